"""Per-robot abstraction of the map for search: key nodes and neutral routes between them.

For robot ``i`` a node is *neutral* when the robot makes no atom true there (``agent_bits == 0``):
all neutral nodes look the same to every automaton. A trajectory therefore splits into visits to
*key nodes* (nodes where the robot makes some atom true, plus its start) and neutral stretches
between them, whose only property that matters is their duration (at least the neutral distance;
longer by loitering on a neutral node). The exact search works on this abstraction.

On maps whose regions span many cells (the grid) a region keeps only its *entry cells*: for every
other region (and the start), the cell of the region nearest to it (``restrict=True``). That is optimal on maps
with point regions (the regions map) and a documented restriction on the grid.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np


@dataclass
class AgentGraph:
    """Key nodes of one robot and neutral shortest routes between them."""

    keys: list[int]
    bits: list[int]
    # dist[u][w] = neutral distance from key u to key w (only reachable pairs)
    dist: dict[int, dict[int, int]] = field(default_factory=dict)
    _paths: dict[tuple[int, int], list[int]] = field(default_factory=dict)
    _pred: dict[int, dict[int, int]] = field(default_factory=dict)

    def path(self, u: int, w: int) -> list[int]:
        """Nodes after ``u`` up to and including ``w`` (intermediates neutral)."""
        key = (u, w)
        p = self._paths.get(key)
        if p is None:
            pred = self._pred[u]
            p = [w]
            v = pred[w]
            while v != u:
                p.append(v)
                v = pred[v]
            p.reverse()
            self._paths[key] = p
        return p


def agent_graph(world, bits: list[int], start: int, restrict: bool | None = None,
                extra_keys: tuple[int, ...] = ()) -> AgentGraph:
    """Build the abstraction for one robot (``bits[v]``: its atoms mask on node ``v``)."""
    N = world.num_nodes
    nbr = world.neighbors
    deg = world.degree
    bits_arr = np.asarray(bits)
    key_set = set(int(v) for v in np.nonzero(bits_arr)[0]) | {int(start)} | set(extra_keys)
    if restrict is None:
        restrict = N > 200
    if restrict:
        key_set = _entry_cells(world, bits_arr, key_set, start, extra_keys)
    keys = sorted(key_set)
    g = AgentGraph(keys=keys, bits=list(bits))
    neutral = bits_arr == 0
    for u in keys:
        d = {u: 0}
        pred: dict[int, int] = {}
        out: dict[int, int] = {}
        q = deque([u])
        while q:
            v = q.popleft()
            dv = d[v]
            for k in range(deg[v]):
                x = int(nbr[v, k])
                if x in d:
                    continue
                if x in key_set:
                    if x not in out:
                        out[x] = dv + 1
                        pred[x] = v
                    continue
                if not neutral[x]:
                    continue
                d[x] = dv + 1
                pred[x] = v
                q.append(x)
        out.pop(u, None)
        g.dist[u] = out
        g._pred[u] = pred
    return g


def _entry_cells(world, bits: np.ndarray, key_set: set[int], start: int,
                 extra: tuple[int, ...]) -> set[int]:
    """Keep, of every class of key nodes, the cell nearest to each other class and to the start.

    A class is the set of nodes where the robot makes the same atoms true (a region, for the
    usual ``<region>_<robot>`` atoms). Ties go to the lowest node index, so facing classes pick
    aligned cells.
    """
    by_class: dict[int, list[int]] = {}
    for v in key_set:
        by_class.setdefault(int(bits[v]), []).append(v)
    keep = {int(start), *extra}
    D = world.dist.astype(np.int64)
    D = np.where(D < 0, 1 << 40, D)
    groups = {c: np.array(sorted(m)) for c, m in by_class.items() if c != 0}
    for c, m in groups.items():
        others = [g for c2, g in groups.items() if c2 != c] + [np.array([start])]
        for g in others:
            d = D[np.ix_(g, m)].min(axis=0)
            keep.add(int(m[int(np.argmin(d))]))
    return keep | _escape(world, bits, int(start))


def _escape(world, bits: np.ndarray, start: int) -> set[int]:
    """Cells of the start's class on a shortest way out of it (so the start is never walled in)."""
    c = bits[start]
    if c == 0:
        return set()
    pred = {start: start}
    q = deque([start])
    while q:
        v = q.popleft()
        for k in range(world.degree[v]):
            x = int(world.neighbors[v, k])
            if x in pred:
                continue
            if bits[x] == 0:
                out = set()
                while v != start:
                    out.add(v)
                    v = pred[v]
                return out
            if bits[x] == c:
                pred[x] = v
                q.append(x)
    return set()
