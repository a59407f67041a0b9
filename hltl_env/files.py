"""Writing output files safely: atomically, with the user's umask, errors as ``OutputError``.

A bottom-layer module (it imports nothing from the package but ``hltl_env.errors``), so every
layer may use it. ``write_bytes_atomic(path, data)`` / ``write_text_atomic(path, text)``:

- the parent directories are created;
- the data goes to a temporary file in the same directory (``.<name>.<random>.tmp``), which is
  flushed, ``fsync``-ed and renamed over ``path`` (``os.replace``): a reader sees the old file
  or the whole new one, never a half-written one, and a full disk, Ctrl-C or a SIGTERM /
  SIGHUP (``timeout``, ``kill``, a closed terminal) leaves no partial file behind: the
  temporary file is removed, then the signal has its usual effect (see ``_signals_remove``);
- a new file gets the mode ``0o666`` minus the user's umask (``0644`` under umask ``022``), as
  ``open()`` would give it; an existing file keeps its mode; a symlink keeps pointing where it
  did (its target is replaced);
- an existing path that is not a regular file or a directory (``/dev/null``, ``/dev/stdout``, a
  FIFO) is written in place: renaming over a device is never what a user meant;
- every ``OSError`` becomes one ``OutputError`` that names the file and the reason.

``check_writable(path)`` does the same checks (and creates the directories) without writing:
commands call it before long work, so a bad ``-o`` fails at once.
"""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from hltl_env.errors import OutputError

__all__ = ["OutputError", "check_writable", "ensure_dir", "open_atomic", "umask",
           "write_bytes_atomic", "write_text_atomic"]


def _reason(e: OSError) -> str:
    return e.strerror or str(e) or type(e).__name__


def _error(path: str | Path, e: OSError, what: str = "write") -> OutputError:
    return OutputError(f"cannot {what} {path}: {_reason(e)}")


def umask() -> int:
    """The process's umask, read without changing it where the OS allows (Linux)."""
    with contextlib.suppress(OSError, ValueError), \
            open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    old = os.umask(0o022)  # elsewhere: set and restore (not thread-safe, but brief)
    os.umask(old)
    return old


def ensure_dir(path: str | Path) -> Path:
    """Create directory ``path`` (and its parents); ``OutputError`` if that is not possible."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"cannot create directory {p}: a file of that name exists") from None
    except OSError as e:
        raise _error(p, e, "create directory") from None
    if not p.is_dir():
        raise OutputError(f"cannot create directory {p}: a file of that name exists")
    return p


def _target(path: str | Path) -> tuple[Path, os.stat_result | None]:
    """The file to replace (symlinks followed) and its stat, or None when it does not exist."""
    p = Path(path)
    if str(path) == "" or p.name in ("", ".", ".."):
        raise OutputError(f"cannot write {str(path)!r}: not a file name")
    try:
        if p.is_symlink():
            p = Path(os.path.realpath(p))
        st = os.stat(p)
    except FileNotFoundError:
        return p, None
    except OSError as e:
        raise _error(path, e) from None
    if stat.S_ISDIR(st.st_mode):
        raise OutputError(f"cannot write {path}: it is a directory (give a file name)")
    return p, st


def check_writable(path: str | Path) -> Path:
    """Fail now (``OutputError``) if ``write_*_atomic(path, ...)`` cannot work: the path is a
    directory, or its directory cannot be created or written. Creates the directories."""
    p, st = _target(path)
    if st is not None and not stat.S_ISREG(st.st_mode):
        if not os.access(p, os.W_OK):
            raise OutputError(f"cannot write {path}: permission denied")
        return Path(path)
    ensure_dir(p.parent)
    try:  # the only reliable test (root ignores modes, read-only mounts, /proc)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as e:
        raise _error(path, e) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)
    return Path(path)


#: Signals that end a process by default and that a user sends to stop a write.
_STOP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGINT", "SIGHUP")
                      if hasattr(signal, n))


@contextlib.contextmanager
def _signals_remove(tmp: str) -> Iterator[None]:
    """While the block writes ``tmp``: a stop signal removes it first. A signal whose handler
    is the default (SIGTERM, SIGHUP) is then delivered again with that default, so the process
    still ends as it would have (exit status -15 for SIGTERM); a Python handler (SIGINT's
    ``KeyboardInterrupt``) is called, and an exception it raises unwinds through
    ``open_atomic``, which removes the file. Ignored signals stay ignored. Only the main thread
    can set handlers; elsewhere the block runs unguarded."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old: dict[int, object] = {}

    def handler(signum: int, frame: object) -> None:
        prev = old[signum]
        if callable(prev):
            prev(signum, frame)
            return
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        signal.signal(signum, prev)  # the default: the process ends now
        signal.raise_signal(signum)

    for sig in _STOP_SIGNALS:
        prev = signal.getsignal(sig)
        if prev is None or prev == signal.SIG_IGN:  # set outside Python, or ignored: leave it
            continue
        old[sig] = prev
        signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, prev in old.items():
            if signal.getsignal(sig) is handler:
                signal.signal(sig, prev)


@contextlib.contextmanager
def open_atomic(path: str | Path, mode: str = "wb", encoding: str | None = None
                ) -> Iterator[IO]:
    """``with open_atomic(path, "w") as fh: fh.write(...)``: the file appears (whole) only when
    the block ends without an exception. ``mode`` is ``"wb"`` or ``"w"``."""
    if mode not in ("w", "wb"):
        raise ValueError(f"open_atomic: mode must be 'w' or 'wb', not {mode!r}")
    if mode == "w" and encoding is None:
        encoding = "utf-8"
    p, st = _target(path)
    if st is not None and not stat.S_ISREG(st.st_mode):  # a device or a FIFO: in place
        try:
            with open(p, mode, encoding=encoding) as fh:
                yield fh
        except OSError as e:
            raise _error(path, e) from None
        return
    ensure_dir(p.parent)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as e:
        raise _error(path, e) from None
    try:
        with _signals_remove(tmp), os.fdopen(fd, mode, encoding=encoding) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
            os.chmod(tmp, stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~umask())
            os.replace(tmp, p)
    except BaseException as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise _error(path, e) from None
        raise
    with contextlib.suppress(OSError):  # make the rename itself durable
        dfd = os.open(p.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see the module docstring); returns ``Path(path)``."""
    with open_atomic(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def write_text_atomic(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see the module docstring); returns ``Path(path)``."""
    return write_bytes_atomic(path, text.encode(encoding))
