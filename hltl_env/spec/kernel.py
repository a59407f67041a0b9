"""The compiled inner loop of ``BatchMonitor``: one letter for many episodes, row by row.

It is ``Monitor._advance`` (DESIGN.md section 5, rules 1-4) over numpy arrays, compiled with
numba: per row, the atoms of the agents' nodes, then the nodes bottom-up, each one table lookup,
skipping a node whose state does not move and whose frozen children did not change. Rows whose
atoms are those of their last step, after a step that changed nothing, are skipped whole (that is
exact: the same letter on the same state changes nothing again).
"""

from __future__ import annotations

import numpy as np
from numba import njit

PROGRESS, POTENTIAL, SPARSE = 0, 1, 2


@njit(cache=True, nogil=True)
def step_rows(rows, pos, first, mode, gamma,                              # what to step
              quiet, atoms, state, status, frozen, dist, reset_dist,     # per-row state
              deff, inv_norm, valid, progress, phi, done_now, failed_now,
              reward, terminated, success, failed,
              agent_bits, node_letters, order, child_ptr, child_idx,      # compiled spec
              child_bit, parent, bit_in_parent, table, toff, width, accepting, aoff,
              distance, doff, num_states, root):  # pragma: no cover - compiled
    num_agents = pos.shape[1]
    num_nodes = order.shape[0]
    fired = np.zeros(num_nodes, dtype=np.bool_)
    touched = np.zeros(num_nodes, dtype=np.bool_)
    for r in range(rows.shape[0]):
        i = rows[r]
        g = 0
        for a in range(num_agents):
            g |= agent_bits[a, pos[i, a]]
        if not first and quiet[i] and g == atoms[i]:
            reward[i] = (gamma - 1.0) * phi[i] if mode == POTENTIAL else 0.0
            continue
        atoms[i] = g
        fired[:] = False
        touched[:] = False
        changed = False
        gain = 0.0  # progress reward of this letter
        drop = 0.0  # decrease of the summed effective distances
        for j in range(num_nodes):
            k = order[j]
            if status[i, k] != 0:
                continue
            letter = 0
            for a in range(num_agents):
                letter |= node_letters[a, pos[i, a], k]
            for e in range(child_ptr[k], child_ptr[k + 1]):
                if fired[child_idx[e]]:
                    letter |= child_bit[e]
            q0 = state[i, k]
            q = table[toff[k] + q0 * width[k] + letter]
            if q == q0 and not touched[k]:
                continue
            changed = True
            state[i, k] = q
            if accepting[aoff[k] + q]:
                d = 0.0
                status[i, k] = 1
                fired[k] = True
                done_now[i, k] = True
            else:
                d = distance[doff[k] + frozen[i, k] * num_states[k] + q]
                if np.isinf(d):
                    status[i, k] = 2
                    failed_now[i, k] = True
            if status[i, k] != 0 and parent[k] >= 0:
                frozen[i, parent[k]] += bit_in_parent[k]
                touched[parent[k]] = True
            dist[i, k] = d
            if not first:
                rd = reset_dist[i, k]
                after = d if np.isfinite(d) else (rd if np.isfinite(rd) else 0.0)
                before = deff[i, k]
                if after != before:
                    gain += (before - after) * inv_norm[i, k]
                    drop += before - after
                    deff[i, k] = after
                    progress[i, k] = min(max(1.0 - after * inv_norm[i, k], 0.0), 1.0) \
                        * valid[i, k]
        quiet[i] = not changed
        end = status[i, root]
        terminal = 1.0 if end == 1 else (-1.0 if end == 2 else 0.0)
        if end != 0:
            terminated[i] = True
            success[i] = end == 1
            failed[i] = end == 2
        if first:
            continue
        if mode == PROGRESS:
            reward[i] = gain + terminal
        elif mode == SPARSE:
            reward[i] = terminal
        else:
            after_phi = phi[i] + drop
            reward[i] = terminal + gamma * (0.0 if end != 0 else after_phi) - phi[i]
            phi[i] = after_phi
