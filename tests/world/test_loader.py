"""load_map: shipped names and paths, caching, unknown names."""

from __future__ import annotations

import pytest

from hltl_env import data
from hltl_env.errors import MapError
from hltl_env.world import WorldMap, load_map


def test_shipped_maps_load_by_name():
    assert {"supermarket", "supermarket_regions"} <= set(data.shipped("maps"))
    for name in ("supermarket", "supermarket_regions"):
        w = load_map(name)
        assert isinstance(w, WorldMap) and w.name == name


def test_loads_are_cached_by_resolved_path():
    path = data.resolve("maps", "supermarket")
    assert load_map("supermarket") is load_map(path) is load_map(str(path))


def test_edited_file_is_reloaded(write_map):
    p = write_map("nodes: {a: [0, 0]}\n")
    first = load_map(p)
    p.write_text("nodes: {a: [0, 0], b: [1, 0]}\nedges: [[a, b]]\n")
    assert load_map(p).num_nodes == 2 and first.num_nodes == 1


def test_unknown_map_name_lists_shipped_maps():
    with pytest.raises(MapError, match=r"unknown map 'supermaket'.*did you mean 'supermarket'\?"):
        load_map("supermaket")
