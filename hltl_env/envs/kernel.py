"""The vectorised env's step in three compiled passes over the sub-envs (numba).

``move_rows`` checks the actions and moves every sub-env, or draws its next start (a next-step
auto-reset, as ``MarketCore.sample_one`` draws it); ``hltl_env.spec.kernel.advance_rows`` reads
the letters; ``finish_rows`` writes rewards, episode ends, observations and masks. No numpy
temporaries: at N = 4096 a step costs about 10% more than the bare movement.

With ``action_mode="option"``, ``option_rows`` replaces the first two passes: it loops
primitive steps (a move, then ``advance_rows``) until every row's option step is over, all in
one compiled call, since a row may need dozens of them and each Python-level call of the
monitor costs more than a quiet row's work.

Moves under node capacities follow ``world.occupancy``'s rule: on a map whose every node has
capacity 1 (the grid) by ``unit_moves``, a formulation of the rule for that case without
branches on the robots' outcomes (the same results, tested against ``resolve_moves``); on
other maps by ``_clash`` and ``_settle``.

Observation row i is the layout of ``MarketCore``: every agent's (x, y), then
``(active, done, failed, progress)`` per spec node, then steps / max_steps (capped at 1).
"""

from __future__ import annotations

import sys

import numpy as np
from numba import njit

