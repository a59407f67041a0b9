"""The graph world: map files (``maps/*.yaml``) -> :class:`WorldMap` (networkx graph + numpy tables).

Knows nothing about LTL: a region is a named set of nodes; ``spec/`` turns regions into
propositions.
"""

from hltl_env.errors import MapError
from hltl_env.world.loader import MapLike, load_map
from hltl_env.world.mapfile import MapData, parse_map, read_map
from hltl_env.world.worldmap import WorldMap, build_world

__all__ = ["MapData", "MapError", "MapLike", "WorldMap", "build_world", "load_map", "parse_map", "read_map"]
