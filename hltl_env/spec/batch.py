"""``BatchMonitor``: the hierarchy monitor for N episodes at once, over numpy arrays."""

from __future__ import annotations

from itertools import product
from types import SimpleNamespace
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError, SpecError
from hltl_env.spec.kernel import step_rows
from hltl_env.spec.model import Spec, load_spec
from hltl_env.spec.monitor import INF, REWARDS, CompiledSpec, check_reward_mode

MAX_BATCH_CHILDREN = 12


class BatchMonitor:
    """``Monitor`` for N episodes at once, over numpy arrays; same numbers, row for row.

    Arrays have shape (N, K) in ``node_ids`` order and are updated in place (copy what you keep).
    ``reset(positions, rows)`` restarts the given rows (all by default); ``step(positions)``
    advances every row that has not terminated and returns the rewards (N,).
    ``done_now``/``failed_now`` mark this step's events.

    The inner loop is compiled (``hltl_env.spec.kernel``). Two shortcuts keep it cheap, both
    exact: a row whose atoms are those of its last step, after a step that changed nothing, is
    skipped; and a reset copies the state that the first reset from the same letter computed.
    """

    def __init__(self, spec: Spec | str | Any, world: Any, num_envs: int,
                 reward: str = "progress", gamma: float = 0.99,
                 compiled: CompiledSpec | None = None):
        c = compiled or CompiledSpec(load_spec(spec, world), world)
        if c.agent_bits is None:
            raise HLTLError("BatchMonitor needs a map")
        self.compiled, self.spec, self.node_ids = c, c.spec, c.node_ids
        self.num_envs, self.reward_mode, self.gamma = num_envs, check_reward_mode(reward), float(gamma)
        self._mode = REWARDS.index(self.reward_mode)
        K = c.num_nodes
        S = np.array(c.num_states, dtype=np.int64)
        L = np.array([t.shape[1] for t in c.tables], dtype=np.int64)
        # distances for every (node, frozen-children mask, state)
        tables, doff, off = [], np.zeros(K, dtype=np.int64), 0
        for k in range(K):
            kids = c.child_bits[k]
            if len(kids) > MAX_BATCH_CHILDREN:
                raise SpecError(f"node {c.node_ids[k]} has {len(kids)} children; BatchMonitor "
                                f"tabulates every set of frozen children and allows at most "
                                f"{MAX_BATCH_CHILDREN} (group them under intermediate nodes)",
                                file=c.spec.source, node=c.node_ids[k])
            table = np.full((L[k], S[k]), INF)
            for chosen in product((0, 1), repeat=len(kids)):
                m = sum(b for (b, _), x in zip(kids, chosen, strict=True) if x)
                table[m] = c.distances[k][m]
            tables.append(table.ravel())
            doff[k], off = off, off + table.size
        kids = [cb for cb in c.child_bits]
        self._tables = dict(
            agent_bits=c.agent_bits, node_letters=np.ascontiguousarray(c.node_letters),
            order=np.array(c.order, dtype=np.int64),
            child_ptr=np.cumsum([0] + [len(cb) for cb in kids]).astype(np.int64),
            child_idx=np.array([ch for cb in kids for _, ch in cb], dtype=np.int64),
            child_bit=np.array([b for cb in kids for b, _ in cb], dtype=np.int64),
            parent=np.array(c.parent, dtype=np.int64),
            bit_in_parent=np.array(c.bit_in_parent, dtype=np.int64),
            table=np.concatenate([t.ravel() for t in c.tables]).astype(np.int64),
            toff=np.concatenate([[0], np.cumsum(S * L)[:-1]]).astype(np.int64), width=L,
            accepting=np.concatenate(c.accepting),
            aoff=np.concatenate([[0], np.cumsum(S)[:-1]]).astype(np.int64),
            distance=np.concatenate(tables), doff=doff, num_states=S, root=c.root)
        self._initial_distance = np.array([c.distances[k][0][0] for k in range(K)])
        self._templates: dict[int, tuple[np.ndarray, ...]] = {}
        shape = (num_envs, K)
        self.state = np.zeros(shape, dtype=np.int64)
        self.status = np.zeros(shape, dtype=np.int8)
        self.frozen = np.zeros(shape, dtype=np.int64)
        self.distance = np.zeros(shape)
        self.reset_distance = np.zeros(shape)
        self.progress = np.zeros(shape)
        self._deff = np.zeros(shape)       # distance, a failed node counting its reset distance
        self._inv_norm = np.ones(shape)     # 1 / reset distance (1 where that is 0 or inf)
        self._valid = np.ones(shape)        # 0 for nodes that failed at reset
        self.done_now = np.zeros(shape, dtype=bool)
        self.failed_now = np.zeros(shape, dtype=bool)
        self.t = np.zeros(num_envs, dtype=np.int64)
        self.terminated = np.zeros(num_envs, dtype=bool)
        self.success = np.zeros(num_envs, dtype=bool)
        self.failed = np.zeros(num_envs, dtype=bool)
        self._reward = np.zeros(num_envs)
        self._phi = np.zeros(num_envs)
        self._atoms = np.full(num_envs, -1, dtype=np.int64)
        self._quiet = np.zeros(num_envs, dtype=bool)

    def _run(self, rows: np.ndarray, positions: np.ndarray, first: bool, arrays: Any) -> None:
        step_rows(rows, positions, first, self._mode, self.gamma,
                  arrays._quiet, arrays._atoms, arrays.state, arrays.status, arrays.frozen,
                  arrays.distance, arrays.reset_distance, arrays._deff, arrays._inv_norm,
                  arrays._valid, arrays.progress, arrays._phi, arrays.done_now,
                  arrays.failed_now, arrays._reward, arrays.terminated, arrays.success,
                  arrays.failed, **self._tables)

    def reset(self, positions: np.ndarray, rows: np.ndarray | None = None) -> None:
        """Restart ``rows`` (a boolean mask or index array; all when None).

        ``positions`` has shape (N, agents), for all rows; only ``rows`` are read.
        """
        rows = np.arange(self.num_envs) if rows is None else np.asarray(rows)
        if rows.dtype == bool:
            rows = np.flatnonzero(rows)
        if rows.size == 0:
            return
        positions = np.asarray(positions, dtype=np.int64)[rows]
        bits = self._tables["agent_bits"]
        atoms = np.bitwise_or.reduce(bits[np.arange(bits.shape[0]), positions], axis=1)
        keys, first, inverse = np.unique(atoms, return_index=True, return_inverse=True)
        for key, i in zip(keys.tolist(), first.tolist(), strict=True):
            if key not in self._templates:
                self._templates[key] = self._template(positions[i:i + 1])
        stacked = [np.concatenate(parts) for parts in
                   zip(*(self._templates[key] for key in keys.tolist()), strict=True)]
        for name, values in zip(_TEMPLATE, stacked, strict=True):
            getattr(self, name)[rows] = values[inverse]
        self.reset_distance[rows] = self.distance[rows]
        self.t[rows] = 0

    def _template(self, positions: np.ndarray) -> tuple[np.ndarray, ...]:
        """The per-row arrays right after a reset at ``positions`` (one row)."""
        names = _TEMPLATE + ("reset_distance", "_reward")
        one = SimpleNamespace(**{n: np.zeros((1,) + getattr(self, n).shape[1:],
                                             dtype=getattr(self, n).dtype) for n in names})
        one.distance[0] = self._initial_distance
        one._atoms[0] = -1
        row = np.zeros(1, dtype=np.int64)
        self._run(row, positions, True, one)
        d = one.distance
        finite = np.isfinite(d)
        one._deff = np.where(finite, d, 0.0)
        one._inv_norm = 1.0 / np.where((d > 0) & finite, d, 1.0)
        one._valid = finite.astype(np.float64)  # a node failed at reset has progress 0 for ever
        one.progress = np.clip(1.0 - one._deff * one._inv_norm, 0.0, 1.0) * one._valid
        one._phi = -one._deff.sum(axis=1)
        # does reading the same letter again change anything? (if not, the row starts quiet)
        probe = SimpleNamespace(**{n: getattr(one, n).copy() for n in names})
        self._run(row, positions, True, probe)
        one._quiet[0] = bool((probe.state == one.state).all() and
                             (probe.status == one.status).all())
        return tuple(getattr(one, name) for name in _TEMPLATE)

    def step(self, positions: np.ndarray) -> np.ndarray:
        """Advance every running row; terminated rows stay frozen and get 0."""
        positions = np.asarray(positions, dtype=np.int64)
        live = ~self.terminated
        self.t[live] += 1
        self.done_now.fill(False)
        self.failed_now.fill(False)
        self._reward.fill(0.0)
        self._run(np.flatnonzero(live), positions, False, self)
        return self._reward.copy()


# the per-row arrays a reset template holds
_TEMPLATE = ("state", "status", "frozen", "distance", "done_now", "failed_now", "progress",
             "_deff", "_inv_norm", "_valid", "_quiet", "_phi", "_atoms", "terminated",
             "success", "failed")
