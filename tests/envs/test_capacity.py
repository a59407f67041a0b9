"""Node capacity in the envs (issue 14): moves resolved by ``world.occupancy.resolve_moves`` in
the single, parallel and vector envs and inside options, ``info["blocked"]``, and starts on
distinct cells; maps without capacity are untouched."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv, MarketCore, parallel_env
from hltl_env.envs.kernel import sample_start
from hltl_env.errors import HLTLError
from hltl_env.world.occupancy import resolve_moves
from tests.envs.scripted import UNLIMITED, action_to, assert_same, core


def hub(w):
    """A grid cell with four free neighbours (an aisle crossing)."""
    return int(np.flatnonzero(w.degree == 4)[0])


def placed(c, nodes):
    e = HLTLMarketEnv(core=c)
    e.reset(seed=0, options={"start": dict(zip(c.agent_ids, [int(v) for v in nodes],
                                               strict=True))})
    return e


def test_the_grid_holds_one_robot_per_cell_and_the_regions_map_any_number():
    assert core("opp_task1").limited and (core("opp_task1").capacity == 1).all()
    assert not core("opp_task1", "supermarket_regions").limited
    assert not core("opp_task1", UNLIMITED).limited


def test_three_robots_contending_for_one_cell_the_lowest_index_gets_it():
    c = core("opp_task1")
    w = c.world
    v = hub(w)
    a, b, d = (int(u) for u in w.neighbors[v][:3])
    e = placed(c, [a, b, d])
    _, _, _, _, info = e.step(np.array([action_to(w, a, v), action_to(w, b, v),
                                        action_to(w, d, v)]))
    assert e.positions == [v, b, d]
    assert info["blocked"].tolist() == [False, True, True]
    assert not info["invalid_move"].any()  # blocked is not invalid: the move was allowed


def test_a_swap_along_one_edge_is_blocked_for_both():
    c = core("opp_task1")
    w = c.world
    v = hub(w)
    u, far = int(w.neighbors[v][0]), int(w.neighbors[v][2])
    e = placed(c, [v, u, far])
    _, _, _, _, info = e.step(np.array([action_to(w, v, u), action_to(w, u, v), 0]))
    assert e.positions == [v, u, far] and info["blocked"].tolist() == [True, True, False]


def test_a_robot_is_blocked_by_one_that_stays_and_may_follow_one_that_leaves():
    c = core("opp_task1")
    w = c.world
    v = hub(w)
    u, x, far = (int(n) for n in w.neighbors[v][:3])
    e = placed(c, [u, v, far])
    _, _, _, _, info = e.step(np.array([action_to(w, u, v), 0, 0]))  # r2 stays on v
    assert e.positions == [u, v, far] and info["blocked"].tolist() == [True, False, False]
    _, _, _, _, info = e.step(np.array([action_to(w, u, v), action_to(w, v, x), 0]))
    assert e.positions == [v, x, far] and not info["blocked"].any()  # following is allowed


def test_without_capacity_robots_share_cells_and_nothing_is_blocked():
    c = core("opp_task1", UNLIMITED)
    w = c.world
    v = hub(w)
    a, b, d = (int(u) for u in w.neighbors[v][:3])
    e = placed(c, [a, b, d])
    _, _, _, _, info = e.step(np.array([action_to(w, a, v), action_to(w, b, v),
                                        action_to(w, d, v)]))
    assert e.positions == [v, v, v] and not info["blocked"].any()


def test_the_parallel_env_reports_blocked_per_agent():
    c = core("opp_task1")
    w = c.world
    v = hub(w)
    u, far = int(w.neighbors[v][0]), int(w.neighbors[v][2])
    e = parallel_env(core=c)
    e.reset(seed=0, options={"start": {"r1": v, "r2": u, "r3": far}})
    _, _, _, _, infos = e.step({"r1": action_to(w, v, u), "r2": action_to(w, u, v), "r3": 0})
    assert [infos[a]["blocked"] for a in e.possible_agents] == [True, True, False]


# -- starts ------------------------------------------------------------------------------------


@pytest.mark.parametrize("start", [
    None,
    {"r1": "dock", "r2": "0,0", "r3": "dock"},  # a fixed node and a region
    {"r1": "grocery", "r2": "grocery", "r3": "grocery"},
    {"r1": None, "r2": "dock", "r3": None},  # anywhere, and a region inside it
])
def test_with_capacity_starts_are_distinct_and_the_compiled_draw_equals_the_single_one(start):
    c = MarketCore("opp_task1", map="supermarket", start=start)
    flat, out = c.flat_start_groups(), np.zeros(c.num_agents, dtype=np.int64)
    rng = np.random.default_rng(0)
    seen = set()
    for key in rng.integers(0, 2**63, size=100, dtype=np.uint64):
        for episode in (0, 1, 7):
            sample_start(key, episode, out, flat)
            one = c.sample_one(int(key), episode)
            assert out.tolist() == one and len(set(one)) == c.num_agents
            seen.add(tuple(one))
    assert len(seen) > 50  # still a random draw


def test_a_start_that_overfills_a_node_or_a_region_is_a_clear_error():
    with pytest.raises(HLTLError, match=r"r1, r2 on node '0,0', which holds 1 robot"):
        MarketCore("opp_task1", map="supermarket", start={"r1": "0,0", "r2": "0,0"})
    e = HLTLMarketEnv(core=core("opp_task1"))
    e.reset(seed=0)
    before = e.positions
    with pytest.raises(HLTLError, match="which holds 1 robot"):
        e.reset(options={"start": {"r1": "3,2", "r3": "3,2"}})
    assert e.positions == before  # nothing changed
    w = core("opp_task1").world
    small = min(w.region_names, key=lambda r: len(w.regions[r]))
    many = len(w.regions[small]) + 1
    spec = {"name": "crowd", "map": "supermarket", "root": "t1", "nodes": {"t1": "F dock_r1"},
            "agents": {f"r{i + 1}": {"start": small} for i in range(many)}}
    with pytest.raises(HLTLError, match=f"room for {many - 1} robots"):
        MarketCore(spec)
    MarketCore(spec, map="supermarket_regions")  # unlimited: fine
    vec = HLTLMarketVectorEnv(num_envs=2, core=core("opp_task1"))
    vec.reset(seed=0)
    with pytest.raises(HLTLError, match="which holds 1 robot"):
        vec.reset(options={"start": {"r1": "3,2", "r2": "3,2"}})


# -- vector == single ---------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["neighbor", "option"])
def test_vector_env_equals_single_envs_with_capacity_and_blocks_happen(mode):
    # all robots start around one cell of the dock and move at random: they bump often
    c = core("opp_task1", max_steps=40, action_mode=mode)
    N, A, n = 8, c.num_agents, c.num_actions
    vec = HLTLMarketVectorEnv(num_envs=N, core=c)
    singles = [HLTLMarketEnv(core=c) for _ in range(N)]
    vo, _ = vec.reset(seed=7)
    for i, s in enumerate(singles):
        s.reset(seed=7 + i)
    rng = np.random.default_rng(0)
    prev, blocks = [False] * N, 0
    for _ in range(200):
        a = rng.integers(0, n, (N, A))
        vo, vr, vterm, vtrunc, vi = vec.step(a)
        for i, s in enumerate(singles):
            if prev[i]:
                o, info = s.reset()
                r, term, trunc = 0.0, False, False
            else:
                o, r, term, trunc, info = s.step(a[i])
            assert_same(o, {k: v[i] for k, v in vo.items()}, f"env {i}")
            assert (r, term, trunc) == (vr[i], vterm[i], vtrunc[i])
            for k in ("blocked", "invalid_move", "step") + (("duration", "choosing")
                                                           if mode == "option" else ()):
                assert_same(np.asarray(info[k]), np.asarray(vi[k][i]), f"env {i} {k}")
            assert len(set(s.positions)) == A  # never two robots on one cell
            prev[i] = term or trunc
        blocks += int(vi["blocked"].sum())
    assert blocks > 20


def test_in_option_mode_a_blocked_robot_chooses_again_and_the_others_keep_their_options():
    c = core("opp_task1", action_mode="option")
    w, move, R = c.world, c.move, len(c.world.region_names)
    far = w.region_dist >= 4  # (region, node): an option from there lasts a while

    def contest():
        """Two robots on two neighbours of a cell whose options both step into it first, and
        a third robot's long option elsewhere."""
        for v in np.flatnonzero(w.degree == 4):
            a, b = (int(u) for u in w.neighbors[v][:2])
            ka = [k for k in range(R) if move[a, k + 1] == v and far[k, a]]
            kb = [k for k in range(R) if move[b, k + 1] == v and far[k, b]]
            if ka and kb:
                for x in range(w.num_nodes):
                    kx = [k for k in range(R) if far[k, x] and w.dist[x, v] > 10]
                    if kx and x not in (a, b):
                        return [a, b, x], [ka[0] + 1, kb[0] + 1, kx[0] + 1]
        pytest.skip("no contested cell on this map")

    nodes, acts = contest()
    e = placed(c, nodes)
    _, _, _, _, info = e.step(np.array(acts))
    assert info["duration"] == 1 and info["blocked"].tolist() == [False, True, False]
    assert info["choosing"].tolist() == [False, True, False]  # only the blocked one chooses
    assert e.positions[1] == nodes[1] and e.positions[0] != nodes[0]


