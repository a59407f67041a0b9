"""``BatchMonitor``: the hierarchy monitor for N episodes at once, over numpy arrays."""

from __future__ import annotations

from itertools import product
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError, SpecError
from hltl_env.spec.kernel import (
    ACTIVITY_FIELDS,
    LEG_AGENT,
    LEG_INT32_BLOCKS,
    RESET,
    ROW_ARRAYS,
    SKIP,
    STEP,
    TABLES,
    advance_rows,
    work_arrays,
)
from hltl_env.spec.model import Spec, load_spec
from hltl_env.spec.monitor import (
    INF,
    PENDING,
    REWARDS,
    CompiledSpec,
    check_reward_mode,
    check_semantics,
)

MAX_BATCH_CHILDREN = 12
START_CACHE_SIZE = 64  # letters 0 whose reset rows are kept


def _pack_activity(on: int, subtree: list[tuple[int, ...]], **parts: list[int]) -> np.ndarray:
    """The kernel's ``activity`` array (see ``kernel.ACTIVITY_FIELDS``): header, parts, then
    the subtrees as ``K + 1`` start indices followed by the node lists."""
    header = len(ACTIVITY_FIELDS)
    out: list[int] = [on] + [0] * (header - 1)
    for f, name in enumerate(ACTIVITY_FIELDS[1:-1], 1):
        out[f] = len(out)
        out += parts[name]
    out[-1 + header] = len(out)
    nodes = len(out) + len(subtree) + 1
    starts = np.cumsum([0] + [len(x) for x in subtree]) + nodes
    out += starts.tolist() + [x for xs in subtree for x in xs]
    return np.array(out, dtype=np.int64)


