"""The map file format: grid and graph forms, corridor expansion, and one test per MapError."""

from __future__ import annotations

import re

import numpy as np
import pytest

from hltl_env.errors import MapError
from hltl_env.world import load_map, parse_map

GRID = """
grid: {width: 4, height: 3, obstacles: [[1, 2, 1, 1]]}
regions:
  a: {cells: [[0, 0, 0, 2]], synonyms: [alpha]}
  b: {nodes: ["3,2"]}
"""


def test_grid_form_names_cells_x_comma_y_row_by_row(map_from):
    w = map_from(GRID)
    assert w.grid == (4, 3)
    assert w.num_nodes == 12 - 2
    assert w.node_names[:4] == ("0,0", "1,0", "2,0", "3,0")
    assert "1,1" not in w.node_names and "2,1" not in w.node_names
    assert tuple(w.positions[w.node("3,2")]) == (3.0, 2.0)
    assert w.graph.number_of_edges() == 10  # 4-connected around the 2x1 block


def test_grid_regions_from_cells_and_nodes(map_from):
    w = map_from(GRID)
    assert [w.node_names[v] for v in w.regions["a"]] == ["0,0", "0,1", "0,2"]
    assert [w.node_names[v] for v in w.regions["b"]] == ["3,2"]
    assert w.synonyms == {"a": ("alpha",), "b": ()}


def test_name_defaults_to_file_stem(write_map):
    assert load_map(write_map(GRID, "tiny_store.yaml")).name == "tiny_store"


@pytest.mark.parametrize("k", [1, 2, 5])
def test_edge_of_length_k_expands_into_k_minus_1_corridor_nodes(map_from, k):
    w = map_from(f"""
    nodes: {{a: [0, 0], b: [{k}, 2]}}
    edges: [[a, b, {{length: {k}}}]]
    """)
    assert w.num_nodes == 2 + (k - 1)
    assert w.node_names[2:] == tuple(f"a~b:{i}" for i in range(1, k))
    assert w.dist[w.node("a"), w.node("b")] == k
    assert w.corridor.tolist() == [False, False] + [True] * (k - 1)
    if k > 1:
        np.testing.assert_allclose(w.positions[2], [1.0, 2 / k])  # interpolated
        assert w.regions_of("a~b:1") == ()


def test_graph_form_keeps_file_order_and_default_length_one(map_from):
    w = map_from("""
    nodes: {z: [0, 0], y: [1, 0], x: [2, 0]}
    edges: [[z, y], [y, x]]
    regions: {ends: {nodes: [z, x]}}
    """)
    assert w.node_names == ("z", "y", "x")
    assert w.region_distance("z", "x") == 2
    assert w.grid is None


def test_disconnected_graph_is_allowed_and_reported(map_from):
    w = map_from("nodes: {a: [0, 0], b: [1, 0]}\n")
    assert not w.connected
    assert w.dist[0, 1] == -1
    assert w.region_distance("a", "b") == float("inf")


def test_parse_map_accepts_a_dict():
    md = parse_map({"nodes": {"a": [0, 0], "b": [1, 1]}, "edges": [["a", "b"]]}, "<test>")
    assert md.node_names == ["a", "b"] and md.edges == [(0, 1)]


# --- one test per error kind: message names file, key path, position, and what is allowed ---


def error_of(write_map, text: str) -> str:
    path = write_map(text)
    with pytest.raises(MapError) as e:
        load_map(path)
    msg = str(e.value)
    assert msg.startswith(str(path)) or msg.startswith(path.name) or path.name in msg
    return msg


def test_yaml_syntax_error_has_line_and_column(write_map):
    msg = error_of(write_map, "grid:\n  width: [1, 2\n  height: 3\n")
    assert "YAML syntax error" in msg
    assert re.search(r"line \d+, column \d+", msg)


def test_unknown_top_level_key_lists_allowed_keys(write_map):
    msg = error_of(write_map, GRID + "colour: red\n")
    assert "colour, line 5, column 1:" in msg
    assert "allowed: name, description, grid, nodes, edges, regions, capacity" in msg


def test_unknown_region_key_lists_allowed_keys(write_map):
    msg = error_of(write_map, "grid: {width: 2, height: 2}\nregions: {a: {cell: [[0, 0, 0, 0]]}}\n")
    assert "regions.a.cell" in msg and "allowed: cells, nodes, synonyms" in msg


def test_needs_exactly_one_of_grid_or_nodes(write_map):
    msg = error_of(write_map, "grid: {width: 2, height: 2}\nnodes: {a: [0, 0]}\n")
    assert "exactly one of 'grid'" in msg


def test_region_cell_on_obstacle(write_map):
    msg = error_of(write_map, """
    grid: {width: 4, height: 3, obstacles: [[1, 2, 1, 1]]}
    regions:
      a: {cells: [[0, 0, 0, 2], [0, 3, 1, 1]]}
    """)
    assert "regions.a.cells[1], line 3" in msg and "cell (1, 1) is an obstacle" in msg


def test_region_cells_out_of_bounds(write_map):
    msg = error_of(write_map, "grid: {width: 4, height: 3}\nregions: {a: {cells: [[0, 4, 0, 0]]}}\n")
    assert "regions.a.cells[0]" in msg and "out of bounds (x in 0..3, y in 0..2)" in msg


