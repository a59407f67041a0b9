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
  monitor's run and the makespan, is unchanged; travel may grow by detours. When a robot finds no
  such route the repair fails (returns None) and the caller keeps a plan it already has. The
  space-time search is compiled (``st_search``).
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

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from hltl_env.planning.st_search import conflict_free, space_time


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
           deadline: float = math.inf) -> list[list[int]] | None:
    """Collision-free paths with every robot's label sequence unchanged, or None.

    ``paths[i]``: robot ``i``'s node per step (equal lengths); ``labels[i, v]``: the atoms mask
    robot ``i`` makes true on node ``v``. ``deadline`` (``time.perf_counter()`` seconds) is
    read inside the searches (None when it passes).
    """
    return _repair(paths, labels, world, deadline)[0]


def repair_with_waits(paths: Sequence[Sequence[int]], labels: np.ndarray, world,
                      deadline: float, accepted: Callable[[list[list[int]]], bool],
                      max_waits: int = 40) -> list[list[int]] | None:
    """Collision-free paths with every robot's label sequence kept, waits inserted where
    needed (at most ``max_waits``), that ``accepted`` approves; or None."""
    paths = [list(p) for p in paths]
    for _ in range(max_waits + 1):
        out, stuck = _repair(paths, labels, world, deadline)
        if out is not None:
            return out if accepted(out) else None
        if stuck is None:  # out of time
            return None
        paths = [p[:stuck + 1] + p[stuck:] for p in paths]
    return None


def _repair(paths, labels, world, deadline) -> tuple[list[list[int]] | None, int | None]:
    """(repaired paths, None), or (None, the step the first robot without a route got stuck
    at), or (None, None) when the deadline passed."""
    cap = world.capacity
    if not cap.any() or conflict_free(paths, cap):
        return [list(p) for p in paths], None
    T = len(paths[0]) - 1
    moves = [sum(1 for t in range(T) if p[t] != p[t + 1]) for p in paths]
    order = sorted(range(len(paths)), key=lambda i: (-moves[i], i))
    done = np.empty((len(paths), T + 1), np.int64)  # the reservations: routes planned so far
    for n, i in enumerate(order):
        if time.perf_counter() > deadline:
            return None, None
        p = space_time(world, int(paths[i][0]), labels[i],
                       [int(labels[i, v]) for v in paths[i]], done[:n], deadline)
        if not isinstance(p, list):
            return None, p
        done[n] = p
    out: list[list[int]] = [[] for _ in paths]
    for n, i in enumerate(order):
        out[i] = done[n].tolist()
    return out, None


def reroute(paths: Sequence[Sequence[int]], i: int, labels: np.ndarray, world,
            deadline: float = math.inf, through: bool = False) -> list[int] | None:
    """Robot ``i``'s fewest-moves path around the others' paths (equal lengths), with its label
    at every step unchanged: the letters stay the same, so the plan stays accepted. With
    ``through`` only its steps in regions (non-zero labels) are kept; in between it may pass
    through any region (the caller's replay says whether that harms). None: no such path, or
    out of time."""
    others = [list(p) for j, p in enumerate(paths) if j != i]
    want = [int(labels[i, v]) for v in paths[i]]
    if through:
        want = [-1 if (w == 0 and t) else w for t, w in enumerate(want)]
    p = space_time(world, int(paths[i][0]), labels[i], want, others, deadline)
    return p if isinstance(p, list) else None

