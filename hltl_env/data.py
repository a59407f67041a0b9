"""Where shipped data lives: ``maps/`` and ``specs/`` (installed as ``hltl_env/_data/...``).

A wheel carries them inside the package; a source checkout or editable install reads them from
the repository root. Both resolve the same names, so ``load_spec("opp_task1")`` works anywhere.
"""

from __future__ import annotations

from pathlib import Path

_PKG = Path(__file__).resolve().parent


def data_dir(kind: str) -> Path:
    """The directory of shipped ``kind`` files (``"maps"`` or ``"specs"``)."""
    installed = _PKG / "_data" / kind
    return installed if installed.is_dir() else _PKG.parent / kind


def shipped(kind: str) -> list[str]:
    """Names (file stems) of the shipped ``kind`` files, sorted."""
    d = data_dir(kind)
    return sorted(p.stem for p in d.glob("*.yaml")) if d.is_dir() else []


def resolve(kind: str, name_or_path: str | Path) -> Path | None:
    """A path as given if it exists, else the shipped file of that name, else ``None`` (also
    for names no file can have: too long for the file system, a NUL byte)."""
    p = Path(name_or_path)
    try:
        if p.is_file():
            return p
        if p.suffix == "" and p.name == str(name_or_path):
            q = data_dir(kind) / f"{p.name}.yaml"
            if q.is_file():
                return q
    except (OSError, ValueError):
        pass
    return None
