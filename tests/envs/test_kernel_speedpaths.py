"""The vector kernel's fast paths give exactly what the general code gives (issue 18).

``envs.kernel.unit_moves`` resolves moves on maps whose every node has capacity 1 by its own
algorithm (leads, chains, cycles); here it is compared, row by row, with
``world.occupancy.resolve_moves`` (the rule's reference) on crowded grids where swaps, chains,
rotations and shared wanted nodes are common.
"""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.envs.kernel import _LOW, move_rows, unit_moves, unit_work
from hltl_env.world.occupancy import resolve_moves


def _grid_tables(w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """``MarketCore``'s ``move`` and ``mask`` for a w x h 4-connected grid: action 0 stays,
    1-4 go left/right/up/down (a masked-out action stays)."""
    n = w * h
    move = np.zeros((n, 5), np.int64)
    mask = np.zeros((n, 5), np.int8)
    for v in range(n):
        x, y = v % w, v // w
        move[v, 0], mask[v, 0] = v, 1
        for k, (dx, dy) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1)), 1):
            nx, ny = x + dx, y + dy
            ok = 0 <= nx < w and 0 <= ny < h
            move[v, k], mask[v, k] = (ny * w + nx, 1) if ok else (v, 0)
    return move, mask


def _reference(positions, actions, move, capacity):
    out = np.empty_like(positions)
    blocked = np.zeros(positions.shape, bool)
    for i in range(positions.shape[0]):
        want = move[positions[i], actions[i]]
        resolve_moves(positions[i].copy(), want, capacity, out[i], blocked[i])
    return out, blocked


@pytest.mark.parametrize(("w", "h", "robots"), [(4, 4, 12), (6, 5, 20), (3, 3, 8), (8, 8, 6)])
def test_unit_moves_equal_resolve_moves(w, h, robots):
    move, mask = _grid_tables(w, h)
    capacity = np.ones(w * h, np.int32)
    rng = np.random.default_rng(w * 100 + robots)
    N = 3000
    positions = np.array([rng.permutation(w * h)[:robots] for _ in range(N)], np.int64)
    actions = rng.integers(0, 5, (N, robots))
    want_out, want_blocked = _reference(positions, actions, move, capacity)
    got = positions.copy()
    invalid = np.zeros((N, robots), bool)
    blocked = np.zeros((N, robots), bool)
    rows = np.arange(N, dtype=np.int64)
    work = unit_work(robots, w * h)
    # in several calls on one scratch: the tags of one call never pass for the next one's
    for part in np.array_split(rows, 7):
        unit_moves(part, part.size, got, actions, move, mask, invalid, capacity, blocked, work)
    np.testing.assert_array_equal(got, want_out)
    np.testing.assert_array_equal(blocked, want_blocked)
    np.testing.assert_array_equal(invalid, mask[positions, actions] == 0)
    # the cases the fast path has to get right do occur
    assert want_blocked.any() and (~want_blocked & (want_out != positions)).any()


def test_unit_moves_chains_cycles_and_swaps():
    """Hand cases on a 3 x 3 grid (nodes 0 1 2 / 3 4 5 / 6 7 8; actions 1 left, 2 right,
    3 up, 4 down)."""
    move, mask = _grid_tables(3, 3)
    capacity = np.ones(9, np.int32)
    cases = [
        # a rotation of four around 0-1-4-3 moves
        ([0, 1, 4, 3], [2, 4, 1, 3], [1, 4, 3, 0], [0, 0, 0, 0]),
        # a swap 0 <-> 1 is blocked; the robot following into 0 is blocked behind it
        ([0, 1, 3], [2, 1, 3], [0, 1, 3], [1, 1, 1]),
        # a chain 2 -> 1 -> 0 -> 3 moves; a later mover into 3 (from 6) is blocked
        ([2, 1, 0, 6], [1, 1, 4, 3], [1, 0, 3, 6], [0, 0, 0, 1]),
        # a chain behind a stayer: 0 stays, 1 -> 0 blocked, 2 -> 1 blocked
        ([0, 1, 2], [0, 1, 1], [0, 1, 2], [0, 1, 1]),
        # two want 4: the lower index goes, the other one and the robot behind it stay
        ([1, 3, 6], [4, 2, 3], [4, 3, 6], [0, 1, 1]),
    ]
    for pos, act, end, blocked_now in cases:
        positions = np.array([pos], np.int64)
        actions = np.array([act], np.int64)
        blocked = np.zeros((1, len(pos)), bool)
        unit_moves(np.zeros(1, np.int64), 1, positions, actions, move, mask, None, capacity,
                   blocked, unit_work(len(pos), 9))
        assert positions[0].tolist() == end, (pos, act)
        assert blocked[0].astype(int).tolist() == blocked_now, (pos, act)
        ref_out, ref_blocked = _reference(np.array([pos], np.int64), actions, move, capacity)
        assert ref_out[0].tolist() == end and ref_blocked[0].astype(int).tolist() == blocked_now


def test_unit_moves_shared_node_falls_back_to_the_rule():
    """Two robots on one node (no env reaches this state): the general rule decides."""
    move, mask = _grid_tables(3, 3)
    capacity = np.ones(9, np.int32)
    rng = np.random.default_rng(7)
    N, A = 500, 6
    positions = rng.integers(0, 3, (N, A)).astype(np.int64)  # crowded onto 3 nodes
    actions = rng.integers(0, 5, (N, A))
    ref_out, ref_blocked = _reference(positions, actions, move, capacity)
    blocked = np.zeros((N, A), bool)
    got = positions.copy()
    unit_moves(np.arange(N, dtype=np.int64), N, got, actions, move, mask, None, capacity,
               blocked, unit_work(A, 9))
    np.testing.assert_array_equal(got, ref_out)
    np.testing.assert_array_equal(blocked, ref_blocked)


