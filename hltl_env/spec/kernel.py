"""The compiled inner loop of ``BatchMonitor``: one letter for many episodes, row by row.

``advance_rows`` is ``advance_nodes`` plus ``Monitor._advance`` (DESIGN.md section 5, rules 1-4)
on the rows of numpy arrays, compiled with numba, with the same float operations in the same
order, so that rewards and progress equal the plain-Python monitor's bit for bit. Per row: the
atoms of the agents' nodes, then the nodes bottom-up, each one table lookup, skipping a node whose
state does not move and whose frozen children did not change. A row whose atoms are those of its
last letter, after a letter that changed nothing, is skipped whole, and so is a node that stayed
in its state at the last letter and whose own atoms did not change since (exact: the same letter
on the same state changes nothing again).

The whole row is one loop body on purpose: numba calls (even ``inline="always"``) that take the
arrays cost several times the work of a quiet row.

Arguments come as two tuples: ``rows`` (per-episode arrays, named in ``ROW_ARRAYS``) and
``tables`` (the compiled spec, named in ``TABLES``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

PROGRESS, POTENTIAL, SPARSE = 0, 1, 2
SKIP, STEP, RESET = 0, 1, 2  # what advance_rows does with a row

# per-episode arrays, in the order of the ``rows`` tuple: (N, K) per node, then (N,) per row
ROW_ARRAYS = ("state", "status", "frozen", "distance", "reset_distance", "progress", "event",
              "moved", "phi", "reward", "atoms", "quiet", "terminated", "success", "failed", "t")
# compiled-spec arrays, in the order of the ``tables`` tuple
TABLES = ("agent_bits", "node_atoms", "node_letters", "order", "child_ptr", "child_idx", "child_bit", "parent",
          "bit_in_parent", "table", "toff", "width", "accepting", "aoff", "distance", "doff",
          "num_states", "initial_distance", "root")


@njit(cache=True, nogil=True)
def advance_rows(what, positions, mode, gamma, rows, tables):  # pragma: no cover - compiled
    """Per row ``i``: ``what[i]`` is ``SKIP``, ``STEP`` (read the letter of ``positions[i]``; a
    terminated row only clears its events and gets 0) or ``RESET`` (fresh automata, then letter 0
    at ``positions[i]``). Sets ``reward``, ``event`` and the rest of the row in place."""
    (state, status, frozen, distance, reset_distance, progress, event, moved,
     phi, reward, atoms, quiet, terminated, success, failed, t) = rows
    (agent_bits, node_atoms, node_letters, order, child_ptr, child_idx, child_bit, parent, bit_in_parent,
     table, toff, width, accepting, aoff, dist_table, doff, num_states, initial_distance,
     root) = tables
    N, A = positions.shape
    K = order.shape[0]
    for i in range(N):
        op = what[i]
        if op == SKIP:
            continue
        for k in range(K):
            event[i, k] = 0
        first = op == RESET
        if first:
            for k in range(K):
                state[i, k] = 0
                status[i, k] = 0
                moved[i, k] = False
                frozen[i, k] = 0
                distance[i, k] = initial_distance[k]
            quiet[i] = terminated[i] = success[i] = failed[i] = False
            t[i] = 0
        elif terminated[i]:
            reward[i] = 0.0
            continue
        else:
            t[i] += 1
        g = 0
        for a in range(A):
            g |= agent_bits[a, positions[i, a]]
        if quiet[i] and g == atoms[i]:
            reward[i] = (gamma - 1.0) * phi[i] if mode == POTENTIAL else 0.0
            continue
        flipped = g ^ atoms[i]  # atoms whose truth changed since the last letter
        atoms[i] = g
        changed = False
        gain = 0.0  # progress reward of this letter
        for j in range(K):
            k = order[j]
            if status[i, k] != 0:
                continue
            letter = 0
            touched = False  # a child froze at this letter: the reachable letters shrank
            for e in range(child_ptr[k], child_ptr[k + 1]):
                ev = event[i, child_idx[e]]  # children come first: their events of this letter
                if ev != 0:
                    touched = True
                    if ev == 1:
                        letter |= child_bit[e]
            if not (first or touched or moved[i, k] or flipped & node_atoms[k]):
                continue  # the letter it read last, on the state it stayed in: it stays again
            for a in range(A):
                letter |= node_letters[a, positions[i, a], k]
            q0 = state[i, k]
            q = table[toff[k] + q0 * width[k] + letter]
            moved[i, k] = q != q0
            if q == q0 and not touched:
                continue
            changed = True
            state[i, k] = q
            before = distance[i, k]
            if accepting[aoff[k] + q]:
                d = 0.0
                status[i, k] = event[i, k] = 1
            else:
                d = dist_table[doff[k] + frozen[i, k] * num_states[k] + q]
                if np.isinf(d):
                    status[i, k] = event[i, k] = 2
            if status[i, k] != 0 and parent[k] >= 0:
                frozen[i, parent[k]] |= bit_in_parent[k]
            distance[i, k] = d
            if first:
                continue
            rd = reset_distance[i, k]
            if d != before and np.isfinite(rd):
                norm = rd if rd > 0.0 else 1.0
                gain += ((rd if np.isinf(before) else before) - (rd if np.isinf(d) else d)) / norm
            s = status[i, k]
            progress[i, k] = 1.0 if s == 1 else (
                0.0 if s == 2 or not np.isfinite(rd) or rd == 0.0
                else min(max(1.0 - d / rd, 0.0), 1.0))
        quiet[i] = not changed
        end = status[i, root]
        if end != 0:
            terminated[i] = True
            success[i] = end == 1
            failed[i] = end == 2
        before_phi = phi[i]
        if first or mode == POTENTIAL:
            # -sum of effective distances (a failed node counts its reset distance), node order
            total = 0.0
            for k in range(K):
                if first:
                    reset_distance[i, k] = distance[i, k]
                    progress[i, k] = 1.0 if status[i, k] == 1 else 0.0
                rd = reset_distance[i, k]
                if np.isfinite(rd):
                    total += rd if np.isinf(distance[i, k]) else distance[i, k]
            phi[i] = -total
        terminal = 1.0 if end == 1 else (-1.0 if end == 2 else 0.0)
        if first:
            reward[i] = 0.0
        elif mode == PROGRESS:
            reward[i] = gain + terminal
        elif mode == SPARSE:
            reward[i] = terminal
        else:
            reward[i] = terminal + gamma * (0.0 if end != 0 else phi[i]) - before_phi
