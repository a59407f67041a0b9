"""LTLf -> minimal complete DFA, symbolically, with BDDs (``dd``; CUDD when available).

Construction (next normal form, no enumeration of letters):

* Every formula ``g`` gets an expansion ``B(g)``: a BDD over the current letter's propositions
  and *obligation* variables ``X h`` (strong: a next position exists and ``h`` holds there) and
  ``WX h`` (weak: no next position, or ``h`` holds there). E.g. ``B(F h) = B(h) | X(F h)``,
  ``B(a U b) = B(b) | (B(a) & X(a U b))``, ``B(G h) = B(h) & WX(G h)``; ``!`` is BDD negation
  (``!X h`` is ``WX !h`` read through the same variable).
* A DFA state is a BDD over obligation variables only. The initial state is ``X phi`` (the
  empty trace is rejected). A state is accepting when it is true with every strong obligation
  false and every weak one true (the trace ends here).
* Successors: substitute each obligation ``v = (X|WX) h`` by ``B(h)`` (vector compose), then
  split the result at the proposition levels (which sit above all obligation variables): the
  sub-BDDs hanging below the proposition levels are the successor states and the paths to them
  are disjoint cubes -- the edge guards. States are canonical up to propositional equivalence.
* Moore partition refinement (over the compiled table when it is small, over guard BDDs
  otherwise) merges the remaining language-equivalent states; states are renumbered in BFS order.
"""

from __future__ import annotations

import functools
from collections import deque
from typing import Any

import numpy as np

from hltl_env import budget
from hltl_env.errors import FormulaError
from hltl_env.logic import formula as fm
from hltl_env.logic.dfa import DFA, Cube, cube_letters
from hltl_env.logic.formula import Formula
from hltl_env.logic.parser import parse

try:  # CUDD is much faster; fall back to the pure-Python BDDs of dd.
    from dd import cudd as _bddmod

    def new_bdd() -> Any:
        b = _bddmod.BDD(memory_estimate=2**18, initial_cache_size=2**8)  # soft targets; grows
        b.configure(reordering=False)
        return b
except ImportError:  # pragma: no cover - depends on the dd build
    from dd import autoref as _bddmod

    def new_bdd() -> Any:
        b = _bddmod.BDD()
        b.configure(reordering=False)
        return b

BACKEND = _bddmod.__name__


def _short(f: Formula) -> str:
    text = str(f)
    return repr(text) if len(text) <= 80 else repr(text[:77] + "...")


def _expansion_children(g: Formula) -> tuple[Formula, ...]:
    """The subformulas whose expansions ``B(g)`` uses, in the order it evaluates them."""
    op = g.op
    if op in ("X", "WX") or not g.args:
        return ()
    if op in ("U", "W", "R", "M"):
        return (g.args[1], g.args[0])
    return g.args
#: Limits of one translation, so a huge formula fails fast with a clear message instead of
#: running for minutes: temporal subformulas (BDD obligation variables) and DFA states.
MAX_OBLIGATIONS = 500
MAX_DFA_STATES = 5000
MAX_EDGE_CUBES = 100_000  # disjoint cubes (edge guard terms) out of one state
#: Largest BDD of one expansion or successor (nodes). Propositions sit above the obligations in
#: the variable order, so a conjunction of n independent ``F p_i`` needs 2**n nodes: the size is
#: checked after every operation, which stops such a formula in well under a second instead of
#: minutes (checking costs at most the operation that built the BDD).
MAX_BDD_NODES = 200_000
# Use the explicit table for minimisation when it has at most this many entries.
_TABLE_MOORE_LIMIT = 1 << 24


