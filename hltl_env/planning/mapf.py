"""Collision-free multi-robot moves (multi-agent path finding) under node capacities.

Two well-known techniques, PIBT for the fast dispatch and prioritised planning for repairs and
the polish, both bound by the env's move rule (``hltl_env.world.occupancy``: a node holds at most
``capacity`` robots, no swaps along an edge, following into a node being vacated is allowed):

- :func:`pibt_step` -- one step of PIBT (priority inheritance with backtracking; Okumura et al.,
  "Priority inheritance with backtracking for iterative multi-agent path finding", AIJ 2022).
  The fast planner dispatches step by step, so it picks every robot's next node this way: robots
  in priority order take their best free candidate; a robot standing there is asked to move
  first (inheriting the priority), and if it cannot the asker tries its next candidate. Each
  step is collision-free by construction and the top-priority robot always progresses on
  graphs without dead ends of width one, which the grid store is.
- :func:`repair` -- prioritised planning with a space-time reservation table (Silver, 2005),
  for plans made without collisions in mind (the exact planner's abstraction): robots one by
  one, highest travel first, each re-routed by space-time A* through the reservations of the
  robots before it, *keeping its label at every step* (at every step it is on a node where it
  makes exactly the same atoms true as in the original plan). Every letter, hence the
  monitor's run and the makespan, is unchanged; travel may grow by detours. When a robot finds
  no such route the repair fails (returns None) and the caller keeps a plan it already has.
- :func:`repair_with_waits` -- the same, but where a robot finds no route everybody waits one
  step at the step it got stuck at (the letter there is repeated) and the repair starts over:
  the pause gives every robot a step of slack, e.g. to let another one pass. Waiting costs no
  travel; the makespan grows by the pauses, and the caller's check says whether the repeated
  letters are accepted.
- :func:`reroute` -- the same space-time search for one robot around the others' fixed paths,
  for the travel polish (fewest moves with the same letters, or passing through regions in
  transit).
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Sequence

import numpy as np


def pibt_step(pos: Sequence[int], candidates: Sequence[Sequence[int]], capacity: np.ndarray,
              order: Sequence[int]) -> list[int]:
    """Next node of every robot, collision-free under ``capacity`` (0 = unlimited).

    ``candidates[i]``: the nodes robot ``i`` may take, best first (neighbours of ``pos[i]``
    and ``pos[i]`` itself; staying is the fallback whether listed or not). ``order``: robots by
    decreasing priority. Assumes the current positions respect the capacities.
    """
    A = len(pos)
    nxt = [-1] * A
    load: dict[int, int] = {}
    at: dict[int, list[int]] = {}
    for i, v in enumerate(pos):
        at.setdefault(v, []).append(i)

    def reserve(i: int, v: int) -> None:
        nxt[i] = v
        load[v] = load.get(v, 0) + 1

    def undecided(v: int) -> list[int]:
        return [j for j in at.get(v, ()) if nxt[j] < 0]

    def go(i: int, forbidden: int) -> bool:
        """Robot ``i`` picks a node; ``forbidden``: its asker's node (taking it is a swap)."""
        u = pos[i]
        for v in candidates[i]:
            c = int(capacity[v])
            if v == u:
                if c and load.get(u, 0) >= c:
                    continue  # its asker has taken the node
                reserve(i, u)
                return True
            limited = c or capacity[u]
            if limited and (v == forbidden or any(nxt[j] == u for j in at.get(v, ()))):
                continue  # a swap along the edge
            if c and load.get(v, 0) >= c:
                continue
            reserve(i, v)
            while c and load[v] + len(undecided(v)) > c:
                go(undecided(v)[0], u)  # asked to make room; stays if it cannot
                if load[v] > c:
                    break
            if c and load[v] > c:
                load[v] -= 1
                nxt[i] = -1
                continue
            return True
        reserve(i, u)
        return False

    for i in order:
        if nxt[i] < 0:
            go(i, -1)
    return nxt


def repair(paths: Sequence[Sequence[int]], labels: np.ndarray, world,
           in_time: Callable[[], bool]) -> list[list[int]] | None:
    """Collision-free paths with every robot's label sequence unchanged, or None.

    ``paths[i]``: robot ``i``'s node per step (equal lengths); ``labels[i, v]``: the atoms mask
    robot ``i`` makes true on node ``v``. ``in_time()`` is polled inside the searches (None
    when it says the budget is spent).
    """
    return _repair(paths, labels, world, in_time)[0]


def repair_with_waits(paths: Sequence[Sequence[int]], labels: np.ndarray, world,
                      in_time: Callable[[], bool], accepted: Callable[[list[list[int]]], bool],
                      max_waits: int = 40) -> list[list[int]] | None:
    """Collision-free paths with every robot's label sequence kept, waits inserted where
    needed (at most ``max_waits``), that ``accepted`` approves; or None."""
    paths = [list(p) for p in paths]
    for _ in range(max_waits + 1):
        out, stuck = _repair(paths, labels, world, in_time)
        if out is not None:
            return out if accepted(out) else None
        if stuck is None:  # out of time
            return None
        paths = [p[:stuck + 1] + p[stuck:] for p in paths]
    return None


