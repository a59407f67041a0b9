"""Complete DFAs with symbolic edges over a formula's own propositions, compiled to numpy tables.

A letter is an int packing the truth values of ``dfa.aps`` (sorted): bit ``i`` is ``aps[i]``.
Each state's outgoing edges are stored as disjoint cubes ``(care, value)`` over those bits (the
letters ``l`` with ``l & care == value``); ``dfa.table`` is filled from them on first use.
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Iterable, Sequence
from collections.abc import Set as AbstractSet

import numpy as np

from hltl_env.errors import HLTLError
from hltl_env.logic import formula as fm
from hltl_env.logic.formula import Formula

MAX_TABLE_APS = 20
Cube = tuple[int, int]  # (care mask, value bits)


@functools.lru_cache(maxsize=4096)
def _submasks(free: int) -> np.ndarray:
    out = np.zeros(1, dtype=np.int64)
    bit = 1
    while bit <= free:
        if free & bit:
            out = np.concatenate((out, out | bit))
        bit <<= 1
    out.setflags(write=False)
    return out


def cube_letters(care: int, value: int, k: int) -> np.ndarray:
    """All letters over ``k`` bits matching the cube, as an int64 array."""
    letters: np.ndarray = _submasks(((1 << k) - 1) & ~care) | value
    return letters


def merge_cubes(cubes: Iterable[Cube], limit: int = 64) -> list[Cube]:
    """A smaller cover of the same letters: merge cubes differing in one bit, drop absorbed ones."""
    cur = set(cubes)
    if len(cur) > limit:
        return sorted(cur)
    while True:
        new = set(cur)
        for c1, v1 in cur:
            for c2, v2 in cur:
                if c1 == c2 and v1 < v2:
                    d = v1 ^ v2
                    if d & (d - 1) == 0:
                        new.add((c1 & ~d, v1 & ~d))
        res = {q for q in new
               if not any(p != q and (p[0] & q[0]) == p[0] and (q[1] & p[0]) == p[1] for p in new)}
        if res == cur:
            return sorted(cur, key=lambda cv: (bin(cv[0]).count("1"), cv[1], cv[0]))
        cur = res


def cubes_to_formula(cubes: Iterable[Cube], aps: Sequence[str]) -> Formula:
    """The propositional formula (sum of products) of a set of cubes."""
    terms = []
    for care, value in cubes:
        lits = []
        for i, name in enumerate(aps):
            if care >> i & 1:
                a = fm.atom(name)
                lits.append(a if value >> i & 1 else fm.Not(a))
        terms.append(fm.And(*lits))
    return fm.Or(*terms)


def _hoa_label(cubes: Sequence[Cube], k: int) -> str:
    terms = []
    for care, value in cubes:
        lits = [(str(i) if value >> i & 1 else f"!{i}") for i in range(k) if care >> i & 1]
        terms.append("&".join(lits) or "t")
    if not terms:
        return "f"
    return " | ".join(terms) if len(terms) > 1 else terms[0]


def _hoa_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


class DFA:
    """A minimal complete DFA over finite words (LTLf). Build it with :func:`translate`.

    Attributes: ``formula``, ``aps`` (sorted; letter bit ``i`` <-> ``aps[i]``), ``num_states``,
    ``initial`` (always 0; states are numbered in BFS order), ``accepting`` (bool array),
    ``distance`` (float array: fewest letters to reach acceptance, 0 if accepting, inf for traps),
    ``edges`` (``(src, dst, guard)`` with one edge per pair, guards in Spot syntax) and ``table``
    (``int32[num_states, 2**len(aps)]``, built on first use).
    """

    initial = 0

    def __init__(self, formula: Formula, aps: Sequence[str], accepting: Sequence[bool],
                 succ: Sequence[Sequence[tuple[int, Sequence[Cube]]]],
                 table: np.ndarray | None = None):
        self.formula = formula
        self.aps: tuple[str, ...] = tuple(aps)
        self.num_states = len(accepting)
        self.accepting = np.asarray(accepting, dtype=bool)
        self.accepting.setflags(write=False)
        self._succ = [tuple((int(d), tuple(c)) for d, c in row) for row in succ]
        self._bit = {a: 1 << i for i, a in enumerate(self.aps)}
        if table is not None:
            table = np.ascontiguousarray(table, dtype=np.int32)
            table.setflags(write=False)
            self.__dict__["table"] = table
        self.distance = self._bfs_distance([{d for d, _ in row} for row in self._succ])

    # ---- structure --------------------------------------------------------------------------
    @property
    def num_letters(self) -> int:
        return 1 << len(self.aps)

    @functools.cached_property
    def edges(self) -> list[tuple[int, int, str]]:
        """``(src, dst, guard)`` for every connected pair; the guard is a Spot-syntax formula."""
        return [(q, d, str(cubes_to_formula(merge_cubes(c), self.aps)))
                for q, row in enumerate(self._succ) for d, c in sorted(row)]

    def edge_cubes(self, q: int) -> tuple[tuple[int, tuple[Cube, ...]], ...]:
        """State ``q``'s edges as ``(dst, cubes)``; the cubes of all edges partition the letters."""
        return self._succ[q]

    @functools.cached_property
    def table(self) -> np.ndarray:
        """``next = table[state, letter]`` (int32), for stepping by one lookup."""
        k = len(self.aps)
        if k > MAX_TABLE_APS:
            raise HLTLError(
                f"formula {self.formula} has {k} atomic propositions; a transition table over "
                f"2**{k} letters is too large (at most {MAX_TABLE_APS} propositions); split it "
                "into smaller nodes or use dfa.step()")
        tab = np.empty((self.num_states, 1 << k), dtype=np.int32)
        for q, row in enumerate(self._succ):
            for d, cubes in row:
                for care, value in cubes:
                    tab[q, cube_letters(care, value, k)] = d
        tab.setflags(write=False)
        return tab

    # ---- running ----------------------------------------------------------------------------
    def letter(self, true_aps: Iterable[str]) -> int:
        """Pack a set of true propositions into a letter; names outside ``aps`` are ignored."""
        bit = self._bit
        return sum(bit.get(a, 0) for a in set(true_aps))

    def step(self, q: int, letter: int) -> int:
        """The successor of state ``q`` on a packed letter."""
        if len(self.aps) <= MAX_TABLE_APS:
            return int(self.table[q, letter])
        for d, cubes in self._succ[q]:
            for care, value in cubes:
                if letter & care == value:
                    return d
        raise ValueError(f"letter {letter} out of range")  # pragma: no cover

    def run(self, trace: Iterable[AbstractSet[str] | int], q: int = 0) -> int:
        """The state reached from ``q`` after reading ``trace`` (sets of true atoms, or letters)."""
        for x in trace:
            q = self.step(q, x if isinstance(x, (int, np.integer)) else self.letter(x))
        return q

    def accepts(self, trace: Sequence[AbstractSet[str] | int]) -> bool:
        """LTLf acceptance of a finite trace (the empty trace is never accepted)."""
        return bool(self.accepting[self.run(trace)])

    # ---- distances ----------------------------------------------------------------------------
    def _bfs_distance(self, succs: Sequence[set[int]]) -> np.ndarray:
        pred: list[list[int]] = [[] for _ in range(self.num_states)]
        for q, ds in enumerate(succs):
            for d in ds:
                pred[d].append(q)
        dist = np.full(self.num_states, np.inf)
        queue = deque(int(q) for q in np.flatnonzero(self.accepting))
        for q in queue:
            dist[q] = 0.0
        while queue:
            q = queue.popleft()
            for p in pred[q]:
                if dist[p] == np.inf:
                    dist[p] = dist[q] + 1
                    queue.append(p)
        return dist

    def distances(self, allowed: np.ndarray | None = None) -> np.ndarray:
        """Distance to acceptance using only letters where ``allowed[letter]`` (all if None)."""
        if allowed is None:
            return self.distance.copy()
        allowed = np.asarray(allowed, dtype=bool)
        if allowed.shape != (self.num_letters,):
            raise HLTLError(f"allowed must be a bool array of length {self.num_letters}")
        tab = self.table[:, allowed]
        return self._bfs_distance([set(np.unique(tab[q]).tolist()) for q in range(self.num_states)])

    # ---- export -------------------------------------------------------------------------------
    def to_hoa(self) -> str:
        """HOA v1 text. This is an automaton over *finite* words.

        HOA has no acceptance name for finite words; like Spot's ``ltl2tgba --ltlf`` output
        ("Büchi acceptance but should be interpreted using finite automata semantics") we write
        ``acc-name: Buchi`` / ``Acceptance: 1 Inf(0)`` with state-based marks ``{0}`` on the
        accepting (final) states.
        """
        k = len(self.aps)
        lines = ["HOA: v1", f"name: {_hoa_str(str(self.formula))}",
                 f"States: {self.num_states}", "Start: 0",
                 "AP: " + " ".join([str(k)] + [_hoa_str(a) for a in self.aps]),
                 "acc-name: Buchi", "Acceptance: 1 Inf(0)",
                 "properties: trans-labels explicit-labels state-acc deterministic complete",
                 "--BODY--"]
        for q, row in enumerate(self._succ):
            lines.append(f"State: {q}" + (" {0}" if self.accepting[q] else ""))
            for d, cubes in sorted(row):
                lines.append(f"[{_hoa_label(merge_cubes(cubes), k)}] {d}")
        lines.append("--END--")
        return "\n".join(lines) + "\n"

    def to_dot(self) -> str:
        """Graphviz DOT text; accepting states are double circles, traps are grey."""
        def esc(s: str) -> str:
            return s.replace("\\", "\\\\").replace('"', '\\"')

        lines = [f'digraph "{esc(str(self.formula))}" {{', "  rankdir=LR;",
                 '  node [shape=circle, fontname="Helvetica"];',
                 "  __init [shape=point, label=\"\"];", "  __init -> 0;"]
        for q in range(self.num_states):
            attrs = ["shape=doublecircle"] if self.accepting[q] else []
            if self.distance[q] == np.inf:
                attrs.append("style=filled, fillcolor=lightgrey")
            if attrs:
                lines.append(f"  {q} [{', '.join(attrs)}];")
        for q, d, g in self.edges:
            lines.append(f'  {q} -> {d} [label="{esc(g)}"];')
        lines.append("}")
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        return (f"DFA({str(self.formula)!r}, states={self.num_states}, aps={list(self.aps)}, "
                f"accepting={np.flatnonzero(self.accepting).tolist()})")
