"""The vector env's bounded pool of compiled specs, for envs that draw a new spec per episode.

One ``BatchMonitor`` per pool slot, over only the rows that run its spec: each sub-env (a
*row*) holds one local row of its slot's monitor from its reset to its next. A step gathers
every slot's rows (their ``what`` and positions) into the slot's local arrays, runs
``spec.kernel.advance_rows`` on them, and scatters reward, termination and quiet back, all in
one compiled call over the slots (``numba.typed.List`` of the slots' arrays); a slot costs
about 2 us of fixed overhead per call plus its rows. Moves, starts and masks are the team's,
the same for every spec, so ``envs.kernel.move_rows`` serves unchanged; option mode runs
``pool_option_rows``, ``envs.kernel.option_rows`` with the pool's monitor call.

Slots start with room for about twice their share of rows and double (their rows copied) when
full. Refresh: after every ``refresh`` resets the oldest slot is retired (no new rows draw it;
it is dropped when its last row resets) and a fresh sample from the source takes a slot;
at most ``size`` slots take new rows and at most ``size // 4 + 1`` retired ones drain, so
memory stays bounded.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numba.typed import List

from hltl_env.envs.kernel import _clash, _settle, sample_start
from hltl_env.spec import BatchMonitor
from hltl_env.spec.kernel import RESET, ROW_ARRAYS, SKIP, advance_rows
from hltl_env.spec.source import SpecList

_STATE, _STATUS, _PROGRESS = (ROW_ARRAYS.index(n) for n in ("state", "status", "progress"))
_REWARD, _QUIET, _TERMINATED = (ROW_ARRAYS.index(n) for n in ("reward", "quiet", "terminated"))
_SUCCESS, _FAILED = ROW_ARRAYS.index("success"), ROW_ARRAYS.index("failed")


class Slot:
    """One compiled spec of the pool and the rows running it."""

    def __init__(self, core: Any, capacity: int, reward: str, gamma: float):
        self.core, self.name = core, core.spec.name
        self.capacity = capacity
        self.monitor = BatchMonitor(core.spec, core.world, capacity, reward=reward, gamma=gamma,
                                    compiled=core.compiled)
        A = core.num_agents
        self.owner = np.full(capacity, -1, dtype=np.int64)
        self.what = np.zeros(capacity, dtype=np.int8)
        self.positions = np.zeros((capacity, A), dtype=np.int64)
        self.free = list(range(capacity - 1, -1, -1))
        self.rows = 0
        self.retired = False

    def grow(self) -> None:
        """Twice the room: a new monitor with this one's rows copied in."""
        C = self.capacity
        old = self.monitor
        new = BatchMonitor(old.spec, self.core.world, 2 * C, reward=old.reward_mode,
                           gamma=old.gamma, compiled=old.compiled)
        for a, b in zip(old.rows, new.rows, strict=True):
            b[:C] = a
        for a, b in zip(old.start_cache, new.start_cache, strict=True):
            b[...] = a
        self.monitor = new
        self.owner = np.concatenate([self.owner, np.full(C, -1, dtype=np.int64)])
        self.what = np.zeros(2 * C, dtype=np.int8)
        self.positions = np.concatenate([self.positions, np.zeros_like(self.positions)])
        self.free.extend(range(2 * C - 1, C - 1, -1))
        self.capacity = 2 * C


