"""Occupancy: how simultaneous moves are resolved when map nodes have a ``capacity``.

One rule, shared by the single env, the PettingZoo env, the vector kernel and the planners'
verification, so that a plan the planners call collision-free is exactly a plan no env blocks.

The rule (docs/envs.md), for one step of every robot (``wanted[i] == current[i]`` is a
stay; ``capacity[v] == 0`` means unlimited):

1. A robot that stays is never blocked.
2. Swap: two robots moving along one edge in opposite directions (``i: u -> v``, ``j: v -> u``)
   are both blocked when ``u`` or ``v`` has a capacity (a narrow passage).
3. Capacity: a robot moving into ``v`` is blocked when ``v`` would then hold more than
   ``capacity[v]`` robots. The robots ``v`` holds are those that end the step there: robots that
   stay or are blocked at ``v``, then movers admitted in order of robot index (lower index
   first). A blocked robot stays where it is, which may fill its own node and block the robots
   following it: the rule is applied again until nothing changes (a fixed point; blocking only
   ever grows, so at most one pass per robot).

Consequences: following into a node being vacated in the same step is allowed (the standard MAPF
rule), a swap is not, and a rotation of three or more robots around a cycle is allowed (every
node is vacated as it is entered). A plan has no vertex conflict (no node over capacity at any
letter) and no swap conflict if and only if replaying it through :func:`resolve_moves` blocks no
move; :func:`plan_conflicts` and :func:`replay_blocked` check the two sides.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def resolve_moves(current: np.ndarray, wanted: np.ndarray, capacity: np.ndarray, out: np.ndarray,
                  blocked: np.ndarray) -> None:  # pragma: no cover - compiled
    """Resolve one step: ``out[i]`` is where robot ``i`` ends, ``blocked[i]`` whether it was stopped.

    ``current``, ``wanted`` and ``out`` are int64 arrays (robots,), ``capacity`` int32 (nodes,),
    ``blocked`` bool (robots,). Deterministic; see the module docstring for the rule. Callable
    from plain Python with numpy arrays and from other compiled kernels.
    """
    M, A = capacity.shape[0], current.shape[0]
    resolve_into(current, wanted, capacity, out, blocked, np.empty(M, np.int64),
                 np.empty(M, np.int64), np.empty(A, np.int64), np.empty(A, np.int64))


@njit(cache=True, nogil=True, inline="always")
def resolve_into(current: np.ndarray, wanted: np.ndarray, capacity: np.ndarray, out: np.ndarray,
                 blocked: np.ndarray, head: np.ndarray, hold: np.ndarray, link: np.ndarray,
                 stack: np.ndarray) -> None:  # pragma: no cover - compiled
    """:func:`resolve_moves` in O(robots), its scratch passed in (a hot loop allocates nothing):
    ``head``, ``hold`` int64 (nodes,), ``link``, ``stack`` int64 (robots,), of any content
    (only the entries of nodes the robots stand on or want are read, each written first).
    ``out`` may be ``wanted``.

    The fixed point of rule 3 in one pass: a node admits the first movers (by index) while it
    has room, so when a robot is blocked its node gains a holder and, if that node is now over
    capacity, its last admitted mover is blocked in turn (a chain, followed on ``stack``).
    Blocking only grows, so this is the least fixed point, the one the rule's repeated passes
    reach. ``head``/``link`` list the robots wanting each node in index order (for swaps and
    to find a node's last admitted mover).
    """
    A = current.shape[0]
    for i in range(A):
        head[current[i]] = head[wanted[i]] = -1
        hold[current[i]] = hold[wanted[i]] = 0
    for i in range(A - 1, -1, -1):
        link[i] = head[wanted[i]]
        head[wanted[i]] = i
    # 2. swaps along one edge: a mover at u to v is blocked by a robot at v wanting u
    for i in range(A):
        u, v = current[i], wanted[i]
        hit = False
        j = head[u]
        while j >= 0:
            hit |= current[j] == v
            j = link[j]
        blocked[i] = hit and u != v and (capacity[u] != 0 or capacity[v] != 0)
    # 3. capacity: holders first, then movers in index order; the blocked ones go on the stack
    # (without branches: these outcomes are random to the branch predictor)
    for i in range(A):
        hold[current[i]] += (current[i] == wanted[i]) | blocked[i]
    top = 0
    for i in range(A):
        v = wanted[i]
        mover = (current[i] != v) & (not blocked[i]) & (capacity[v] != 0)
        room = hold[v] < capacity[v]
        hold[v] += mover & room
        full = mover & (not room)
        blocked[i] |= full
        stack[top] = i
        top += full
    while top:  # a blocked robot holds its node: that node's last admitted mover may go
        top -= 1
        u = current[stack[top]]
        hold[u] += 1
        if capacity[u] == 0 or hold[u] <= capacity[u]:
            continue
        last, j = -1, head[u]
        while j >= 0:
            if current[j] != u and not blocked[j]:
                last = j
            j = link[j]
        if last >= 0:
            hold[u] -= 1
            blocked[last] = True
            stack[top] = last
            top += 1
    for i in range(A):
        out[i] = current[i] if blocked[i] else wanted[i]


class Conflict(NamedTuple):
    """A violation of capacity in a plan: at ``step`` (the letter, 0 = the start positions)."""

    step: int
    kind: str  # "vertex": ``node`` holds more robots than its capacity; "swap": along an edge
    robots: tuple[int, ...]
    nodes: tuple[int, ...]  # (node,) for a vertex conflict, (u, v) for a swap (robots[0]: u -> v)

    def describe(self, agent_names: Sequence[str] | None = None,
                 node_names: Sequence[str] | None = None) -> str:
        """A one-line message naming robots and nodes."""
        who = [agent_names[r] if agent_names else f"robot {r}" for r in self.robots]
        where = [node_names[v] if node_names else str(v) for v in self.nodes]
        if self.kind == "vertex":
            return f"step {self.step}: {', '.join(who)} on node {where[0]} at once (over capacity)"
        return f"step {self.step}: {who[0]} and {who[1]} swap along edge {where[0]}-{where[1]}"


def _at(path: Sequence[int], t: int) -> int:
    return int(path[t]) if t < len(path) else int(path[-1])


def plan_conflicts(paths: Sequence[Sequence[int]], capacity: np.ndarray,
                   limit: int | None = None) -> list[Conflict]:
    """Vertex and swap conflicts of a plan (per robot, its node at each letter; a path that ends
    early stays at its last node), in order of step; at most ``limit`` of them."""
    capacity = np.asarray(capacity)
    if not len(paths) or not capacity.any():
        return []
    found: list[Conflict] = []
    horizon = max(len(p) for p in paths)
    for t in range(horizon):
        here: dict[int, list[int]] = {}
        for r, p in enumerate(paths):
            here.setdefault(_at(p, t), []).append(r)
        for v, rs in here.items():
            if capacity[v] and len(rs) > capacity[v]:
                found.append(Conflict(t, "vertex", tuple(rs), (v,)))
        if t > 0:
            moves: dict[tuple[int, int], int] = {}
            for r, p in enumerate(paths):
                u, v = _at(p, t - 1), _at(p, t)
                if u != v and (capacity[u] or capacity[v]):
                    back = moves.get((v, u))
                    if back is not None:
                        found.append(Conflict(t, "swap", (back, r), (v, u)))
                    moves[(u, v)] = r
        if limit is not None and len(found) >= limit:
            return found[:limit]
    return found


def replay_blocked(paths: Sequence[Sequence[int]],
                   capacity: np.ndarray) -> tuple[int, int] | None:
    """Replay a plan through :func:`resolve_moves`: the first ``(step, robot)`` whose move the env
    would block, or None when every move goes through."""
    capacity = np.ascontiguousarray(capacity, dtype=np.int32)
    if not len(paths) or not capacity.any():
        return None
    A = len(paths)
    horizon = max(len(p) for p in paths)
    cur = np.array([_at(p, 0) for p in paths], np.int64)
    want, out, blocked = np.empty(A, np.int64), np.empty(A, np.int64), np.empty(A, np.bool_)
    for t in range(1, horizon):
        for r, p in enumerate(paths):
            want[r] = _at(p, t)
        resolve_moves(cur, want, capacity, out, blocked)
        if blocked.any():
            return t, int(np.flatnonzero(blocked)[0])
        cur, out = out, cur
    return None
