"""Travel polish: one robot's path with the fewest moves that shows the same labels in order.

A robot's contribution to the letters is its label (the atoms it makes true) at each step. For
a robot whose part of the spec no other robot touches, any path that shows the same sequence
of labels (each label for at least one step) reads the same word up to repeated letters, so
the cheapest one is a breadth-first search over (node, how many labels shown so far). The
entry-cell abstraction of the exact search (``abstraction``) and the dispatch's routing fix
the cells a region is entered and left by; this picks them for the whole route at once. The
caller replays the result through the monitor and keeps the original if it is not accepted
(repeated letters can matter to a node activated by the last letter).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np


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
    L = len(seq)
    start = int(path[0])
    nbr, deg = world.neighbors, world.degree
    came: dict[tuple[int, int], tuple[int, int] | None] = {(start, 0): None}
    todo = deque([(start, 0)])
    end = None
    while todo:
        v, j = todo.popleft()
        if j == L - 1:
            end = (v, j)
            break
        for k in range(int(deg[v])):
            x = int(nbr[v, k])
            b = int(bits[x])
            j2 = j + 1 if b == seq[j + 1] else (j if b == seq[j] else -1)
            if j2 < 0 or (x, j2) in came:
                continue
            came[(x, j2)] = (v, j)
            todo.append((x, j2))
    if end is None:
        return list(path)
    out = []
    key: tuple[int, int] | None = end
    while key is not None:
        out.append(key[0])
        key = came[key]
    out.reverse()
    moves = sum(1 for a, b in zip(path, path[1:], strict=False) if a != b)
    return out if len(out) - 1 < moves else list(path)


def trim(paths: list[list[int]], bits: np.ndarray, score,
         in_time=lambda: True) -> list[list[int]]:
    """Stop robots early: robot by robot (most moves first), the earliest step after one of its
    label changes from which it may stay where it is and the plan still scores no worse.

    ``score(paths)``: a sortable cost of an accepted (and, with capacities, collision-free)
    plan, or None when it is not. A robot whose remaining moves serve nothing (the other branch
    of an "either", a return trip nobody asks for) stops there.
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
            if sc is not None and sc <= best:
                paths, best = trial, sc
                break
    return paths