class _Builder:
    """One translation: a BDD manager, obligation variables, expansions, the raw automaton."""

    def __init__(self, f: Formula):
        self.f = f
        self.aps = tuple(sorted(f.aps))
        self.k = len(self.aps)
        b = self.bdd = new_bdd()
        self.apnames = [f"p{i}" for i in range(self.k)]
        if self.apnames:
            b.declare(*self.apnames)
        self.apvar = {a: b.var(n) for a, n in zip(self.aps, self.apnames, strict=True)}
        self.obl: dict[tuple[bool, Formula], str] = {}
        self.obl_def: dict[str, tuple[bool, Formula]] = {}
        self.exp: dict[Formula, Any] = {}
        self.split_memo: dict[Any, dict[Any, list[Cube]]] = {}

    # -- expansions ----------------------------------------------------------------------------
    def ob(self, strong: bool, g: Formula) -> Any:
        if strong and g is fm.FALSE:
            return self.bdd.false
        if not strong and g is fm.TRUE:
            return self.bdd.true
        key = (strong, g)
        name = self.obl.get(key)
        if name is None:
            if len(self.obl) >= MAX_OBLIGATIONS:
                raise FormulaError(
                    f"formula {_short(self.f)} is too large to translate: more than "
                    f"{MAX_OBLIGATIONS} temporal subformulas (the limit); split it into nodes")
            name = f"o{len(self.obl)}"
            self.bdd.declare(name)
            self.obl[key] = name
            self.obl_def[name] = key
        return self.bdd.var(name)

    def B(self, g: Formula) -> Any:  # noqa: N802 - the usual name of the expansion
        """The expansion of ``g``: computed children first, iteratively (formulas can be deep),
        in the order a recursive definition would visit them (so obligation variables are
        declared in the same order)."""
        r = self.exp.get(g)
        if r is not None:
            return r
        return fm.memo_postorder(g, _expansion_children, self._expand, self.exp)

    def _expand(self, g: Formula) -> Any:
        b = self.bdd
        e = self.exp
        op = g.op
        if op == "ap":
            r = self.apvar[g.name]  # type: ignore[index]  # an atom always has a name
        elif op == "true":
            r = b.true
        elif op == "false":
            r = b.false
        elif op == "!":
            r = ~e[g.args[0]]
        elif op == "&":
            r = b.true
            for a in g.args:
                r = self.bounded(r & e[a])
        elif op == "|":
            r = b.false
            for a in g.args:
                r = self.bounded(r | e[a])
        elif op == "->":
            r = ~e[g.args[0]] | e[g.args[1]]
        elif op == "<->":
            r = ~b.apply("xor", e[g.args[0]], e[g.args[1]])
        elif op == "xor":
            r = b.apply("xor", e[g.args[0]], e[g.args[1]])
        elif op == "X":
            r = self.ob(True, g.args[0])
        elif op == "WX":
            r = self.ob(False, g.args[0])
        elif op == "F":
            r = e[g.args[0]] | self.ob(True, g)
        elif op == "G":
            r = e[g.args[0]] & self.ob(False, g)
        elif op == "U":
            r = e[g.args[1]] | (e[g.args[0]] & self.ob(True, g))
        elif op == "W":
            r = e[g.args[1]] | (e[g.args[0]] & self.ob(False, g))
        elif op == "R":
            r = e[g.args[1]] & (e[g.args[0]] | self.ob(False, g))
        elif op == "M":
            r = e[g.args[1]] & (e[g.args[0]] | self.ob(True, g))
        else:  # pragma: no cover
            raise AssertionError(op)
        return r

    def bounded(self, u: Any) -> Any:
        """``u``, unless it has more than ``MAX_BDD_NODES`` nodes (then a ``FormulaError``)."""
        if u.dag_size > MAX_BDD_NODES:
            raise FormulaError(
                f"formula {_short(self.f)} is too large to translate: its automaton's "
                f"transition function needs more than {MAX_BDD_NODES} BDD nodes (the limit; "
                f"{self.k} propositions, {len(self.obl)} temporal subformulas); split it into "
                "smaller nodes")
        return u

    # -- states ----------------------------------------------------------------------------------
    def unfold(self, s: Any) -> Any:
        """The state's obligations expanded at the next letter: a BDD over props + obligations."""
        b = self.bdd
        if s == b.true or s == b.false:
            return s
        sub = {v: self.B(self.obl_def[v][1]) for v in b.support(s)}
        return self.bounded(b.let(sub, s))

    def accepting(self, s: Any) -> bool:
        b = self.bdd
        if s == b.true or s == b.false:
            return bool(s == b.true)
        val = {v: not self.obl_def[v][0] for v in b.support(s)}
        return bool(b.let(val, s) == b.true)

    def split(self, u: Any) -> dict[Any, list[Cube]]:
        """Successor BDD -> disjoint cubes, for the paths through the proposition levels.

        Iterative over the proposition levels (a formula may have thousands of propositions).
        """
        memo = self.split_memo.get(u)
        if memo is not None:
            return memo
        b = self.bdd
        k = self.k
        cof: dict[Any, tuple[Any, Any]] = {}

        def children(v: Any) -> tuple[Any, ...]:
            if v == b.true or v == b.false or v.level >= k:
                return ()
            name = self.apnames[v.level]
            pair = cof[v] = (b.let({name: False}, v), b.let({name: True}, v))
            return pair

        def combine(v: Any) -> dict[Any, list[Cube]]:
            if v not in cof:
                return {v: [(0, 0)]}
            bit = 1 << v.level
            res: dict[Any, list[Cube]] = {}
            low, high = cof.pop(v)
            for s, cubes in self.split_memo[low].items():
                res.setdefault(s, []).extend((c | bit, x) for c, x in cubes)
            for s, cubes in self.split_memo[high].items():
                res.setdefault(s, []).extend((c | bit, x | bit) for c, x in cubes)
            if len(res) > MAX_DFA_STATES or sum(map(len, res.values())) > MAX_EDGE_CUBES:
                raise FormulaError(
                    f"formula {_short(self.f)} is too large to translate: one state has more "
                    f"than {MAX_DFA_STATES} successors or {MAX_EDGE_CUBES} edge cubes (the "
                    "limits); split it into smaller nodes")
            return res

        return fm.memo_postorder(u, children, combine, self.split_memo)

    def explore(self) -> tuple[list[bool], list[list[tuple[int, list[Cube]]]]]:
        init = self.ob(True, self.f)
        states = [init]
        index = {init: 0}
        succ: list[list[tuple[int, list[Cube]]]] = []
        i = 0
        while i < len(states):
            budget.check(f"translating {_short(self.f)}")
            row = []
            for s, cubes in self.split(self.unfold(states[i])).items():
                j = index.get(s)
                if j is None:
                    if len(states) >= MAX_DFA_STATES:
                        raise FormulaError(
                            f"formula {_short(self.f)} is too large to translate: its automaton "
                            f"has more than {MAX_DFA_STATES} states (the limit); split it into "
                            "smaller nodes")
                    j = index[s] = len(states)
                    states.append(s)
                row.append((j, cubes))
            succ.append(row)
            i += 1
        return [self.accepting(s) for s in states], succ

    def guard_bdd(self, cubes: list[Cube]) -> Any:
        b = self.bdd
        g = b.false
        for care, value in cubes:
            t = b.true
            for i in range(self.k):
                if care >> i & 1:
                    x = b.var(self.apnames[i])
                    t = t & (x if value >> i & 1 else ~x)
            g = g | t
        return g


