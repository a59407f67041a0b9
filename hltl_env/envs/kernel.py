"""The vectorised env's step in three compiled passes over the sub-envs (numba).

``move_rows`` checks the actions and moves every sub-env, or draws its next start (a next-step
auto-reset, as ``MarketCore.sample_one`` draws it); ``hltl_env.spec.kernel.advance_rows`` reads
the letters; ``finish_rows`` writes rewards, episode ends, observations and masks. No numpy
temporaries: at N = 4096 a step costs about 10% more than the bare movement.

Observation row i is the layout of ``MarketCore``: every agent's (x, y), then
``(active, done, failed, progress)`` per spec node, then steps / max_steps (capped at 1).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hltl_env.spec.kernel import RESET, STEP

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)


@njit(cache=True, nogil=True, inline="always")
def _mix(x):
    """SplitMix64's finaliser (``hltl_env.envs.core._mix_int``); uint64 arithmetic wraps."""
    x = (x ^ (x >> np.uint64(30))) * _M1
    x = (x ^ (x >> np.uint64(27))) * _M2
    return x ^ (x >> np.uint64(31))


@njit(cache=True, nogil=True)
def sample_start(key, episode, out, starts):  # pragma: no cover - compiled
    """``MarketCore.sample_one(key, episode)`` into ``out`` (agents,).

    ``starts`` flattens ``MarketCore.start_groups()``: agents per group (``agents[ptr[g]:
    ptr[g+1]]``), candidate cells per group (``cells[cptr[g]:cptr[g+1]]``, empty for a fixed
    node), the fixed node per group (-1 for a region), and a scratch array of agents' length.
    """
    agents, ptr, cells, cptr, fixed, chosen = starts
    A = out.shape[0]
    base = key ^ _mix(np.uint64(episode) * np.uint64(A) + _GOLDEN)
    for grp in range(fixed.shape[0]):
        if fixed[grp] >= 0:
            out[agents[ptr[grp]]] = fixed[grp]
            continue
        c0, m = cptr[grp], cptr[grp + 1] - cptr[grp]
        count = 0  # picks of this round so far, kept sorted in chosen[:count]
        for j in range(ptr[grp + 1] - ptr[grp]):
            agent = agents[ptr[grp] + j]
            if j % m == 0:
                count = 0
            bits = _mix(base + np.uint64(agent + 1) * _GOLDEN)
            pick = np.int64(bits % np.uint64(m - count))
            for c in range(count):  # the pick-th cell not chosen yet
                if pick >= chosen[c]:
                    pick += 1
            c = count
            while c > 0 and chosen[c - 1] > pick:
                chosen[c] = chosen[c - 1]
                c -= 1
            chosen[c] = pick
            count += 1
            out[agent] = cells[c0 + pick]


@njit(cache=True, nogil=True)
def sample_rows(keys, episodes, out, starts):  # pragma: no cover - compiled
    """``sample_start`` for every row: ``out[i]`` gets the start of ``(keys[i], episodes[i])``."""
    for i in range(keys.shape[0]):
        sample_start(keys[i], episodes[i], out[i], starts)


@njit(cache=True, nogil=True)
def move_rows(actions, done, positions, keys, episodes, t, move, mask, starts, what,
              invalid):  # pragma: no cover - compiled
    """The first half of a step: returns -1, or the flat index of the first action outside
    ``Discrete(n)`` (then nothing has changed).

    A sub-env that ended at the last step (``done``) resets (next-step auto-reset): its next
    start is drawn, ``t`` restarts and ``what`` says ``RESET``; the others move, count the step
    and ``what`` says ``STEP`` (``hltl_env.spec.kernel.advance_rows`` reads the letters next).
    """
    N, A = actions.shape
    n = mask.shape[1]
    for i in range(N):
        for a in range(A):
            if actions[i, a] < 0 or actions[i, a] >= n:
                return i * A + a
    for i in range(N):
        if done[i]:
            episodes[i] += 1
            sample_start(keys[i], episodes[i], positions[i], starts)
            what[i], t[i] = RESET, 0
            for a in range(A):
                invalid[i, a] = False
        else:
            what[i], t[i] = STEP, t[i] + 1
            for a in range(A):
                p, act = positions[i, a], actions[i, a]
                invalid[i, a] = mask[p, act] == 0
                positions[i, a] = move[p, act]
    return -1


@njit(cache=True, nogil=True)
def finish_rows(what, max_steps, positions, t, xy, mask, monitor, obs, action_mask, reward,
                terminated, truncated, done):  # pragma: no cover - compiled
    """The second half of a step: rewards, episode ends, observation rows and action masks.

    ``monitor`` holds the ``BatchMonitor``'s status, progress, reward and terminated; ``t`` the
    env's step counts (the monitor stops counting at termination; the env does not).
    Without ``what`` (None) it only observes (after ``reset``). A reset sub-env gets reward 0
    and no episode end.
    """
    status, progress, mon_reward, mon_terminated = monitor
    N, A = positions.shape
    K, n = status.shape[1], mask.shape[1]
    inv_max_steps = 1.0 / max_steps
    for i in range(N):
        if what is not None:
            if what[i] == RESET:
                reward[i] = 0.0
                terminated[i] = truncated[i] = done[i] = False
            else:
                reward[i] = mon_reward[i]
                terminated[i] = mon_terminated[i]
                truncated[i] = t[i] >= max_steps and not terminated[i]
                done[i] = terminated[i] or truncated[i]
        for a in range(A):
            p = positions[i, a]
            obs[i, 2 * a] = xy[p, 0]
            obs[i, 2 * a + 1] = xy[p, 1]
            for j in range(n):
                action_mask[i, a * n + j] = mask[p, j]
        base = 2 * A
        for k in range(K):  # (no branches: statuses are random to the branch predictor)
            s = status[i, k]
            obs[i, base + 4 * k] = np.float32(s == 0)
            obs[i, base + 4 * k + 1] = np.float32(s == 1)
            obs[i, base + 4 * k + 2] = np.float32(s == 2)
            obs[i, base + 4 * k + 3] = progress[i, k]
        obs[i, base + 4 * K] = min(t[i] * inv_max_steps, 1.0)
