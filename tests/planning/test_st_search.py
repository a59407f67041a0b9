"""The compiled space-time A* (``planning.st_search``) against a plain dynamic-programming
reference on small grids, the compiled conflict test against ``occupancy.plan_conflicts``, and
the compiled same-labels search against a plain breadth-first search."""

from __future__ import annotations

import math
import time
from collections import deque

import numpy as np
import pytest

from hltl_env.planning.shorten import labels_in_order, shortest_same_labels
from hltl_env.planning.st_search import conflict_free, space_time
from hltl_env.world.occupancy import plan_conflicts


def grid(width: int, height: int, capacity: int | None = 1):
    from hltl_env.world import build_world, parse_map

    data = {"name": "g", "grid": {"width": width, "height": height}, "regions": {}}
    if capacity is not None:
        data["capacity"] = capacity
    return build_world(parse_map(data))


def moves(path) -> int:
    return sum(1 for a, b in zip(path, path[1:], strict=False) if a != b)


def reference_cost(w, start, lab, want, others) -> int | None:
    """Fewest moves by dynamic programming over (step, node): the same rules, no heuristic."""
    T = len(want) - 1
    cap = w.capacity
    N = w.num_nodes
    at = np.zeros((T + 1, N), int)
    for p in others:
        for t, v in enumerate(p):
            at[t, v] += 1
    if cap[start] and at[0, start] >= cap[start]:
        return None
    best = {start: 0}
    for t in range(T):
        nxt: dict[int, int] = {}
        for v, g in best.items():
            for x in [v] + [int(w.neighbors[v, k]) for k in range(w.degree[v])]:
                if want[t + 1] >= 0 and lab[x] != want[t + 1]:
                    continue
                if cap[x] and at[t + 1, x] >= cap[x]:
                    continue
                if x != v and (cap[x] or cap[v]) and any(p[t] == x and p[t + 1] == v
                                                         for p in others):
                    continue
                g2 = g + (x != v)
                if g2 < nxt.get(x, math.inf):
                    nxt[x] = g2
        best = nxt
    return min(best.values()) if best else None


def random_walk(w, T, rng) -> list[int]:
    """A random walk of ``T + 1`` nodes (a step stays or moves to a neighbour) from a random node."""
    v = int(rng.integers(w.num_nodes))
    p = [v]
    for _ in range(T):
        nb = [v] + [int(w.neighbors[v, k]) for k in range(w.degree[v])]
        v = nb[int(rng.integers(len(nb)))]
        p.append(v)
    return p


def random_walks(w, n, T, rng):
    """``n`` mutually collision-free random walks of ``T + 1`` nodes (rejection sampling)."""
    out: list[list[int]] = []
    while len(out) < n:
        p = random_walk(w, T, rng)
        if not plan_conflicts(out + [p], w.capacity, limit=1):
            out.append(p)
    return out


def check_route(w, p, start, lab, want, others):
    assert p[0] == start and len(p) == len(want)
    for a, b in zip(p, p[1:], strict=False):
        assert a == b or w.graph.has_edge(a, b)
    assert all(x < 0 or lab[v] == x for v, x in zip(p, want, strict=True))
    assert plan_conflicts([p] + others, w.capacity) == []


@pytest.mark.parametrize("seed", range(40))
def test_equals_the_reference_on_random_small_grids(seed):
    rng = np.random.default_rng(seed)
    w = grid(int(rng.integers(2, 5)), int(rng.integers(2, 4)))
    T = int(rng.integers(3, 9))
    others = random_walks(w, int(rng.integers(0, 4)), T, rng)
    lab = rng.integers(0, 3, w.num_nodes)
    # want: the labels of a random walk (often feasible), some steps free
    start = int(rng.integers(w.num_nodes))
    walk = [start]
    for _ in range(T):
        v = walk[-1]
        walk.append(int(w.neighbors[v, int(rng.integers(w.degree[v]))]))
    want = [int(lab[v]) if rng.random() < 0.6 else -1 for v in walk]
    ref = reference_cost(w, start, lab, want, others)
    got = space_time(w, start, lab, want, others)
    if ref is None:
        assert isinstance(got, int) and not isinstance(got, bool)
    else:
        assert isinstance(got, list), got
        check_route(w, got, start, lab, want, others)
        assert moves(got) == ref


def test_a_robot_that_stays_is_gone_round():
    w = grid(3, 2)
    a, mid, b = w.node("0,0"), w.node("1,0"), w.node("2,0")
    lab = np.zeros(w.num_nodes, np.int64)
    lab[b] = 1
    # two steps are not enough to go round the robot standing in the middle
    assert space_time(w, a, lab, [0, -1, 1], [[mid] * 3]) == 1
    got = space_time(w, a, lab, [0, -1, -1, -1, 1], [[mid] * 5])
    assert got is not None and mid not in got and moves(got) == 4
    # without anybody in the way the straight line
    assert space_time(w, a, lab, [0, -1, 1], []) == [a, mid, b]


