"""The spec-graph observation (``observation_mode="graph"``): layout and meaning of features."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv
from hltl_env.envs.graph import (
    KIND,
    LEAF,
    RELEVANT,
    REMAINING,
    ROBOTS,
    STATUS,
    node_columns,
    node_feature_size,
    robot_columns,
    robot_feature_size,
)
from hltl_env.spec.shape import COMPOSITE_KINDS, LEAF_KINDS
from hltl_env.spec.source import SpecList

MAP = "supermarket_regions"
INACTIVE, PENDING, DONE, FAILED = range(4)  # columns of the status block
TWO_ROBOTS = {"root": "t", "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}},
              "nodes": {"t": "F t_1 & F t_2", "t_1": "F health_r1", "t_2": "F pet_r2"}}


def env_of(spec="opp_task1", **kw):
    return HLTLMarketEnv(spec=spec, map=MAP if isinstance(spec, str) else None,
                         observation_mode="graph", **kw)


def rows_by_name(env):
    core = env.unwrapped.core
    g = core.graph
    return {n: int(g.row_of[k]) for k, n in enumerate(core.node_ids)}


def kind(obs_nodes, row):
    k = int(np.flatnonzero(obs_nodes[row, KIND:KIND + 10])[0])
    return COMPOSITE_KINDS[k] if k < 5 else LEAF_KINDS[k - 5]


def test_layout_and_blocks_tile_the_features():
    env = env_of()
    obs, _ = env.reset(seed=0)
    R, G = 3, len(env.world.region_names)
    F = node_feature_size(R, G)
    assert obs["nodes"].shape == (18, F)
    assert obs["robots"].shape == (R, robot_feature_size(G, False)) == (R, 3 * G + 5)
    cols = node_columns(R, G)
    covered = sorted(c for a, w in cols.values() for c in range(a, a + w))
    assert covered == list(range(F))
    rc = robot_columns(G, options=True)
    assert sorted(c for a, w in rc.values() for c in range(a, a + w)) == list(range(4 * G + 6))
    assert env.observation_space.contains(obs)


def test_tree_rows_are_breadth_first_with_parents():
    env = env_of()
    obs, _ = env.reset(seed=0)
    row = rows_by_name(env)
    assert row["t1"] == 0 and obs["parent"][0] == -1
    assert [row[c] for c in ("t1_1", "t1_2", "t1_3", "t1_4")] == [1, 2, 3, 4]
    spec = env.hltl_spec
    for n, p in spec.parent.items():
        if p:
            assert obs["parent"][row[n]] == row[p]
    assert obs["node_mask"].sum() == len(spec.node_ids)
    levels = [spec.level[n] for n in sorted(row, key=row.get)]
    assert levels == sorted(levels)


def test_kinds_status_relevance_and_names_at_reset():
    env = env_of()
    obs, _ = env.reset(seed=0)
    nodes, row = obs["nodes"], rows_by_name(env)
    assert kind(nodes, row["t1_2"]) == "sequence"
    assert kind(nodes, row["t1_1_3"]) == "joint_visit"
    assert kind(nodes, row["t1_1_1"]) == "wait_for"
    assert kind(nodes, row["t1_4_1"]) == "visit"
    assert nodes[row["t1_4_1"], LEAF] == 1 and nodes[row["t1_4"], LEAF] == 0
    # activation: t1_1 and t1_4 run at once, t1_2 waits for t1_1 (not relevant yet)
    status = nodes[:, STATUS:STATUS + 4].argmax(1)
    assert status[row["t1_1"]] == PENDING and status[row["t1_4"]] == PENDING
    assert status[row["t1_2"]] == INACTIVE
    assert nodes[row["t1_1"], RELEVANT] == 1 and nodes[row["t1_2"], RELEVANT] == 0
    assert nodes[0, RELEVANT] == 1 and nodes[0, REMAINING] == 1
    # one status bit per real node, none on padding
    assert (nodes[:18, STATUS:STATUS + 4].sum(1) == 1).all()
    # the robots and regions a leaf names: "F health_r2"
    R, G = 3, len(env.world.region_names)
    health = env.world.region_names.index("health")
    r = row["t1_4_1"]
    assert nodes[r, ROBOTS:ROBOTS + R].tolist() == [0, 1, 0]
    assert np.flatnonzero(nodes[r, ROBOTS + R:ROBOTS + R + G]).tolist() == [health]
    # ... and its advance table: only r2 standing in health advances it now
    adv = nodes[r, ROBOTS + R + G:].reshape(R, G)
    assert np.argwhere(adv).tolist() == [[1, health]]
    # a composite and an inactive leaf advance nothing
    assert not nodes[row["t1_4"], ROBOTS + R + G:].any()
    assert not nodes[row["t1_2_1"], ROBOTS + R + G:].any()


def test_joint_visit_advance_table_names_both_robots():
    env = env_of("opp_task1")
    row = rows_by_name(env)
    g = env.unwrapped.core.graph
    R, G = 3, len(env.world.region_names)
    furniture = env.world.region_names.index("furniture")
    k = env.hltl_spec.node_ids.index("t1_1_3")
    adv = g.advance[g.voff[k]].reshape(R, G)  # state 0 of F(furniture_r1 & furniture_r3)
    assert np.argwhere(adv).tolist() == [[0, furniture], [2, furniture]]
    assert row["t1_1_3"] > row["t1_1"]


@pytest.mark.parametrize("formula, bits", [
    ("F health_r1 | F health_r2", [[0, "health"], [1, "health"]]),
    # r2 waits in grocery until r1 comes: only r2's move into grocery advances it first
    ("F(!grocery_r1 & grocery_r2 & (grocery_r2 U (grocery_r1 & grocery_r2)))",
     [[1, "grocery"]]),
    ("!packing_r2 U pet_r1", [[0, "pet"]]),
])
def test_advance_table_names_only_robots_whose_own_atoms_advance(formula, bits):
    """A robot whose share of an advancing letter is "none of its atoms" gets no bit: in
    ``F health_r1 | F health_r2`` robot 1 in outdoor does not advance the leaf (robot 2 in
    health would), so the table must not say it does."""
    spec = {"root": "t", "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}},
            "nodes": {"t": "F t_1", "t_1": formula}}
    env = HLTLMarketEnv(spec=spec, map=MAP, observation_mode="graph")
    obs, _ = env.reset(seed=0)
    names = env.world.region_names
    adv = obs["nodes"][1, ROBOTS + 2 + len(names):].reshape(2, len(names))
    assert [[int(r), names[g]] for r, g in np.argwhere(adv)] == bits


def test_graph_agrees_with_the_flat_observation_along_an_episode():
    """Status and remaining fraction of every node equal the flat observation's active /
    done / failed / progress, step by step (same seed, same actions)."""
    kw = dict(spec="opp_task3", map=MAP, action_mode="option")
    flat, graph = HLTLMarketEnv(**kw), HLTLMarketEnv(observation_mode="graph", **kw)
    fo, _ = flat.reset(seed=2)
    go, _ = graph.reset(seed=2)
    row = rows_by_name(graph)
    K, A = len(flat.hltl_spec.node_ids), 3
    rng = np.random.default_rng(0)
    for _ in range(60):
        v = fo["observation"][2 * A:2 * A + 4 * K].reshape(K, 4)
        for k, n in enumerate(flat.hltl_spec.node_ids):
            st = go["nodes"][row[n], STATUS:STATUS + 4]
            assert (st[PENDING], st[DONE], st[FAILED]) == tuple(v[k, :3])
            assert go["nodes"][row[n], REMAINING] == np.float32(1) - v[k, 3]
        m = fo["action_mask"].reshape(A, -1)
        a = (rng.random(m.shape) * m).argmax(-1)
        fo, r1, t1, u1, _ = flat.step(a)
        go, r2, t2, u2, info = graph.step(a)
        assert r1 == r2
        G = len(graph.world.region_names)
        at, width = robot_columns(G, options=True)["option"]
        opt = go["robots"][:, at:at + width]
        assert (opt.argmax(1) == info["option"]).all() and (opt.sum(1) == 1).all()
        if t1 or u1:
            fo, _ = flat.reset()
            go, _ = graph.reset()


def test_robot_features():
    env = env_of("opp_task2", start={"r1": "dock"})
    obs, _ = env.reset(seed=0)
    w = env.world
    G = len(w.region_names)
    dock = w.region_names.index("dock")
    rob = obs["robots"][0]
    assert np.flatnonzero(rob[:G]).tolist() == [dock]
    assert rob[G + 2 + dock] == 0 and (rob[G + 2:2 * G + 2] <= 1).all()
    assert rob[-1] == 1  # named by the spec


def test_source_pads_rows_and_marks_unnamed_robots():
    src = SpecList(["opp_task1", "opp_task2"], map=MAP)
    env = HLTLMarketEnv(spec=src, observation_mode="graph")
    obs, _ = env.reset(seed=0, options={"spec": "opp_task2"})
    K = len(env.hltl_spec.node_ids)
    assert obs["nodes"].shape[0] == src.max_nodes > K
    assert not obs["nodes"][K:].any() and (obs["parent"][K:] == -1).all()
    assert obs["node_mask"].tolist() == [1] * K + [0] * (src.max_nodes - K)
    assert obs["robots"][:, -1].tolist() == [1, 0, 0]


@pytest.mark.parametrize("map_", [MAP, "supermarket"])
@pytest.mark.parametrize("action_mode", ["neighbor", "option"])
def test_fixed_spec_vector_env_graph_equals_single_envs(action_mode, map_):
    N = 3
    kw = dict(spec="opp_task3", map=map_, action_mode=action_mode, observation_mode="graph",
              max_steps=30)
    venv = HLTLMarketVectorEnv(num_envs=N, **kw)
    singles = [HLTLMarketEnv(**kw) for _ in range(N)]
    obs, _ = venv.reset(seed=7)
    outs = [e.reset(seed=7 + i)[0] for i, e in enumerate(singles)]
    rng, done = np.random.default_rng(0), np.zeros(N, bool)
    for _ in range(80):
        for i in range(N):
            for k, v in outs[i].items():
                assert np.array_equal(obs[k][i], v), k
        m = obs["action_mask"].reshape(N, 3, -1)
        a = (rng.random(m.shape) * m).argmax(-1)
        obs, r, te, tr, _ = venv.step(a)
        for i, e in enumerate(singles):
            if done[i]:
                outs[i], _ = e.reset()
            else:
                outs[i], ri, *_ = e.step(a[i])
                assert ri == r[i]
        done = te | tr


def test_blocked_clock_and_ahead_on_a_grid_with_capacity():
    """On the grid (capacity 1 per cell) two robots face each other along the path to a
    region: ``ahead`` marks that region for the robot whose next cell is taken, the move into
    it is blocked (``blocked``, as ``info["blocked"]``), and ``clock`` counts the steps."""
    from hltl_env.world import load_map

    w = load_map("supermarket")
    core = HLTLMarketEnv(spec=TWO_ROBOTS, map="supermarket", observation_mode="graph",
                         action_mode="region").unwrapped.core
    G = len(w.region_names)
    g = w.region_names.index("health")
    # a cell outside health whose next step toward health is another cell outside it, and
    # toward some other region a third cell
    here = next(p for p in range(w.num_nodes)
                if w.region_dist[g][p] >= 2 and len(set(core.toward[p].tolist()) - {p}) > 1)
    there = int(core.toward[here, g])
    start = {"r1": w.node_names[here], "r2": w.node_names[there]}
    cols = robot_columns(G, options=False)
    env = HLTLMarketEnv(spec=TWO_ROBOTS, map="supermarket", observation_mode="graph",
                        action_mode="region", max_steps=40)
    obs, _ = env.reset(seed=0, options={"start": start})
    at = cols["ahead"][0]
    rob = obs["robots"]
    assert rob[0, at + g] == 1 and rob[0, cols["blocked"][0]] == 0
    assert rob[0, cols["clock"][0]] == 0
    free = [h for h in range(G) if core.toward[here, h] not in (here, there)]
    assert free and not rob[0, at + free[0]]
    obs, _, _, _, info = env.step(np.array([g + 1, 0]))  # r1 steps into r2: blocked
    assert info["blocked"][0] and obs["robots"][0, cols["blocked"][0]] == 1
    assert obs["robots"][0, cols["clock"][0]] == np.float32(1 / 40)
    obs, _, _, _, info = env.step(np.array([0, 0]))
    assert not info["blocked"][0] and obs["robots"][0, cols["blocked"][0]] == 0
    assert obs["robots"][:, cols["clock"][0]].tolist() == [np.float32(2 / 40)] * 2
