"""MarketCore: move/mask tables, observation layout, start positions, argument errors."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.envs import InvalidActionError, MarketCore
from hltl_env.errors import HLTLError
from hltl_env.spec import DONE, FAILED, PENDING, load_spec
from tests.envs.scripted import MAPS, core


@pytest.mark.parametrize("map", MAPS)
def test_neighbor_actions_follow_the_neighbour_table_and_stay_is_always_valid(map):
    c = core("opp_task1", map)
    w = c.world
    assert c.num_actions == w.max_degree + 1
    assert (c.mask[:, 0] == 1).all() and c.mask.dtype == np.int8
    for v in range(w.num_nodes):
        assert c.move[v, 0] == v
        for k in range(1, c.num_actions):
            u = w.neighbors[v, k - 1]
            assert c.mask[v, k] == (u >= 0)
            assert c.move[v, k] == (u if u >= 0 else v)


@pytest.mark.parametrize("map", MAPS)
def test_region_actions_walk_a_shortest_path_into_the_region(map):
    c = core("opp_task1", map, action_mode="region")
    w = c.world
    assert c.num_actions == len(w.region_names) + 1
    for r, name in enumerate(w.region_names):
        for v in range(0, w.num_nodes, 7):
            d, u, steps = w.region_dist[r, v], v, 0
            while not w.region_mask[r, u]:
                u = int(c.move[u, r + 1])
                steps += 1
                assert steps <= d, f"walk toward {name} from {v} is not shortest"
            assert steps == d
            assert c.move[u, r + 1] == u  # inside: acts as stay


def test_observation_layout_has_positions_then_four_features_per_node_then_time():
    c = core("opp_task1")
    A, K = c.num_agents, c.num_tree_nodes
    assert A == 3 and len(c.node_ids) == K
    assert c.obs_size == 2 * A + 4 * K + 1
    rows = c.observation_table("r2")
    assert len(rows) == c.obs_size
    assert rows[0][1] == "x of r2" and rows[2][1] == "x of r1"
    assert [r[1] for r in rows[2 * A:2 * A + 5]] == [
        "active of node t1", "done of node t1", "failed of node t1", "progress of node t1",
        f"active of node {c.node_ids[1]}"]
    assert rows[-1][1] == "steps elapsed / max_steps"
    # agent r2's observation gathers its own position first
    g = np.arange(c.obs_size, dtype=np.float32)
    assert list(g[c.agent_index[1]][:6]) == [2, 3, 0, 1, 4, 5]
    assert (g[c.agent_index[1]][6:] == g[6:]).all()


def test_positions_are_scaled_into_the_unit_square():
    for map in MAPS:
        xy = core("opp_task1", map).xy
        assert xy.dtype == np.float32 and xy.min() == 0.0 and xy.max() == 1.0


def starts(c, key, episode, start=None):
    return c.sample_starts(np.array([key], dtype=np.uint64), np.array([episode]), start)[0]


def test_starts_are_distinct_cells_of_the_start_region_and_reproducible():
    c = core("opp_task1")
    dock = c.world.region_index["dock"]
    assert list(starts(c, 5, 0)) == list(starts(c, 5, 0))
    draws = c.sample_starts(np.full(3000, 5, dtype=np.uint64), np.arange(3000))
    assert (draws[:, 0] != draws[:, 1]).all() and (draws[:, 1] != draws[:, 2]).all()
    assert (draws[:, 0] != draws[:, 2]).all() and c.world.region_mask[dock, draws].all()
    # uniform over the 24 dock cells, for every robot (a loose chi-square bound)
    for i in range(3):
        counts = np.bincount(draws[:, i], minlength=c.world.num_nodes)[c.world.regions["dock"]]
        expected = 3000 / 24
        assert ((counts - expected) ** 2 / expected).sum() < 60
    # other keys, other episodes: other starts
    assert len({tuple(starts(c, k, 0)) for k in range(30)}) > 25


def test_a_group_larger_than_its_region_uses_every_cell_before_repeating():
    c = core("opp_task1", "supermarket_regions")  # dock has two nodes, three robots start there
    draws = c.sample_starts(np.arange(200, dtype=np.uint64), np.zeros(200, dtype=np.int64))
    assert (draws[:, 0] != draws[:, 1]).all()
    assert set(draws[:, 2]) == set(c.world.regions["dock"].tolist())


def test_vectorised_starts_equal_one_at_a_time_starts():
    c = core("opp_task3")
    keys = np.array([1, 2**62 + 7, 99], dtype=np.uint64)
    eps = np.array([0, 4, 17])
    override = c.parse_start({"r1": "3,2", "r2": "packing", "r3": "packing"})
    for start in (None, override):  # the compiled batch draw and the single envs' Python draw
        batch = c.sample_starts(keys, eps, start)
        for k, e, row in zip(keys, eps, batch, strict=True):
            assert c.sample_one(int(k), int(e), start) == list(row)


def test_start_override_accepts_node_names_indices_and_regions():
    c = core("opp_task1")
    w = c.world
    start = c.parse_start({"r1": "3,2", "r2": w.node("10,7"), "r3": "packing"})
    pos = starts(c, 0, 0, start)
    assert pos[0] == w.node("3,2") and pos[1] == w.node("10,7")
    assert "packing" in w.regions_of(int(pos[2]))


def test_bad_start_names_the_agent_and_what_is_allowed():
    c = core("opp_task1")
    with pytest.raises(HLTLError, match="unknown agent 'r9'"):
        c.parse_start({"r9": "dock"})
    with pytest.raises(HLTLError, match="start of agent r1.*or a region"):
        c.parse_start({"r1": "kitchen"})


def test_spec_is_accepted_as_name_path_dict_or_spec_object():
    spec = load_spec("opp_task2")
    for given in ("opp_task2", spec.source, spec.to_dict(), spec):
        c = MarketCore(given, map="supermarket_regions")
        assert c.spec.name == "opp_task2" and c.agent_ids == ("r1",)
        assert c.world.name == "supermarket_regions"
    assert MarketCore("opp_task2").world.name == "supermarket"  # the spec's own map


@pytest.mark.parametrize("kwargs, message", [
    ({"reward": "dense"}, "unknown reward 'dense'"),
    ({"action_mode": "teleport"}, "unknown action_mode 'teleport'"),
    ({"max_steps": 0}, "max_steps must be an int from 1 to"),
    ({"spec": None}, "needs spec="),
    ({"map": "mall"}, "unknown map 'mall'"),
])
def test_bad_arguments_raise_project_errors_that_say_what_is_allowed(kwargs, message):
    args = {"spec": "opp_task1", **kwargs}
    with pytest.raises(HLTLError, match=message):
        MarketCore(args.pop("spec"), **args)


def test_actions_outside_the_space_raise_invalid_action_error():
    c = core("opp_task1")
    assert c.check_action("r1", np.int64(3)) == 3
    for bad in (5, -1, 1.5, "1", None):
        with pytest.raises(InvalidActionError, match=r"agent r1: action .* is not in Discrete\(5\)"):
            c.check_action("r1", bad)
    assert c.check_joint_action(np.array([0, 4, 1])) == [0, 4, 1]
    for bad in ([0, 5, 1], [0, 1], [[0, 1, 2]], [0.0, 1.0, 2.0]):
        with pytest.raises(InvalidActionError):
            c.check_joint_action(bad)
    assert isinstance(InvalidActionError("x"), ValueError)


@pytest.mark.parametrize("semantics", ["activation", "event"])
@pytest.mark.parametrize("reward", ["progress", "potential"])
def test_episode_info_and_observation_follow_the_monitor(reward, semantics):
    """Random play across resets, with a monitor small enough to clear its tables often: info
    shows the monitor's current values as immutable tuples, and the observation (built from a
    per-configuration template) is a fresh writable array that shares no memory between calls."""
    from hltl_env.envs.core import NODE_FEATURES, Episode

    c = core("seq", reward=reward, semantics=semantics)
    ep = Episode(c)
    assert ep.monitor.semantics == semantics
    m = ep.monitor
    m.cache_limit = 8
    rng = np.random.default_rng(2)
    prev = None
    clears = 0
    for k in range(1500):
        if k == 0 or ep.terminated or ep.truncated:
            ep.reset(c.sample_one(7, k))
        else:
            size = m._size
            ep.step(rng.integers(0, c.num_actions, c.num_agents).tolist())
            clears += m._size < size
        info, obs = ep.info(), ep.global_obs()
        for key, value in (("node_state", m.state), ("node_distance", m.distance),
                           ("node_status", m.status), ("node_active", m.active),
                           ("node_progress", m.progress),
                           ("events", m.events)):
            assert isinstance(info[key], tuple) and list(info[key]) == value, key
        assert info["success"] == m.success and info["violation"] == m.failed
        assert info["step"] == ep.t and ep.terminated == m.terminated
        feats = [f for s, p in zip(m.status, m.progress, strict=True)
                 for f in (s == PENDING, s == DONE, s == FAILED, p)]
        assert info["node_active"] == tuple(int(s == PENDING) for s in m.status)
        expect = np.array([v for p in ep.positions for v in c.xy[p]]
                          + feats + [min(ep.t / c.max_steps, 1.0)], dtype=np.float32)
        assert obs.dtype == np.float32 and obs.tolist() == expect.tolist()
        assert len(feats) == len(NODE_FEATURES) * c.num_tree_nodes
        assert obs.flags.writeable and (prev is None or not np.shares_memory(obs, prev))
        prev = obs
    assert clears > 0
