"""Frozen copy of the hierarchy monitor before activation semantics (stop 10), as the reference
that ``semantics="event"`` must reproduce exactly (tests/spec/test_activation.py). Do not edit."""
# ruff: noqa

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError, SpecError
from hltl_env.logic import translate
from hltl_env.spec.model import Spec, load_spec

PENDING, DONE, FAILED = 0, 1, 2
STATUS_NAMES = ("pending", "done", "failed")
REWARDS = ("progress", "potential", "sparse")
INF = math.inf


class _Distances(dict):
    """Distance tables of one DFA by frozen-children mask, computed when first needed.

    A node with c children has 2^c masks, but an episode meets at most c + 1 of them.
    """

    def __init__(self, dfa: Any):
        super().__init__({0: dfa.distance})
        self.dfa = dfa

    def __missing__(self, mask: int) -> np.ndarray:
        letters = np.arange(self.dfa.table.shape[1])
        table = self[mask] = self.dfa.distances((letters & mask) == 0)
        return table


class _DistanceLists(dict):
    """``_Distances`` as Python lists, for the plain-Python monitor."""

    def __init__(self, tables: _Distances):
        super().__init__()
        self.tables = tables

    def __missing__(self, mask: int) -> list[float]:
        value = self[mask] = self.tables[mask].tolist()
        return value


class CompiledSpec:
    """A spec turned into tables: DFAs, child bits, distance tables, proposition grounding."""

    def __init__(self, spec: Spec, world: Any = None):
        if spec.roles:
            raise SpecError(f"spec has unbound roles {sorted(spec.roles)}; bind them to robots "
                            "first (spec.bind(...), or let the planner allocate them)",
                            file=spec.source)
        self.spec, self.world = spec, world
        self.node_ids = spec.node_ids
        index = {n: k for k, n in enumerate(self.node_ids)}
        self.index = index
        self.num_nodes = K = len(self.node_ids)
        self.root = index[spec.root]
        self.parent = [index[spec.parent[n]] if spec.parent[n] else -1 for n in self.node_ids]
        self.order = [index[n] for n in spec.bottom_up]
        self.atoms = spec.atomic_propositions
        atom_index = {a: i for i, a in enumerate(self.atoms)}

        self.dfas = [translate(spec.formulas[n]) for n in self.node_ids]
        self.tables = [d.table for d in self.dfas]
        self.accepting = [d.accepting for d in self.dfas]
        self.num_states = [d.num_states for d in self.dfas]
        # per node: local bits of its atoms (global atom index) and of its children (node index)
        self.atom_bits: list[list[tuple[int, int]]] = []
        self.child_bits: list[list[tuple[int, int]]] = []
        self.bit_in_parent = [0] * K
        for d in self.dfas:
            ab, cb = [], []
            for bit, ap in enumerate(d.aps):
                if ap in index:
                    cb.append((1 << bit, index[ap]))
                    self.bit_in_parent[index[ap]] = 1 << bit
                else:
                    ab.append((1 << bit, atom_index[ap]))
            self.atom_bits.append(ab)
            self.child_bits.append(cb)
        # distance tables for every set of frozen children: letters with a frozen child's bit
        # set are impossible (rule 4)
        self.distances = [_Distances(d) for d in self.dfas]
        self._distance_lists: list[dict[int, list[float]]] | None = None
        self._ground(world)

    def step_plan(self) -> list[tuple]:
        """Per node, bottom-up: (index, table, accepting, child bits, distance lists, parent,
        bit in parent), as plain Python lists -- what ``advance_nodes`` walks."""
        tables = [t.tolist() for t in self.tables]
        dist = self.distance_lists()
        return [(k, tables[k], self.accepting[k].tolist(), self.child_bits[k], dist[k],
                 self.parent[k], self.bit_in_parent[k]) for k in self.order]

    def distance_lists(self) -> list[dict[int, list[float]]]:
        """Per node: frozen-children mask -> distance per state, as lists (computed on demand,
        once per compiled spec: every monitor, planner model and stepper shares them)."""
        if self._distance_lists is None:
            self._distance_lists = [_DistanceLists(by) for by in self.distances]
        return self._distance_lists

    def _ground(self, world: Any) -> None:
        """For each agent and map node, the bitmask of atoms true when the agent stands there."""
        spec, self.agent_bits = self.spec, None
        if world is None:
            return
        agents = spec.agent_ids
        # a letter of more than 63 atoms does not fit int64: then Python ints (object arrays)
        dtype = np.int64 if len(self.atoms) <= 63 else object
        bits = np.zeros((len(agents), world.num_nodes), dtype=dtype)
        for i, atom in enumerate(self.atoms):
            if atom in spec.propositions:
                p = spec.propositions[atom]
                if p.region is None:
                    raise SpecError(f"proposition {atom} has no region, so the map cannot make it "
                                    "true; give it a region or drive the monitor with labels",
                                    file=spec.source)
                region, who = p.region, p.agents or agents
            else:
                region, _, agent = atom.partition("_")
                who = (agent,)
            members = world.region_mask[world.region_index[region]]
            for a in who:
                bits[agents.index(a)] |= members.astype(dtype) << i
        self.agent_bits = bits
        # per agent: (map node, tree node) -> that agent's share of the node's atomic letter
        node_letters = np.zeros((len(agents), world.num_nodes, self.num_nodes), dtype=np.int64)
        for k, ab in enumerate(self.atom_bits):
            for local, g in ab:
                node_letters[:, :, k] |= np.where(((bits >> g) & 1).astype(bool), local, 0)
        self.node_letters = node_letters

    def letters_of(self, atoms_mask: int) -> tuple[int, ...]:
        """The atomic part of every node's letter, given the bitmask of true atoms."""
        return tuple(sum(local for local, g in ab if atoms_mask >> g & 1)
                     for ab in self.atom_bits)

    def atoms_mask(self, true_atoms: Iterable[str]) -> int:
        true_atoms = set(true_atoms)
        unknown = true_atoms - set(self.atoms) - set(self.spec.propositions)
        if unknown:
            raise HLTLError(f"unknown proposition(s) in label: {sorted(unknown)} "
                            f"(the spec's atomic propositions: {', '.join(self.atoms)})")
        return sum(1 << i for i, a in enumerate(self.atoms) if a in true_atoms)


