"""``load_map``: a shipped map name or a path -> a cached, immutable :class:`WorldMap`."""

from __future__ import annotations

from pathlib import Path
from typing import TypeAlias

from hltl_env import data
from hltl_env.errors import MapError, did_you_mean
from hltl_env.world.mapfile import read_map
from hltl_env.world.worldmap import WorldMap, build_world

#: what every ``map=`` / ``world=`` argument takes: a loaded map, a shipped name or a path
MapLike: TypeAlias = WorldMap | str | Path

_CACHE: dict[tuple[str, int, int], WorldMap] = {}


def load_map(name_or_path: MapLike) -> WorldMap:
    """Load a map by shipped name (``"supermarket"``, ``"supermarket_regions"``) or file path.

    Loads are cached by resolved path (and file mtime/size), so every caller shares one
    immutable ``WorldMap``.
    """
    if isinstance(name_or_path, WorldMap):
        return name_or_path
    if not isinstance(name_or_path, str | Path):
        shown = repr(name_or_path)
        raise MapError(f"load_map() needs a map name or a path, not "
                       f"{type(name_or_path).__name__} {shown[:60]}")
    path = data.resolve("maps", name_or_path)
    if path is None:
        known = data.shipped("maps")
        shown = str(name_or_path)
        shown = repr(shown if len(shown) <= 80 else shown[:77] + "...")
        raise MapError(f"unknown map {shown}: no such file and no shipped map of that "
                       f"name {did_you_mean(str(name_or_path)[:200], known)}")
    try:
        path = path.resolve()
        st = path.stat()
    except (OSError, RuntimeError) as e:
        raise MapError(f"{path}: cannot read map file: {e}") from None
    key = (str(path), st.st_mtime_ns, st.st_size)
    world = _CACHE.get(key)
    if world is None:
        world = build_world(read_map(_display(path)))
        _CACHE[key] = world
    return world


def _display(path: Path) -> Path:
    """The path relative to the working directory when possible, for shorter error messages."""
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path