class SpecPool:
    """The slots, which row runs which, and the typed lists the compiled passes read.

    ``slot_of[i]`` / ``local_of[i]``: row i's slot and its row in that slot's monitor;
    ``names[s]``: the spec name of slot s (``info["spec"]`` holds slot indices).
    """

    def __init__(self, core: Any, num_envs: int, size: int, refresh: int | None,
                 rng: np.random.Generator):
        self.core, self.N = core, num_envs
        src = core.source
        # a fixed spec (graph observation) is a pool of one; a short list is all of it
        listed = [core.spec] if src is None else list(src.specs) \
            if isinstance(src, SpecList) and len(src.specs) <= size else None
        self.sampled = listed is None
        self.refresh = refresh if self.sampled else None
        self.size = size if self.sampled else len(listed)
        self.max_retired = self.size // 4 + 1
        self.reward, self.gamma = core.reward, core.gamma
        specs = [src.sample(rng) for _ in range(size)] if self.sampled else listed
        self._capacity = min(num_envs, max(8, 2 * -(-num_envs // self.size)))
        self.slots: list[Slot] = []
        self.live: list[int] = []  # slots that new rows may draw, oldest first
        self.lists: tuple = ()
        for spec in specs:
            self._add(spec)
        self.slot_of = np.full(num_envs, -1, dtype=np.int64)
        self.local_of = np.full(num_envs, -1, dtype=np.int64)
        self.resets = 0
        self._build_lists()

    def __getstate__(self) -> dict[str, Any]:
        # typed lists do not pickle: they are views of the slots, rebuilt on load
        state = self.__dict__.copy()
        state.pop("lists", None)
        state.pop("finish_lists", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        counts = self.count.copy()
        self._build_lists()
        assert (self.count == counts).all()

    @property
    def names(self) -> list[str]:
        return [s.name for s in self.slots]

    def _add(self, spec: Any) -> int:
        core = self.core if self.core.source is None else self.core.for_spec(spec)
        slot = Slot(core, self._capacity, self.reward, self.gamma)
        for s, old in enumerate(self.slots):
            if old.retired and old.rows == 0:  # a drained slot's index is reused
                self.slots[s] = slot
                self.live.append(s)
                return s
        self.slots.append(slot)
        self.live.append(len(self.slots) - 1)
        return len(self.slots) - 1

    def _build_lists(self) -> None:
        L = [List() for _ in range(7)]
        for s in self.slots:
            for lst, x in zip(L, self._entry(s), strict=True):
                lst.append(x)
        self.count = np.array([s.rows for s in self.slots], dtype=np.int64)
        # (count, owner, what, positions, rows, tables, start caches, graph tables) per slot
        self.lists = (self.count, *L)
        self.finish_lists = (self.count, L[0], L[3], L[6])

    def _entry(self, s: Slot) -> tuple:
        m = s.monitor
        graph = s.core.graph.as_tuple() if s.core.graph is not None else (np.zeros(1),)
        return (s.owner, s.what, s.positions, m.rows, m.tables, m.start_cache, graph)

    def _set(self, index: int) -> None:
        if index >= len(self.lists[1]):
            self._build_lists()
            return
        for lst, x in zip(self.lists[1:], self._entry(self.slots[index]), strict=True):
            lst[index] = x

    def assign(self, rows: np.ndarray, rng: np.random.Generator) -> None:
        """Rows about to reset: each leaves its slot and draws a slot of the pool."""
        rows = np.asarray(rows, dtype=np.int64)
        if not rows.size:
            return
        slots, changed = self.slots, set()
        draws = rng.integers(0, 2**62, size=rows.size)
        for i, d in zip(rows.tolist(), draws.tolist(), strict=True):
            old = int(self.slot_of[i])
            if old >= 0:
                sl = slots[old]
                loc = int(self.local_of[i])
                sl.owner[loc] = -1
                sl.what[loc] = SKIP
                sl.free.append(loc)
                sl.rows -= 1
                self.count[old] -= 1
            s = self.live[d % len(self.live)]
            sl = slots[s]
            if not sl.free:
                sl.grow()
                changed.add(s)
            loc = sl.free.pop()
            sl.owner[loc] = i
            sl.rows += 1
            self.count[s] += 1
            self.slot_of[i], self.local_of[i] = s, loc
            self.resets += 1
            if self.refresh is not None and self.resets % self.refresh == 0:
                self._refresh(rng)
        for s in changed:
            self._set(s)

    def _refresh(self, rng: np.random.Generator) -> None:
        """Retire the oldest slot and add a fresh sample (in a drained slot's place, or one
        more slot), unless ``max_retired`` retired slots still run rows."""
        retired = sum(1 for s in self.slots if s.retired and s.rows)
        if retired >= self.max_retired:
            return
        old = self.live.pop(0)
        self.slots[old].retired = True
        s = self._add(self.core.source.sample(rng))
        if s >= len(self.count):
            self._build_lists()
        else:
            self.count[s] = 0
            self._set(s)


@njit(cache=True, nogil=True)
def pool_advance(what, positions, mode, gamma, count, owners, whats, lpos, rowss, tabless,
                 caches, reward, quiet, terminated):  # pragma: no cover - compiled
    """``advance_rows`` for every row (``what`` per global row) through its slot's monitor;
    the rows read get ``reward``, ``quiet`` and ``terminated`` (N,) from it. The slots'
    arrays come as separate typed lists (``SpecPool.lists`` but the last): a Python tuple
    of them would cost numba's dispatch ~100 us per call to type, measured."""
    A = positions.shape[1]
    for s in range(count.shape[0]):
        if count[s] == 0:
            continue
        owner, lwhat, lp = owners[s], whats[s], lpos[s]
        some = False
        for j in range(owner.shape[0]):
            i = owner[j]
            if i < 0:
                lwhat[j] = SKIP
                continue
            op = what[i]
            lwhat[j] = op
            if op != SKIP:
                some = True
                for a in range(A):
                    lp[j, a] = positions[i, a]
        if not some:
            continue
        rows = rowss[s]
        advance_rows(lwhat, lp, mode, gamma, rows, tabless[s], caches[s])
        r_reward, r_quiet, r_terminated = rows[_REWARD], rows[_QUIET], rows[_TERMINATED]
        for j in range(owner.shape[0]):
            if lwhat[j] != SKIP:
                i = owner[j]
                reward[i] = r_reward[j]
                quiet[i] = r_quiet[j]
                terminated[i] = r_terminated[j]


@njit(cache=True, nogil=True)
def pool_option_rows(actions, done, positions, keys, episodes, t, move, mask, arrived, starts,
                     option, choosing, what, invalid, ignored, duration, ret, scratch,
                     max_steps, gamma, monitor, mode, mon_gamma, capacity, blocked, count,
                     owners, whats, lpos, rowss, tabless,
                     caches):  # pragma: no cover - compiled
    """``envs.kernel.option_rows`` with the pool's monitors: the same loop, number for
    number (moves under ``capacity`` as there), run slot by slot. ``mode``, ``mon_gamma`` and
    the slot lists are ``pool_advance``'s; ``monitor`` holds the (N,) reward (unused: the
    option's discounted sum goes to ``ret``), terminated and quiet of each row's last
    primitive step, for ``pool_finish``."""
    sub, disc, live = scratch
    _, mon_terminated, quiet = monitor
    N, A = actions.shape
    for i in range(N):
        for a in range(A):
            if actions[i, a] < 0 or actions[i, a] >= mask.shape[1]:
                return i * A + a
    M = move.shape[0]
    want, current, link, stack = (np.empty(A, np.int64), np.empty(A, np.int64),
                                  np.empty(A, np.int64), np.empty(A, np.int64))
    bl, head, hold = np.empty(A, np.bool_), np.empty(M, np.int64), np.empty(M, np.int64)
    owner = np.full(M, -1, np.int64)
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
        what[i] = sub[i] = 1  # STEP
        for a in range(A):
            act = actions[i, a]
            invalid[i, a] = ignored[i, a] = False
            if not choosing[i, a]:
                ignored[i, a] = act != 0
            elif mask[positions[i, a], act]:
                option[i, a] = act
            else:
                option[i, a], invalid[i, a] = 0, True
    # slot by slot (rows are independent): each slot's arrays are taken from the typed lists
    # once, then its rows run their primitive steps to the end, one advance_rows per step
    for s in range(count.shape[0]):
        if count[s] == 0:
            continue
        own, lwhat, lp = owners[s], whats[s], lpos[s]
        rows, tables, cache = rowss[s], tabless[s], caches[s]
        r_reward, r_quiet, r_term = rows[_REWARD], rows[_QUIET], rows[_TERMINATED]
        m, resets = 0, False
        for j in range(own.shape[0]):
            i = own[j]
            lwhat[j] = SKIP if i < 0 else sub[i]
            if i < 0:
                continue
            if sub[i] == RESET:
                resets = True
                for a in range(A):
                    lp[j, a] = positions[i, a]
            elif sub[i] != SKIP:
                live[m] = j
                m += 1
        first = True
        while m or (first and resets):
            for jj in range(m):
                j = live[jj]
                i = own[j]
                t[i] += 1
                duration[i] += 1
                if capacity is None:
                    for a in range(A):
                        positions[i, a] = move[positions[i, a], option[i, a]]
                        blocked[i, a] = False
                else:
                    for a in range(A):
                        want[a] = move[positions[i, a], option[i, a]]
                    if _clash(positions, i, want, owner):
                        _settle(positions, i, capacity, blocked, want, current, bl, head, hold,
                                link, stack)
                    else:
                        for a in range(A):
                            positions[i, a], blocked[i, a] = want[a], False
                for a in range(A):
                    lp[j, a] = positions[i, a]
            advance_rows(lwhat, lp, mode, mon_gamma, rows, tables, cache)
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
                i = own[j]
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
def pool_finish(what, max_steps, positions, t, xy, mask, monitor, action_mask, reward,
                terminated, truncated, done, choosing, count, owners, rowss, graphs, success,
                failed, flat, graph, option, robot_table):  # pragma: no cover - compiled
    """``envs.kernel.finish_rows`` for the pool: rewards, ends, masks per row, then per slot
    its rows' node blocks (rows whose monitor changed, or reset: padding cleared) and
    ``success`` / ``failed``. ``flat`` is the flat observation buffer (or None);
    ``graph`` (or None) is ``(nodes, node_mask, parent, robots)``, written as
    ``envs.graph`` documents, with ``option`` (N, A) and ``robot_table`` (map nodes, 2G+2)."""
    mon_reward, mon_terminated, quiet = monitor
    N, A = positions.shape
    n = mask.shape[1]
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
            if flat is not None:
                flat[i, 2 * a] = xy[p, 0]
                flat[i, 2 * a + 1] = xy[p, 1]
            if choosing is not None and not choosing[i, a]:
                action_mask[i, a * n] = 1
                for j in range(1, n):
                    action_mask[i, a * n + j] = 0
            else:
                for j in range(n):
                    action_mask[i, a * n + j] = mask[p, j]
        if flat is not None:
            flat[i, flat.shape[1] - 1] = min(t[i] * inv_max_steps, 1.0)
    if graph is not None:
        nodes, node_mask, parent, robots = graph
        W = robot_table.shape[1]
        for i in range(N):
            for a in range(A):
                p = positions[i, a]
                for c in range(W):
                    robots[i, a, c] = robot_table[p, c]
                if option is not None:
                    for c in range(W, robots.shape[2] - 1):
                        robots[i, a, c] = 0.0
                    robots[i, a, W + option[i, a]] = 1.0
    base = 2 * A
    for s in range(count.shape[0]):
        if count[s] == 0:
            continue
        owner, rows = owners[s], rowss[s]
        status, progress, state = rows[_STATUS], rows[_PROGRESS], rows[_STATE]
        r_quiet, r_success, r_failed = rows[_QUIET], rows[_SUCCESS], rows[_FAILED]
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
                for k in range(K):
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
