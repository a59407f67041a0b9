"""The planner's view of a spec: a hashable hierarchy state and a step function over it.

This is the monitor of ``hltl_env.spec`` (same tables, same rules, docs/semantics.md) in a
form a search can branch on: a state is a tuple with one int per node -- the DFA state while
the node is pending (active), ``DONE`` or ``FAILED`` once frozen, ``INACTIVE`` while it waits
for its parent to need it (activation semantics) -- and ``step(state, atoms_mask)`` returns a
new tuple. The step is ``spec.advance_nodes`` itself (the monitor's walk, activity included), on
lists rebuilt from the tuple: an inactive node has DFA state 0 and no frozen children, a frozen
node's DFA state no longer matters, and a node's frozen-children mask is the set of its done or
failed children, so the tuple holds everything the walk reads. Plans found here are still
replayed through ``spec.Monitor`` (same semantics) before they are returned.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from hltl_env.errors import PlanError
from hltl_env.spec import CompiledSpec, Spec, advance_nodes
from hltl_env.spec.monitor import DONE as M_DONE
from hltl_env.spec.monitor import FAILED as M_FAILED
from hltl_env.spec.monitor import INACTIVE as M_INACTIVE
from hltl_env.spec.monitor import PENDING as M_PENDING

DONE, FAILED, INACTIVE = -1, -2, -3
INF = math.inf

State = tuple[int, ...]


class Budget(PlanError):
    """A search ran out of expansions or time (the spec may still be satisfiable)."""

# monitor status -> the code a planner state holds for a node that is not pending
_CODE = {M_DONE: DONE, M_FAILED: FAILED, M_INACTIVE: INACTIVE}
_STATUS = {DONE: M_DONE, FAILED: M_FAILED, INACTIVE: M_INACTIVE}


class Model:
    """Compiled hierarchy (per node: table, accepting, distances by frozen-children mask,
    relevant children per state) under ``semantics`` ("activation" or "event")."""

    def __init__(self, spec: Spec, world: Any, semantics: str = "activation"):
        c = CompiledSpec(spec, world, semantics)
        self.semantics = c.semantics
        self.activation = c.activation
        self.spec, self.world, self.compiled = spec, world, c
        self.node_ids = c.node_ids
        self.index = c.index
        self.K = c.num_nodes
        self.root = c.root
        self.order = list(c.order)
        self.parent = list(c.parent)
        self.tables = [t.tolist() for t in c.tables]
        self.accepting = [a.tolist() for a in c.accepting]
        self.dist = c.distance_lists()
        self.child_bits = c.child_bits
        self.bit_in_parent = c.bit_in_parent
        self.relevant = c.relevant
        self.agents = spec.agent_ids
        # agent_bits[i][v]: mask of atoms agent i makes true standing on v (0 = neutral for i)
        self.agent_bits: list[list[int]] = c.agent_bits.tolist()
        self.node_letters = c.node_letters  # (A, N, K) local atomic letter shares
        self._letters: dict[int, tuple[int, ...]] = {}
        self._step_cache: dict[tuple[State, int], State] = {}
        self._plan = c.step_plan()
        self._activity = c.activity_plan()
        self._ones = [1.0] * self.K
        self._zeros = [0.0] * self.K
        self._initial_distance = list(c.initial_distance)
        children = {k: [ch for _, ch in c.child_bits[k]] for k in range(self.K)}
        self.children = children
        self.leaves = [k for k in range(self.K) if not children[k]]
        # atoms (global bit index) each node mentions, and agents involved in each subtree
        self.node_atoms = [sum(1 << g for _, g in ab) for ab in c.atom_bits]
        A = len(self.agents)
        involved = [0] * self.K
        for k in self.order:  # bottom-up
            m = 0
            for i in range(A):
                if any(b & self.node_atoms[k] for b in set(self.agent_bits[i])):
                    m |= 1 << i
            for ch in children[k]:
                m |= involved[ch]
            involved[k] = m
        self.involved = involved  # bitmask of agents per subtree
        self.required = self._required()
        self.resettable = self._resettable()

    # -- stepping ------------------------------------------------------------------------------

    def label(self, positions: Sequence[int]) -> int:
        g = 0
        bits = self.agent_bits
        for i, p in enumerate(positions):
            g |= bits[i][p]
        return g

    def letters(self, g: int) -> tuple[int, ...]:
        out = self._letters.get(g)
        if out is None:
            out = self._letters[g] = self.compiled.letters_of(g)
        return out

    def before_start(self) -> State:
        """The hierarchy before letter 0: under activation only the root is active (and
        ``initial`` activates the rest it needs first); under event every node is pending."""
        return tuple(0 if st == M_PENDING else _CODE[st]
                     for st in self.compiled.initial_status())

    def initial(self, g: int) -> State:
        """The state after letter 0 (the label of the initial positions)."""
        return self._walk(self.before_start(), g, True)

    def frozen_mask(self, s: Sequence[int], k: int) -> int:
        """Local bits of node ``k``'s done or failed children."""
        m = 0
        for bit, ch in self.child_bits[k]:
            if FAILED <= s[ch] < 0:
                m |= bit
        return m

    def step(self, s: State, g: int) -> State:
        """One letter (atoms mask ``g``), exactly as ``Monitor`` steps (``advance_nodes``)."""
        key = (s, g)
        out = self._step_cache.get(key)
        if out is not None:
            return out
        out = self._walk(s, g, False)
        if len(self._step_cache) < 2_000_000:
            self._step_cache[key] = out
        return out

    def _walk(self, s: State, g: int, start: bool) -> State:
        state = [q if q >= 0 else 0 for q in s]
        status = [M_PENDING if q >= 0 else _STATUS[q] for q in s]
        frozen = [self.frozen_mask(s, k) if self.child_bits[k] else 0 for k in range(self.K)]
        # distances only feed the progress reward, which the planner does not read
        advance_nodes(self._plan, self.letters(g), state, status, frozen, list(self._zeros),
                      self._ones, self._ones, self._activity, self._initial_distance, start)
        return tuple(q if st == M_PENDING else _CODE[st] for q, st in zip(state, status,
                                                                          strict=True))

    def distance(self, s: State, k: int) -> float:
        """Effective distance of node ``k`` to acceptance (0 done, inf failed, the DFA's
        initial distance while inactive)."""
        q = s[k]
        if q >= 0:
            return self.dist[k][self.frozen_mask(s, k)][q]
        if q == DONE:
            return 0.0
        if q == FAILED:
            return INF
        return self.dist[k][0][0]

    def done(self, s: State) -> bool:
        return s[self.root] == DONE

    def failed(self, s: State) -> bool:
        return s[self.root] == FAILED

    # -- analysis ------------------------------------------------------------------------------

    def _required(self) -> list[bool]:
        """Nodes without which the root can never be accepted (from the initial DFA states)."""
        req = [False] * self.K
        req[self.root] = True
        for k in reversed(self.order):  # top-down
            if not req[k]:
                continue
            for bit, ch in self.child_bits[k]:
                by = self.dist[k]
                if by[bit][0] == INF:
                    req[ch] = True
        return req

    def _resettable(self) -> list[bool]:
        """Nodes whose pending run may be discarded (rule 6) while the root still needs them:
        some live state of the parent, reached without this child's event from a state where
        the child is relevant, no longer has it relevant -- or an ancestor is resettable. For
        the others a pending run is the one that has to finish (the exact search's heuristic
        relies on it). Always False under event semantics."""
        out = [False] * self.K
        if not self.activation:
            return out
        for k in reversed(self.order):  # top-down: parents first
            table, acc, rel = self.tables[k], self.accepting[k], self.relevant[k]
            live = self.dist[k][0]
            for bit, ch in self.child_bits[k]:
                if out[k]:
                    out[ch] = True
                    continue
                for q, row in enumerate(table):
                    if not rel[q] & bit:
                        continue
                    if any(not rel[q2] & bit and not acc[q2] and live[q2] < INF
                           for L, q2 in enumerate(row) if not L & bit):
                        out[ch] = True
                        break
        return out

    def pending_path(self, s: State) -> str:
        """The deepest pending required node on the way down from the root (for errors)."""
        k = self.root
        while True:
            nxt = [ch for ch in self.children[k] if s[ch] >= 0 and self.required[ch]]
            if not nxt:
                return self.node_ids[k]
            k = nxt[0]
