"""The hierarchy monitor: automaton progress of every node of a spec, and the reward it pays.

Semantics (docs/semantics.md), shared with the vector kernel, the planners and the RL stepper:

1. Letter 0 is the label of the initial positions (``reset``); letter t the label after step t.
2. A node is *inactive*, *pending* (active), *done* or *failed*. With ``semantics="activation"``
   (the default) only the root is active at reset, and activation propagates down before letter
   0 is read; with ``semantics="event"`` (the Hierarchical-LTL-STAP reading) every node is
   active from letter 0 and never becomes inactive.
3. An active node runs its DFA from the initial state on the letters read after it became active;
   it is *done* at the first letter its DFA accepts, and is then frozen.
4. A composite proposition (a child id) is true at exactly one letter: the one at which the child
   becomes done. Nodes are updated bottom-up, so a parent sees its children's events in the same
   letter.
5. Relevance: child ``c`` is relevant in its parent's state ``q`` when its event alone makes a
   difference there (``hltl_env.logic.relevance``); precomputed per (node, state) as a bitmask.
6. After a letter, activity is recomputed top-down: an inactive child relevant in its active
   parent's new state becomes active (from the next letter); a pending child that is no longer
   relevant, or whose parent is no longer pending, becomes inactive with its whole subtree reset.
7. A node *fails* when its DFA can no longer reach acceptance, counting as impossible only the
   events of children that are done or failed in this run. The episode succeeds when the root is
   done and fails when the root fails.

Distances: a pending node's effective distance comes from the distance table of its frozen
children; an inactive node counts with its reset distance (the distance after letter 0, or the
DFA's initial distance for a node inactive then), a done node 0, a failed one ``inf``.

Reward modes (``"progress"``, ``"potential"``, ``"sparse"``): see ``Monitor``; they pay out the
drop of every node's remaining fraction (``remaining``), whose travel part comes from
``hltl_env.spec.travel``.

Everything formula-related is compiled once (``CompiledSpec``): per node a DFA transition table
over the node's own propositions, per set of frozen children a distance table, and per state the
relevant children; ``advance_nodes`` walks one letter through them. ``Monitor`` steps one
episode in plain Python and memoises that walk per (hierarchy configuration, letter), so a
repeated step is one dictionary lookup; ``hltl_env.spec.batch.BatchMonitor`` steps N episodes
through a compiled kernel.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from hltl_env import budget
from hltl_env.argtypes import ArgumentError
from hltl_env.errors import HLTLError, SpecError
from hltl_env.logic import translate
from hltl_env.logic.relevance import relevant_events
from hltl_env.spec.model import Spec, load_spec
from hltl_env.spec.travel import travel_tables
from hltl_env.world import load_map

PENDING, DONE, FAILED, INACTIVE = 0, 1, 2, 3
STATUS_NAMES = ("pending", "done", "failed", "inactive")
REWARDS = ("progress", "potential", "sparse")
SEMANTICS = ("activation", "event")
INF = math.inf


class _Distances(dict[int, np.ndarray]):
    """Distance tables of one DFA by frozen-children mask, computed when first needed.

    A node with c children has 2^c masks, but an episode meets at most c + 1 of them.
    """

    def __init__(self, dfa: Any):
        super().__init__({0: dfa.distance})
        self.dfa = dfa

    def __missing__(self, mask: int) -> np.ndarray:
        letters = np.arange(self.dfa.table.shape[1])
        table: np.ndarray = self.dfa.distances((letters & mask) == 0)
        self[mask] = table
        return table


class _DistanceLists(dict[int, list[float]]):
    """``_Distances`` as Python lists, for the plain-Python monitor."""

    def __init__(self, tables: _Distances):
        super().__init__()
        self.tables = tables

    def __missing__(self, mask: int) -> list[float]:
        value: list[float] = self.tables[mask].tolist()
        self[mask] = value
        return value


def node_relevance(dfa: Any, children: int, semantics: str = "activation") -> list[int]:
    """Per DFA state, the bits of ``children`` (a mask over ``dfa.aps``) active there: the
    relevant ones under activation (rule 5), every one under event."""
    if semantics == "activation":
        return relevant_events(dfa, children)
    return [children] * dfa.num_states


class CompiledSpec:
    """A spec turned into tables: DFAs, child bits, distance tables, relevance, grounding.

    ``semantics`` (``"activation"`` or ``"event"``, docs/semantics.md) fixes ``relevant``:
    per node and DFA state, the local bits of the children that are active there (under
    ``"event"`` every child, always).
    """

    def __init__(self, spec: Spec, world: Any = None, semantics: str = "activation"):
        self.semantics = check_semantics(semantics)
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
        self.parent = [index[p] if (p := spec.parent[n]) else -1 for n in self.node_ids]
        self.order = [index[n] for n in spec.bottom_up]
        self.atoms = spec.atomic_propositions
        atom_index = {a: i for i, a in enumerate(self.atoms)}

        self.dfas = []
        for n in self.node_ids:  # the expensive part of a big spec: within the open budget
            budget.check(f"translating the {K} nodes of the spec to automata")
            self.dfas.append(translate(spec.formulas[n]))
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
        self.initial_distance = [float(d.distance[0]) for d in self.dfas]
        self._distance_lists: list[dict[int, list[float]]] | None = None
        # descendants of every node (walk order: children before parents), for subtree resets
        self.subtree: list[tuple[int, ...]] = [()] * K
        for k in self.order:
            self.subtree[k] = tuple(x for _, ch in self.child_bits[k]
                                    for x in (*self.subtree[ch], ch))
        self.activation = semantics == "activation"
        if self.activation:
            self._check_one_event_per_letter()
        self.relevant = []
        for k, d in enumerate(self.dfas):
            budget.check(f"compiling the {K} nodes of the spec")
            self.relevant.append(node_relevance(d, sum(b for b, _ in self.child_bits[k]),
                                                semantics))
        self._ground(world)
        self._travel: list[np.ndarray | None] | None = None
        self._travel_lists: list[list[Any] | None] | None = None

    def _check_one_event_per_letter(self) -> None:
        """Under activation a parent must be satisfiable with one child event per letter: a
        child starts only when its parent needs it, so two children never finish together on
        purpose (``F(a & b)`` is unsatisfiable in practice)."""
        for k, kids in enumerate(self.child_bits):
            if len(kids) < 2:
                continue
            dfa = self.dfas[k]
            events = sum(b for b, _ in kids)
            letters = np.arange(dfa.num_letters)
            ev = letters & events
            single = (ev & (ev - 1)) == 0
            if dfa.distance[0] < INF and dfa.distances(single)[0] == INF:
                n = self.node_ids[k]
                raise SpecError(
                    f"formula {self.spec.formulas[n]} can only be satisfied when two children "
                    "are done at the same step, which activation semantics never lets happen "
                    "on purpose (a child starts only when its parent needs it); put the joint "
                    "condition into one child node (or use semantics='event')",
                    file=self.spec.source, node=n, line=self.spec.lines.get(n))

    def activity_plan(self) -> list[tuple[Any, ...]]:
        """Per node with children, top-down: (index, children as (bit, index), relevant bits
        per state, descendants) -- what ``advance_nodes`` reads to recompute activity (rule 6).
        Empty under ``semantics="event"``, where nothing is ever inactive."""
        if not self.activation:
            return []
        return [(k, self.child_bits[k], self.relevant[k], self.subtree)
                for k in reversed(self.order) if self.child_bits[k]]

    def start_status(self) -> list[int]:
        """Statuses once activation has propagated down before letter 0 (rule 2): what
        ``advance_nodes(..., start=True)`` does first, for tables that precompute it."""
        K, status, d = self.num_nodes, self.initial_status(), list(self.initial_distance)
        _activate(self.activity_plan(), [0] * K, status, [0] * K, d, d, [1.0] * K, d, [])
        return status

    def initial_status(self) -> list[int]:
        """Statuses before letter 0: under activation only the root is pending, and ``advance_nodes``
        (with ``start=True``) activates what it needs; under event every node is pending."""
        if not self.activation:
            return [PENDING] * self.num_nodes
        status = [INACTIVE] * self.num_nodes
        status[self.root] = PENDING
        return status

    def step_plan(self) -> list[tuple[Any, ...]]:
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

    def travel(self) -> list[np.ndarray | None]:
        """Per node, the travel fractions of ``hltl_env.spec.travel`` (a leaf's (states, agents,
        map nodes) array, or None); all None without a world. Built on first use."""
        if self._travel is None:
            self._travel = travel_tables(self) if self.world is not None else [None] * self.num_nodes
        return self._travel

    def travel_lists(self) -> list[list[Any] | None]:
        """``travel()`` for the Python monitor: per leaf and DFA state, ``(agent, f per map node
        as a list)`` for the agents with atoms in the leaf (the others never raise ``f``)."""
        if self._travel_lists is None:
            self._travel_lists = [
                None if t is None else
                [tuple((a, t[q, a].tolist()) for a in np.flatnonzero(self.node_letters[:, :, k].any(1)))
                 for q in range(t.shape[0])]
                for k, t in enumerate(self.travel())]
        return self._travel_lists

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


def advance_nodes(plan: list[tuple[Any, ...]], letters: Sequence[int], state: list[int],
                  status: list[int], frozen: list[int], distance: list[float],
                  reset_distance: Sequence[float], norm: Sequence[float],
                  activity: Sequence[tuple[Any, ...]] = (), initial_distance: Sequence[float] = (),
                  start: bool = False) -> tuple[float, list[tuple[int, int]], list[int]]:
    """Read one letter through the nodes bottom-up (rules 1-4 and 7 of docs/semantics.md), then
    recompute activity top-down (rule 6, from ``activity``: ``CompiledSpec.activity_plan()``),
    in place.

    ``letters`` holds the atomic part of each node's letter; child events are added as the walk
    goes up. ``start=True`` first activates what the root needs (rule 2), for letter 0.
    Returns the drop of the nodes' normalised distances (``norm``; a failed node counts its
    reset distance), the events ``(node, DONE | FAILED)`` in walk order, and the nodes that
    became inactive (their subtrees reset). The rewards are ``Monitor``'s remaining fractions,
    which need no such sum.
    """
    progress = 0.0
    if start and activity:
        progress += _activate(activity, state, status, frozen, distance, reset_distance, norm,
                              initial_distance, [])
    fired = touched = 0  # bitmasks over nodes: done this letter; frozen-children mask grew
    events = []
    moved = start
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
        state[k], moved = q, True
        before = distance[k]
        if accepting[q]:
            status[k], d = DONE, 0.0
            fired |= 1 << k
        else:
            d = dists[frozen[k]][q]
            if d == INF:
                status[k] = FAILED
        if status[k]:
            events.append((k, status[k]))
            if parent >= 0:
                frozen[parent] |= bit
                touched |= 1 << parent
        distance[k] = d
        rd = reset_distance[k]
        if d != before and rd != INF:
            progress += ((rd if before == INF else before) - (rd if d == INF else d)) / norm[k]
    resets: list[int] = []
    if activity and moved:  # (activity is a function of the states and statuses)
        progress += _activate(activity, state, status, frozen, distance, reset_distance, norm,
                              initial_distance, resets)
    return progress, events, resets


def _activate(activity: Sequence[tuple[Any, ...]], state: list[int], status: list[int], frozen: list[int],
              distance: list[float], reset_distance: Sequence[float], norm: Sequence[float],
              initial_distance: Sequence[float], resets: list[int]) -> float:
    """Rule 6, top-down, in place: start the inactive children that became relevant, reset the
    pending ones that no longer are. An inactive node has state 0, no frozen children and its
    reset distance. Returns the progress reward of the distance changes."""
    gain = 0.0
    for k, kids, relevant, subtree in activity:
        s = status[k]
        if s == INACTIVE:
            continue
        live = relevant[state[k]] if s == PENDING else 0
        for b, c in kids:
            sc = status[c]
            if sc == INACTIVE:
                if live & b:
                    status[c] = PENDING
                    gain += _set_distance(c, initial_distance[c], distance, reset_distance, norm)
            elif sc == PENDING and not live & b:
                resets.append(c)
                for x in (c, *subtree[c]):
                    state[x], status[x], frozen[x] = 0, INACTIVE, 0
                    gain += _set_distance(x, reset_distance[x], distance, reset_distance, norm)
    return gain


def _set_distance(k: int, d: float, distance: list[float], reset_distance: Sequence[float],
                  norm: Sequence[float]) -> float:
    """Set node ``k``'s distance; the progress reward of the change (``inf`` counts as the
    reset distance, as in ``advance_nodes``)."""
    before, rd = distance[k], reset_distance[k]
    distance[k] = d
    if d == before or rd == INF:
        return 0.0
    return ((rd if before == INF else before) - (rd if d == INF else d)) / norm[k]


def remaining(compiled: CompiledSpec, travels: Sequence[Any], state: Sequence[int],
              status: Sequence[int], distance: Sequence[float], norm: Sequence[float]
              ) -> tuple[tuple[float, ...], float, tuple[tuple[int, Any, float, float], ...]]:
    """The remaining fraction ``rho`` of every node of a configuration (see ``Monitor``).

    Returns ``rho`` per node (a travelling leaf counted with ``f = 1``), the sum of ``rho`` over
    the nodes that do not travel, in node order, and the travelling leaves -- pending, under no
    frozen ancestor, with a table in ``travels`` -- as ``(node, the table of its state, d - 1,
    norm)`` in walk order: their ``rho = min(1, (d - 1 + f) / norm)`` needs the positions.
    """
    K = compiled.num_nodes
    settled = [PENDING] * K  # status of the topmost done or failed node on the path from the root
    for k in reversed(compiled.order):
        up = compiled.parent[k]
        above = settled[up] if up >= 0 else PENDING
        settled[k] = above if above else status[k] if status[k] in (DONE, FAILED) else PENDING
    rho = [0.0 if s == DONE else 1.0 if s == FAILED or st == INACTIVE
           else min(1.0, distance[k] / norm[k])
           for k, (s, st) in enumerate(zip(settled, status, strict=True))]
    moving = [k for k in compiled.order if travels[k] is not None and not settled[k]
              and status[k] == PENDING]
    skip = set(moving)
    base = 0.0
    for k in range(K):
        if k not in skip:
            base += rho[k]
    return tuple(rho), base, tuple((k, travels[k][state[k]], distance[k] - 1.0, norm[k])
                                   for k in moving)


def check_semantics(semantics: str) -> str:
    if semantics not in SEMANTICS:
        raise HLTLError(f"unknown semantics {semantics!r} (allowed: {', '.join(SEMANTICS)}; "
                        "see docs/semantics.md)")
    return semantics
def check_reward_mode(reward: str) -> str:
    if reward not in REWARDS:
        raise HLTLError(f"unknown reward mode {reward!r} (allowed: {', '.join(REWARDS)})")
    return reward


class HierarchyState:
    """One configuration of the whole hierarchy (every node's state, status, distance, ...).

    A monitor interns them, so equal configurations are one object: ``next`` memoises the
    transitions out of it (atoms mask -> (next, reward, events, reset nodes); see
    ``Monitor._transition``), and callers may keep a per-configuration cache in ``cache``
    (the envs keep their observation template there). All other fields are tuples or scalars
    and must not change; ``info()`` hands the per-node tuples out as they are.
    """

    __slots__ = ("state", "status", "active", "frozen", "distance", "reset_distance", "norm",
                 "progress", "rho", "base", "travel", "terminated", "success", "failed", "next",
                 "cache")

    def __init__(self, state: tuple[int, ...], status: tuple[int, ...],
                 frozen: tuple[int, ...], distance: tuple[float, ...],
                 reset_distance: tuple[float, ...], norm: tuple[float, ...], root: int):
        self.state, self.status, self.frozen, self.distance = state, status, frozen, distance
        self.reset_distance, self.norm = reset_distance, norm
        self.active = tuple(int(s == PENDING) for s in status)
        self.progress = tuple(1.0 if s == DONE else 0.0 if s or rd == INF or rd == 0
                              else max(0.0, min(1.0, 1.0 - d / rd))
                              for s, d, rd in zip(status, distance, reset_distance, strict=True))
        # the remaining fractions, set by the monitor that interns it (``remaining``)
        self.rho: tuple[float, ...] = ()
        self.base = 0.0
        self.travel: tuple[tuple[Any, ...], ...] = ()
        self.terminated = status[root] != PENDING
        self.success, self.failed = status[root] == DONE, status[root] == FAILED
        self.next: dict[int, tuple[Any, ...]] = {}  # atoms -> (next, reward, events, resets)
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

    ``semantics`` is ``"activation"`` (default: a child starts when its parent needs it) or
    ``"event"`` (every node runs from letter 0); a given ``compiled`` spec fixes it.

    **Reward** (``reward=``; ``BatchMonitor``, the envs and ``rl.automata`` pay the same). Every
    node ``k`` has a *remaining fraction* ``rho_k`` in [0, 1] (``remaining``). The topmost done
    or failed node on the path from the root to ``k`` (``k`` included) settles it: 0 under a
    done one, 1 under a failed one -- so a failure takes back its whole subtree, done
    descendants included, and success leaves nothing. Otherwise ``rho_k`` is 1 while ``k`` is
    inactive (not started, or reset), ``min(1, d_k / n_k)`` for a pending node with children,
    and ``min(1, (d_k - 1 + f_k) / n_k)`` for a pending leaf: ``d_k`` its effective distance,
    ``n_k`` its reset distance (1 when that is 0 or inf), ``f_k`` in [0, 1] the travel
    fraction of ``hltl_env.spec.travel`` at the robots' positions (the part of the next
    automaton step still to walk; 1 for a leaf of more than ``travel.MAX_ATOMS`` atoms and for
    a monitor driven by labels). With ``R = sum_k rho_k`` and ``K`` nodes:

    - ``"progress"`` (default): ``R(s) - R(s') + (1 on success, -1 on failure)``. It telescopes
      to ``R(s_0) - R(s_T)``: a node that gets done pays 1 in all, a reset or failed subtree
      pays everything back, a failed episode earns ``R(s_0) - K - 1 <= -1``, a successful one
      ``R(s_0) + 1`` (the most any episode earns), an unfinished one ``R(s_0) - R(s_T)``, less
      by ``1 + R(s_T) > 1``. It pays while robots walk: ``f`` shrinks toward the region that
      moves an active leaf on.
    - ``"potential"``: ``gamma * Phi(s') - Phi(s) + (1 on success, 0 on failure)`` with
      ``Phi(s) = max(0, (R(s_0) - R(s)) / K)`` in [0, 1], ``Phi = 0`` at termination (shaping
      after Ng et al. 1999). ``gamma`` must be the learner's discount: then the shaping of any
      episode sums to ``gamma^T Phi(s_T) - Phi(s_0)``, which is 0 for an episode that ends and
      at most ``gamma^H`` for one cut at ``H`` steps, so success earns ``gamma^(T-1)``, failing
      0, "stay" exactly 0 (``Phi`` is measured from letter 0, whatever the start), and nothing
      beats the fastest success. Failure pays 0, not -1: with -1, "stay" (0) would beat failing
      fast; with ``Phi`` measured from 0 instead of ``R(s_0)``, "stay" would earn
      ``gamma^H Phi(s_0) > 0``, again more than failing.
    - ``"sparse"``: +1 on success, -1 on failure, else 0.
    """

    def __init__(self, spec: Spec | str | Any, world: Any = None, reward: str = "progress",
                 gamma: float = 0.99, compiled: CompiledSpec | None = None,
                 cache_limit: int = 20_000, semantics: str = "activation"):
        if compiled is None:
            spec = load_spec(spec, world)
            if world is None and spec.map:
                world = load_map(spec.map)
            compiled = CompiledSpec(spec, world, semantics)
        self.compiled = c = compiled
        self.semantics = c.semantics
        self.spec = c.spec
        self.node_ids = c.node_ids
        self.reward_mode = check_reward_mode(reward)
        self.gamma = float(gamma)
        self.cache_limit = int(cache_limit)
        self._letters: dict[int, tuple[int, ...]] = {}
        self._agent_bits = c.agent_bits.tolist() if c.agent_bits is not None else None
        self._plan = c.step_plan()
        self._activity = c.activity_plan()
        # the travel tables only where the reward reads them
        self._travels = [None] * c.num_nodes if reward == "sparse" else c.travel_lists()
        self._positions: Sequence[int] | None = None
        self._s = self._s0 = self._phi = 0.0  # remaining sum now, after letter 0; potential
        self._K = float(c.num_nodes)
        self._clear()
        self.hstate: HierarchyState = None  # type: ignore[assignment]  # set by reset()
        self.event_tuple: tuple[tuple[str, str], ...] = ()
        self.t = -1

    # -- driving -------------------------------------------------------------------------------

    def reset(self, positions: Sequence[int]) -> None:
        """Start an episode; ``positions`` are the agents' map nodes (letter 0)."""
        self._start(self._mask_of_positions(positions), positions)

    def step(self, positions: Sequence[int]) -> float:
        """Advance one letter (the positions after a step); returns the reward."""
        return self._advance(self._mask_of_positions(positions), positions)

    def reset_label(self, true_atoms: Iterable[str]) -> None:
        """Like ``reset``, from the set of true atomic propositions (no map needed; travelling
        leaves count with ``f = 1``)."""
        self._start(self.compiled.atoms_mask(true_atoms), None)

    def step_label(self, true_atoms: Iterable[str]) -> float:
        """Like ``step``, from the set of true atomic propositions."""
        return self._advance(self.compiled.atoms_mask(true_atoms), None)

    def _mask_of_positions(self, positions: Sequence[int]) -> int:
        """The atoms true at these positions (checked: one map node per agent)."""
        bits = self._agent_bits
        if bits is None:
            raise HLTLError("this monitor has no map; drive it with reset_label/step_label")
        g = i = 0
        try:
            for p in positions:  # a counter beats zip and enumerate here (zip(strict=) is slowest)
                if p < 0:  # a negative index would wrap around to another node
                    raise IndexError
                g |= bits[i][p]
                i += 1  # noqa: SIM113
        except (IndexError, TypeError):
            raise self._positions_error(positions) from None
        if i != len(bits):
            raise self._positions_error(positions)
        return g

    def _positions_error(self, positions: Any) -> HLTLError:
        agents, n = self.spec.agent_ids, len(self._agent_bits[0]) if self._agent_bits else 0
        return ArgumentError(f"positions must be one map node index in 0..{n - 1} per agent "
                         f"({', '.join(agents)}), got {positions!r}")

    def _start(self, atoms_mask: int, positions: Sequence[int] | None) -> None:
        start = self._starts.get(atoms_mask)
        if start is None:
            start = self._compute_start(atoms_mask)
        self.hstate, done, failed, self.event_tuple = start
        self.done_step, self.failed_step = dict(done), dict(failed)
        self.t, self.episode_reward = 0, 0.0
        self.reset_letter = atoms_mask  # the atoms of letter 0: with the states, fixes everything
        self._positions = positions
        self._s = self._s0 = self._remaining_sum(self.hstate, positions)
        self._phi = 0.0

    def _advance(self, atoms_mask: int, positions: Sequence[int] | None) -> float:
        hs = self.hstate
        if hs is None:
            raise HLTLError("the monitor has not been started: call reset(positions) or "
                            "reset_label(atoms) before step / step_label")
        if hs.terminated:
            self.event_tuple = ()
            return 0.0
        self.t += 1
        step = hs.next.get(atoms_mask)
        if step is None:
            step = self._transition(hs, atoms_mask)
        self.hstate, r, events, resets = step  # r: the terminal reward
        self.event_tuple = events
        if events or resets:
            self._record(events, resets)
        mode = self.reward_mode
        if mode != "sparse":
            self._positions = positions
            s = self._remaining_sum(self.hstate, positions)
            if mode == "progress":
                r = (self._s - s) + r
            else:
                phi = 0.0 if self.hstate.terminated else max(0.0, (self._s0 - s) / self._K)
                r = r + self.gamma * phi - self._phi
                self._phi = phi
            self._s = s
        self.episode_reward += r
        return float(r)

    def _remaining_sum(self, hs: HierarchyState, positions: Sequence[int] | None) -> float:
        """Sum of ``rho`` over the nodes: the configuration's base plus the travelling leaves
        (``f`` the maximum over the agents of the table at their positions; 1 without them)."""
        s = hs.base
        for _, rows, d1, norm in hs.travel:
            f = 1.0
            if positions is not None:
                f = 0.0
                for a, row in rows:
                    v = row[positions[a]]
                    if v > f:
                        f = v
            x = (d1 + f) / norm
            s += x if x < 1.0 else 1.0
        return s

    def _record(self, events: tuple[tuple[str, str], ...], resets: tuple[str, ...]) -> None:
        t = self.t
        for node, what in events:
            (self.done_step if what == "done" else self.failed_step)[node] = t
        for node in resets:  # a reset subtree has no done or failed nodes
            self.done_step.pop(node, None)
            self.failed_step.pop(node, None)

    # -- the lazily built product automaton ----------------------------------------------------

    def _clear(self) -> None:
        """Drop every table; the configurations stay valid objects but are no longer shared."""
        for hs in getattr(self, "_states", {}).values():
            hs.next.clear()  # break the cycles between configurations, so memory is freed now
        self._states: dict[tuple[Any, ...], HierarchyState] = {}  # (reset distances, states, statuses)
        self._starts: dict[int, tuple[Any, ...]] = {}  # letter 0 -> (configuration, done, failed, events)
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
              norm: Sequence[float], start: bool = False
              ) -> tuple[list[list[Any]], tuple[Any, ...], tuple[Any, ...]]:
        """``advance_nodes`` on copies of ``hs``: (lists, events, the nodes reset to inactive
        with their subtrees)."""
        lists: list[list[Any]] = [list(hs.state), list(hs.status), list(hs.frozen),
                                  list(hs.distance)]
        c = self.compiled
        _, events, resets = advance_nodes(
            self._plan, self._letters_of(atoms_mask), lists[0], lists[1], lists[2], lists[3],
            reset_distance, norm,
            self._activity, c.initial_distance, start)
        ids = self.node_ids
        subtree = c.subtree
        return (lists, tuple((ids[k], STATUS_NAMES[what]) for k, what in events),
                tuple(ids[x] for k in resets for x in (k, *subtree[k])))

    def _make(self, lists: list[list[Any]], reset_distance: tuple[float, ...],
              norm: tuple[float, ...]) -> HierarchyState:
        state, status, frozen, distance = (tuple(x) for x in lists)
        hs = self._intern(HierarchyState(state, status, frozen, distance, reset_distance, norm,
                                         self.compiled.root))
        if not hs.rho:
            hs.rho, hs.base, hs.travel = remaining(self.compiled, self._travels, state, status,
                                                   distance, norm)
        return hs

    def _compute_start(self, atoms_mask: int) -> tuple[Any, ...]:
        c = self.compiled
        K = c.num_nodes
        d0 = tuple(c.initial_distance)
        before = HierarchyState((0,) * K, tuple(c.initial_status()), (0,) * K, d0, d0,
                                (1.0,) * K, c.root)
        lists, events, resets = self._walk(before, atoms_mask, d0, before.norm, start=True)
        rd = tuple(lists[3])
        hs = self._make(lists, rd, tuple(d if 0 < d < INF else 1.0 for d in rd))
        reset = set(resets)
        done = {n: 0 for n, what in events if what == "done" and n not in reset}
        failed = {n: 0 for n, what in events if what == "failed" and n not in reset}
        start = self._starts[atoms_mask] = (hs, done, failed, events)
        self._count(hs)
        return start

    def _transition(self, hs: HierarchyState, atoms_mask: int) -> tuple[Any, ...]:
        lists, events, resets = self._walk(hs, atoms_mask, hs.reset_distance, hs.norm)
        nxt = self._make(lists, hs.reset_distance, hs.norm)
        failure = 0.0 if self.reward_mode == "potential" else -1.0
        terminal = (1.0 if nxt.success else failure) if nxt.terminated else 0.0
        step = hs.next[atoms_mask] = (nxt, terminal, events, resets)
        self._count(nxt)
        return step

    # -- reading -------------------------------------------------------------------------------

    @property
    def state(self) -> list[int]:
        """Per node: DFA state."""
        return list(self.hstate.state)

    @property
    def status(self) -> list[int]:
        """Per node: ``PENDING``, ``DONE``, ``FAILED`` or ``INACTIVE``."""
        return list(self.hstate.status)

    @property
    def active(self) -> list[int]:
        """Per node: 1 while its automaton runs (pending), else 0."""
        return list(self.hstate.active)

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
    def remaining(self) -> list[float]:
        """Per node: ``rho``, the remaining fraction the shaped rewards pay out (see the class
        docstring), at the last positions (in sparse mode travelling leaves count ``f = 1``)."""
        hs, positions = self.hstate, self._positions
        rho = list(hs.rho)
        for k, rows, d1, norm in hs.travel:
            f = 1.0 if positions is None else max(0.0, *(row[positions[a]] for a, row in rows))
            rho[k] = min(1.0, (d1 + f) / norm)
        return rho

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
            "node_active": hs.active,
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