def _rule(current, wanted, capacity):
    """The occupancy rule as its module docstring states it, pair by pair and pass by pass."""
    A = len(current)
    blocked = [False] * A
    for i in range(A):
        for j in range(A):
            u, v = current[i], wanted[i]
            if i != j and u != v and (capacity[u] or capacity[v]) and current[j] == v \
                    and wanted[j] == u:
                blocked[i] = True
    changed = True
    while changed:
        changed = False
        hold = {}
        for i in range(A):
            if current[i] == wanted[i] or blocked[i]:
                hold[current[i]] = hold.get(current[i], 0) + 1
        for i in range(A):
            v = wanted[i]
            if current[i] == v or blocked[i] or not capacity[v]:
                continue
            if hold.get(v, 0) < capacity[v]:
                hold[v] = hold.get(v, 0) + 1
            else:
                blocked[i] = changed = True
    return [current[i] if blocked[i] else wanted[i] for i in range(A)], blocked


def test_the_one_pass_resolution_equals_the_rule_applied_to_a_fixed_point():
    """``resolve_into`` follows chains of blocks in one pass; capacities 0 to 2, crowded
    nodes, swaps and starts over capacity included."""
    rng = np.random.default_rng(7)
    for _ in range(3000):
        M, A = int(rng.integers(1, 7)), int(rng.integers(1, 9))
        capacity = rng.integers(0, 3, M).astype(np.int32)
        current = rng.integers(0, M, A)
        wanted = np.where(rng.random(A) < 0.3, current, rng.integers(0, M, A))
        out, blocked = np.empty(A, np.int64), np.empty(A, bool)
        resolve_moves(current, wanted, capacity, out, blocked)
        want_out, want_blocked = _rule(current.tolist(), wanted.tolist(), capacity.tolist())
        assert out.tolist() == want_out and blocked.tolist() == want_blocked
