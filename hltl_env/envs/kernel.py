"""Compiled observation building for the vectorised env (one pass over the rows, numba).

Row i of the output is the layout of ``MarketCore``: every agent's (x, y), then
``(done, failed, progress)`` per spec node, then steps / max_steps (capped at 1).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def fill_observations(out, positions, xy, status, progress, t, inv_max_steps):  # pragma: no cover
    num_agents = positions.shape[1]
    num_nodes = status.shape[1]
    base = 2 * num_agents
    for i in range(out.shape[0]):
        for a in range(num_agents):
            p = positions[i, a]
            out[i, 2 * a] = xy[p, 0]
            out[i, 2 * a + 1] = xy[p, 1]
        for k in range(num_nodes):
            s = status[i, k]
            out[i, base + 3 * k] = 1.0 if s == 1 else 0.0
            out[i, base + 3 * k + 1] = 1.0 if s == 2 else 0.0
            out[i, base + 3 * k + 2] = progress[i, k]
        out[i, base + 3 * num_nodes] = min(t[i] * inv_max_steps, 1.0)