def advance_nodes(plan: list[tuple], letters: Sequence[int], state: list[int],
                  status: list[int], frozen: list[int], distance: list[float],
                  reset_distance: Sequence[float], norm: Sequence[float]) -> tuple[float, list[int]]:
    """Read one letter through the nodes bottom-up (rules 1-4 of docs/semantics.md), in place.

    ``letters`` holds the atomic part of each node's letter; child events are added as the walk
    goes up. Returns the progress reward of the letter and the nodes that changed, in walk order
    (a changed node that is no longer pending became done or failed at this letter).
    """
    fired = touched = 0  # bitmasks over nodes: done this letter; frozen-children mask grew
    changed = []
    progress = 0.0
    for k, table, accepting, kids, dists, parent, bit in plan:
        if status[k]:
            continue
        letter = letters[k]
        if fired and kids:
            for b, child in kids:
                if fired >> child & 1:
                    letter |= b
        q0 = state[k]
        q = table[q0][letter]
        if q == q0 and not touched >> k & 1:
            continue  # same state, same reachable letters: nothing changes
        changed.append(k)
        state[k] = q
        before = distance[k]
        if accepting[q]:
            status[k], d = DONE, 0.0
            fired |= 1 << k
        else:
            d = dists[frozen[k]][q]
            if d == INF:
                status[k] = FAILED
        if status[k] and parent >= 0:
            frozen[parent] |= bit
            touched |= 1 << parent
        distance[k] = d
        rd = reset_distance[k]
        if d != before and rd != INF:
            progress += ((rd if before == INF else before) - (rd if d == INF else d)) / norm[k]
    return progress, changed


def check_reward_mode(reward: str) -> str:
    if reward not in REWARDS:
        raise HLTLError(f"unknown reward mode {reward!r} (allowed: {', '.join(REWARDS)})")
    return reward


