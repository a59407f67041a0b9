"""The hierarchy monitor: automaton progress of every node of a spec, and the reward it pays.

Semantics (DESIGN.md section 5), shared with the planner and the tests:

1. Letter 0 is the label of the initial positions (``reset``); letter t the label after step t.
2. Every node's DFA runs from letter 0. A node is *done* at the first letter its DFA accepts, and
   is then frozen.
3. A composite proposition (a child id) is true at exactly one letter: the one at which the child
   becomes done. Nodes are updated bottom-up, so a parent sees its children's events in the same
   step.
4. A node *fails* when its DFA can no longer reach acceptance using only letters still possible:
   frozen (done or failed) children never fire again. The episode succeeds when the root is done
   and fails when the root fails.

Reward modes: ``"progress"`` (default) pays, per node, the normalised drop of its effective
distance to acceptance, ``(d_prev - d_now) / d_reset`` -- it telescopes to 1 for a node that gets
done and to 0 for one that fails -- plus +1 on success and -1 on failure; ``"potential"`` pays the
sparse reward plus ``gamma * Phi(s') - Phi(s)`` with ``Phi = -sum of distances`` (``Phi = 0`` at
termination); ``"sparse"`` pays +1 / -1 at the end only. A failed node counts with its reset
distance in both shaped modes.

Everything formula-related is compiled once (``CompiledSpec``): per node a DFA transition table
over the node's own propositions, and per set of frozen children a distance table. A step is then
one dictionary lookup for the atomic letters of all nodes and one table lookup per pending node.
``Monitor`` steps one episode in plain Python; ``BatchMonitor`` steps N episodes with numpy.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from itertools import product
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError, SpecError
from hltl_env.logic import translate
from hltl_env.spec.model import Spec, load_spec

PENDING, DONE, FAILED = 0, 1, 2
STATUS_NAMES = ("pending", "done", "failed")
REWARDS = ("progress", "potential", "sparse")
INF = math.inf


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
        for k, d in enumerate(self.dfas):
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
        self.distances: list[dict[int, np.ndarray]] = []
        for k, d in enumerate(self.dfas):
            bits = [b for b, _ in self.child_bits[k]]
            letters = np.arange(1 << len(d.aps))
            by_mask = {}
            for chosen in product((0, 1), repeat=len(bits)):
                mask = sum(b for b, c in zip(bits, chosen, strict=True) if c)
                by_mask[mask] = d.distances((letters & mask) == 0) if mask else d.distance
            self.distances.append(by_mask)
        self._ground(world)

    def _ground(self, world: Any) -> None:
        """For each agent and map node, the bitmask of atoms true when the agent stands there."""
        spec, self.agent_bits = self.spec, None
        if world is None:
            return
        agents = spec.agent_ids
        bits = np.zeros((len(agents), world.num_nodes), dtype=np.int64)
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
                bits[agents.index(a)] |= members.astype(np.int64) << i
        self.agent_bits = bits
        # per agent: (map node, tree node) -> that agent's share of the node's atomic letter
        node_letters = np.zeros((len(agents), world.num_nodes, self.num_nodes), dtype=np.int64)
        for k, ab in enumerate(self.atom_bits):
            for local, g in ab:
                node_letters[:, :, k] |= np.where((bits >> g) & 1, local, 0)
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


def _reward_mode(reward: str) -> str:
    if reward not in REWARDS:
        raise HLTLError(f"unknown reward mode {reward!r} (allowed: {', '.join(REWARDS)})")
    return reward


class Monitor:
    """Tracks one episode: DFA state, effective distance, status and progress of every node.

    >>> m = Monitor("dishwasher")
    >>> m.reset_label(set())
    >>> for label in [{"plates_lower", "mugs_lower"}, {"utensils_lower"}, {"saucers_upper"},
    ...               {"cups_upper"}]:
    ...     r = m.step_label(label)
    >>> m.success, m.done_step["t1_1"], m.done_step["t1"]
    (True, 2, 4)
    """

    def __init__(self, spec: Spec | str | Any, world: Any = None, reward: str = "progress",
                 gamma: float = 0.99, compiled: CompiledSpec | None = None):
        if compiled is None:
            spec = load_spec(spec, world)
            if world is None and spec.map:
                from hltl_env.world import load_map

                world = load_map(spec.map)
            compiled = CompiledSpec(spec, world)
        self.compiled = c = compiled
        self.spec = c.spec
        self.node_ids = c.node_ids
        self.reward_mode = _reward_mode(reward)
        self.gamma = float(gamma)
        self._tables = [t.tolist() for t in c.tables]
        self._accepting = [a.tolist() for a in c.accepting]
        self._dist = [{m: d.tolist() for m, d in by.items()} for by in c.distances]
        self._letters: dict[int, tuple[int, ...]] = {}
        self._agent_bits = c.agent_bits.tolist() if c.agent_bits is not None else None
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
        bits = self._agent_bits
        if bits is None:
            raise HLTLError("this monitor has no map; drive it with reset_label/step_label")
        g = 0
        for i, p in enumerate(positions):
            g |= bits[i][p]
        return g

    def _start(self, atoms_mask: int) -> None:
        K = self.compiled.num_nodes
        self.t = -1
        self.state = [0] * K
        self.status = [PENDING] * K
        self.frozen = [0] * K  # per node: mask of local bits of frozen children
        self.distance = [float(self._dist[k][0][0]) for k in range(K)]
        self.norm = [1.0] * K
        self.done_step: dict[str, int] = {}
        self.failed_step: dict[str, int] = {}
        self.terminated = self.success = self.failed = False
        self._advance(atoms_mask)
        self.reset_distance = list(self.distance)
        self.norm = [d if 0 < d < INF else 1.0 for d in self.distance]
        self._phi = self._potential()
        self.episode_reward = 0.0

    def _advance(self, atoms_mask: int) -> float:
        if self.terminated:
            self.events = []
            return 0.0
        c = self.compiled
        self.t += 1
        letters = self._letters.get(atoms_mask)
        if letters is None:
            letters = self._letters[atoms_mask] = c.letters_of(atoms_mask)
        state, status, frozen, distance, norm = (self.state, self.status, self.frozen,
                                                 self.distance, self.norm)
        fired = 0
        events = []
        progress = 0.0
        for k in c.order:
            if status[k]:
                continue
            letter = letters[k]
            for bit, child in c.child_bits[k]:
                if fired >> child & 1:
                    letter |= bit
            q = state[k] = self._tables[k][state[k]][letter]
            before = distance[k]
            if self._accepting[k][q]:
                status[k], d = DONE, 0.0
                fired |= 1 << k
                events.append((self.node_ids[k], "done"))
                self.done_step[self.node_ids[k]] = self.t
            else:
                d = self._dist[k][frozen[k]][q]
                if d == INF:
                    status[k] = FAILED
                    events.append((self.node_ids[k], "failed"))
                    self.failed_step[self.node_ids[k]] = self.t
            if status[k]:
                p = c.parent[k]
                if p >= 0:
                    frozen[p] |= c.bit_in_parent[k]
            distance[k] = d
            if self.t:
                d_eff = self.reset_distance[k] if d == INF else d
                b_eff = self.reset_distance[k] if before == INF else before
                if d_eff != b_eff:
                    progress += (b_eff - d_eff) / norm[k]
        self.events = events
        root = status[c.root]
        terminal = 0.0
        if root:
            self.terminated = True
            self.success, self.failed = root == DONE, root == FAILED
            terminal = 1.0 if self.success else -1.0
        if self.t == 0:
            return 0.0
        if self.reward_mode == "progress":
            r = progress + terminal
        elif self.reward_mode == "sparse":
            r = terminal
        else:
            phi_before, self._phi = self._phi, self._potential()
            r = terminal + self.gamma * (0.0 if self.terminated else self._phi) - phi_before
        self.episode_reward += r
        return r

    def _potential(self) -> float:
        """``-sum`` of effective distances; a failed node counts with its reset distance."""
        return -sum(r if d == INF else d for d, r in zip(self.distance, self.reset_distance,
                                                         strict=True) if r != INF)

    # -- reading -------------------------------------------------------------------------------

    @property
    def progress(self) -> list[float]:
        """Per node: fraction of the way from its reset distance to acceptance (1 when done)."""
        out = []
        for d, r, s in zip(self.distance, self.reset_distance, self.status, strict=True):
            if s == DONE:
                out.append(1.0)
            elif s == FAILED or r == INF or r == 0:
                out.append(0.0)
            else:
                out.append(max(0.0, min(1.0, 1.0 - d / r)))
        return out

    def info(self) -> dict[str, Any]:
        """Per-node breakdown (arrays in ``node_ids`` order), events, success and violation."""
        return {
            "node_ids": self.node_ids,
            "node_state": np.array(self.state, dtype=np.int64),
            "node_distance": np.array(self.distance, dtype=np.float64),
            "node_status": np.array(self.status, dtype=np.int8),
            "node_progress": np.array(self.progress, dtype=np.float64),
            "events": list(self.events),
            "success": self.success,
            "violation": self.failed,
        }

    def summary(self) -> list[dict[str, Any]]:
        """One row per node, for tables: id, level, status, state, distance, progress."""
        return [{"node": n, "level": self.spec.level[n], "status": STATUS_NAMES[s],
                 "state": q, "distance": d, "progress": p,
                 "done_step": self.done_step.get(n)}
                for n, s, q, d, p in zip(self.node_ids, self.status, self.state, self.distance,
                                         self.progress, strict=True)]


class BatchMonitor:
    """``Monitor`` for N episodes at once, in numpy; same numbers, row for row.

    Arrays have shape (N, K) in ``node_ids`` order. ``reset(positions, rows)`` restarts the given
    rows (all by default); ``step(positions)`` advances every row that has not terminated and
    returns the rewards (N,). ``done_now``/``failed_now`` mark this step's events.
    """

    def __init__(self, spec: Spec | str | Any, world: Any, num_envs: int,
                 reward: str = "progress", gamma: float = 0.99,
                 compiled: CompiledSpec | None = None):
        c = compiled or CompiledSpec(load_spec(spec, world), world)
        if c.agent_bits is None:
            raise HLTLError("BatchMonitor needs a map")
        self.compiled, self.spec, self.node_ids = c, c.spec, c.node_ids
        self.num_envs, self.reward_mode, self.gamma = num_envs, _reward_mode(reward), float(gamma)
        K = c.num_nodes
        S = np.array(c.num_states)
        L = np.array([t.shape[1] for t in c.tables])
        self._toff = np.concatenate([[0], np.cumsum(S * L)[:-1]])
        self._T = np.concatenate([t.ravel() for t in c.tables]).astype(np.int64)
        self._L = L
        self._aoff = np.concatenate([[0], np.cumsum(S)[:-1]])
        self._A = np.concatenate(c.accepting)
        # distances for every (node, frozen mask, state); masks index a dense range per node
        width = [1 << len(d.aps) for d in c.dfas]
        self._doff = np.zeros(K, dtype=np.int64)
        chunks, off = [], 0
        for k in range(K):
            table = np.full((width[k], S[k]), INF)
            for m, d in c.distances[k].items():
                table[m] = d
            chunks.append(table.ravel())
            self._doff[k] = off
            off += table.size
        self._D = np.concatenate(chunks)
        self._S = S
        levels = sorted({c.spec.level[n] for n in c.node_ids}, reverse=True)
        self._groups = [np.array([k for k in range(K) if c.spec.level[c.node_ids[k]] == lv])
                        for lv in levels]
        # composite bits: fired (N,K) @ C -> local child bits of each node (exact in float)
        self._C = np.zeros((K, K))
        for k, cb in enumerate(c.child_bits):
            for bit, child in cb:
                self._C[child, k] = bit
        self._P = np.zeros((K, K))  # frozen child k -> its bit in its parent
        for k in range(K):
            if c.parent[k] >= 0:
                self._P[k, c.parent[k]] = c.bit_in_parent[k]
        self._node_letters = c.node_letters
        shape = (num_envs, K)
        self.state = np.zeros(shape, dtype=np.int64)
        self.status = np.zeros(shape, dtype=np.int8)
        self.frozen = np.zeros(shape, dtype=np.int64)
        self.distance = np.zeros(shape)
        self.reset_distance = np.zeros(shape)
        self.norm = np.ones(shape)
        self.done_now = np.zeros(shape, dtype=bool)
        self.failed_now = np.zeros(shape, dtype=bool)
        self.t = np.zeros(num_envs, dtype=np.int64)
        self.terminated = np.zeros(num_envs, dtype=bool)
        self.success = np.zeros(num_envs, dtype=bool)
        self.failed = np.zeros(num_envs, dtype=bool)

    def _atomic_letters(self, positions: np.ndarray) -> np.ndarray:
        nl = self._node_letters
        letters = nl[0][positions[:, 0]]
        for i in range(1, nl.shape[0]):
            letters = letters | nl[i][positions[:, i]]
        return letters

    def _advance(self, rows: np.ndarray | slice, positions: np.ndarray, first: bool) -> np.ndarray:
        """Step ``rows`` (letter from ``positions``); returns the progress and potential terms."""
        state, status, frozen = self.state[rows], self.status[rows], self.frozen[rows]
        dist = self.distance[rows]
        letters = self._atomic_letters(positions)
        n = letters.shape[0]
        fired = np.zeros(state.shape)
        done_now = np.zeros(state.shape, dtype=bool)
        failed_now = np.zeros(state.shape, dtype=bool)
        before = dist.copy()
        for ks in self._groups:
            pend = status[:, ks] == PENDING
            letter = letters[:, ks] | (fired @ self._C[:, ks]).astype(np.int64)
            idx = self._toff[ks] + state[:, ks] * self._L[ks] + letter
            nxt = np.where(pend, self._T[idx], state[:, ks])
            state[:, ks] = nxt
            acc = pend & self._A[self._aoff[ks] + nxt]
            d = self._D[self._doff[ks] + frozen[:, ks] * self._S[ks] + nxt]
            fail = pend & ~acc & np.isinf(d)
            dist[:, ks] = np.where(pend, np.where(acc, 0.0, d), dist[:, ks])
            status[:, ks] = np.where(acc, DONE, np.where(fail, FAILED, status[:, ks]))
            done_now[:, ks], failed_now[:, ks] = acc, fail
            fired[:, ks] = acc
            newly = (acc | fail).astype(np.float64)
            if newly.any():
                frozen += (newly @ self._P[ks]).astype(np.int64)
        self.state[rows], self.status[rows], self.frozen[rows] = state, status, frozen
        self.distance[rows] = dist
        self.done_now[rows], self.failed_now[rows] = done_now, failed_now
        if first:
            return np.zeros(n)
        rd = self.reset_distance[rows]
        d_eff = np.where(np.isinf(dist), rd, dist)
        b_eff = np.where(np.isinf(before), rd, before)
        drop = np.where(d_eff == b_eff, 0.0, b_eff - d_eff)
        return drop

    def reset(self, positions: np.ndarray, rows: np.ndarray | None = None) -> None:
        """Restart ``rows`` (a boolean mask or index array; all when None).

        ``positions`` has shape (N, agents), for all rows; only ``rows`` are read.
        """
        rows = np.arange(self.num_envs) if rows is None else np.asarray(rows)
        if rows.dtype == bool:
            rows = np.flatnonzero(rows)
        if rows.size == 0:
            return
        positions = np.asarray(positions)[rows]
        c = self.compiled
        self.state[rows] = 0
        self.status[rows] = PENDING
        self.frozen[rows] = 0
        self.distance[rows] = np.array([c.distances[k][0][0] for k in range(c.num_nodes)])
        self.t[rows] = 0
        self._advance(rows, positions, first=True)
        d = self.distance[rows]
        self.reset_distance[rows] = d
        self.norm[rows] = np.where((d > 0) & np.isfinite(d), d, 1.0)
        root = self.status[rows, c.root]
        self.terminated[rows] = root != PENDING
        self.success[rows] = root == DONE
        self.failed[rows] = root == FAILED

    def step(self, positions: np.ndarray) -> np.ndarray:
        """Advance every running row; terminated rows stay frozen and get 0."""
        live = ~self.terminated
        rows = np.flatnonzero(live) if not live.all() else slice(None)
        pos = np.asarray(positions)[rows]
        reward = np.zeros(self.num_envs)
        if isinstance(rows, np.ndarray) and rows.size == 0:
            self.done_now[:] = False
            self.failed_now[:] = False
            return reward
        phi_before = self._phi()[rows]
        drop = self._advance(rows, pos, first=False)
        self.done_now[~live] = False
        self.failed_now[~live] = False
        self.t[rows] += 1
        root = self.status[rows, self.compiled.root]
        term = root != PENDING
        self.terminated[rows] = term
        self.success[rows] = root == DONE
        self.failed[rows] = root == FAILED
        terminal = np.where(root == DONE, 1.0, np.where(root == FAILED, -1.0, 0.0))
        if self.reward_mode == "progress":
            r = (drop / self.norm[rows]).sum(axis=1) + terminal
        elif self.reward_mode == "sparse":
            r = terminal
        else:
            phi_after = np.where(term, 0.0, self._phi()[rows])
            r = terminal + self.gamma * phi_after - phi_before
        reward[rows] = r
        return reward

    def _phi(self) -> np.ndarray:
        d = np.where(np.isinf(self.distance), self.reset_distance, self.distance)
        return -np.where(np.isinf(d), 0.0, d).sum(axis=1)

    @property
    def progress(self) -> np.ndarray:
        rd = self.reset_distance
        frac = np.where((rd > 0) & np.isfinite(rd), 1.0 - self.distance / np.where(rd > 0, rd, 1),
                        0.0)
        frac = np.clip(np.nan_to_num(frac, nan=0.0, neginf=0.0), 0.0, 1.0)
        return np.where(self.status == DONE, 1.0, np.where(self.status == FAILED, 0.0, frac))