def _letter_words(bits: np.ndarray, num_atoms: int, words: int) -> np.ndarray:
    """``CompiledSpec.agent_bits`` (int64, or Python ints past 63 atoms) as (agents, map nodes,
    ``words``) int64 words: atom ``g`` is bit ``g % 64`` of word ``g // 64``."""
    out = np.zeros(bits.shape + (words,), dtype=np.int64)
    for g in range(num_atoms):
        on = ((bits >> g) & 1).astype(bool)
        out[:, :, g // 64] |= on.astype(np.int64) << np.int64(g % 64)
    return out


def _norms(distance: np.ndarray) -> list[float]:
    """The norms a leaf's remaining fraction can have: its reset distance (a distance of one
    of its states, as the float32 the rows keep) when finite and positive, else 1."""
    d = np.asarray(distance, dtype=np.float32).astype(np.float64)
    return sorted({1.0, *d[(d > 0) & np.isfinite(d)].tolist()})


def _rho_blocks(f: np.ndarray, distance: np.ndarray, agents: np.ndarray,
                norms: list[float]) -> np.ndarray:
    """A travelling leaf's ``min(1, (d - 1 + f) / norm)`` per (norm, state, agent, map node),
    the kernel's float64 operations (``f`` the travel table, ``d`` per state); one agent of
    ``f = 0`` when ``agents`` is empty."""
    d1 = np.asarray(distance, dtype=np.float32).astype(np.float64) - 1.0
    own = f[:, agents, :] if len(agents) else np.zeros((f.shape[0], 1, f.shape[2]))
    x = np.array([(d1[:, None, None] + own) / norm for norm in norms])
    return np.where(x < 1.0, x, 1.0).reshape(-1, f.shape[2])


class BatchMonitor:
    """``Monitor`` for N episodes at once, over numpy arrays; same numbers, row for row.

    Arrays have shape (N, K) in ``node_ids`` order and are updated in place (copy what you keep);
    states are int32 and distances and progress float32 (whole numbers or inf, and fractions:
    the arithmetic is done in float64 as ``Monitor`` does it). ``reset(positions, rows)``
    restarts the given rows (all by default); ``step(positions)`` advances every row that has
    not terminated and returns the rewards (N,); ``advance(what, positions)`` does either, per
    row. ``event`` marks this letter's events (1 done, 2 failed). ``status`` is ``PENDING``,
    ``DONE``, ``FAILED`` or ``INACTIVE`` (``semantics="activation"``, the default, docs/semantics.md;
    ``"event"`` runs every node from letter 0); ``active`` is ``status == PENDING``.

    The loop is compiled (``hltl_env.spec.kernel``); ``rows``, ``tables``, ``start_cache`` and
    ``work`` (its scratch) are the arrays in the order it takes them. Letters have any number
    of atomic propositions: ``atoms`` (N, V) holds each row's last letter in V = ceil(atoms /
    64) int64 words (atom ``g`` is bit ``g % 64`` of word ``g // 64``, as bit ``g`` of
    ``Monitor``'s int). The reward modes are ``Monitor``'s; ``remaining`` (N,) is each row's
    sum of remaining fractions.
    """

    def __init__(self, spec: Spec | str | Any, world: Any, num_envs: int,
                 reward: str = "progress", gamma: float = 0.99,
                 compiled: CompiledSpec | None = None, semantics: str | None = None):
        if compiled is None:
            c = CompiledSpec(load_spec(spec, world), world,
                             check_semantics("activation" if semantics is None else semantics))
        else:
            c = compiled
            if semantics is not None and check_semantics(semantics) != c.semantics:
                raise HLTLError(f"semantics={semantics!r} but the compiled spec was built for "
                                f"{c.semantics!r}")
        if c.agent_bits is None:
            raise HLTLError("BatchMonitor needs a map")
        if c.agent_bits.shape[0] > LEG_AGENT + 1:
            raise HLTLError(f"BatchMonitor allows at most {LEG_AGENT + 1} agents, the spec has "
                            f"{c.agent_bits.shape[0]}")
        self.compiled, self.spec, self.node_ids = c, c.spec, c.node_ids
        self.semantics = c.semantics
        self.num_envs, self.gamma = num_envs, float(gamma)
        self.reward_mode = check_reward_mode(reward)
        self._reward_code = REWARDS.index(self.reward_mode)  # the kernel's PROGRESS, ...
        K = c.num_nodes
        S = np.array(c.num_states, dtype=np.int64)
        L = np.array([t.shape[1] for t in c.tables], dtype=np.int64)
        # distances for every (node, frozen-children mask, state)
        dist_tables, doff, off = [], np.zeros(K, dtype=np.int64), 0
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
            dist_tables.append(table.ravel())
            doff[k], off = off, off + table.size
        W = (K + 63) // 64  # words of a bitmask over the nodes
        V = max((len(c.atoms) + 63) // 64, 1)  # words of a letter (global atom g: word g // 64)
        readers = np.zeros((64 * V, W), dtype=np.int64)  # atom -> nodes reading it
        for j, k in enumerate(c.order):
            for _, g in c.atom_bits[k]:
                readers[g, j // 64] |= np.int64(1) << np.int64(j % 64)
        all_kids = c.child_bits
        walk_position = np.argsort(c.order).astype(np.int64)
        has_children = np.zeros(W, dtype=np.int64)  # walk positions of the nodes with children
        for k in range(K):
            if all_kids[k]:
                j = int(walk_position[k])
                has_children[j // 64] |= np.int64(1) << np.int64(j % 64)
        # per node: itself, then its descendants in CompiledSpec.subtree order (a reset's order)
        sub = [(k, *c.subtree[k]) for k in range(K)]
        start_status = c.start_status()  # the activation before letter 0 (rule 2)
        start_pending = np.zeros(W, dtype=np.int64)
        for k in range(K):
            if start_status[k] == PENDING:
                j = int(walk_position[k])
                start_pending[j // 64] |= np.int64(1) << np.int64(j % 64)
        # per node, the agents whose positions set its atoms (the others' shares are 0, and
        # their f is 0): per (node, such agent) pair e, its share on every map node at
        # letters[e * M:]; per travelling leaf its rho blocks (``kernel.TABLES``)
        involved = [np.flatnonzero(c.node_letters[:, :, k].any(axis=1)) for k in range(K)]
        travel = c.travel() if self.reward_mode != "sparse" else [None] * K
        M = c.node_letters.shape[1]
        norms = [_norms(c.distances[k][0]) if f is not None else [] for k, f in enumerate(travel)]
        blocks = [np.zeros((0, M)) if f is None else _rho_blocks(f, c.distances[k][0], involved[k],
                                                                 norms[k])
                  for k, f in enumerate(travel)]
        foff = np.cumsum([0] + [len(b) for b in blocks])[:-1]
        # the legs a row can have: per leaf with a table, one per agent (at least one)
        P = sum(max(len(involved[k]), 1) for k in range(K) if travel[k] is not None)
        tables: dict[str, Any] = dict(
            rho=np.concatenate(blocks).ravel(),
            foff=np.where([f is None for f in travel], -1, foff).astype(np.int64),
            norm_ptr=np.cumsum([0] + [len(n) for n in norms]).astype(np.int64),
            norms=np.concatenate([np.zeros(0)] + [np.array(n) for n in norms]),
            agent_ptr=np.cumsum([0] + [len(a) for a in involved]).astype(np.int64),
            agent=np.concatenate([np.zeros(0, np.int64)] + involved).astype(np.int64),
            letters=np.concatenate([np.zeros(0, np.int32)] + [
                c.node_letters[a, :, k].astype(np.int32) for k in range(K) for a in involved[k]]),
            agent_bits=_letter_words(c.agent_bits, len(c.atoms), V),
            readers=readers, walk_position=walk_position,
            order=np.array(c.order, dtype=np.int64),
            child_ptr=np.cumsum([0] + [len(cb) for cb in all_kids]).astype(np.int64),
            child_idx=np.array([ch for cb in all_kids for _, ch in cb], dtype=np.int64),
            child_bit=np.array([b for cb in all_kids for b, _ in cb], dtype=np.int32),
            parent=np.array(c.parent, dtype=np.int64),
            bit_in_parent=np.array(c.bit_in_parent, dtype=np.int32),
            table=np.concatenate([t.ravel() for t in c.tables]).astype(np.int32),
            toff=np.concatenate([[0], np.cumsum(S * L)[:-1]]).astype(np.int64), width=L,
            accepting=np.concatenate(c.accepting),
            aoff=np.concatenate([[0], np.cumsum(S)[:-1]]).astype(np.int64),
            distance=np.concatenate(dist_tables), doff=doff, num_states=S,
            initial_distance=np.array([c.distances[k][0][0] for k in range(K)]), root=c.root,
            activity=_pack_activity(
                on=int(c.activation),
                relevant=[r for k in range(K) for r in c.relevant[k]],
                has_children=has_children.tolist(), start_pending=start_pending.tolist(),
                start_status=start_status, subtree=sub))
        self.tables = tuple(tables[name] for name in TABLES)
        shape = (num_envs, K)
        self.state = np.zeros(shape, dtype=np.int32)
        self.status = np.zeros(shape, dtype=np.int8)
        self.frozen = np.zeros(shape, dtype=np.int32)
        # distances are whole numbers or inf, exact in float32; the arithmetic is float64
        self.distance = np.zeros(shape, dtype=np.float32)
        self.reset_distance = np.zeros(shape, dtype=np.float32)
        self.progress = np.zeros(shape, dtype=np.float32)
        self.event = np.zeros(shape, dtype=np.int8)  # this letter: 1 a node got done, 2 failed
        # bitmasks over walk positions (c.order): the node is pending; its automaton moved at
        # the last letter
        self.pending = np.zeros((num_envs, W), dtype=np.int64)
        self.moved = np.zeros((num_envs, W), dtype=np.int64)
        # per row: its travelling leaves, one leg per agent (``kernel.ROW_ARRAYS``); the sum
        # of the remaining fractions now, of the nodes that do not travel, and after letter 0;
        # the potential now
        rho_blocks = len(tables["rho"]) // max(M, 1)
        self.leg = np.zeros((num_envs, P), dtype=np.int32 if rho_blocks < LEG_INT32_BLOCKS
                            else np.int64)  # packed: ``kernel.LEG_SHIFT``
        self.legs = np.zeros(num_envs, dtype=np.int64)
        self.remaining = np.zeros(num_envs)
        self.base = np.zeros(num_envs)
        self.start_remaining = np.zeros(num_envs)
        self.phi = np.zeros(num_envs)
        self.reward = np.zeros(num_envs)
        self.atoms = np.full((num_envs, V), -1, dtype=np.int64)  # the last letter, V words
        self.quiet = np.zeros(num_envs, dtype=bool)
        self.terminated = np.zeros(num_envs, dtype=bool)
        self.success = np.zeros(num_envs, dtype=bool)
        self.failed = np.zeros(num_envs, dtype=bool)
        self.t = np.zeros(num_envs, dtype=np.int64)
        self.rows = tuple(getattr(self, name) for name in ROW_ARRAYS)
        C = START_CACHE_SIZE
        self.start_cache = (np.zeros((C, V), np.int64), np.zeros(1, np.int64)) + tuple(
            np.zeros((C,) + a.shape[1:], a.dtype) for a in (
                self.state, self.status, self.frozen, self.distance, self.progress, self.event,
                self.pending, self.moved, self.quiet))
        self._step_all = np.full(num_envs, STEP, dtype=np.int8)
        # the kernel's scratch, kept: allocating it per call was most of a small call's cost
        self.work = work_arrays(num_envs, K, W, V)

    @property
    def active(self) -> np.ndarray:
        """(N, K) int8: 1 where the node's automaton runs (``status == PENDING``), else 0; a
        fresh array (``info["node_active"]`` of the envs)."""
        active: np.ndarray = (self.status == PENDING).view(np.int8)
        return active

    def reset(self, positions: np.ndarray, rows: np.ndarray | None = None) -> None:
        """Restart ``rows`` (a boolean mask or index array; all when None).

        ``positions`` has shape (N, agents), for all rows; only ``rows`` are read.
        """
        positions = self._checked(positions)
        what = np.full(self.num_envs, RESET if rows is None else SKIP, dtype=np.int8)
        if rows is not None:
            what[rows] = RESET
        self.advance(what, positions)

    def step(self, positions: np.ndarray) -> np.ndarray:
        """Advance every running row; terminated rows stay frozen and get 0."""
        self.advance(self._step_all, self._checked(positions))
        return self.reward.copy()

    def advance(self, what: np.ndarray, positions: np.ndarray) -> None:
        """Per row, as ``what`` (int8) says: ``kernel.SKIP``, ``STEP`` or ``RESET``.

        ``positions`` is not checked here (the vector env's hot path passes its own); ``reset``
        and ``step`` check it, as the compiled loop does not check its indices.
        """
        advance_rows(what, np.asarray(positions, dtype=np.int64), self._reward_code,
                     self.gamma, self.rows, self.tables, self.start_cache, self.work)

    def _checked(self, positions: Any) -> np.ndarray:
        """``positions`` as int64, or an error: one map node index per env and agent."""
        p = np.asarray(positions)
        assert self.compiled.agent_bits is not None  # a batch monitor is always grounded
        A, n = self.compiled.agent_bits.shape
        got = f"{p.dtype} {p.shape}"
        ok = p.shape == (self.num_envs, A) and p.dtype.kind in "iu"
        if ok and p.size:
            lo, hi = int(p.min()), int(p.max())
            ok, got = lo >= 0 and hi < n, f"{got} with values {lo}..{hi}"
        if not ok:
            raise HLTLError(f"positions must be an int array of shape ({self.num_envs}, {A}) of "
                            f"map node indices in 0..{n - 1} (agents "
                            f"{', '.join(self.spec.agent_ids)}), got {got}")
        return p.astype(np.int64, copy=False)