def test_obstacle_out_of_bounds(write_map):
    msg = error_of(write_map, "grid: {width: 4, height: 3, obstacles: [[0, 0, 0, 3]]}\n")
    assert "grid.obstacles[0]" in msg and "out of bounds" in msg


def test_malformed_rectangle(write_map):
    msg = error_of(write_map, "grid: {width: 4, height: 3, obstacles: [[0, 0, 0]]}\n")
    assert "[x0, x1, y0, y1]" in msg


def test_unknown_node_in_edge_suggests_a_name(write_map):
    msg = error_of(write_map, "nodes: {dock: [0, 0], packing: [1, 0]}\nedges: [[dock, pakcing]]\n")
    assert "edges[0][1]" in msg and "unknown node 'pakcing'" in msg
    assert "did you mean 'packing'?" in msg


@pytest.mark.parametrize("length", ["0", "1.5", "true", "x"])
def test_bad_edge_length(write_map, length):
    msg = error_of(write_map, f"nodes: {{a: [0, 0], b: [1, 0]}}\nedges: [[a, b, {{length: {length}}}]]\n")
    assert "edges[0][2].length" in msg and "edge length must be" in msg


def test_unknown_edge_attribute(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0], b: [1, 0]}\nedges: [[a, b, {cost: 2}]]\n")
    assert "unknown key 'cost' (allowed: length)" in msg


def test_duplicate_node_name(write_map):
    msg = error_of(write_map, "nodes:\n  a: [0, 0]\n  a: [1, 0]\n")
    assert "nodes.a, line 3" in msg and "duplicate key 'a'" in msg


def test_duplicate_region_name(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0]}\nregions:\n  r: {nodes: [a]}\n  r: {nodes: [a]}\n")
    assert "regions.r" in msg and "duplicate key 'r'" in msg


def test_duplicate_edge(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0], b: [1, 0]}\nedges: [[a, b], [b, a]]\n")
    assert "edges[1]" in msg and "duplicate edge" in msg


def test_self_loop(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0]}\nedges: [[a, a]]\n")
    assert "self-loop" in msg


def test_corridor_name_clash(write_map):
    msg = error_of(write_map, 'nodes: {a: [0, 0], b: [1, 0], "a~b:1": [2, 0]}\n'
                              "edges: [[a, b, {length: 2}]]\n")
    assert "clashes" in msg


def test_bad_node_position(write_map):
    msg = error_of(write_map, "nodes: {a: [0]}\n")
    assert "nodes.a" in msg and "[x, y]" in msg


@pytest.mark.parametrize("name", ["pick_up", "Dock", "2nd", "dock-a"])
def test_region_name_must_be_a_proposition_prefix(write_map, name):
    msg = error_of(write_map, f"nodes: {{a: [0, 0]}}\nregions: {{{name}: {{nodes: [a]}}}}\n")
    assert f"regions.{name}" in msg and "[a-z][a-z0-9]*" in msg and "no underscores" in msg


def test_region_unknown_node(write_map):
    msg = error_of(write_map, "nodes: {dock: [0, 0]}\nregions: {d: {nodes: [dokc]}}\n")
    assert "regions.d.nodes[0]" in msg and "did you mean 'dock'?" in msg


def test_region_node_not_a_free_cell(write_map):
    msg = error_of(write_map, "grid: {width: 2, height: 2, obstacles: [[0, 0, 0, 0]]}\n"
                              'regions: {d: {nodes: ["0,0"]}}\n')
    assert "not a free cell '0,0'" in msg


def test_region_cells_need_grid_form(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0]}\nregions: {d: {cells: [[0, 0, 0, 0]]}}\n")
    assert "'cells' needs the grid form" in msg


def test_empty_region(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0]}\nregions: {d: {synonyms: [x]}}\n")
    assert "at least one node" in msg


def test_synonym_claimed_by_two_regions(write_map):
    msg = error_of(write_map, "nodes: {a: [0, 0]}\nregions:\n"
                              "  d: {nodes: [a], synonyms: [depot]}\n"
                              "  e: {nodes: [a], synonyms: [Depot]}\n")
    assert "regions.e.synonyms[0]" in msg and "already names region 'd'" in msg


def test_bad_grid_size(write_map):
    msg = error_of(write_map, "grid: {width: 0, height: 2}\n")
    assert "grid.width" in msg and "width must be >= 1" in msg


def test_not_a_mapping(write_map):
    msg = error_of(write_map, "- a\n- b\n")
    assert "expected a mapping" in msg


def test_capacity_is_unlimited_by_default_one_number_or_per_node(map_from):
    assert map_from(GRID).capacity.tolist() == [0] * 10
    assert map_from(GRID + "capacity: 1\n").capacity.tolist() == [1] * 10
    w = map_from("""
    nodes: {a: [0, 0], b: [2, 0]}
    edges: [[a, b, {length: 2}]]
    capacity: {b: 3}
    """)
    assert w.capacity.tolist() == [0, 3, 0]  # a, b, then the corridor node a~b:1
    assert load_map("supermarket").capacity.min() == 1
    assert load_map("supermarket_regions").capacity.max() == 0


@pytest.mark.parametrize(("extra", "expected"), [
    ("capacity: 0\n", "capacity, line 5"),
    ("capacity: {'9,9': 1}\n", "capacity.9,9"),
    ("capacity: {'0,0': two}\n", "capacity.0,0"),
])
def test_bad_capacity_names_the_key(write_map, extra, expected):
    assert expected in error_of(write_map, GRID + extra)
