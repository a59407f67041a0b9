"""The shipped maps: the supermarket grid as in the reference, and its region-level twin."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest

from hltl_env.world import load_map

SECTIONS = {  # docs/maps.md: aisle columns beside each shelf, y = 8..12
    "grocery": (5, 8), "health": (10, 13), "outdoor": (15, 18),
    "pet": (20, 23), "furniture": (25, 28), "electronics": (30, 33),
}
SHELVES = [(6, 7), (11, 12), (16, 17), (21, 22), (26, 27), (31, 32)]


def cells(world, region):
    return {tuple(int(c) for c in world.node_names[v].split(",")) for v in world.regions[region]}


def test_grid_is_40_by_15_with_540_free_cells(grid):
    assert grid.grid == (40, 15)
    assert grid.num_nodes == 600 - 60 == 540
    assert grid.max_degree == 4
    assert grid.connected


def test_shelf_cells_are_not_nodes(grid):
    names = set(grid.node_names)
    for x0, x1 in SHELVES:
        for x in (x0, x1):
            for y in range(8, 13):
                assert f"{x},{y}" not in names
    assert "6,7" in names and "6,13" in names  # round the shelf, front and back


def test_section_cells_match_the_reference(grid):
    for name, (xl, xr) in SECTIONS.items():
        assert cells(grid, name) == {(x, y) for x in (xl, xr) for y in range(8, 13)}
    assert cells(grid, "dock") == {(x, y) for x in range(2, 6) for y in range(6)}
    assert cells(grid, "packing") == {(x, y) for x in range(35, 39) for y in range(4)}


def test_synonyms_for_lexical_grounding(grid, regions):
    assert grid.synonyms["health"][:4] == ("medicine", "pharmaceuticals", "pharmacy", "medical")
    assert {"loading bay", "depot"} <= set(grid.synonyms["dock"])
    assert "checkout" in grid.synonyms["packing"] and "garden" in grid.synonyms["outdoor"]
    assert dict(regions.synonyms) == dict(grid.synonyms)


@pytest.mark.parametrize("name", ["supermarket", "supermarket_regions"])
def test_reference_shortest_distances(name):
    w = load_map(name)
    expected = {"grocery": 3, "health": 8, "outdoor": 13, "pet": 18, "furniture": 23,
                "electronics": 28, "packing": 30}
    assert {r: w.region_distance("dock", r) for r in expected} == expected
    for a, b in itertools.pairwise(SECTIONS):
        assert w.region_distance(a, b) == 2
    assert w.region_distance("electronics", "packing") == 7


def test_regions_map_equals_grid_on_every_region_pair(grid, regions):
    assert set(regions.region_names) == set(grid.region_names)
    for a, b in itertools.combinations(grid.region_names, 2):
        assert regions.region_distance(a, b) == grid.region_distance(a, b), (a, b)


def represented_cells(grid, name):
    """The grid cells a declared node of the regions map stands for (see its header)."""
    if name.startswith("j"):
        return [grid.node(f"{name[1:]},7")]
    fixed = {"dock.n": "5,5", "dock.m": "5,4", "dock.s": "5,3", "packing": "35,3"}
    if name in fixed:
        return [grid.node(fixed[name])]
    section, side = name.split(".")
    x = SECTIONS[section][0 if side == "w" else 1]
    return [grid.node(f"{x},{y}") for y in range(8, 13)]


def test_regions_map_equals_grid_on_every_declared_node_pair(grid, regions):
    declared = [n for n, c in zip(regions.node_names, regions.corridor, strict=True) if not c]
    assert len(declared) == 28 and regions.num_nodes == 85
    for a, b in itertools.combinations(declared, 2):
        d_grid = grid.dist[np.ix_(represented_cells(grid, a), represented_cells(grid, b))].min()
        assert regions.dist[regions.node(a), regions.node(b)] == d_grid, (a, b)


def test_junctions_and_corridors_are_unlabelled(regions):
    labelled = regions.region_mask.any(axis=0)
    for v, name in enumerate(regions.node_names):
        assert labelled[v] == (not (name.startswith("j") or regions.corridor[v]))


@pytest.mark.parametrize("name", ["supermarket", "supermarket_regions"])
def test_no_region_lies_on_every_shortest_path_between_two_others(name):
    """Ordered tasks stay feasible: a robot can go from a to b without entering another region."""
    w = load_map(name)
    for a, b in itertools.permutations(w.region_names, 2):
        others = set().union(*(w.regions[r].tolist() for r in w.region_names if r not in (a, b)))
        sub = nx.subgraph_view(w.graph, filter_node=lambda v, o=others: v not in o)
        src, dst = w.regions[a].tolist(), w.regions[b].tolist()
        lengths = nx.multi_source_dijkstra_path_length(sub, src)
        assert min(lengths.get(v, np.inf) for v in dst) == w.region_distance(a, b), (a, b)


def test_positions_are_consistent_with_the_grid(regions):
    for name in ("grocery.w", "electronics.e", "j13", "packing"):
        cell = represented_cells(load_map("supermarket"), name)[0]
        gx, gy = load_map("supermarket").positions[cell]
        x, y = regions.positions[regions.node(name)]
        assert x == gx and gy <= y <= gy + 2
