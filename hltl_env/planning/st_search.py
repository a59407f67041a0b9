"""Compiled space-time A* for one robot through the others' fixed paths (label-constrained).

The search behind ``mapf.repair``, ``mapf.repair_with_waits`` and ``mapf.reroute``: the fewest
moves from ``start`` over steps ``0..T`` such that at step ``t`` the robot is on a node where its
label (the atoms mask it makes true there) is ``want[t]`` (any node where ``want[t] == -1``),
never over a node's capacity together with the others (vertex conflicts) and never moving along
an edge that another robot takes the other way at the same step (swap conflicts, when either end
has a capacity) -- the env's move rule (``hltl_env.world.occupancy``). Following into a node that
is being vacated is allowed, as there.

It is compiled (numba) because the polish and the repairs run it many times per plan, tens of
thousands of heap pops each: the reservations are arrays (robots per (step, node); per (step,
node, neighbour slot) whether somebody arrives from that neighbour), and the heuristic tables are
filled by breadth-first search inside the kernel. The heuristic is the hop distance to the
nearest node of the next label the robot must show (admissible for moves); ties pop the lowest
cost-to-come, then the latest step, then the oldest entry, so the route is deterministic.
"""

from __future__ import annotations

import heapq
import math
import time

import numba
import numpy as np
from numba import njit

FOUND, STUCK, OUT_OF_TIME = 0, 1, 2
_BIG = 1 << 30
_CLOCK_EVERY = 4095  # pops between two reads of the clock (a read costs about a microsecond)


def space_time(world, start: int, lab: np.ndarray, want, others,
               deadline: float = math.inf) -> list[int] | int | None:
    """Robot route (``len(want)`` nodes) avoiding ``others`` (paths of ``len(want)`` nodes
    each), with the label ``lab[v]`` equal to ``want[t]`` at every step ``t`` where that is not
    -1 (labels: ints of any size). Without a route: the last step the search reached (an int); None when the clock passed
    ``deadline`` (``time.perf_counter()`` seconds) during the search."""
    # labels are atom masks, unbounded Python ints with many atoms: the kernel sees their ranks
    vals, ranks = np.unique(np.asarray(lab), return_inverse=True)
    rank = {int(v): k for k, v in enumerate(vals.tolist())}
    want = np.array([-1 if w == -1 else rank.get(int(w), len(vals)) for w in want], np.int64)
    T = len(want) - 1
    others = np.asarray(others, dtype=np.int64)
    if not len(others):
        others = np.empty((0, T + 1), np.int64)
    elif others.ndim != 2 or others.shape[1] != T + 1:
        raise ValueError(f"the others' paths must have {T + 1} nodes each, like the route")
    status, reached, path = _search(_as64(world.neighbors), _as64(world.degree),
                                    _as64(world.capacity), _as64(ranks.reshape(-1)), want,
                                    others, int(start), float(deadline))
    if status == FOUND:
        return path.tolist()
    return None if status == OUT_OF_TIME else int(reached)


def _as64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int64)


