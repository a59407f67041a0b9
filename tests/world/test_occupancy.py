"""The move-resolution rule (``hltl_env.world.occupancy``) and the plan checks built on it."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.world.occupancy import plan_conflicts, replay_blocked, resolve_moves


def resolve(current, wanted, capacity):
    cur = np.array(current, np.int64)
    want = np.array(wanted, np.int64)
    cap = np.array(capacity, np.int32)
    out, blocked = np.empty_like(cur), np.empty(len(cur), np.bool_)
    resolve_moves(cur, want, cap, out, blocked)
    return out.tolist(), blocked.tolist()


def test_three_robots_contending_for_one_cell_lowest_index_wins():
    # a star: node 0 in the middle, robots on 1, 2, 3 all want 0
    out, blocked = resolve([3, 1, 2], [0, 0, 0], [1, 1, 1, 1])
    assert out == [0, 1, 2]
    assert blocked == [False, True, True]


def test_capacity_two_admits_two_lowest_indices():
    out, blocked = resolve([1, 2, 3], [0, 0, 0], [2, 1, 1, 1])
    assert out == [0, 0, 3] and blocked == [False, False, True]


def test_move_into_a_cell_whose_robot_stays_is_blocked():
    out, blocked = resolve([0, 1], [1, 1], [1, 1])
    assert out == [0, 1] and blocked == [True, False]


def test_a_robot_that_stays_is_never_blocked_even_over_capacity():
    out, blocked = resolve([0, 0, 1], [0, 0, 0], [1, 1])
    assert out == [0, 0, 1] and blocked == [False, False, True]


def test_swap_along_an_edge_is_blocked():
    out, blocked = resolve([0, 1], [1, 0], [1, 1])
    assert out == [0, 1] and blocked == [True, True]


def test_swap_is_blocked_even_when_capacity_would_allow_it():
    out, blocked = resolve([0, 1], [1, 0], [2, 2])
    assert blocked == [True, True]


def test_chain_behind_a_robot_that_stays_is_blocked_in_cascade():
    # line 0-1-2-3: robot 0 stays at 3; robots 1, 2, 3 at 2, 1, 0 each try to step right
    out, blocked = resolve([3, 2, 1, 0], [3, 3, 2, 1], [1, 1, 1, 1])
    assert out == [3, 2, 1, 0]
    assert blocked == [False, True, True, True]


def test_cascade_resolves_regardless_of_robot_order():
    # the same chain, the robots numbered front to back in the other direction
    out, blocked = resolve([0, 1, 2, 3], [1, 2, 3, 3], [1, 1, 1, 1])
    assert out == [0, 1, 2, 3] and blocked == [True, True, True, False]


def test_chain_following_into_cells_being_vacated_moves():
    # line 0-1-2-3, 3 free: everyone steps right together
    out, blocked = resolve([2, 1, 0], [3, 2, 1], [1, 1, 1, 1])
    assert out == [3, 2, 1] and not any(blocked)


def test_loser_of_a_contest_blocks_its_follower():
    # robots 0 (at 1) and 1 (at 2) want node 0; robot 2 (at 3) follows robot 1 into 2
    # edges 1-0, 2-0, 3-2; robot 1 loses, so robot 2 is blocked too
    out, blocked = resolve([1, 2, 3], [0, 0, 2], [1, 1, 1, 1])
    assert out == [0, 2, 3] and blocked == [False, True, True]


def test_rotation_of_three_robots_around_a_cycle_moves():
    out, blocked = resolve([0, 1, 2], [1, 2, 0], [1, 1, 1])
    assert out == [1, 2, 0] and not any(blocked)


def test_unlimited_capacity_blocks_nothing_not_even_swaps():
    out, blocked = resolve([0, 1, 1], [1, 0, 0], [0, 0])
    assert out == [1, 0, 0] and not any(blocked)


def test_limited_node_beside_an_unlimited_one():
    # node 0 unlimited, node 1 capacity 1: two robots may enter 0, only one may enter 1
    out, blocked = resolve([2, 3, 2, 3], [0, 0, 1, 1], [0, 1, 0, 0])
    assert out == [0, 0, 1, 3] and blocked == [False, False, False, True]


@pytest.mark.parametrize("seed", range(20))
def test_resolved_step_never_overfills_a_node_and_replays_clean(seed):
    rng = np.random.default_rng(seed)
    n, A = 6, 5
    cap = rng.integers(0, 3, n)
    cur = rng.choice(n, A, replace=False)
    want = rng.integers(0, n, A)
    out, blocked = resolve(cur, want, cap)
    counts = np.bincount(out, minlength=n)
    for v in range(n):
        if cap[v]:
            assert counts[v] <= cap[v]
    for i in range(A):
        assert out[i] == (cur[i] if blocked[i] else want[i])
        if cur[i] == want[i]:
            assert not blocked[i]
    # the resolved step, as a plan, has no conflict and replays without a block
    step = [[c, o] for c, o in zip(cur, out, strict=True)]
    assert plan_conflicts(step, cap) == []
    assert replay_blocked(step, cap) is None


def test_plan_conflicts_finds_vertex_and_swap_and_agrees_with_replay():
    cap = np.ones(4, np.int32)
    vertex = [[0, 1], [2, 1]]
    (c,) = plan_conflicts(vertex, cap)
    assert (c.step, c.kind, c.robots, c.nodes) == (1, "vertex", (0, 1), (1,))
    assert replay_blocked(vertex, cap) == (1, 1)
    swap = [[0, 1], [1, 0]]
    (c,) = plan_conflicts(swap, cap)
    assert (c.step, c.kind, c.robots) == (1, "swap", (0, 1))
    assert "swap" in c.describe(["r1", "r2"])
    assert replay_blocked(swap, cap) == (1, 0)


def test_plan_conflicts_holds_a_finished_robot_at_its_last_node():
    cap = np.ones(3, np.int32)
    paths = [[0], [2, 1, 0]]  # robot 0 finished at 0; robot 1 arrives there at step 2
    (c,) = plan_conflicts(paths, cap)
    assert (c.step, c.kind, c.nodes) == (2, "vertex", (0,))
    assert replay_blocked(paths, cap) == (2, 1)


def test_following_and_rotation_are_not_conflicts():
    cap = np.ones(4, np.int32)
    assert plan_conflicts([[1, 2], [0, 1]], cap) == []
    assert plan_conflicts([[0, 1], [1, 2], [2, 0]], cap) == []
    assert replay_blocked([[0, 1], [1, 2], [2, 0]], cap) is None


def test_unlimited_map_has_no_conflicts():
    assert plan_conflicts([[0, 1], [1, 0], [0, 0]], np.zeros(2, np.int32)) == []
