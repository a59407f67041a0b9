"""The vectorised env's step in three compiled passes over the sub-envs (numba).

``move_rows`` checks the actions and moves every sub-env, or draws its next start (a next-step
auto-reset, as ``MarketCore.sample_one`` draws it); ``hltl_env.spec.kernel.advance_rows`` reads
the letters; ``finish_rows`` writes rewards, episode ends, observations and masks. No numpy
temporaries: at N = 4096 a step costs about 10% more than the bare movement.

With ``action_mode="option"``, ``option_rows`` replaces the first two passes: it loops
primitive steps (a move, then ``advance_rows``) until every row's option step is over, all in
one compiled call, since a row may need dozens of them and each Python-level call of the
monitor costs more than a quiet row's work.

``option_rows`` and ``finish_rows`` read the monitors as *slots* (``envs.pool``: a
``BatchMonitor`` per compiled spec, over the rows running it); the fixed-spec env is a pool of
one slot whose row i is row i, so both envs run one code path (measured: no slower than the
fixed-spec kernels it replaced). Scratch arrays come from the caller (``unit_work``,
``BatchMonitor.work``): allocated per call, they were most of a pool slot's fixed cost.

Moves under node capacities follow ``world.occupancy``'s rule: on a map whose every node has
capacity 1 (the grid) by ``unit_moves``, a formulation of the rule for that case without
branches on the robots' outcomes (the same results, tested against ``resolve_moves``); on
other maps by ``_clash`` and ``_settle``.

Observation row i is the layout of ``MarketCore``: every agent's (x, y), then
``(active, done, failed, progress)`` per spec node, then steps / max_steps (capped at 1); the
graph observation is ``envs.graph``'s.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from numba import njit

from hltl_env.spec.kernel import RESET, ROW_ARRAYS, SKIP, STEP, advance_rows
from hltl_env.world.occupancy import resolve_into

_REWARD, _QUIET, _TERMINATED = (ROW_ARRAYS.index(n) for n in ("reward", "quiet", "terminated"))
# the monitor arrays ``finish_rows`` reads per slot (a few of ``ROW_ARRAYS``: each array an
# argument takes costs the call's dispatch, or a typed list's item, measurably)
OBSERVED = ("state", "status", "progress", "quiet", "success", "failed")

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


def observed_arrays(monitor: Any) -> tuple:
    """A ``BatchMonitor``'s arrays that ``finish_rows`` reads (``OBSERVED``), in order."""
    return tuple(getattr(monitor, name) for name in OBSERVED)


def unit_work(num_agents: int, map_nodes: int) -> tuple:
    """``unit_moves``' scratch, kept by the env: per robot 6 int64 and 3 bool rows, per map
    node 5 int64 rows (the tags of ``occ``, ``first``, ``goes``; ``head``, ``hold``), and the
    last tag generation used (its high half: ``unit_moves``)."""
    return (np.zeros((6, num_agents), np.int64), np.zeros((3, num_agents), np.bool_),
            np.zeros((5, map_nodes), np.int64), np.zeros(1, np.int64))


def detour_tables(move: np.ndarray, world: Any) -> tuple:
    """``detour_row``'s read-only tables, built once per ``MarketCore``: the move table with
    the neighbour steps after the option columns, the neighbours, the region mask, and
    ``goal[node, option]``, where the option's region steps from ``node`` stop."""
    n = move.shape[0]
    nbr = np.ascontiguousarray(world.neighbors, dtype=np.int64)
    step = np.where(nbr >= 0, nbr, np.arange(n)[:, None])
    moves = np.ascontiguousarray(np.concatenate([move, step], axis=1), dtype=np.int64)
    region = np.ascontiguousarray(world.region_mask, dtype=np.bool_)
    goal = np.repeat(np.arange(n)[:, None], move.shape[1], axis=1)
    for _ in range(n):  # follow the region steps to where they stop (inside, or unreachable)
        nxt = np.take_along_axis(move, goal, axis=0)
        if (nxt == goal).all():
            break
        goal = nxt
    out = (moves, nbr, region, np.ascontiguousarray(goal, dtype=np.int64))
    for a in out:
        a.setflags(write=False)
    return out