def test_vertex_conflict_with_a_passing_robot_makes_it_wait():
    w = grid(3, 1)
    a, mid, b = w.node("0,0"), w.node("1,0"), w.node("2,0")
    lab = np.zeros(w.num_nodes, np.int64)
    lab[mid] = 1
    # the other robot holds the middle until step 3, when it leaves to the right: following it
    # in at that step is the only way
    assert space_time(w, a, lab, [0, -1, -1, 1], [[mid, mid, mid, b]]) == [a, a, a, mid]
    assert space_time(w, a, lab, [0, -1, -1, 1], [[mid, mid, mid, mid]]) == 2
    # two robots for one cell of capacity 2 fit
    w2 = grid(3, 1, capacity=2)
    assert space_time(w2, a, lab, [0, 1], [[mid, mid]]) == [a, mid]


def test_swap_is_refused_but_following_is_allowed():
    w = grid(2, 1)
    a, b = w.node("0,0"), w.node("1,0")
    lab = np.zeros(w.num_nodes, np.int64)
    lab[b] = 1
    assert space_time(w, a, lab, [0, 1], [[b, a]]) == 0  # a head-on swap along the edge
    w3 = grid(3, 1)
    a, mid, b = w3.node("0,0"), w3.node("1,0"), w3.node("2,0")
    lab3 = np.zeros(w3.num_nodes, np.int64)
    lab3[mid] = 1
    assert space_time(w3, a, lab3, [0, 1], [[mid, b]]) == [a, mid]  # into a cell being left
    # without capacities neither blocks
    free = grid(2, 1, capacity=None)
    a, b = free.node("0,0"), free.node("1,0")
    assert space_time(free, a, lab, [0, 1], [[b, a]]) == [a, b]


def test_labels_are_kept_and_big_masks_work():
    w = grid(4, 1)
    big = 1 << 80  # atom masks of specs with many atoms exceed 64 bits
    lab = np.array([0, big, 0, big | 1], dtype=object)
    got = space_time(w, 0, lab, [0, big, -1, big | 1], [])
    assert got == [0, 1, 2, 3]
    assert space_time(w, 0, lab, [0, big | 1], []) == 0  # not reachable in one step


def test_out_of_time_returns_none():
    # a label shown nowhere: the search pops every reachable (step, node) before giving up
    w = grid(30, 30, capacity=1)
    lab = np.zeros(w.num_nodes, np.int64)
    want = [0] * 200 + [1]
    assert space_time(w, 0, lab, want, [], deadline=time.perf_counter() - 1) is None
    assert space_time(w, 0, lab, want, []) == 199


@pytest.mark.parametrize("seed", range(30))
def test_conflict_free_agrees_with_plan_conflicts(seed):
    rng = np.random.default_rng(seed)
    w = grid(3, 3, capacity=int(rng.integers(1, 3)))
    T = int(rng.integers(1, 6))
    paths = [random_walk(w, T, rng) for _ in range(int(rng.integers(1, 5)))]
    assert conflict_free(paths, w.capacity) == (plan_conflicts(paths, w.capacity) == [])


def reference_same_labels(w, path, bits) -> int:
    """Fewest moves showing ``labels_in_order(path)`` (plain BFS over (node, labels shown))."""
    seq = labels_in_order(path, bits)
    todo, seen = deque([(path[0], 0, 0)]), {(path[0], 0)}
    while todo:
        v, j, d = todo.popleft()
        if j == len(seq) - 1:
            return d
        for k in range(w.degree[v]):
            x = int(w.neighbors[v, k])
            j2 = j + 1 if bits[x] == seq[j + 1] else (j if bits[x] == seq[j] else -1)
            if j2 >= 0 and (x, j2) not in seen:
                seen.add((x, j2))
                todo.append((x, j2, d + 1))
    raise AssertionError("the path itself shows the labels")


@pytest.mark.parametrize("seed", range(20))
def test_shortest_same_labels_is_shortest(seed):
    rng = np.random.default_rng(seed)
    w = grid(5, 4, capacity=None)
    bits = rng.integers(0, 3, w.num_nodes)
    v = int(rng.integers(w.num_nodes))
    path = [v]
    for _ in range(int(rng.integers(1, 15))):
        v = int(w.neighbors[v, int(rng.integers(w.degree[v]))])
        path.append(v)
    got = shortest_same_labels(w, path, bits)
    assert got[0] == path[0]
    assert labels_in_order(got, bits) == labels_in_order(path, bits)
    assert moves(got) == min(moves(path), reference_same_labels(w, path, bits))