class HierarchyState:
    """One configuration of the whole hierarchy (every node's state, status, distance, ...).

    A monitor interns them, so equal configurations are one object: ``next`` memoises the
    transitions out of it (atoms mask -> (next, reward, events); see
    ``Monitor._transition``), and callers may keep a per-configuration cache in ``cache``
    (the envs keep their observation template there). All other fields are tuples or scalars
    and must not change; ``info()`` hands the per-node tuples out as they are.
    """

    __slots__ = ("state", "status", "frozen", "distance", "reset_distance", "norm", "progress",
                 "phi", "terminated", "success", "failed", "next", "cache")

    def __init__(self, state: tuple[int, ...], status: tuple[int, ...],
                 frozen: tuple[int, ...], distance: tuple[float, ...],
                 reset_distance: tuple[float, ...], norm: tuple[float, ...], root: int):
        self.state, self.status, self.frozen, self.distance = state, status, frozen, distance
        self.reset_distance, self.norm = reset_distance, norm
        self.progress = tuple(1.0 if s == DONE else 0.0 if s or rd == INF or rd == 0
                              else max(0.0, min(1.0, 1.0 - d / rd))
                              for s, d, rd in zip(status, distance, reset_distance, strict=True))
        # Phi of the potential reward: a failed node counts with its reset distance
        self.phi = -sum(r if d == INF else d for d, r in zip(distance, reset_distance,
                                                            strict=True) if r != INF)
        self.terminated = status[root] != PENDING
        self.success, self.failed = status[root] == DONE, status[root] == FAILED
        self.next: dict[int, tuple] = {}  # atoms -> (next, reward, events)
        self.cache: Any = None


