"""Travel polish: one robot's path with the fewest moves that shows the same labels in order.

A robot's contribution to the letters is its label (the atoms it makes true) at each step. For
a robot whose part of the spec no other robot touches, any path that shows the same sequence
of labels (each label for at least one step) reads the same word up to repeated letters, so
the cheapest one is a breadth-first search over (node, how many labels shown so far). The
entry-cell abstraction of the exact search (``abstraction``) and the dispatch's routing fix
the cells a region is entered and left by; this picks them for the whole route at once. The
caller replays the result through the monitor and keeps the original if it is not accepted
(repeated letters can matter to a node activated by the last letter). The search is compiled
(numba): the polish runs it for every robot in every round.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit


def labels_in_order(path: Sequence[int], bits: np.ndarray) -> list[int]:
    """The robot's labels along ``path``, repeats merged."""
    out: list[int] = []
    for v in path:
        b = int(bits[v])
        if not out or out[-1] != b:
            out.append(b)
    return out


def shortest_same_labels(world, path: Sequence[int], bits: np.ndarray) -> list[int]:
    """The fewest-moves path from ``path[0]`` showing ``labels_in_order(path)``, ending
    wherever the last label holds; ``path`` itself when nothing shorter exists."""
    seq = labels_in_order(path, bits)
    # labels are atom masks (ints of any size): the compiled search sees their ranks
    vals, ranks = np.unique(np.asarray(bits), return_inverse=True)
    rank = {int(v): k for k, v in enumerate(vals.tolist())}
    out = _same_labels(np.ascontiguousarray(world.neighbors, np.int64),
                       np.ascontiguousarray(world.degree, np.int64),
                       ranks.reshape(-1).astype(np.int64),
                       np.array([rank[b] for b in seq], np.int64), int(path[0]))
    moves = sum(1 for a, b in zip(path, path[1:], strict=False) if a != b)
    return out.tolist() if len(out) and len(out) - 1 < moves else list(path)


@njit(cache=True)
def _same_labels(nbr, deg, bits, seq, start):  # pragma: no cover - compiled
    """Breadth-first search over (node, labels shown so far); the route, or empty."""
    N, L = nbr.shape[0], seq.shape[0]
    came = np.full(N * L, -2, np.int64)  # state v * L + j -> previous state (-1: the start)
    queue = np.empty(N * L, np.int64)
    came[start * L] = -1
    queue[0] = start * L
    head, tail = 0, 1
    end = -1
    while head < tail:
        st = queue[head]
        head += 1
        v, j = st // L, st % L
        if j == L - 1:
            end = st
            break
        for k in range(deg[v]):
            x = nbr[v, k]
            b = bits[x]
            j2 = j + 1 if b == seq[j + 1] else (j if b == seq[j] else -1)
            if j2 < 0 or came[x * L + j2] != -2:
                continue
            came[x * L + j2] = st
            queue[tail] = x * L + j2
            tail += 1
    if end < 0:
        return np.empty(0, np.int64)
    n = 0
    st = end
    while st != -1:
        n += 1
        st = came[st]
    out = np.empty(n, np.int64)
    st = end
    for i in range(n - 1, -1, -1):
        out[i] = st // L
        st = came[st]
    return out


def trim(paths: list[list[int]], bits: np.ndarray, score, in_time=lambda: True,
         fix=None) -> list[list[int]]:
    """Stop robots early: robot by robot (most moves first), the earliest step after one of its
    label changes from which it may stay where it is and the plan still scores no worse.

    ``score(paths)``: a sortable cost of an accepted (and, with capacities, collision-free)
    plan, or None when it is not. A robot whose remaining moves serve nothing (the other branch
    of an "either", a return trip nobody asks for) stops there. ``fix(paths)``: the plan with
    the others re-routed around a robot that now stands in their way, or None.
    """
    best = score(paths)
    if best is None:
        return paths
    moves = [sum(1 for a, b in zip(p, p[1:], strict=False) if a != b) for p in paths]
    for i in sorted(range(len(paths)), key=lambda i: (-moves[i], i)):
        p = paths[i]
        cuts = [t for t in range(1, len(p)) if bits[i][p[t]] != bits[i][p[t - 1]]]
        for t in [0] + cuts:
            if all(v == p[t] for v in p[t:]) or not in_time():
                break
            trial = list(paths)
            trial[i] = p[:t + 1] + [p[t]] * (len(p) - t - 1)
            sc = score(trial)
            if sc is None and fix is not None and (fixed := fix(trial)) is not None:
                trial, sc = fixed, score(fixed)
            if sc is not None and sc <= best:
                paths, best = trial, sc
                break
    return paths