def _repair(paths, labels, world, in_time) -> tuple[list[list[int]] | None, int | None]:
    """(repaired paths, None), or (None, the step the first robot without a route got stuck
    at), or (None, None) when ``in_time()`` said stop."""
    from hltl_env.world.occupancy import plan_conflicts

    cap = world.capacity
    if not cap.any() or not plan_conflicts(paths, cap, limit=1):
        return [list(p) for p in paths], None
    T = len(paths[0]) - 1
    moves = [sum(1 for t in range(T) if p[t] != p[t + 1]) for p in paths]
    order = sorted(range(len(paths)), key=lambda i: (-moves[i], i))
    table = _Reservations(cap)
    out: list[list[int]] = [[] for _ in paths]
    for i in order:
        p = _space_time(world, int(paths[i][0]), labels[i],
                        [int(labels[i, v]) for v in paths[i]], table, in_time)
        if not isinstance(p, list):
            return None, p
        out[i] = p
        table.add(p)
    return out, None


def reroute(paths: Sequence[Sequence[int]], i: int, labels: np.ndarray, world,
            in_time: Callable[[], bool], through: bool = False) -> list[int] | None:
    """Robot ``i``'s fewest-moves path around the others' paths (equal lengths), with its label
    at every step unchanged: the letters stay the same, so the plan stays accepted. With
    ``through`` only its steps in regions (non-zero labels) are kept; in between it may pass
    through any region (the caller's replay says whether that harms). None: no such path, or
    out of time."""
    table = _Reservations(world.capacity)
    for j, p in enumerate(paths):
        if j != i:
            table.add(list(p))
    want = [int(labels[i, v]) for v in paths[i]]
    if through:
        want = [-1 if (w == 0 and t) else w for t, w in enumerate(want)]
    p = _space_time(world, int(paths[i][0]), labels[i], want, table, in_time)
    return p if isinstance(p, list) else None


class _Reservations:
    """Who is where at which step (the space-time reservation table), edges included."""

    def __init__(self, capacity: np.ndarray):
        self.cap = capacity
        self.vertex: dict[tuple[int, int], int] = {}
        self.edges: set[tuple[int, int, int]] = set()  # (u, v, t): someone moves u -> v at t

    def add(self, path: list[int]) -> None:
        for t, v in enumerate(path):
            self.vertex[(v, t)] = self.vertex.get((v, t), 0) + 1
            if t:
                self.edges.add((path[t - 1], v, t))

    def free(self, v: int, t: int) -> bool:
        c = self.cap[v]
        return not c or self.vertex.get((v, t), 0) < c

    def crossing(self, u: int, v: int, t: int) -> bool:
        return bool(self.cap[u] or self.cap[v]) and (v, u, t) in self.edges


def _space_time(world, start: int, lab: np.ndarray, want: list[int], table: _Reservations,
                in_time: Callable[[], bool]) -> list[int] | int | None:
    """Space-time A* (fewest moves) from ``start`` through steps ``0..T``, on nodes whose label
    at step ``t`` is ``want[t]`` (any node where it is -1), avoiding the reservations. The
    heuristic is the hop distance to the nearest node of the next label the robot must show
    (admissible for moves). Without a route: the last step it reached (None when out of
    time)."""
    T = len(want) - 1
    nbr, deg = world.neighbors, world.degree
    if not table.free(start, 0):
        return 0
    change = [T + 1] * (T + 1)
    for t in range(T - 1, -1, -1):
        w = want[t + 1]
        change[t] = t + 1 if w >= 0 and w != want[t] else change[t + 1]
    fields: dict[int, np.ndarray] = {}

    def h(x: int, t: int) -> int:
        t2 = change[t]
        if t2 > T:
            return 0
        f = fields.get(want[t2])
        if f is None:
            f = fields[want[t2]] = _label_field(world, lab, want[t2])
        return int(f[x])

    counter = itertools.count()
    heap = [(h(start, 0), 0, -0, next(counter), start)]
    cost = {(start, 0): 0}
    came: dict[tuple[int, int], tuple[int, int]] = {}
    n = reached = 0
    while heap:
        _, g, neg_t, _, v = heapq.heappop(heap)
        t = -neg_t
        if cost.get((v, t), 1 << 30) < g:
            continue
        reached = max(reached, t)
        if t == T:
            path, key = [v], (v, t)
            while key in came:
                key = came[key]
                path.append(key[0])
            return path[::-1]
        n += 1
        if n % 256 == 0 and not in_time():
            return None
        t2 = t + 1
        for k in range(-1, int(deg[v])):
            x = v if k < 0 else int(nbr[v, k])
            if (want[t2] >= 0 and lab[x] != want[t2]) or not table.free(x, t2) or \
                    (x != v and table.crossing(v, x, t2)):
                continue
            g2 = g + (x != v)
            key = (x, t2)
            if g2 >= cost.get(key, 1 << 30):
                continue
            cost[key] = g2
            came[key] = (v, t)
            heapq.heappush(heap, (g2 + h(x, t2), g2, -t2, next(counter), x))
    return reached


def _label_field(world, lab: np.ndarray, w: int) -> np.ndarray:
    """Hop distance from every node to the nearest node where the robot's label is ``w``."""
    D = world.dist[:, np.flatnonzero(lab == w)]
    return np.where(D < 0, 1 << 30, D).min(axis=1)