def detour_work(core: Any, rows: int) -> tuple | None:
    """``detour_row``'s inputs for ``rows`` rows of ``core`` (a ``MarketCore``): its
    ``detour_tables`` and fresh scratch; None unless option actions on a map with capacity."""
    if core.detour_tables is None:
        return None
    n = core.move.shape[0]
    return ((np.zeros((rows, core.num_agents), np.int64),) + core.detour_tables
            + (np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n, np.int64),
               np.zeros(1, np.int64)))


@njit(cache=True, nogil=True)
def unit_moves(rows, m, positions, via, move, mask, invalid, capacity, blocked,
               work):  # pragma: no cover - compiled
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
    lead) hold ``g << 32 | robot``, valid where the high half is ``g``, new for every row
    and every call: no array is cleared between rows, nor between calls (``work``, from
    ``unit_work``, keeps the last ``g``; the tags restart from cleared arrays before ``g``
    would overflow its half). Allocated per call, the scratch cost a pool slot's sub-step
    more than its rows.
    """
    A = positions.shape[1]
    ints, flags, nodes, gen = work
    want, cur, nxt, deps, link, stack = ints[0], ints[1], ints[2], ints[3], ints[4], ints[5]
    bl, lead, dep = flags[0], flags[1], flags[2]
    occ, first, goes, head, hold = nodes[0], nodes[1], nodes[2], nodes[3], nodes[4]
    if gen[0] + m >= _LOW:  # (not in any test's reach: 2**32 rows)
        occ[:] = 0
        first[:] = 0
        gen[0] = 0
    g0 = gen[0]
    gen[0] = g0 + m
    for r in range(m):
        i = rows[r]
        g = np.int64(g0 + r + 1)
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
def _move_scratch(A, M):  # pragma: no cover - compiled
    """Scratch of the general move rule (``_clash``, ``_settle``): per robot ``want``,
    ``current``, ``link``, ``stack``, ``bl``; per map node ``head``, ``hold`` and ``owner``
    (-1 everywhere, as ``_clash`` leaves it)."""
    return (np.empty(A, np.int64), np.empty(A, np.int64), np.empty(A, np.int64),
            np.empty(A, np.int64), np.empty(A, np.bool_), np.empty(M, np.int64),
            np.empty(M, np.int64), np.full(M, -1, np.int64))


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
              invalid, capacity, blocked, unit_scratch):  # pragma: no cover - compiled
    """The first half of a step: returns -1, or the flat index of the first action outside
    ``Discrete(n)`` (then nothing has changed).

    A sub-env that ended at the last step (``done``) resets (next-step auto-reset): its next
    start is drawn, ``t`` restarts and ``what`` says ``RESET``; the others move (resolved by
    ``world.occupancy.resolve_moves`` under ``capacity``, None when unlimited; ``blocked``),
    count the step and ``what`` says ``STEP`` (``hltl_env.spec.kernel.advance_rows`` reads
    the letters next). ``unit_scratch``: ``unit_moves``' (``unit_work``).
    """
    N, A = actions.shape
    bad = _first_bad_action(actions, mask.shape[1])
    if bad >= 0:
        return bad
    want, current, link, stack, bl, head, hold, owner = _move_scratch(A, move.shape[0])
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
        unit_moves(live, m, positions, actions, move, mask, invalid, capacity, blocked,
                   unit_scratch)
    return -1


@njit(cache=True, nogil=True)
def detour_row(pos, option, via, move, nbr, region_mask, goal, tag, first, queue,
               gen):  # pragma: no cover - compiled
    """The option moves of one row with node capacity, around robots in the way: ``via[a]``
    is ``option[a]`` (its step toward the region, column of ``move``) unless a robot holds
    the region node that path ends in (``goal[node, option]``), or the node the step enters
    holds a robot that stays there, or swaps with it and comes earlier in the team (only one
    of two robots head to head steps aside: both did, to the same side, for ever; a robot
    that moves on is followed);
    then it is ``move.shape[1] + k``, neighbour k (``nbr``, -1 padded) on a shortest path
    over the nodes no other robot holds to the nearest node of the region with room
    (breadth-first, neighbours in order; none: the step stays as it was, and is blocked).
    ``tag``/``first``/``queue`` (map nodes,) are scratch, ``gen`` (1,) its generation:
    nothing is cleared between calls. The vector env and the single env call this, so both
    move alike."""
    A, D, base = pos.shape[0], nbr.shape[1], move.shape[1]
    for a in range(A):
        via[a] = option[a]
    for a in range(A):
        g = option[a]
        p = pos[a]
        w = move[p, g]
        if g == 0 or w == p:
            continue
        end = goal[p, g]
        b, held = -1, False
        for c in range(A):
            if c != a:
                if pos[c] == w:
                    b = c
                held |= pos[c] == end
        if not held:
            if b < 0:
                continue
            wb = move[pos[b], option[b]]
            if wb != pos[b] and (wb != p or a < b):
                continue  # it moves on: follow it (of two that swap, the later one yields)
        gen[0] += 1
        t = gen[0]
        for c in range(A):
            tag[pos[c]] = t  # the robots' nodes (and the start) are never entered
        head, tail, found = 0, 0, -1
        for k in range(D):
            q = nbr[p, k]
            if q >= 0 and tag[q] != t:
                tag[q], first[q] = t, k
                queue[tail] = q
                tail += 1
        while head < tail:
            u = queue[head]
            head += 1
            if region_mask[g - 1, u]:
                found = u
                break
            for k in range(D):
                q = nbr[u, k]
                if q >= 0 and tag[q] != t:
                    tag[q], first[q] = t, first[u]
                    queue[tail] = q
                    tail += 1
        if found >= 0:
            via[a] = base + first[found]


@njit(cache=True, nogil=True)
def option_rows(actions, done, positions, keys, episodes, t, move, mask, arrived, starts,
                option, choosing, what, invalid, ignored, duration, ret, scratch, max_steps,
                gamma, monitor, mode, mon_gamma, capacity, blocked, unit_scratch, detour, count,
                owners, whats, lpos, rowss, tabless, caches, works):  # pragma: no cover
    """``move_rows`` and the monitor for option steps (``core.Episode._step_options``, row by
    row): returns -1 or the flat index of the first action outside ``Discrete(n)``.

    The monitors are *slots* (``envs.pool``), each a ``BatchMonitor`` over some rows: slot s
    runs global row ``owners[s][j]`` in its row j (-1: none), with ``count[s]`` rows;
    ``whats[s]`` and ``lpos[s]`` are its local ``what`` and positions, ``rowss[s]``,
    ``tabless[s]``, ``caches[s]`` and ``works[s]`` its monitor's ``rows``, ``tables``,
    ``start_cache`` and ``work`` (typed lists for the pool; for one fixed spec 1-tuples, row j
    = row j, its ``what`` the sub-step's and ``lpos`` the positions themselves: the same
    loop). Rows are independent, so the slots run one after another, each slot's rows their
    primitive steps to the end, one ``advance_rows`` per step.

    ``option``, ``choosing`` (N, A) carry the running options; ``duration`` and ``ret`` (N,)
    get each row's primitive steps and discounted reward; ``scratch`` is ``(what of the
    sub-step (N,) int8, discount (N,) float64, live rows (N,) int64, their global rows (N,)
    int64)``; ``monitor`` the (N,) reward (unused: the option's discounted sum goes to
    ``ret``), terminated and quiet of each row's last primitive step (``quiet``: it changed no
    node's state or status), for ``finish_rows``; ``mode``, ``mon_gamma`` the monitors'
    reward mode and discount. Moves are resolved as in ``move_rows`` under ``capacity`` (None:
    unlimited; ``unit_scratch``: ``unit_work``), each row's wanted steps first routed around
    the robots in the way (``detour_row``; ``detour`` is ``(via (N, A), move with the
    neighbour columns after the option ones, neighbours, region mask, goal, tag, first,
    queue, gen)``, None without capacity); a blocked robot's option ends (it chooses again).
    """
    sub, disc, live, glive = scratch
    _, mon_terminated, quiet = monitor
    N, A = actions.shape
    bad = _first_bad_action(actions, mask.shape[1])
    if bad >= 0:
        return bad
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
        for a in range(A):
            act = actions[i, a]
            invalid[i, a] = ignored[i, a] = False
            if not choosing[i, a]:
                ignored[i, a] = act != 0
            elif mask[positions[i, a], act]:
                option[i, a] = act
            else:
                option[i, a], invalid[i, a] = 0, True
    want, current, link, stack, bl, head, hold, owner = _move_scratch(A, move.shape[0])
    unit = _unit_capacity(capacity)
    # the moves: the options' own steps, or with detours the steps detour_row picks
    via, moves = (option, move) if detour is None else (detour[0], detour[1])
    for s in range(count.shape[0]):
        if count[s] == 0:
            continue
        own, lwhat, lp = owners[s], whats[s], lpos[s]
        rows, tables, cache, work = rowss[s], tabless[s], caches[s], works[s]
        r_reward, r_quiet, r_term = rows[_REWARD], rows[_QUIET], rows[_TERMINATED]
        # the fixed spec's slot: its positions are the env's (nothing to gather)
        gather = lp.ctypes.data != positions.ctypes.data
        m, resets = 0, False  # the rows still inside their option step: live[:m]
        for j in range(own.shape[0]):
            i = own[j]
            if i < 0:
                lwhat[j] = SKIP
                continue
            op = sub[i]
            lwhat[j] = op
            if op == RESET:
                resets = True
                for a in range(A if gather else 0):
                    lp[j, a] = positions[i, a]
            elif op != SKIP:
                live[m] = j
                m += 1
        first = True
        while m or (first and resets):
            for jj in range(m):
                i = own[live[jj]]
                glive[jj] = i
                t[i] += 1
                duration[i] += 1
            if detour is not None:
                for jj in range(m):
                    i = glive[jj]
                    detour_row(positions[i], option[i], via[i], move, detour[2], detour[3],
                               detour[4], detour[5], detour[6], detour[7], detour[8])
            if unit and m:
                unit_moves(glive, m, positions, via, moves, mask, None, capacity, blocked,
                           unit_scratch)
            for jj in range(m):
                i = glive[jj]
                if capacity is None:
                    for a in range(A):
                        positions[i, a] = move[positions[i, a], option[i, a]]
                        blocked[i, a] = False
                elif not unit:
                    for a in range(A):
                        want[a] = moves[positions[i, a], via[i, a]]
                    # (as in move_rows, written out: an inlined helper made the row 3x
                    # slower, measured)
                    if _clash(positions, i, want, owner):
                        _settle(positions, i, capacity, blocked, want, current, bl, head, hold,
                                link, stack)
                    else:
                        for a in range(A):
                            positions[i, a], blocked[i, a] = want[a], False
                j = live[jj]
                for a in range(A if gather else 0):
                    lp[j, a] = positions[i, a]
            advance_rows(lwhat, lp, mode, mon_gamma, rows, tables, cache, work)
            if first:  # the resets are read: they skip from now on
                for j in range(own.shape[0]):
                    if lwhat[j] == RESET:
                        lwhat[j] = SKIP
                        i = own[j]
                        quiet[i], mon_terminated[i] = r_quiet[j], r_term[j]
                first = False
            left = 0
            for jj in range(m):
                j = live[jj]
                i = glive[jj]
                ret[i] += disc[i] * r_reward[j]
                disc[i] *= gamma
                quiet[i], mon_terminated[i] = r_quiet[j], r_term[j]
                if not r_quiet[j] or r_term[j] or t[i] >= max_steps:
                    for a in range(A):
                        choosing[i, a] = True
                    lwhat[j] = SKIP
                    continue
                over = False
                for a in range(A):
                    choosing[i, a] = arrived[positions[i, a], option[i, a]] != 0 or blocked[i, a]
                    over |= choosing[i, a]
                if over:
                    lwhat[j] = SKIP
                else:
                    live[left] = j
                    left += 1
            m = left
    return -1


@njit(cache=True, nogil=True)
def finish_rows(what, max_steps, positions, t, xy, mask, monitor, action_mask, reward,
                terminated, truncated, done, choosing, count, owners, observed, graphs,
                success, failed, flat, graph, robot_in):  # pragma: no cover
    """The second half of a step: rewards, episode ends, action masks and observations.

    ``monitor`` holds the (N,) reward (in option mode the option steps' rewards instead),
    terminated and quiet of every row; ``t`` the env's step counts (the monitor stops counting
    at termination; the env does not). Without ``what`` (None) it only observes (after
    ``reset``). A reset sub-env gets reward 0 and no episode end. ``choosing`` (None but in
    option mode) marks the robots that may choose: the others' masks allow only 0.

    The per-node blocks come from the slots' monitors (``option_rows`` says how ``count`` and
    ``owners`` describe them; ``observed[s]``: slot s's ``observed_arrays``; ``graphs[s]`` its
    ``envs.graph`` tables, for ``graph``), slot by slot, with each row's ``success`` and
    ``failed``. ``flat`` is the flat
    observation buffer (or None), layout of ``MarketCore``: every agent's (x, y), then
    ``(active, done, failed, progress)`` per spec node (padding 0), then steps / max_steps
    (capped at 1); ``graph`` (or None) is ``(nodes, node_mask, parent, robots)``, written as
    ``envs.graph`` documents, with ``robot_in`` the inputs of ``write_robots``.

    The observations are the env's own buffers, kept from step to step: the monitor writes a
    row's statuses and progress only at a reset or when a node changes (the row is not
    ``quiet``; in option mode the row's last sub-step is its only loud one), so only those
    rows rewrite their node block, the bulk of the row (a reset row clears its padding).

    With at most 8 actions the masks are written 8 bytes at a time (``action_mask`` is one
    C-contiguous stream of every robot's mask row, in order; a byte at a time cost most of
    the pass): ``words`` packs each map node's mask row into a little-endian word.
    """
    mon_reward, mon_terminated, quiet = monitor
    N, A = positions.shape
    n = mask.shape[1]
    inv_max_steps = 1.0 / max_steps
    packed = n <= 8 and _LITTLE_ENDIAN
    words = np.zeros(mask.shape[0] if packed else 0, np.uint64)
    for p in range(words.shape[0]):
        for j in range(n):
            words[p] |= np.uint64(np.uint8(mask[p, j])) << np.uint64(8 * j)
    stream_bytes = action_mask.reshape(-1)
    size = stream_bytes.shape[0] - stream_bytes.shape[0] % 8 if packed else 0
    stream = stream_bytes[:size].view(np.uint64)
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
            if flat is not None:
                flat[i, 2 * a] = xy[p, 0]
                flat[i, 2 * a + 1] = xy[p, 1]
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
        if flat is not None:
            flat[i, flat.shape[1] - 1] = min(t[i] * inv_max_steps, 1.0)
    for b in range(fill if packed else 0):  # the bytes after the last whole word
        stream_bytes[8 * done_words + b] = np.int8((acc >> np.uint64(8 * b)) & np.uint64(0xFF))
    if graph is not None:
        nodes, node_mask, parent, robots = graph
        write_robots(robots, positions, t, inv_max_steps, *robot_in)
    base = 2 * A
    for s in range(count.shape[0]):
        if count[s] == 0:
            continue
        owner = owners[s]
        state, status, progress, r_quiet, r_success, r_failed = observed[s]
        K = status.shape[1]
        for j in range(owner.shape[0]):
            i = owner[j]
            if i < 0:
                continue
            success[i], failed[i] = r_success[j], r_failed[j]
            fresh = what is None or what[i] == RESET
            if not fresh and r_quiet[j]:
                continue
            if flat is not None:
                for k in range(K):  # (no branches: statuses are random to the branch predictor)
                    st = status[j, k]
                    flat[i, base + 4 * k] = np.float32(st == 0)
                    flat[i, base + 4 * k + 1] = np.float32(st == 1)
                    flat[i, base + 4 * k + 2] = np.float32(st == 2)
                    flat[i, base + 4 * k + 3] = progress[j, k]
                if fresh:
                    for c in range(base + 4 * K, flat.shape[1] - 1):
                        flat[i, c] = 0.0
            if graph is not None:
                _write_nodes(graphs[s], fresh, i, j, state, status, progress, nodes, node_mask,
                             parent, robots)


@njit(cache=True, nogil=True)
def write_robots(robots, positions, t, inv_max_steps, table, option, blocked, toward,
                  capacity):  # pragma: no cover - compiled
    """Every row's graph robot features but ``named`` (the single env's
    ``envs.graph.robot_rows`` calls this on a batch of one): ``table`` the static columns per map node, ``option`` (N, A) or None,
    ``blocked`` (N, A), ``toward`` (map nodes, G), ``capacity`` per map node (0: unlimited;
    empty: none anywhere)."""
    N, A = positions.shape
    W, G = table.shape[1], toward.shape[1]
    limited = capacity.shape[0] > 0
    at = W if option is None else W + G + 1
    for i in range(N):
        clock = min(t[i] * inv_max_steps, 1.0)
        for a in range(A):
            p = positions[i, a]
            for c in range(W):
                robots[i, a, c] = table[p, c]
            if option is not None:
                for c in range(W, at):
                    robots[i, a, c] = 0.0
                robots[i, a, W + option[i, a]] = 1.0
            robots[i, a, at] = np.float32(blocked[i, a])
            robots[i, a, at + 1] = clock
            for g in range(G):
                nxt = toward[p, g]
                full = False
                if limited and nxt != p and capacity[nxt] > 0:
                    load = 0
                    for b in range(A):
                        if b != a and positions[i, b] == nxt:
                            load += 1
                    full = load >= capacity[nxt]
                robots[i, a, at + 2 + g] = np.float32(full)


@njit(cache=True, nogil=True)
def _write_nodes(g, fresh, i, j, state, status, progress, nodes, node_mask, parent,
                 robots):  # pragma: no cover - compiled
    """Row i's graph node features from its slot's monitor row j (``graph.write_dynamic``)."""
    static, row_of, parent_node, bit_in_parent, relevant, aoff, adv, voff, is_leaf, named = g
    Kmax, F = nodes.shape[1], nodes.shape[2]
    K = row_of.shape[0]
    R = robots.shape[1]
    G = (F - 18 - R) // (R + 1)
    if fresh:
        for r in range(Kmax):
            for c in range(F):
                nodes[i, r, c] = static[r, c]
            node_mask[i, r] = 1 if r < K else 0
            parent[i, r] = -1
        for k in range(K):
            if parent_node[k] >= 0:
                parent[i, row_of[k]] = row_of[parent_node[k]]
        for a in range(R):
            robots[i, a, robots.shape[2] - 1] = named[a]
    a0 = 18 + R + G
    for k in range(K):
        r = row_of[k]
        st = status[j, k]
        for c in range(12, 16):
            nodes[i, r, c] = 0.0
        nodes[i, r, 12 + (st + 1) % 4] = 1.0
        nodes[i, r, 16] = np.float32(1.0) - progress[j, k]
        p = parent_node[k]
        rel = 1.0
        if p >= 0:
            rel = 1.0 if (relevant[aoff[p] + state[j, p]] & bit_in_parent[k]) != 0 else 0.0
        nodes[i, r, 17] = rel
        if st == 0 and is_leaf[k]:
            v = voff[k] + state[j, k]
            for c in range(R * G):
                nodes[i, r, a0 + c] = adv[v, c]
        else:
            for c in range(R * G):
                nodes[i, r, a0 + c] = 0.0