def _fill_table(succ: list[list[tuple[int, list[Cube]]]], k: int) -> np.ndarray:
    width = 1 << k
    if width <= 64:  # small alphabets: plain Python beats numpy's per-call overhead
        rows = []
        for row in succ:
            out = [row[0][0]] * width
            for d, cubes in row[1:]:
                for care, value in cubes:
                    for letter in range(width):
                        if letter & care == value:
                            out[letter] = d
            rows.append(out)
        return np.array(rows, dtype=np.int32).reshape(len(succ), width)
    tab = np.empty((len(succ), width), dtype=np.int32)
    for q, row in enumerate(succ):
        if len(row) == 1:
            tab[q, :] = row[0][0]
            continue
        for d, cubes in row:
            for care, value in cubes:
                tab[q, cube_letters(care, value, k)] = d
    return tab


def _moore_rows(acc: list[bool], rows: list[list[int]]) -> np.ndarray:
    """Moore refinement over explicit rows in plain Python (small automata)."""
    block = [1 if a else 0 for a in acc]
    nb = len(set(block))
    while True:
        sigs: dict[tuple[int, ...], int] = {}
        block = [sigs.setdefault((block[q], *[block[d] for d in row]), len(sigs))
                 for q, row in enumerate(rows)]
        if len(sigs) == nb:
            return np.asarray(block, dtype=np.int64)
        nb = len(sigs)


def _moore_table(acc: np.ndarray, tab: np.ndarray) -> np.ndarray:
    """Coarsest partition compatible with acceptance and the table (hashed rows, then checked)."""
    n, width = tab.shape
    if n * width <= 4096:
        return _moore_rows(acc.tolist(), tab.tolist())
    block = acc.astype(np.int64)
    nb = len(np.unique(block))
    w = np.random.default_rng(0x5EED).integers(1, 2**62, size=width, dtype=np.int64)
    while True:
        h = (block[tab] * w).sum(axis=1)
        _, new = np.unique(np.stack([block, h], axis=1), axis=0, return_inverse=True)
        new = new.reshape(-1)
        new_nb = int(new.max()) + 1
        block = new
        if new_nb == nb:
            break
        nb = new_nb
    rep = np.zeros(nb, dtype=np.int64)
    rep[block] = np.arange(n)
    rows = block[tab]
    if not (rows == rows[rep[block]]).all():  # hash collision: astronomically unlikely
        return _moore_exact_table(acc, tab)
    return block


def _moore_exact_table(acc: np.ndarray, tab: np.ndarray) -> np.ndarray:
    block = acc.astype(np.int64)
    nb = len(np.unique(block))
    while True:
        key = np.concatenate([block[:, None], block[tab]], axis=1)
        _, block = np.unique(key, axis=0, return_inverse=True)
        block = block.reshape(-1)
        if int(block.max()) + 1 == nb:
            return block
        nb = int(block.max()) + 1