@njit(cache=True)  # not nogil: the clock is read in object mode
def _search(nbr, deg, cap, lab, want, others, start, deadline):  # pragma: no cover - compiled
    """(status, last step reached, route): ``FOUND`` with the route, ``STUCK`` or
    ``OUT_OF_TIME`` with an empty one."""
    T = want.shape[0] - 1
    N, D = nbr.shape
    none = np.empty(0, np.int64)
    # the reservation table
    occ = np.zeros((T + 1, N), np.int32)
    arrive = np.zeros((T + 1, N, D), np.bool_)  # [t, v, k]: somebody moves nbr[v, k] -> v at t
    for j in range(others.shape[0]):
        for t in range(T + 1):
            v = others[j, t]
            occ[t, v] += 1
            if t > 0:
                u = others[j, t - 1]
                if u != v:
                    for k in range(deg[v]):
                        if nbr[v, k] == u:
                            arrive[t, v, k] = True
    if cap[start] != 0 and occ[0, start] >= cap[start]:
        return STUCK, 0, none
    # heuristic: per label the robot must show, hop distances to its nearest node (BFS)
    vals = np.unique(want[want >= 0])
    field = np.full((max(vals.shape[0], 1), N), _BIG, np.int64)
    queue = np.empty(N, np.int64)
    for a in range(vals.shape[0]):
        head = tail = 0
        for v in range(N):
            if lab[v] == vals[a]:
                field[a, v] = 0
                queue[tail] = v
                tail += 1
        while head < tail:
            v = queue[head]
            head += 1
            for k in range(deg[v]):
                x = nbr[v, k]
                if field[a, x] == _BIG:
                    field[a, x] = field[a, v] + 1
                    queue[tail] = x
                    tail += 1
    # at step t the next label to show is the one of the first later step that changes it
    target = np.full(T + 1, -1, np.int64)
    for t in range(T - 1, -1, -1):
        w = want[t + 1]
        target[t] = np.searchsorted(vals, w) if w >= 0 and w != want[t] else target[t + 1]
    cost = np.full((T + 1, N), _BIG, np.int32)
    came = np.full((T + 1, N), -1, np.int32)
    h0 = 0 if target[0] < 0 else field[target[0], start]
    heap = [(h0, 0, 0, 0, start)]  # (f, g, -t, entry number, node)
    cost[0, start] = 0
    entries = 1
    pops = 0
    reached = 0
    while len(heap) > 0:
        _, g, neg_t, _, v = heapq.heappop(heap)
        t = -neg_t
        if cost[t, v] < g:
            continue
        if t > reached:
            reached = t
        if t == T:
            path = np.empty(T + 1, np.int64)
            path[T] = v
            for s in range(T, 0, -1):
                v = came[s, v]
                path[s - 1] = v
            return FOUND, T, path
        pops += 1
        if pops & _CLOCK_EVERY == 0:
            with numba.objmode(now="float64"):
                now = time.perf_counter()
            if now > deadline:
                return OUT_OF_TIME, reached, none
        t2 = t + 1
        w = want[t2]
        for k in range(-1, deg[v]):
            x = v if k < 0 else nbr[v, k]
            if w >= 0 and lab[x] != w:
                continue
            c = cap[x]
            if c != 0 and occ[t2, x] >= c:
                continue  # vertex conflict
            if x != v and (c != 0 or cap[v] != 0) and arrive[t2, v, k]:
                continue  # swap conflict: somebody comes x -> v meanwhile
            g2 = g + (1 if x != v else 0)
            if g2 >= cost[t2, x]:
                continue
            cost[t2, x] = g2
            came[t2, x] = v
            h = 0 if target[t2] < 0 else field[target[t2], x]
            heapq.heappush(heap, (g2 + h, g2, -t2, entries, x))
            entries += 1
    return STUCK, reached, none


def conflict_free(paths, capacity: np.ndarray, T: int | None = None) -> bool:
    """No vertex and no swap conflict in steps ``0..T`` of equal-length ``paths`` (the test of
    ``hltl_env.world.occupancy.plan_conflicts``, compiled: the polish asks it for every
    candidate)."""
    a = np.asarray(paths, dtype=np.int64)
    if T is not None:
        a = a[:, :T + 1]
    return _conflict_free(np.ascontiguousarray(a), _as64(capacity))


@njit(cache=True)
def _conflict_free(paths, cap):  # pragma: no cover - compiled
    A, H = paths.shape
    occ = np.zeros(cap.shape[0], np.int64)
    for t in range(H):
        for i in range(A):
            v = paths[i, t]
            occ[v] += 1
            if cap[v] != 0 and occ[v] > cap[v]:
                return False
        for i in range(A):
            occ[paths[i, t]] = 0
        if t == 0:
            continue
        for i in range(A):
            u, v = paths[i, t - 1], paths[i, t]
            if u == v or (cap[u] == 0 and cap[v] == 0):
                continue
            for j in range(i + 1, A):
                if paths[j, t - 1] == v and paths[j, t] == u:
                    return False
    return True