def test_unit_moves_tags_restart_before_they_overflow():
    """A scratch whose tag generation is about to leave its 32 bits, full of tags of every
    generation near it: the tags restart from cleared arrays, and the moves stay the rule's."""
    w, h, A, N = 4, 4, 12, 400
    move, mask = _grid_tables(w, h)
    capacity = np.ones(w * h, np.int32)
    rng = np.random.default_rng(11)
    positions = np.array([rng.permutation(w * h)[:A] for _ in range(N)], np.int64)
    actions = rng.integers(0, 5, (N, A))
    want_out, want_blocked = _reference(positions, actions, move, capacity)
    work = unit_work(A, w * h)
    near = int(_LOW) - 50
    work[3][0] = near
    # stale tags of the generations this call would reuse if it did not restart
    for row in (0, 1):
        work[2][row] = ((near + rng.integers(-60, 60, w * h)) << 32) | rng.integers(0, A, w * h)
    got, blocked = positions.copy(), np.zeros((N, A), bool)
    unit_moves(np.arange(N, dtype=np.int64), N, got, actions, move, mask, None, capacity,
               blocked, work)
    assert work[3][0] == N  # restarted
    np.testing.assert_array_equal(got, want_out)
    np.testing.assert_array_equal(blocked, want_blocked)


def test_move_rows_unit_and_general_capacity_agree():
    """``move_rows`` with capacity 1 everywhere (the fast path) against capacity 1 where one
    far corner node has capacity 2 that no robot can reach (the general path): the same
    moves and flags."""
    w, h = 6, 5
    move, mask = _grid_tables(w + 1, h)  # column w is a spare column
    n = (w + 1) * h
    rng = np.random.default_rng(3)
    N, A = 2000, 14
    cells = [y * (w + 1) + x for y in range(h) for x in range(w)]
    # no robot may enter the spare column: its moves stay
    for v in cells:
        for k in range(5):
            if move[v, k] % (w + 1) == w:
                move[v, k], mask[v, k] = v, 0
    positions = np.array([rng.permutation(cells)[:A] for _ in range(N)], np.int64)
    actions = rng.integers(0, 5, (N, A))
    starts = (np.zeros(0, np.int64),) * 5 + (np.zeros(0, np.int64),
                                              np.zeros(0, np.int32), np.zeros(0, np.int64))
    results = []
    for spare in (1, 2):
        capacity = np.ones(n, np.int32)
        capacity[w] = spare
        pos = positions.copy()
        what = np.zeros(N, np.int8)
        invalid, blocked = np.zeros((N, A), bool), np.zeros((N, A), bool)
        bad = move_rows(actions, np.zeros(N, bool), pos, np.zeros(N, np.uint64),
                        np.zeros(N, np.int64), np.zeros(N, np.int64), move, mask, starts, what,
                        invalid, capacity, blocked, unit_work(A, n))
        assert bad == -1
        results.append((pos, invalid, blocked))
    for x, y in zip(results[0], results[1], strict=True):
        np.testing.assert_array_equal(x, y)
    assert results[0][2].any()


@pytest.mark.parametrize("n", [5, 8, 11])
def test_finish_rows_masks_equal_the_table(n):
    """``finish_rows`` writes ``mask[position]`` per robot (busy robots: only action 0), for
    any stream length (rows x robots x actions not a multiple of 8 leaves a tail) and for more
    than 8 actions (byte by byte)."""
    from hltl_env.envs.kernel import finish_rows

    rng = np.random.default_rng(n)
    M, K = 40, 3
    mask = rng.integers(0, 2, (M, n)).astype(np.int8)
    mask[:, 0] = 1
    xy = rng.random((M, 2)).astype(np.float32)
    for N, A in [(1, 1), (1, 3), (3, 3), (5, 7), (64, 30)]:
        positions = rng.integers(0, M, (N, A)).astype(np.int64)
        t = np.zeros(N, np.int64)
        # (a slot's ``kernel.OBSERVED``: state, status, progress, quiet, success, failed)
        observed = (np.zeros((N, K), np.int32), np.zeros((N, K), np.int8),
                    np.zeros((N, K), np.float32)) + tuple(np.zeros(N, bool) for _ in range(3))
        monitor = (np.zeros(N), np.zeros(N, bool), np.zeros(N, bool))
        slot = (np.array([N]), (np.arange(N),), (observed,), ((np.zeros(1),),))
        obs = np.zeros((N, 2 * A + 4 * K + 1), np.float32)
        for choosing in (None, rng.random((N, A)) < 0.6):
            got = np.full((N, A * n), 7, np.int8)
            finish_rows(None, 100, positions, t, xy, mask, monitor, got, None, None, None,
                        None, choosing, *slot, np.zeros(N, bool), np.zeros(N, bool), obs,
                        None, None)
            want = mask[positions].copy()
            if choosing is not None:
                want[~choosing] = 0
                want[~choosing, 0] = 1
            np.testing.assert_array_equal(got, want.reshape(N, A * n))
            np.testing.assert_array_equal(obs[:, :2 * A].reshape(N, A, 2), xy[positions])
