"""The compiled inner loop of ``BatchMonitor``: one letter for many episodes, row by row.

``advance_rows`` is ``advance_nodes`` plus ``Monitor._advance`` (docs/semantics.md, rules 1-7)
on the rows of numpy arrays, compiled with numba, with the same float operations in the same
order, so that rewards and progress equal the plain-Python monitor's bit for bit. Under
activation semantics (the ``activity`` table) a letter is read bottom-up and then activity is
recomputed top-down (rule 6) over the parents whose state or status changed at this letter (the
others' children keep their activity); a node activated now is marked ``moved``, so it reads the
next letter whatever its atoms do, and a reset subtree leaves ``pending``.

It reads only the nodes that can move, all skips exact (the same letter on the same state
changes nothing again):

- a row whose atoms are those of its last letter, after a letter that changed nothing (its
  automata stay; only its travelling leaves are read);
- a node that neither moved, nor read a child's event, nor became active at the last letter,
  none of whose own atoms flipped since, and none of whose children froze now (an inactive node
  is never read). Per row, bitmasks over the walk order
  (``pending``, ``moved``) and per atom the nodes that read it (``readers``) find the others
  without visiting every node;
- a reset from a letter 0 met before copies the row that reset produced (``START_CACHE``).

The shaped rewards (``Monitor``'s remaining fractions) are summed as ``Monitor`` sums them: the
nodes that do not travel in node order (``base``), then the travelling leaves in walk order.
Both change only with the automata, so after a reset or a letter that changed them the row
gets ``base`` and its *legs*: per travelling leaf and agent, where in ``rho`` its fraction
lies; a quiet row then pays one table read per leg and one addition per leaf (the fractions
are tabulated, with no division), a cost that grows with the travelling leaves alone. A leg is
one packed word (``LEG_SHIFT``), and the sums are made after the rows' letters, two rows at
a time: a sum is a chain of additions, each waiting for the last, so two independent chains
run in the time of one (the same additions in the same order: the same bits).

A letter (the atoms true at the agents' positions) is V int64 words, V = ceil(atoms / 64),
each ORed in a register over the agents, so a spec of at most 64 atoms costs what it did when
a letter was one int64 (and the second word of a 78-atom spec no longer waits on memory).
A node reads its own letter (its local bits) from ``letters``, only from the agents that set
them.

The whole row is one loop body on purpose: numba calls (even ``inline="always"``) that take the
arrays cost several times the work of a quiet row.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros

PROGRESS, POTENTIAL, SPARSE = 0, 1, 2
PENDING, DONE, FAILED, INACTIVE = 0, 1, 2, 3  # as hltl_env.spec.monitor
SKIP, STEP, RESET = 0, 1, 2  # what advance_rows does with a row
# a leg packs its block of ``rho`` (M values from ``block * M``; from bit LEG_SHIFT), its agent
# (bits 1 to LEG_SHIFT - 1) and whether it is its leaf's last (bit 0): one load a leg instead of
# three, in int32 while the blocks number under 2**10 (``LEG_INT32_BLOCKS``), else int64
LEG_SHIFT = 21
LEG_AGENT = (1 << (LEG_SHIFT - 1)) - 1  # so at most 2**20 agents
LEG_INT32_BLOCKS = 1 << (31 - LEG_SHIFT)

# per-episode arrays, in the order of the ``rows`` tuple: (N, K) per node, (N, W) bitmasks over
# the K nodes in walk order (W = ceil(K / 64) words), then (N,) per row, except ``atoms``: the
# last letter, (N, V) words (V = ceil(atoms / 64); a letter of any width)
ROW_ARRAYS = ("state", "status", "frozen", "distance", "reset_distance", "progress", "event",
              "pending", "moved", "leg",
              "remaining", "base", "start_remaining", "phi", "reward", "atoms", "quiet",
              "terminated", "success", "failed", "t", "legs")
# ``leg`` (N, P), P the (travelling leaf, agent) pairs a row can have: the row's travelling
# leaves in walk order, one entry per agent (see ``advance_rows``), ``legs`` (N,) of them used
# the rows after a reset, by letter 0: its atoms ((C, V) words), how many are used, then the
# arrays a reset sets
START_CACHE = ("keys", "count", "state", "status", "frozen", "distance", "progress", "event",
               "pending", "moved", "quiet")
# compiled-spec arrays, in the order of the ``tables`` tuple; ``agent_bits`` is (A, map nodes, V):
# the words of the atoms an agent makes true standing on a map node
TABLES = ("agent_bits", "readers", "walk_position", "letters", "order", "child_ptr",
          "child_idx", "child_bit", "parent", "bit_in_parent", "table", "toff", "width",
          "accepting", "aoff", "distance", "doff", "num_states", "initial_distance", "root",
          "activity", "rho", "foff", "norm_ptr", "norms", "agent_ptr", "agent")
# node ``k``'s agents (those whose positions set its atoms) are ``agent[e]`` for ``e`` from
# ``agent_ptr[k]`` to ``agent_ptr[k + 1]``; pair ``e``'s share of the node's letter on map node
# ``n`` is ``letters[e * M + n]`` (M map nodes). ``rho`` holds a travelling leaf's remaining
# fraction ``min(1, (d - 1 + f) / norm)`` (``hltl_env.spec.travel``'s f of one agent, the
# others' f taken as 0) per (norm, DFA state, agent), in blocks of M from block ``foff[k]``
# (-1: no table), the norms the leaf can have listed from ``norm_ptr[k]`` in ``norms``; a leaf
# that no agent moves has one block (of agent 0). Rounding is monotone, so the maximum over
# the agents of these is the fraction of the maximum f, bit for bit: a step reads one value
# per agent and adds, with no division, from tables small enough to stay in cache.
# ``activity`` packs the activation tables into one int64 array (each array argument costs the
# compiled call's dispatch about 0.2 us): a header of ACTIVITY_FIELDS, then the parts. ``on`` is
# 1 under activation semantics; the others are offsets into ``activity`` of: per (node, DFA
# state) at ``aoff`` the relevant children's local bits; W words of walk positions of nodes
# with children; W words of walk positions pending after the activation before letter 0, and
# per node its status then; per node + 1 the start (an index into ``activity``) of the node
# and its descendants, the order in which a reset walks them
ACTIVITY_FIELDS = ("on", "relevant", "has_children", "start_pending", "start_status",
                   "subtree")
# ``advance_rows``' scratch, in the order of the ``work`` tuple (``work_arrays`` makes it): a
# row's letter (V,) int64; walk positions still to read and parents whose children's activity
# may change, (W,) int64 bitmasks; per node the status of the topmost done or failed node above
# it (K,) int8; the rows that get a reward from the sums (N,) int64 and their sums (N,) float64
WORK_ARRAYS = ("g", "todo", "parents", "settled", "tail", "sums")


def work_arrays(num_rows: int, num_nodes: int, words: int, letter_words: int
                ) -> tuple[np.ndarray, ...]:
    """The ``work`` tuple of ``advance_rows`` for ``num_rows`` rows (see ``WORK_ARRAYS``)."""
    return (np.zeros(letter_words, np.int64), np.zeros(words, np.int64),
            np.zeros(words, np.int64), np.zeros(num_nodes, np.int8),
            np.zeros(num_rows, np.int64), np.zeros(num_rows))


@njit(cache=True, nogil=True)
def advance_rows(what: Any, positions: Any, mode: Any, gamma: Any, rows: Any, tables: Any,
                 starts: Any, work: Any) -> Any:  # pragma: no cover  # numba's types
    """Per row ``i``: ``what[i]`` is ``SKIP``, ``STEP`` (read the letter of ``positions[i]``; a
    terminated row only clears its events and gets 0) or ``RESET`` (fresh automata, then letter 0
    at ``positions[i]``). Sets ``reward``, ``event`` and the rest of the row in place.

    ``starts`` (see ``START_CACHE``) keeps the rows that resets from the first few letters 0
    produced; a reset from one of those letters copies its row. ``work`` is the caller's
    scratch (see ``WORK_ARRAYS``; every entry is written before it is read): allocated per
    call it was the call's fixed cost, ~1 us, paid per pool slot and primitive step.
    """
    (state, status, frozen, distance, reset_distance, progress, event, pending, moved, leg,
     remaining, base, start_remaining, phi, reward, atoms, quiet, terminated, success, failed,
     t, legs) = rows
    (agent_bits, readers, walk_position, letters, order, child_ptr, child_idx, child_bit,
     parent, bit_in_parent, table, toff, width, accepting, aoff, dist_table, doff, num_states,
     initial_distance, root, activity, rho, foff, norm_ptr, norms, agent_ptr, agent) = tables
    activation = activity[0] != 0
    relevant, has_children, start_pending = activity[1], activity[2], activity[3]
    start_status, subtree = activity[4], activity[5]
    (keys, count, c_state, c_status, c_frozen, c_distance, c_progress, c_event, c_pending,
     c_moved, c_quiet) = starts
    N, A = positions.shape
    K, W, V = order.shape[0], pending.shape[1], atoms.shape[1]
    M = agent_bits.shape[1]  # map nodes
    shaped = mode != SPARSE
    g, todo, parents, settled, tail, sums = work
    nt = 0
    for i in range(N):
        op = what[i]
        if op == SKIP:
            continue
        first = op == RESET
        # read the letter through the automata (not for a cached reset, nor for a quiet row
        # that sees its last letter again)
        walk = True
        changed = False
        if first:
            for v in range(V):
                g[v] = 0
            for a in range(A):
                for v in range(V):
                    g[v] |= agent_bits[a, positions[i, a], v]
            hit = -1
            for c in range(count[0]):
                same = True
                for v in range(V):
                    if keys[c, v] != g[v]:
                        same = False
                        break
                if same:
                    hit = c
                    break
            if hit >= 0:
                for k in range(K):
                    state[i, k] = c_state[hit, k]
                    status[i, k] = c_status[hit, k]
                    frozen[i, k] = c_frozen[hit, k]
                    distance[i, k] = reset_distance[i, k] = c_distance[hit, k]
                    progress[i, k] = c_progress[hit, k]
                    event[i, k] = c_event[hit, k]
                for w in range(W):
                    pending[i, w], moved[i, w] = c_pending[hit, w], c_moved[hit, w]
                end = status[i, root]
                terminated[i], success[i], failed[i] = end != 0, end == 1, end == 2
                quiet[i] = c_quiet[hit]
                for v in range(V):
                    atoms[i, v] = g[v]
                t[i] = 0
                walk = False
        if walk:
            if first or terminated[i] or not quiet[i]:  # (a quiet row had no events to clear)
                for k in range(K):
                    event[i, k] = 0
            if first:
                # the statuses after the activation that precedes letter 0 (rule 2): all states
                # 0, so they are the spec's (``start_status``); every node at its initial
                # distance
                for k in range(K):
                    state[i, k] = 0
                    status[i, k] = activity[start_status + k]
                    frozen[i, k] = 0
                    distance[i, k] = reset_distance[i, k] = initial_distance[k]
                for w in range(W):
                    pending[i, w] = activity[start_pending + w]
                quiet[i] = terminated[i] = success[i] = failed[i] = False
                t[i] = 0
            elif terminated[i]:
                reward[i] = 0.0
                continue
            else:
                t[i] += 1
                # word 0 in a register, as when a letter was one int64 (no cost under 64 atoms)
                g0 = 0
                for a in range(A):
                    g0 |= agent_bits[a, positions[i, a], 0]
                for v in range(1, V):  # (word by word: each an OR in a register)
                    gv = 0
                    for a in range(A):
                        gv |= agent_bits[a, positions[i, a], v]
                    g[v] = gv
                if quiet[i] and g0 == atoms[i, 0]:
                    same = True
                    for v in range(1, V):
                        if g[v] != atoms[i, v]:
                            same = False
                            break
                    if same:  # the automata stay: only the travelling leaves can pay
                        walk = False
                        if not shaped or legs[i] == 0:
                            # (the formulas below with nothing changed, bit for bit)
                            reward[i] = 0.0 + gamma * phi[i] - phi[i] if mode == POTENTIAL \
                                else 0.0
                            continue
                g[0] = g0
        if walk:
            # the nodes to read: every pending one at letter 0; later those that moved (or
            # became active) at the last letter or read an atom that flipped since (the others
            # would stay where they are), and the parents of nodes that freeze now (added as
            # the walk goes up)
            for w in range(W):
                todo[w] = pending[i, w] if first else moved[i, w]
            for v in range(V):
                flipped = g[v] ^ atoms[i, v]
                atoms[i, v] = g[v]
                while flipped:
                    b = 64 * v + trailing_zeros(flipped)
                    flipped &= flipped - 1
                    for w in range(W):
                        todo[w] |= readers[b, w]
            for w in range(W):
                word = todo[w] & pending[i, w]  # (kept in a register: this loop is the hot one)
                moved[i, w] = 0
                while word:
                    b = trailing_zeros(word)
                    word &= word - 1
                    k = order[64 * w + b]
                    letter = 0
                    touched = False  # a child froze at this letter: the reachable letters shrank
                    for e in range(child_ptr[k], child_ptr[k + 1]):
                        ev = event[i, child_idx[e]]  # children come first: their events now
                        if ev != 0:
                            touched = True
                            if ev == 1:
                                letter |= child_bit[e]
                    for e in range(agent_ptr[k], agent_ptr[k + 1]):
                        letter |= letters[e * M + positions[i, agent[e]]]
                    q0 = state[i, k]
                    q = table[toff[k] + q0 * width[k] + letter]
                    if q == q0 and not touched:
                        continue
                    # moved, or read a child's event (a bit that is gone at the next letter)
                    moved[i, w] |= np.int64(1) << b
                    changed = True
                    state[i, k] = q
                    if accepting[aoff[k] + q]:
                        d = 0.0
                        status[i, k] = event[i, k] = 1
                    else:
                        d = dist_table[doff[k] + frozen[i, k] * num_states[k] + q]
                        if np.isinf(d):
                            status[i, k] = event[i, k] = 2
                    if status[i, k] != 0:
                        pending[i, w] &= ~(np.int64(1) << b)
                        up = parent[k]
                        if up >= 0:
                            frozen[i, up] |= bit_in_parent[k]
                        if up >= 0 and status[i, up] == 0:  # it reads this event, now
                            pw = walk_position[up]
                            if pw >> 6 == w:
                                word |= np.int64(1) << (pw & 63)
                            else:
                                todo[pw >> 6] |= np.int64(1) << (pw & 63)
                    distance[i, k] = d
                    if first:
                        continue
                    rd = np.float64(reset_distance[i, k])
                    s = status[i, k]
                    progress[i, k] = 1.0 if s == 1 else (
                        0.0 if s == 2 or not np.isfinite(rd) or rd == 0.0
                        else min(max(1.0 - d / rd, 0.0), 1.0))
            # rule 6, top-down (walk positions downwards), from the parents that moved: an
            # inactive child relevant in its pending parent's state starts; a pending child no
            # longer relevant, or whose parent froze, is reset with its subtree
            # (``monitor._activate``)
            if activation and changed:
                for w in range(W):
                    parents[w] = moved[i, w] & activity[has_children + w]
                for w in range(W - 1, -1, -1):
                    while parents[w]:
                        b = 63 - leading_zeros(parents[w])
                        parents[w] &= ~(np.int64(1) << b)
                        k = order[64 * w + b]
                        s = status[i, k]
                        if s == INACTIVE:
                            continue
                        live = activity[relevant + aoff[k] + state[i, k]] if s == PENDING else 0
                        for e in range(child_ptr[k], child_ptr[k + 1]):
                            ch = child_idx[e]
                            sc = status[i, ch]
                            if sc == INACTIVE:
                                if live & child_bit[e]:
                                    status[i, ch] = PENDING
                                    pc = walk_position[ch]
                                    bit = np.int64(1) << (pc & 63)
                                    pending[i, pc >> 6] |= bit
                                    moved[i, pc >> 6] |= bit  # it reads from the next letter on
                                    parents[pc >> 6] |= bit & activity[has_children + (pc >> 6)]
                                    rd = np.float64(reset_distance[i, ch])
                                    d = initial_distance[ch]
                                    distance[i, ch] = d
                                    progress[i, ch] = (
                                        0.0 if not np.isfinite(rd) or rd == 0.0
                                        else min(max(1.0 - d / rd, 0.0), 1.0))
                            elif sc == PENDING and not live & child_bit[e]:
                                # ch, then its subtree
                                for j in range(activity[subtree + ch],
                                               activity[subtree + ch + 1]):
                                    x = activity[j]
                                    state[i, x], status[i, x], frozen[i, x] = 0, INACTIVE, 0
                                    px = walk_position[x]
                                    pending[i, px >> 6] &= ~(np.int64(1) << (px & 63))
                                    distance[i, x] = reset_distance[i, x]
                                    progress[i, x] = 0.0
            quiet[i] = not changed
            end = status[i, root]
            if end != 0:
                terminated[i] = True
                success[i] = end == 1
                failed[i] = end == 2
            if first:
                for k in range(K):
                    reset_distance[i, k] = distance[i, k]
                    progress[i, k] = 1.0 if status[i, k] == 1 else 0.0
        if shaped and (first or changed):
            # rho of the nodes that do not travel, in node order; the travelling leaves
            for j in range(K - 1, -1, -1):  # top-down: the topmost frozen node decides
                k = order[j]
                up = parent[k]
                above = settled[up] if up >= 0 else 0
                sk = status[i, k]
                settled[k] = above if above != 0 else (sk if sk == 1 or sk == 2 else 0)
            total = 0.0
            for k in range(K):
                sk = status[i, k]
                if settled[k] == 1:
                    total += 0.0
                elif settled[k] == 2 or sk == INACTIVE:
                    total += 1.0
                elif foff[k] < 0:
                    rd = np.float64(reset_distance[i, k])
                    x = np.float64(distance[i, k]) / (rd if 0.0 < rd < np.inf else 1.0)
                    total += x if x < 1.0 else 1.0
            base[i] = total
            # the legs: per travelling leaf in walk order, per agent the ``rho`` block of
            # its norm and state (a pending leaf's distance is its state's), the last
            # marked (``leg``: where in ``rho``, the agent, the last one: ``LEG_SHIFT``)
            n = 0
            for j in range(K):
                k = order[j]
                if settled[k] != 0 or status[i, k] != PENDING or foff[k] < 0:
                    continue
                rd = np.float64(reset_distance[i, k])
                norm = rd if 0.0 < rd < np.inf else 1.0
                r = norm_ptr[k]
                while norms[r] != norm:  # (every norm a reset can give is listed)
                    r += 1
                e0, e1 = agent_ptr[k], agent_ptr[k + 1]
                span = e1 - e0 if e1 > e0 else 1
                block = foff[k] + ((r - norm_ptr[k]) * num_states[k] + state[i, k]) * span
                for e in range(span):
                    who = agent[e0 + e] if e1 > e0 else 0
                    leg[i, n] = ((block + e) << LEG_SHIFT) | (who << 1) | (e == span - 1)
                    n += 1
            legs[i] = n
        tail[nt] = i  # its sum of remaining fractions and its reward: below
        nt += 1
        if first:
            c = count[0]
            if walk and c < keys.shape[0]:  # remember this letter 0's row
                count[0] = c + 1
                for v in range(V):
                    keys[c, v] = atoms[i, v]
                for k in range(K):
                    c_state[c, k], c_status[c, k] = state[i, k], status[i, k]
                    c_frozen[c, k], c_distance[c, k] = frozen[i, k], distance[i, k]
                    c_progress[c, k], c_event[c, k] = progress[i, k], event[i, k]
                for w in range(W):
                    c_pending[c, w], c_moved[c, w] = pending[i, w], moved[i, w]
                c_quiet[c] = quiet[i]
    # the sums of the remaining fractions (``monitor.remaining``): ``base``, then per
    # travelling leaf the largest of its legs, in walk order; two rows at once, as each sum is
    # a chain of additions that waits for the last (the same additions, so the same bits)
    if shaped:
        r = 0
        while r < nt:
            i0 = tail[r]
            i1 = tail[r + 1] if r + 1 < nt else i0
            n0, n1 = legs[i0], legs[i1] if r + 1 < nt else 0
            s0, s1 = base[i0], base[i1]
            x0 = x1 = 0.0
            for j in range(min(n0, n1)):
                l0, l1 = leg[i0, j], leg[i1, j]
                v0 = rho[(l0 >> LEG_SHIFT) * M + positions[i0, (l0 >> 1) & LEG_AGENT]]
                v1 = rho[(l1 >> LEG_SHIFT) * M + positions[i1, (l1 >> 1) & LEG_AGENT]]
                x0 = v0 if v0 > x0 else x0
                x1 = v1 if v1 > x1 else x1
                if l0 & 1:
                    s0 += x0
                    x0 = 0.0
                if l1 & 1:
                    s1 += x1
                    x1 = 0.0
            for j in range(min(n0, n1), n0):
                l0 = leg[i0, j]
                v0 = rho[(l0 >> LEG_SHIFT) * M + positions[i0, (l0 >> 1) & LEG_AGENT]]
                x0 = v0 if v0 > x0 else x0
                if l0 & 1:
                    s0 += x0
                    x0 = 0.0
            for j in range(min(n0, n1), n1):
                l1 = leg[i1, j]
                v1 = rho[(l1 >> LEG_SHIFT) * M + positions[i1, (l1 >> 1) & LEG_AGENT]]
                x1 = v1 if v1 > x1 else x1
                if l1 & 1:
                    s1 += x1
                    x1 = 0.0
            sums[r] = s0
            if r + 1 < nt:
                sums[r + 1] = s1
            r += 2
    for r in range(nt):
        i = tail[r]
        s_now = sums[r] if shaped else 0.0
        end = status[i, root]
        if what[i] == RESET:
            reward[i] = 0.0
            remaining[i] = start_remaining[i] = s_now
            phi[i] = 0.0
            continue
        if mode == PROGRESS:
            terminal = 1.0 if end == 1 else (-1.0 if end == 2 else 0.0)
            reward[i] = (remaining[i] - s_now) + terminal
        elif mode == SPARSE:
            reward[i] = 1.0 if end == 1 else (-1.0 if end == 2 else 0.0)
        else:
            terminal = 1.0 if end == 1 else 0.0  # failing pays 0 (``Monitor``)
            after = 0.0 if end != 0 else (start_remaining[i] - s_now) / K
            after = after if after > 0.0 else 0.0
            reward[i] = terminal + gamma * after - phi[i]
            phi[i] = after
        remaining[i] = s_now
