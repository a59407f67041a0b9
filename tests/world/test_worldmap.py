"""WorldMap tables: neighbours, distances, toward_region, lookups, start nodes, immutability."""

from __future__ import annotations

import dataclasses

import networkx as nx
import numpy as np
import pytest

from hltl_env.errors import MapError
from hltl_env.world import load_map


@pytest.fixture(scope="module", params=["supermarket", "supermarket_regions"])
def world(request):
    return load_map(request.param)


def test_neighbours_table_matches_the_graph(world):
    assert world.neighbors.shape == (world.num_nodes, world.max_degree)
    assert world.max_degree == world.degree.max()
    for v in range(world.num_nodes):
        row = world.neighbors[v]
        d = world.degree[v]
        assert row[:d].tolist() == sorted(world.graph.neighbors(v))  # fixed order: by node index
        assert (row[d:] == -1).all()


def test_graph_nodes_carry_name_pos_regions(world):
    for v in (0, world.num_nodes - 1):
        attrs = world.graph.nodes[v]
        assert attrs["name"] == world.node_names[v]
        assert tuple(attrs["pos"]) == tuple(world.positions[v])
        assert attrs["regions"] == world.regions_of(v)
    assert sorted(world.graph.nodes) == list(range(world.num_nodes))


def test_distances_equal_networkx_bfs(world):
    ref = dict(nx.all_pairs_shortest_path_length(world.graph))
    for v in range(0, world.num_nodes, 7):
        assert [ref[v].get(u, -1) for u in range(world.num_nodes)] == world.dist[v].tolist()
    assert world.dist.dtype == np.int32
    assert (world.dist == world.dist.T).all()


def test_region_mask_and_region_dist_agree_with_regions(world):
    for r, name in enumerate(world.region_names):
        assert world.region_index[name] == r
        assert np.flatnonzero(world.region_mask[r]).tolist() == world.regions[name].tolist()
        assert (world.region_dist[r] == world.dist[:, world.regions[name]].min(axis=1)).all()


def test_toward_region_step_decreases_region_distance_by_one(world):
    for r in range(len(world.region_names)):
        for v in range(world.num_nodes):
            a = world.toward_region[r, v]
            d = world.region_dist[r, v]
            if d <= 0:
                assert a == 0
            else:
                assert 1 <= a <= world.degree[v]
                assert world.region_dist[r, world.neighbors[v, a - 1]] == d - 1


def test_walking_toward_a_region_never_passes_through_another(world):
    # ties between shortest paths go to the one that enters no other region
    for target in world.region_names:
        r = world.region_index[target]
        for source in world.region_names:
            for v in world.regions[source]:
                v = int(v)
                while world.toward_region[r, v]:
                    v = int(world.neighbors[v, world.toward_region[r, v] - 1])
                    assert set(world.regions_of(v)) <= {source, target}, (source, target)
                assert world.region_mask[r, v]


def test_region_distance_accepts_regions_nodes_and_ints(world):
    dock, packing = world.regions["dock"], world.regions["packing"]
    assert world.region_distance("dock", "packing") == 30
    assert world.region_distance(int(dock[0]), "dock") == 0
    assert world.region_distance(world.node_names[packing[0]], "packing") == 0
    with pytest.raises(MapError, match="unknown region or node 'furnture'.*did you mean 'furniture'"):
        world.region_distance("furnture", "dock")


def test_node_lookup_and_errors(world):
    name = world.node_names[3]
    assert world.node(name) == 3 and world.node(3) == 3
    with pytest.raises(MapError, match="unknown node"):
        world.node("nowhere")
    with pytest.raises(MapError, match="out of range"):
        world.node(world.num_nodes)


def test_regions_of_lists_regions_in_order(world):
    v = int(world.regions["grocery"][0])
    assert world.regions_of(v) == ("grocery",)
    assert world.regions_of(world.node_names[v]) == ("grocery",)


def test_start_nodes_are_seeded_and_distinct(world):
    a = world.start_nodes("dock", 2, np.random.default_rng(7))
    b = world.start_nodes("dock", 2, np.random.default_rng(7))
    assert a == b and len(set(a)) == 2
    assert set(a) <= set(world.regions["dock"].tolist())
    assert all(isinstance(v, int) for v in a)
    assert world.start_nodes("dock", 2, 7) == a  # an int seed works too
    assert world.start_nodes("dock", 0, 0) == []


def test_start_nodes_repeat_only_after_using_every_node(world):
    n = len(world.regions["packing"])
    starts = world.start_nodes("packing", n + 1, 0)
    assert len(starts) == n + 1
    assert set(starts[:n]) == set(world.regions["packing"].tolist())


def test_start_nodes_unknown_region(world):
    with pytest.raises(MapError, match="did you mean 'dock'"):
        world.start_nodes("dokc", 1, 0)


def test_world_is_immutable(world):
    with pytest.raises(dataclasses.FrozenInstanceError):
        world.name = "x"
    for arr in (world.neighbors, world.dist, world.toward_region, world.region_mask,
                world.positions, world.degree, world.regions["dock"]):
        with pytest.raises(ValueError):
            arr[0] = 0
    with pytest.raises(TypeError):
        world.regions["x"] = np.array([0])
    with pytest.raises(nx.NetworkXError):
        world.graph.add_node(10**6)


@pytest.mark.parametrize("seed", range(6))
def test_all_pairs_distances_match_networkx_on_random_maps(seed):
    """Both BFS modes (pair lists on corridors, bit-packed rows on open areas) are exact."""
    import random

    from hltl_env.world import build_world, parse_map

    rng = random.Random(seed)
    n = rng.randint(3, 120)
    edges = {tuple(sorted(rng.sample(range(n), 2))) for _ in range(rng.randint(n // 2, 3 * n))}
    md = parse_map({"nodes": {f"n{i}": [i, 0] for i in range(n)},
                    "edges": [[f"n{a}", f"n{b}", {"length": rng.randint(1, 6)}]
                              for a, b in sorted(edges)],
                    "regions": {f"r{j}": {"nodes": [f"n{i}" for i in rng.sample(range(n), 2)]}
                                for j in range(3)}})
    w = build_world(md)
    ref = dict(nx.all_pairs_shortest_path_length(w.graph))
    for v in range(w.num_nodes):
        for u in range(w.num_nodes):
            assert w.dist[v, u] == ref[v].get(u, -1)
    for r in range(len(w.region_names)):
        for v in range(w.num_nodes):
            d, a = w.region_dist[r, v], w.toward_region[r, v]
            if d > 0:
                assert w.region_dist[r, w.neighbors[v, a - 1]] == d - 1
            else:
                assert a == 0