def _moore_symbolic(bld: _Builder, acc: list[bool],
                    succ: list[list[tuple[int, list[Cube]]]]) -> np.ndarray:
    """Moore refinement with edge guards as BDDs (for alphabets too large for a table)."""
    guards = [[(d, bld.guard_bdd(c)) for d, c in row] for row in succ]
    block = [1 if a else 0 for a in acc]
    nb = len(set(block))
    while True:
        sigs: dict[Any, int] = {}
        new = []
        for q, row in enumerate(guards):
            per: dict[int, Any] = {}
            for d, g in row:
                bd = block[d]
                per[bd] = per[bd] | g if bd in per else g
            sig = (block[q], frozenset(per.items()))
            new.append(sigs.setdefault(sig, len(sigs)))
        block = new
        if len(sigs) == nb:
            return np.asarray(block, dtype=np.int64)
        nb = len(sigs)


def _quotient(f: Formula, aps: tuple[str, ...], acc: list[bool],
              succ: list[list[tuple[int, list[Cube]]]], block: np.ndarray,
              tab: np.ndarray | None) -> DFA:
    """The automaton of the partition, states renumbered in BFS order from the initial block."""
    nb = int(block.max()) + 1
    rep = [-1] * nb
    for q in range(len(block) - 1, -1, -1):
        rep[int(block[q])] = q
    rows: list[list[tuple[int, list[Cube]]]] = []
    for b in range(nb):
        merged: dict[int, list[Cube]] = {}
        for d, cubes in succ[rep[b]]:
            merged.setdefault(int(block[d]), []).extend(cubes)
        rows.append(sorted(merged.items(), key=lambda dc: min(v for _, v in dc[1])))
    order = [int(block[0])]
    new_id = {order[0]: 0}
    queue = deque(order)
    while queue:
        b = queue.popleft()
        for d, _ in rows[b]:
            if d not in new_id:
                new_id[d] = len(order)
                order.append(d)
                queue.append(d)
    new_succ = [[(new_id[d], c) for d, c in rows[b]] for b in order]
    new_acc = [acc[rep[b]] for b in order]
    new_tab = None
    if tab is not None:
        relabel = np.empty(nb, dtype=np.int32)
        for b, i in new_id.items():
            relabel[b] = i
        new_tab = relabel[block[tab[[rep[b] for b in order]]]]
    return DFA(f, aps, new_acc, new_succ, table=new_tab)


def _build(f: Formula, minimize: bool) -> DFA:
    bld = _Builder(f)
    acc, succ = bld.explore()
    k, n = bld.k, len(acc)
    use_table = k <= 12 and n * (1 << k) <= _TABLE_MOORE_LIMIT
    tab = _fill_table(succ, k) if use_table else None
    if not minimize:
        return DFA(f, bld.aps, acc, succ, table=tab)
    if n == 1:
        block = np.zeros(1, dtype=np.int64)
    elif tab is not None:
        block = _moore_table(np.asarray(acc), tab)
    else:
        block = _moore_symbolic(bld, acc, succ)
    return _quotient(f, bld.aps, acc, succ, block, tab)


@functools.lru_cache(maxsize=16384)  # more than a spec's nodes: a big spec translates once
def _translate_cached(f: Formula, minimize: bool) -> DFA:
    return _build(f, minimize)


def translate(f: Formula | str, *, minimize: bool = True) -> DFA:
    """The minimal complete DFA of an LTLf formula (cached; a string is parsed first).

    ``minimize=False`` returns the raw automaton of the construction (for testing that
    minimisation preserves the language).
    """
    if isinstance(f, str):
        f = parse(f)
    elif not isinstance(f, Formula):
        raise FormulaError(f"translate() needs a Formula or a formula string, not "
                           f"{type(f).__name__}")
    return _translate_cached(f, bool(minimize))


def _cache_clear() -> None:
    _translate_cached.cache_clear()
    parse.cache_clear()  # type: ignore[attr-defined]


translate.cache_clear = _cache_clear  # type: ignore[attr-defined]
translate.cache_info = _translate_cached.cache_info  # type: ignore[attr-defined]


def equivalent(f: Formula | str, g: Formula | str) -> bool:
    """Whether ``f`` and ``g`` accept the same finite traces (the DFA of ``f xor g`` is empty)."""
    f, g = (parse(x) if isinstance(x, str) else x for x in (f, g))
    for x in (f, g):
        if not isinstance(x, Formula):
            raise FormulaError(f"equivalent() needs Formulas or formula strings, not "
                               f"{type(x).__name__}")
    if f is g:
        return True
    return not translate(fm.Xor(f, g)).accepting.any()
