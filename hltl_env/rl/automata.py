"""The spec monitor as a pure function of an automaton configuration, for counterfactual replay.

``Monitor`` keeps one episode's automaton configuration in mutable lists. A learner that wants to
ask "what would this letter have done had the automata been elsewhere?" (counterfactual reward
machines, Toro Icarte et al. 2022) needs the same step as a function:
``AutomataStepper.step(config, atoms_mask) -> (config', reward, terminal)``.

A *configuration* is the tuple ``(state_0..state_{K-1}, status_0..status_{K-1})`` in
``spec.node_ids`` order (DFA state and pending/done/failed/inactive status of every node). It
follows the compiled spec's semantics (activation or event, docs/semantics.md). Everything
else the monitor tracks is derived from it: the frozen-children masks (children that are done
or failed) and the effective distances (distance table of the frozen mask, at the state; the
reset distance for an inactive node). Rewards are the monitor's (``hltl_env.spec.monitor``,
the remaining fractions ``rho``), with the reset distances and the remaining sum of the
episode's first letter (``initial``). The travel part of ``rho`` needs the robots' positions:
pass ``moves=(positions before, positions after)`` to ``step`` (and the start positions to
``initial``) for the env's reward; without them travelling leaves count with ``f = 1``, as a
monitor driven by labels. The test ``tests/rl/test_automata.py`` checks the stepper against
``Monitor`` step by step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from hltl_env.spec import DONE, FAILED, INACTIVE, PENDING, STATUS_NAMES, CompiledSpec, advance_nodes
from hltl_env.spec.monitor import remaining

INF = math.inf
Config = tuple[int, ...]
Positions = Sequence[int] | None


class AutomataStepper:
    """Steps automaton configurations through the compiled tables of a spec (no episode state).

    ``reward`` is the monitor's mode (``progress``, ``potential`` or ``sparse``). Transitions
    are cached per ``(config, atoms_mask)`` and so are the remaining fractions of each
    configuration; a spec has few distinct letters, so replaying one letter from many
    configurations is mostly dictionary look-ups (plus the travelling leaves' lookups).
    """

    def __init__(self, compiled: CompiledSpec, reward: str = "progress", gamma: float = 0.99):
        c = compiled
        self.compiled, self.reward, self.gamma = c, reward, float(gamma)
        self.K = c.num_nodes
        self._dist = c.distance_lists()
        self._plan = c.step_plan()
        self._activity = c.activity_plan()
        self._travels = [None] * self.K if reward == "sparse" else c.travel_lists()
        self._letters: dict[int, tuple[int, ...]] = {}
        self._cache: dict[tuple[Config, int], tuple[Config, float, bool]] = {}
        self._rho: dict[Config, tuple] = {}
        self.reset_distance: list[float] = [1.0] * self.K
        self.norm: list[float] = [1.0] * self.K
        self.start_remaining = 0.0

    # -- derived quantities ----------------------------------------------------------------------

    def frozen(self, config: Config) -> list[int]:
        """Per node: the mask of its children's local bits that are frozen (done or failed)."""
        K, c = self.K, self.compiled
        fr = [0] * K
        for k in range(K):
            if config[K + k] in (DONE, FAILED) and c.parent[k] >= 0:
                fr[c.parent[k]] |= c.bit_in_parent[k]
        return fr

    def distances(self, config: Config) -> list[float]:
        """Effective distance to acceptance of every node (0 done, inf failed)."""
        K, fr, rd = self.K, self.frozen(config), self.reset_distance
        out = []
        for k in range(K):
            s = config[K + k]
            out.append(0.0 if s == DONE else INF if s == FAILED else rd[k] if s == INACTIVE
                       else float(self._dist[k][fr[k]][config[k]]))
        return out

    def terminal(self, config: Config) -> bool:
        return config[self.K + self.compiled.root] != PENDING

    def success(self, config: Config) -> bool:
        return config[self.K + self.compiled.root] == DONE

    def remaining(self, config: Config, positions: Positions = None) -> float:
        """Sum of the remaining fractions ``rho`` (``Monitor``'s, in its order of addition)."""
        got = self._rho.get(config)
        if got is None:
            K = self.K
            got = self._rho[config] = remaining(self.compiled, self._travels, config[:K],
                                                config[K:], self.distances(config), self.norm)[1:]
        s, travel = got
        for _, rows, d1, norm in travel:
            f = 1.0
            if positions is not None:
                f = max(0.0, *(row[positions[a]] for a, row in rows))
            x = (d1 + f) / norm
            s += x if x < 1.0 else 1.0
        return s

    def potential(self, config: Config, positions: Positions = None) -> float:
        """``Phi`` of the potential reward (0 at termination)."""
        if self.terminal(config):
            return 0.0
        return max(0.0, (self.start_remaining - self.remaining(config, positions)) / self.K)

    # -- stepping --------------------------------------------------------------------------------

    def letters(self, atoms_mask: int) -> tuple[int, ...]:
        got = self._letters.get(atoms_mask)
        if got is None:
            got = self._letters[atoms_mask] = self.compiled.letters_of(atoms_mask)
        return got

    def initial(self, atoms_mask: int, positions: Positions = None) -> Config:
        """The configuration after letter 0 (the reset positions); also fixes the reset distances
        the shaped rewards normalise by and the remaining sum ``Phi`` is measured from."""
        c = self.compiled
        state, status = [0] * self.K, c.initial_status()
        distance = list(c.initial_distance)
        advance_nodes(self._plan, self.letters(atoms_mask), state, status, [0] * self.K,
                      distance, distance[:], [1.0] * self.K, self._activity,
                      c.initial_distance, True)
        config = tuple(state) + tuple(status)
        rd = distance
        if rd != self.reset_distance:
            self.reset_distance = rd
            self.norm = [d if 0 < d < INF else 1.0 for d in rd]
            self._cache.clear()
            self._rho.clear()
        self.start_remaining = self.remaining(config, positions)
        return config

    def step(self, config: Config, atoms_mask: int,
             moves: tuple[Sequence[int], Sequence[int]] | None = None
             ) -> tuple[Config, float, bool]:
        """``(config', reward, terminal)`` of one letter after reset, as ``Monitor.step``;
        ``moves``: the positions before and after the step (the letter's), for the travel part."""
        key = (config, atoms_mask)
        got = self._cache.get(key)
        if got is None:
            got = self._cache[key] = self._advance(config, atoms_mask)
        new, r, terminal = got
        if self.reward == "sparse" or self.terminal(config):
            return got
        before, after = moves if moves is not None else (None, None)
        if self.reward == "progress":
            r = (self.remaining(config, before) - self.remaining(new, after)) + r
        else:
            r = r + self.gamma * self.potential(new, after) - self.potential(config, before)
        return new, r, terminal

    def _advance(self, config: Config, atoms_mask: int) -> tuple[Config, float, bool]:
        """The letter through the automata; the reward part that ends the episode."""
        K = self.K
        if config[K + self.compiled.root] != PENDING:
            return config, 0.0, True
        state, status = list(config[:K]), list(config[K:])
        advance_nodes(self._plan, self.letters(atoms_mask), state, status, self.frozen(config),
                      self.distances(config), self.reset_distance, self.norm, self._activity,
                      self.compiled.initial_distance)
        root = status[self.compiled.root]
        failure = 0.0 if self.reward == "potential" else -1.0
        terminal = 1.0 if root == DONE else failure if root == FAILED else 0.0
        return tuple(state) + tuple(status), terminal, bool(root)

    def describe(self, config: Config) -> dict[str, Any]:
        """Readable form: node -> (state, status name)."""
        return {n: (config[k], STATUS_NAMES[config[self.K + k]])
                for k, n in enumerate(self.compiled.node_ids)}