from hltl_env.spec.kernel import RESET, SKIP, STEP, advance_rows
from hltl_env.world.occupancy import resolve_into

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_LOW = np.int64(0xFFFFFFFF)  # the robot half of ``unit_moves``' tags
_LITTLE_ENDIAN = sys.byteorder == "little"  # (``finish_rows`` packs mask bytes into words)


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
    node), the fixed node per group (-1 for a region), and a scratch array of agents' length;
    then the node capacities (empty: unlimited) and a scratch array of one count per node.
    """
    agents, ptr, cells, cptr, fixed, chosen, capacity, load = starts
    A = out.shape[0]
    base = key ^ _mix(np.uint64(episode) * np.uint64(A) + _GOLDEN)
    limited = capacity.shape[0] > 0
    for grp in range(fixed.shape[0]):
        if fixed[grp] >= 0:
            out[agents[ptr[grp]]] = fixed[grp]
            if limited:
                load[fixed[grp]] += 1
            continue
        c0, m = cptr[grp], cptr[grp + 1] - cptr[grp]
        if limited:  # MarketCore._sample_room: uniform among the nodes with room left
            for j in range(ptr[grp + 1] - ptr[grp]):
                agent = agents[ptr[grp] + j]
                free = 0
                for c in range(c0, c0 + m):
                    free += capacity[cells[c]] == 0 or load[cells[c]] < capacity[cells[c]]
                pick = np.int64(_mix(base + np.uint64(agent + 1) * _GOLDEN) % np.uint64(free))
                for c in range(c0, c0 + m):
                    v = cells[c]
                    if capacity[v] == 0 or load[v] < capacity[v]:
                        if pick == 0:
                            load[v] += 1
                            out[agent] = v
                            break
                        pick -= 1
            continue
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
    if limited:
        for a in range(A):
            load[out[a]] = 0


@njit(cache=True, nogil=True)
def sample_rows(keys, episodes, out, starts):  # pragma: no cover - compiled
    """``sample_start`` for every row: ``out[i]`` gets the start of ``(keys[i], episodes[i])``."""
    for i in range(keys.shape[0]):
        sample_start(keys[i], episodes[i], out[i], starts)


@njit(cache=True, nogil=True, inline="always")
def _clash(positions, i, want, owner):  # pragma: no cover - compiled
    """Two robots of row ``i`` want one node or two want to swap: the only ways a move can be
    blocked (otherwise no node ends over capacity, as a stayer's node is its want), so
    ``_settle`` runs only then (``core.Episode._settle`` checks the same). O(robots):
    ``owner`` (map nodes,) is -1 everywhere and is left so; it maps a wanted node to the robot
    that wants it, so a mover's swap partner is the robot that wants the mover's node."""
    A = want.shape[0]
    clash = False
    for a in range(A):
        clash |= owner[want[a]] >= 0
        owner[want[a]] = a
    if not clash:
        for a in range(A):
            p = positions[i, a]
            b = owner[p]
            if want[a] != p and b >= 0 and positions[i, b] == want[a]:
                clash = True
                break
    for a in range(A):
        owner[want[a]] = -1
    return clash


@njit(cache=True, nogil=True, inline="always")
def _settle(positions, i, capacity, blocked, want, current, bl, head, hold, link,
            stack):  # pragma: no cover - compiled
    """Row ``i``'s robots to ``want`` as ``world.occupancy.resolve_moves`` lets them
    (``blocked[i]``), in O(robots), on scratch arrays allocated once per call: a row view, a
    tuple unpacked or a compiled call per row each cost more than the resolution, measured."""
    A = want.shape[0]
    for a in range(A):
        current[a] = positions[i, a]
    resolve_into(current, want, capacity, want, bl, head, hold, link, stack)
    for a in range(A):
        positions[i, a], blocked[i, a] = want[a], bl[a]


@njit(cache=True, nogil=True)
def unit_moves(rows, m, positions, via, move, mask, invalid, capacity,
               blocked):  # pragma: no cover - compiled
    """Rows ``rows[:m]`` move along ``via`` (actions or options; ``invalid`` flags the
    actions ``mask`` forbids, None: not checked) as ``world.occupancy.resolve_moves`` lets
    them when every node has capacity 1 (a grid; ``blocked``), in four passes over a row's
    robots without branches on their outcomes, and a walk for the few robots that follow a
    robot that moves too. With 30 robots nearly every row has two robots wanting one node, so
    ``_clash`` and ``_settle`` ran for nearly every row: 0.50 us a row, this 0.25 (the
    linked lists they build, and their branches, cost more than the rule's work), bit for
    bit the same (``resolve_into`` decides the rows where two robots share a node, a state no
    env reaches).

    The rule with capacity 1: a robot ends where it is when it stays, swaps, or another
    mover that does not swap and has a lower index wants its node too (it is not the node's
    *lead*). A lead moves unless the robot on its node ends there: the lead onto a node whose
    robot is no lead is blocked; onto an empty node it moves; onto a lead's node it does as
    that lead does (leads follow each other in chains, each lead followed by at most one, or
    rotate in a cycle, which moves). ``occ`` (the robot on a node) and ``first`` (the node's
    lead) hold ``g << 32 | robot``, valid where the high half is ``g``, new for every row:
    no array is cleared between rows.
    """
    M = move.shape[0]
    A = positions.shape[1]
    want, cur, nxt = np.empty(A, np.int64), np.empty(A, np.int64), np.empty(A, np.int64)
    deps, link, stack = np.empty(A, np.int64), np.empty(A, np.int64), np.empty(A, np.int64)
    bl, lead, dep = np.empty(A, np.bool_), np.empty(A, np.bool_), np.empty(A, np.bool_)
    occ, first, goes = np.zeros(M, np.int64), np.zeros(M, np.int64), np.zeros(M, np.int64)
    head, hold = np.empty(M, np.int64), np.empty(M, np.int64)
    for r in range(m):
        i = rows[r]
        g = np.int64(r + 1)
        tag = g << 32
        shared = False
        for a in range(A):
            p = positions[i, a]
            act = via[i, a]
            if invalid is not None:
                invalid[i, a] = mask[p, act] == 0
            w = move[p, act]
            cur[a], want[a] = p, w
            shared |= (occ[p] >> 32) == g
            occ[p] = tag | a
            goes[p] = w  # where the robot on p wants to go
        if shared:
            resolve_into(cur, want, capacity, want, bl, head, hold, link, stack)
            for a in range(A):
                positions[i, a], blocked[i, a] = want[a], bl[a]
            continue
        for a in range(A):  # swaps, and each node's lead
            p, w = cur[a], want[a]
            o = occ[w]
            there = (o >> 32) == g
            j = (o & _LOW) * there
            swap = there & (goes[w] == p)
            f = first[w]
            ld = (p != w) & (not swap) & ((f >> 32) != g)
            first[w] = f + ld * ((tag | a) - f)
            lead[a] = ld
            nxt[a] = j - (not there)  # the robot on the wanted node, -1: none
        n = 0
        for a in range(A):  # who ends where it is, and the leads onto a lead's node
            j = nxt[a]
            occupied = j >= 0
            jl = lead[j * occupied]
            ld = lead[a]
            d = ld & occupied & jl
            dep[a] = d
            bl[a] = (not ld) | (occupied & (not jl))
            deps[n] = a
            n += d
        for k in range(n):  # follow a chain to its end (or round its cycle), then set it
            a = deps[k]
            if not dep[a]:
                continue
            x = nxt[a]
            while dep[x] and x != a:
                x = nxt[x]
            stays = bl[x] and x != a
            x = a
            while dep[x]:
                dep[x] = False
                bl[x] = stays
                x = nxt[x]
        for a in range(A):
            p, w, b = cur[a], want[a], bl[a]
            positions[i, a] = w + b * (p - w)
            blocked[i, a] = b & (p != w)


@njit(cache=True, nogil=True, inline="always")
def _unit_capacity(capacity):  # pragma: no cover - compiled
    """Every node has capacity 1 (``unit_moves`` applies); False for None (unlimited)."""
    if capacity is None:
        return False
    return capacity.shape[0] > 0 and np.all(capacity == 1)


@njit(cache=True, nogil=True, inline="always")
def _first_bad_action(actions, n):  # pragma: no cover - compiled
    """The flat index of the first action outside ``Discrete(n)``, or -1."""
    N, A = actions.shape
    for i in range(N):
        for a in range(A):
            if actions[i, a] < 0 or actions[i, a] >= n:
                return i * A + a
    return -1


@njit(cache=True, nogil=True)
def move_rows(actions, done, positions, keys, episodes, t, move, mask, starts, what,
              invalid, capacity, blocked):  # pragma: no cover - compiled
    """The first half of a step: returns -1, or the flat index of the first action outside
    ``Discrete(n)`` (then nothing has changed).

    A sub-env that ended at the last step (``done``) resets (next-step auto-reset): its next
    start is drawn, ``t`` restarts and ``what`` says ``RESET``; the others move (resolved by
    ``world.occupancy.resolve_moves`` under ``capacity``, None when unlimited; ``blocked``),
    count the step and ``what`` says ``STEP`` (``hltl_env.spec.kernel.advance_rows`` reads
    the letters next).
    """
    N, A = actions.shape
    bad = _first_bad_action(actions, mask.shape[1])
    if bad >= 0:
        return bad
    M = move.shape[0]
    want, current, link, stack = (np.empty(A, np.int64), np.empty(A, np.int64),
                                  np.empty(A, np.int64), np.empty(A, np.int64))
    bl, head, hold = np.empty(A, np.bool_), np.empty(M, np.int64), np.empty(M, np.int64)
    owner = np.full(M, -1, np.int64)
    unit = _unit_capacity(capacity)
    live, m = np.empty(N if unit else 0, np.int64), 0  # with unit capacity: rows to move
    for i in range(N):
        if done[i]:
            episodes[i] += 1
            sample_start(keys[i], episodes[i], positions[i], starts)
            what[i], t[i] = RESET, 0
            for a in range(A):
                invalid[i, a] = blocked[i, a] = False
        else:
            what[i], t[i] = STEP, t[i] + 1
            if capacity is None:  # (compiled apart: without capacity a move is a look-up)
                for a in range(A):
                    p, act = positions[i, a], actions[i, a]
                    invalid[i, a] = mask[p, act] == 0
                    positions[i, a], blocked[i, a] = move[p, act], False
                continue
            if unit:
                live[m] = i
                m += 1
                continue
            for a in range(A):
                p, act = positions[i, a], actions[i, a]
                invalid[i, a] = mask[p, act] == 0
                want[a] = move[p, act]
            if _clash(positions, i, want, owner):
                _settle(positions, i, capacity, blocked, want, current, bl, head, hold, link,
                        stack)
            else:
                for a in range(A):
                    positions[i, a], blocked[i, a] = want[a], False
    if m:
        unit_moves(live, m, positions, actions, move, mask, invalid, capacity, blocked)
    return -1


@njit(cache=True, nogil=True)
def option_rows(actions, done, positions, keys, episodes, t, move, mask, arrived, starts,
                option, choosing, what, invalid, ignored, duration, ret, scratch, max_steps,
                gamma, monitor, advance, capacity, blocked):  # pragma: no cover - compiled
    """``move_rows`` and the monitor for option steps (``core.Episode._step_options``, row by
    row): returns -1 or the flat index of the first action outside ``Discrete(n)``.

    ``option``, ``choosing`` (N, A) carry the running options; ``duration`` and ``ret`` (N,)
    get each row's primitive steps and discounted reward; ``scratch`` is ``(what of the
    sub-step (N,) int8, discount (N,) float64, rows still running (N,) int64)``; ``monitor``
    the ``BatchMonitor``'s ``(reward, terminated, quiet)`` (``quiet``: the last letter changed
    no node's state or status) and ``advance`` the rest of ``advance_rows``' arguments. Moves
    are resolved as in ``move_rows`` under ``capacity`` (None: unlimited); a blocked robot's option
    ends (it chooses again).
    """
    sub, disc, live = scratch
    mon_reward, mon_terminated, quiet = monitor
    mode, mon_gamma, rows, tables, start_cache = advance
    N, A = actions.shape
    bad = _first_bad_action(actions, mask.shape[1])
    if bad >= 0:
        return bad
    m = 0  # the rows still inside their option step: live[:m]
    for i in range(N):
        duration[i], ret[i], disc[i] = 0, 0.0, 1.0
        if done[i]:
            episodes[i] += 1
            sample_start(keys[i], episodes[i], positions[i], starts)
            what[i] = sub[i] = RESET
            t[i] = 0
            for a in range(A):
                invalid[i, a] = ignored[i, a] = blocked[i, a] = False
                option[i, a], choosing[i, a] = 0, True
            continue
        what[i] = sub[i] = STEP
        live[m] = i
        m += 1
        for a in range(A):
            act = actions[i, a]
            invalid[i, a] = ignored[i, a] = False
            if not choosing[i, a]:
                ignored[i, a] = act != 0
            elif mask[positions[i, a], act]:
                option[i, a] = act
            else:
                option[i, a], invalid[i, a] = 0, True
    M = move.shape[0]
    want, current, link, stack = (np.empty(A, np.int64), np.empty(A, np.int64),
                                  np.empty(A, np.int64), np.empty(A, np.int64))
    bl, head, hold = np.empty(A, np.bool_), np.empty(M, np.int64), np.empty(M, np.int64)
    owner = np.full(M, -1, np.int64)
    unit = _unit_capacity(capacity)
    first = True
    while m or first:
        if unit:
            for j in range(m):
                t[live[j]] += 1
                duration[live[j]] += 1
            if m:
                unit_moves(live, m, positions, option, move, mask, None, capacity, blocked)
        for j in range(m if not unit else 0):
            i = live[j]
            t[i] += 1
            duration[i] += 1
            if capacity is None:
                for a in range(A):
                    positions[i, a] = move[positions[i, a], option[i, a]]
                    blocked[i, a] = False
                continue
            for a in range(A):
                want[a] = move[positions[i, a], option[i, a]]
            # (as in move_rows, written out: an inlined helper made the row 3x slower, measured)
            if _clash(positions, i, want, owner):
                _settle(positions, i, capacity, blocked, want, current, bl, head, hold, link,
                        stack)
            else:
                for a in range(A):
                    positions[i, a], blocked[i, a] = want[a], False
        advance_rows(sub, positions, mode, mon_gamma, rows, tables, start_cache)
        if first:  # the resets are read: they skip from now on
            for i in range(N):
                if sub[i] == RESET:
                    sub[i] = SKIP
            first = False
        left = 0
        for j in range(m):
            i = live[j]
            ret[i] += disc[i] * mon_reward[i]
            disc[i] *= gamma
            if not quiet[i] or mon_terminated[i] or t[i] >= max_steps:
                for a in range(A):
                    choosing[i, a] = True
                sub[i] = SKIP
                continue
            over = False
            for a in range(A):
                choosing[i, a] = arrived[positions[i, a], option[i, a]] != 0 or blocked[i, a]
                over |= choosing[i, a]
            if over:
                sub[i] = SKIP
            else:
                live[left] = i
                left += 1
        m = left
    return -1


@njit(cache=True, nogil=True)
def finish_rows(what, max_steps, positions, t, xy, mask, monitor, obs, action_mask, reward,
                terminated, truncated, done, choosing):  # pragma: no cover - compiled
    """The second half of a step: rewards, episode ends, observation rows and action masks.

    ``monitor`` holds the ``BatchMonitor``'s status, progress, reward, terminated (in option
    mode the option steps' rewards instead) and quiet; ``t`` the env's step counts (the monitor
    stops counting at termination; the env does not). Without ``what`` (None) it only observes
    (after ``reset``). A reset sub-env gets reward 0 and no episode end. ``choosing`` (None
    but in option mode) marks the robots that may choose: the others' masks allow only 0.

    ``obs`` is the env's own buffer, kept from step to step: the monitor writes a row's
    statuses and progress only at a reset or when a node changes (the row is not ``quiet``;
    in option mode the row's last sub-step is its only loud one), so only those rows rewrite
    their node block, the bulk of the row.

    With at most 8 actions the masks are written 8 bytes at a time (``action_mask`` is one
    C-contiguous stream of every robot's mask row, in order; a byte at a time cost most of
    the pass): ``words`` packs each map node's mask row into a little-endian word.
    """
    status, progress, mon_reward, mon_terminated, quiet = monitor
    N, A = positions.shape
    K, n = status.shape[1], mask.shape[1]
    inv_max_steps = 1.0 / max_steps
    packed = n <= 8 and _LITTLE_ENDIAN
    words = np.zeros(mask.shape[0] if packed else 0, np.uint64)
    for p in range(words.shape[0]):
        for j in range(n):
            words[p] |= np.uint64(np.uint8(mask[p, j])) << np.uint64(8 * j)
    flat = action_mask.reshape(-1)
    size = flat.shape[0] - flat.shape[0] % 8 if packed else 0
    stream = flat[:size].view(np.uint64)
    acc, fill, done_words = np.uint64(0), 0, 0  # the word being filled, its bytes, words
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
            if packed:
                w = words[p] if choosing is None or choosing[i, a] else np.uint64(1)
                acc |= w << np.uint64(8 * fill)
                fill += n
                if fill >= 8:
                    stream[done_words] = acc
                    done_words += 1
                    fill -= 8
                    acc = w >> np.uint64(8 * (n - fill)) if fill else np.uint64(0)
                continue
            if choosing is not None and not choosing[i, a]:
                action_mask[i, a * n] = 1
                for j in range(1, n):
                    action_mask[i, a * n + j] = 0
                continue
            for j in range(n):
                action_mask[i, a * n + j] = mask[p, j]
        base = 2 * A
        if what is None or what[i] == RESET or not quiet[i]:
            for k in range(K):  # (no branches: statuses are random to the branch predictor)
                s = status[i, k]
                obs[i, base + 4 * k] = np.float32(s == 0)
                obs[i, base + 4 * k + 1] = np.float32(s == 1)
                obs[i, base + 4 * k + 2] = np.float32(s == 2)
                obs[i, base + 4 * k + 3] = progress[i, k]
        obs[i, base + 4 * K] = min(t[i] * inv_max_steps, 1.0)
    for b in range(fill if packed else 0):  # the bytes after the last whole word
        flat[8 * done_words + b] = np.int8((acc >> np.uint64(8 * b)) & np.uint64(0xFF))