class Monitor:
    """Tracks one episode: DFA state, effective distance, status and progress of every node.

    The hierarchy's product automaton is built lazily: each (configuration, letter) pair is
    walked through ``advance_nodes`` once, after which a step is one dictionary lookup. The
    tables are dropped (the current configuration survives) once they hold ``cache_limit``
    entries, which bounds memory on huge specs; ``cache_limit=0`` recomputes every step.

    ``hstate`` (the current ``HierarchyState``) and ``event_tuple`` (the last letter's events)
    are plain attributes for the envs' hot path; read them, never assign them. The list-valued
    readers (``state``, ``status``, ``distance``, ``progress``, ``events``, ...) return copies.

    >>> m = Monitor("dishwasher")
    >>> m.reset_label(set())
    >>> for label in [{"plates_lower", "mugs_lower"}, {"utensils_lower"}, {"saucers_upper"},
    ...               {"cups_upper"}]:
    ...     r = m.step_label(label)
    >>> m.success, m.done_step["t1_1"], m.done_step["t1"]
    (True, 2, 4)
    """

    def __init__(self, spec: Spec | str | Any, world: Any = None, reward: str = "progress",
                 gamma: float = 0.99, compiled: CompiledSpec | None = None,
                 cache_limit: int = 20_000):
        if compiled is None:
            spec = load_spec(spec, world)
            if world is None and spec.map:
                from hltl_env.world import load_map

                world = load_map(spec.map)
            compiled = CompiledSpec(spec, world)
        self.compiled = c = compiled
        self.spec = c.spec
        self.node_ids = c.node_ids
        self.reward_mode = check_reward_mode(reward)
        self.gamma = float(gamma)
        self.cache_limit = int(cache_limit)
        self._letters: dict[int, tuple[int, ...]] = {}
        self._agent_bits = c.agent_bits.tolist() if c.agent_bits is not None else None
        self._plan = c.step_plan()
        self._clear()
        self.hstate: HierarchyState | None = None
        self.event_tuple: tuple[tuple[str, str], ...] = ()
        self.t = -1

    # -- driving -------------------------------------------------------------------------------

    def reset(self, positions: Sequence[int]) -> None:
        """Start an episode; ``positions`` are the agents' map nodes (letter 0)."""
        self._start(self._mask_of_positions(positions))

    def step(self, positions: Sequence[int]) -> float:
        """Advance one letter (the positions after a step); returns the reward."""
        return self._advance(self._mask_of_positions(positions))

    def reset_label(self, true_atoms: Iterable[str]) -> None:
        """Like ``reset``, from the set of true atomic propositions (no map needed)."""
        self._start(self.compiled.atoms_mask(true_atoms))

    def step_label(self, true_atoms: Iterable[str]) -> float:
        return self._advance(self.compiled.atoms_mask(true_atoms))

    def _mask_of_positions(self, positions: Sequence[int]) -> int:
        """The atoms true at these positions (checked: one map node per agent)."""
        bits = self._agent_bits
        if bits is None:
            raise HLTLError("this monitor has no map; drive it with reset_label/step_label")
        g = i = 0
        try:
            for p in positions:  # a counter beats zip and enumerate here (zip(strict=) is slowest)
                g |= bits[i][p]
                i += 1  # noqa: SIM113
        except (IndexError, TypeError):
            raise self._positions_error(positions) from None
        if i != len(bits):
            raise self._positions_error(positions)
        return g

    def _positions_error(self, positions: Any) -> HLTLError:
        agents, n = self.spec.agent_ids, len(self._agent_bits[0])
        return HLTLError(f"positions must be one map node index in 0..{n - 1} per agent "
                         f"({', '.join(agents)}), got {positions!r}")

    def _start(self, atoms_mask: int) -> None:
        start = self._starts.get(atoms_mask)
        if start is None:
            start = self._compute_start(atoms_mask)
        self.hstate, done, failed, self.event_tuple = start
        self.done_step, self.failed_step = dict(done), dict(failed)
        self.t, self.episode_reward = 0, 0.0
        self.reset_letter = atoms_mask  # the atoms of letter 0: with the states, fixes everything

    def _advance(self, atoms_mask: int) -> float:
        hs = self.hstate
        if hs.terminated:
            self.event_tuple = ()
            return 0.0
        self.t += 1
        step = hs.next.get(atoms_mask)
        if step is None:
            step = self._transition(hs, atoms_mask)
        self.hstate, r, events = step
        self.event_tuple = events
        if events:
            self._record(events)
        self.episode_reward += r
        return r

    def _record(self, events: tuple[tuple[str, str], ...]) -> None:
        t = self.t
        for node, what in events:
            (self.done_step if what == "done" else self.failed_step)[node] = t

    # -- the lazily built product automaton ----------------------------------------------------

    def _clear(self) -> None:
        """Drop every table; the configurations stay valid objects but are no longer shared."""
        for hs in getattr(self, "_states", {}).values():
            hs.next.clear()  # break the cycles between configurations, so memory is freed now
        self._states: dict[tuple, HierarchyState] = {}  # (reset distances, states, statuses)
        self._starts: dict[int, tuple] = {}  # letter 0 -> (configuration, done, failed, events)
        self._size = 0

    def _count(self, keep: HierarchyState) -> None:
        """One more table entry; past the limit, start over keeping the current configuration."""
        self._size += 1
        if self._size > self.cache_limit:
            self._clear()
            self._intern(keep)

    def _intern(self, hs: HierarchyState) -> HierarchyState:
        key = (hs.reset_distance, hs.state, hs.status)
        known = self._states.get(key)
        if known is not None:
            return known
        self._states[key] = hs
        self._size += 1
        return hs

    def _letters_of(self, atoms_mask: int) -> tuple[int, ...]:
        letters = self._letters.get(atoms_mask)
        if letters is None:
            if len(self._letters) > self.cache_limit:
                self._letters.clear()
            letters = self._letters[atoms_mask] = self.compiled.letters_of(atoms_mask)
        return letters

    def _walk(self, hs: HierarchyState, atoms_mask: int, reset_distance: Sequence[float],
              norm: Sequence[float]) -> tuple[list, float, tuple]:
        """``advance_nodes`` on copies of ``hs``: (lists, progress reward, events)."""
        lists = [list(hs.state), list(hs.status), list(hs.frozen), list(hs.distance)]
        progress, changed = advance_nodes(self._plan, self._letters_of(atoms_mask), *lists,
                                          reset_distance, norm)
        status = lists[1]
        events = tuple((self.node_ids[k], STATUS_NAMES[status[k]]) for k in changed
                       if status[k])
        return lists, progress, events

    def _make(self, lists: list, reset_distance: tuple, norm: tuple) -> HierarchyState:
        state, status, frozen, distance = (tuple(x) for x in lists)
        return self._intern(HierarchyState(state, status, frozen, distance, reset_distance,
                                           norm, self.compiled.root))

    def _compute_start(self, atoms_mask: int) -> tuple:
        c = self.compiled
        K = c.num_nodes
        d0 = tuple(float(c.distances[k][0][0]) for k in range(K))
        before = HierarchyState((0,) * K, (PENDING,) * K, (0,) * K, d0, d0, (1.0,) * K, c.root)
        lists, _, events = self._walk(before, atoms_mask, d0, before.norm)
        rd = tuple(lists[3])
        hs = self._make(lists, rd, tuple(d if 0 < d < INF else 1.0 for d in rd))
        done = {n: 0 for n, what in events if what == "done"}
        failed = {n: 0 for n, what in events if what == "failed"}
        start = self._starts[atoms_mask] = (hs, done, failed, events)
        self._count(hs)
        return start

    def _transition(self, hs: HierarchyState, atoms_mask: int) -> tuple:
        lists, progress, events = self._walk(hs, atoms_mask, hs.reset_distance, hs.norm)
        nxt = self._make(lists, hs.reset_distance, hs.norm)
        terminal = (1.0 if nxt.success else -1.0) if nxt.terminated else 0.0
        if self.reward_mode == "progress":
            r = progress + terminal
        elif self.reward_mode == "sparse":
            r = terminal
        else:
            r = terminal + self.gamma * (0.0 if nxt.terminated else nxt.phi) - hs.phi
        step = hs.next[atoms_mask] = (nxt, r, events)
        self._count(nxt)
        return step

    # -- reading -------------------------------------------------------------------------------

    @property
    def state(self) -> list[int]:
        """Per node: DFA state."""
        return list(self.hstate.state)

    @property
    def status(self) -> list[int]:
        """Per node: ``PENDING``, ``DONE`` or ``FAILED``."""
        return list(self.hstate.status)

    @property
    def frozen(self) -> list[int]:
        """Per node: mask of the local bits of its frozen (done or failed) children."""
        return list(self.hstate.frozen)

    @property
    def distance(self) -> list[float]:
        """Per node: effective distance to acceptance (0 done, ``inf`` failed)."""
        return list(self.hstate.distance)

    @property
    def reset_distance(self) -> list[float]:
        return list(self.hstate.reset_distance)

    @property
    def norm(self) -> list[float]:
        """Per node: what the progress reward divides by (the reset distance, or 1)."""
        return list(self.hstate.norm)

    @property
    def progress(self) -> list[float]:
        """Per node: fraction of the way from its reset distance to acceptance (1 when done)."""
        return list(self.hstate.progress)

    @property
    def events(self) -> list[tuple[str, str]]:
        """``(node, "done" | "failed")`` of the last letter, in bottom-up order."""
        return list(self.event_tuple)

    @property
    def terminated(self) -> bool:
        return self.hstate.terminated

    @property
    def success(self) -> bool:
        return self.hstate.success

    @property
    def failed(self) -> bool:
        return self.hstate.failed

    def info(self) -> dict[str, Any]:
        """Per-node breakdown (tuples in ``node_ids`` order), events, success and violation."""
        hs = self.hstate
        return {
            "node_ids": self.node_ids,
            "node_state": hs.state,
            "node_distance": hs.distance,
            "node_status": hs.status,
            "node_progress": hs.progress,
            "events": self.event_tuple,
            "success": hs.success,
            "violation": hs.failed,
        }

    def summary(self) -> list[dict[str, Any]]:
        """One row per node, for tables: id, level, status, state, distance, progress."""
        hs = self.hstate
        return [{"node": n, "level": self.spec.level[n], "status": STATUS_NAMES[s],
                 "state": q, "distance": d, "progress": p,
                 "done_step": self.done_step.get(n)}
                for n, s, q, d, p in zip(self.node_ids, hs.status, hs.state, hs.distance,
                                         hs.progress, strict=True)]
