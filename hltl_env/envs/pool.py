"""The vector env's bounded pool of compiled specs, for envs that draw a new spec per episode.

One ``BatchMonitor`` per pool slot, over only the rows that run its spec: each sub-env (a
*row*) holds one local row of its slot's monitor from its reset to its next. A step gathers
every slot's rows (their ``what`` and positions) into the slot's local arrays, runs
``spec.kernel.advance_rows`` on them, and scatters reward, termination and quiet back, all in
one compiled call over the slots (``numba.typed.List`` of the slots' arrays); a slot costs
about 1 us of fixed overhead per call plus its rows. Moves, starts and masks are the team's,
the same for every spec, so ``envs.kernel.move_rows`` serves unchanged; option mode and the
observations run the fixed-spec env's own passes, ``envs.kernel.option_rows`` and
``finish_rows``, which take the slots (the fixed spec is a pool of one slot to them).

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

from hltl_env.envs.kernel import observed_arrays
from hltl_env.spec import BatchMonitor
from hltl_env.spec.kernel import ROW_ARRAYS, SKIP, advance_rows
from hltl_env.spec.source import SpecList

_REWARD, _QUIET, _TERMINATED = (ROW_ARRAYS.index(n) for n in ("reward", "quiet", "terminated"))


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
        for name in ("lists", "finish_lists", "_typed"):
            state.pop(name, None)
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
        L = [List() for _ in range(9)]
        for s in self.slots:
            for lst, x in zip(L, self._entry(s), strict=True):
                lst.append(x)
        self._typed = L
        self.count = np.array([s.rows for s in self.slots], dtype=np.int64)
        # per slot: owner, what, positions, rows, tables, start caches, works (the kernels'
        # slot arguments, ``kernel.option_rows``); owner, observed arrays, graph tables
        # (``kernel.finish_rows``)
        self.lists = (self.count, *L[:7])
        self.finish_lists = (self.count, L[0], L[7], L[8])

    def _entry(self, s: Slot) -> tuple:
        m = s.monitor
        graph = s.core.graph.as_tuple() if s.core.graph is not None else (np.zeros(1),)
        return (s.owner, s.what, s.positions, m.rows, m.tables, m.start_cache, m.work,
                observed_arrays(m), graph)

    def _set(self, index: int) -> None:
        if index >= len(self._typed[0]):
            self._build_lists()
            return
        for lst, x in zip(self._typed, self._entry(self.slots[index]), strict=True):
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
                 caches, works, reward, quiet, terminated):  # pragma: no cover - compiled
    """``advance_rows`` for every row (``what`` per global row) through its slot's monitor;
    the rows read get ``reward``, ``quiet`` and ``terminated`` (N,) from it. The slots'
    arrays come as separate typed lists (``SpecPool.lists``): a Python tuple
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
        advance_rows(lwhat, lp, mode, gamma, rows, tabless[s], caches[s], works[s])
        r_reward, r_quiet, r_terminated = rows[_REWARD], rows[_QUIET], rows[_TERMINATED]
        for j in range(owner.shape[0]):
            if lwhat[j] != SKIP:
                i = owner[j]
                reward[i] = r_reward[j]
                quiet[i] = r_quiet[j]
                terminated[i] = r_terminated[j]
