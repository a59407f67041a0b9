"""Recording files by name and by content, without loading rerun-sdk: the file of each episode
(``episode_path``), which names can be patterns for it (``check_pattern``), and whether a file is
a Rerun recording at all (``check_recording``, what ``hltl view`` opens)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from hltl_env.errors import HLTLError
from hltl_env.files import OutputError


class PatternError(OutputError, ValueError):
    """A recording path that cannot name a file (``check_pattern``): an ``OutputError``, and a
    ``ValueError`` for callers that check values."""


def episode_path(path: str | Path, episode: int, spec: str = "") -> Path:
    """File of episode ``k``: ``{episode}`` (and ``{spec}``) in the name are formatted;
    otherwise episode 0 writes ``path`` itself and episode k >= 1 writes ``<stem>-ep<k><suffix>``
    next to it. A name that is not a usable pattern is an ``OutputError``
    (``check_pattern``)."""
    s = check_pattern(path)
    if "{" in s or "}" in s:
        return Path(s.format(episode=episode, spec=spec))
    p = Path(s)
    return p if episode == 0 else p.with_name(f"{p.stem}-ep{episode}{p.suffix or '.rrd'}")


def check_pattern(path: Any) -> str:
    """``path`` as a string, if it is a file name or pattern ``episode_path`` can use: a
    ``str`` or ``os.PathLike``, not empty, with only ``{episode}`` (``{episode:03d}``) and
    ``{spec}`` in braces. Anything else (``None``, ``'{x}.rrd'``, ``'{'``) is a
    ``PatternError`` (an ``OutputError``) that says what is allowed."""
    if isinstance(path, os.PathLike):
        path = os.fspath(path)
    if not isinstance(path, str) or not path.strip():
        raise PatternError(f"recording path {path!r}: give a file name such as 'out/run.rrd' "
                          "(a str or a path; '{episode}' and '{spec}' may be in it)")
    try:
        path.format(episode=0, spec="spec")
    except (KeyError, IndexError, ValueError, AttributeError) as e:
        raise PatternError(f"recording path {path!r}: not a usable file name pattern ({e!r}); "
                          "only {episode} (e.g. {episode:03d}) and {spec} may be in braces") \
            from None
    return path


RRD_MAGIC = b"RRF"  # every .rrd starts with it (then the format version: RRF2 here)


def check_recording(path: str | Path) -> Path:
    """``path`` if it is a Rerun recording (a file that starts with ``RRD_MAGIC``); else an
    ``HLTLError`` naming it and what it starts with. What ``hltl view`` opens."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            head = fh.read(4)
    except IsADirectoryError:
        raise HLTLError(f"{path}: a directory, not a recording (give the .rrd files, e.g. "
                        "out/*.rrd)") from None
    except FileNotFoundError:
        raise HLTLError(f"no such recording: {path} (write one with 'hltl demo' or "
                        "'hltl run SPEC --rrd FILE.rrd')") from None
    except OSError as e:
        raise HLTLError(f"cannot read {path}: {e.strerror or e}") from None
    if not head.startswith(RRD_MAGIC):
        raise HLTLError(f"{path}: not a Rerun recording (it starts with {head!r}; an .rrd "
                        f"file starts with {RRD_MAGIC!r}); write one with 'hltl demo' or "
                        "'hltl run SPEC --rrd FILE.rrd'")
    return p
