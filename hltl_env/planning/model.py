"""The planner's view of a spec: a hashable hierarchy state and a step function over it.

This is the monitor of ``hltl_env.spec`` (same tables, same rules, DESIGN.md section 5) in a
form a search can branch on: a state is a tuple with one int per node (the DFA state while the
node is pending, ``DONE`` or ``FAILED`` once frozen), and ``step(state, atoms_mask)`` returns a
new tuple. Plans found here are still replayed through ``spec.Monitor`` before they are returned.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from hltl_env.spec import CompiledSpec, Spec

DONE, FAILED = -1, -2
INF = math.inf

State = tuple[int, ...]


class Model:
    """Compiled hierarchy (per node: table, accepting, distances by frozen-children mask)."""

    def __init__(self, spec: Spec, world: Any):
        c = CompiledSpec(spec, world)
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
        self.agents = spec.agent_ids
        # agent_bits[i][v]: mask of atoms agent i makes true standing on v (0 = neutral for i)
        self.agent_bits: list[list[int]] = c.agent_bits.tolist()
        self.node_letters = c.node_letters  # (A, N, K) local atomic letter shares
        self._letters: dict[int, tuple[int, ...]] = {}
        self._step_cache: dict[tuple[State, int], State] = {}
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

    def initial(self, g: int) -> State:
        """The state after letter 0 (the label of the initial positions)."""
        return self.step(tuple([0] * self.K), g)

    def frozen_mask(self, s: Sequence[int], k: int) -> int:
        m = 0
        for bit, ch in self.child_bits[k]:
            if s[ch] < 0:
                m |= bit
        return m

    def step(self, s: State, g: int) -> State:
        """One letter (atoms mask ``g``), exactly as ``Monitor._advance``."""
        key = (s, g)
        out = self._step_cache.get(key)
        if out is not None:
            return out
        letters = self.letters(g)
        new = list(s)
        fired = 0
        for k in self.order:
            if new[k] < 0:
                continue
            letter = letters[k]
            fm = 0
            for bit, ch in self.child_bits[k]:
                if fired >> ch & 1:
                    letter |= bit
                if new[ch] < 0:
                    fm |= bit
            q = self.tables[k][new[k]][letter]
            if self.accepting[k][q]:
                new[k] = DONE
                fired |= 1 << k
            elif self.dist[k][fm][q] == INF:
                new[k] = FAILED
            else:
                new[k] = q
        out = tuple(new)
        if len(self._step_cache) < 2_000_000:
            self._step_cache[key] = out
        return out

    def distance(self, s: State, k: int) -> float:
        """Effective distance of node ``k`` to acceptance (0 done, inf failed)."""
        if s[k] == DONE:
            return 0.0
        if s[k] == FAILED:
            return INF
        return self.dist[k][self.frozen_mask(s, k)][s[k]]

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

    def pending_path(self, s: State) -> str:
        """The deepest pending required node on the way down from the root (for errors)."""
        k = self.root
        while True:
            nxt = [ch for ch in self.children[k] if s[ch] >= 0 and self.required[ch]]
            if not nxt:
                return self.node_ids[k]
            k = nxt[0]
