"""Reasons a spec has no plan that can be proved before any search, each named plainly.

- an *ordering cycle*: a node's conjuncts ask for child ``a`` before ``b`` (``F(a & F b)``) and,
  through other conjuncts, ``b`` before ``a``; each child is done at one letter only, so no plan
  can do both;
- *one robot in two places at once*: a node needs a letter in which one robot makes true atoms
  that no single node of the map gives it together (``F(health_r1 & grocery_r1)``).

Anything else the searches find out: an unreachable region (the exact search's heuristic is
infinite), or no plan within the budget, which is never reported as unsatisfiable.
"""

from __future__ import annotations

import numpy as np

from hltl_env import budget as work_budget
from hltl_env.errors import PlanError
from hltl_env.logic import Formula
from hltl_env.spec import CompiledSpec


def diagnose_static(spec, world, starts: dict[str, int], semantics: str = "activation"
                    ) -> PlanError | None:
    """The first provable reason there is no plan, as a ``PlanError`` naming the node, or None."""
    for n in spec.node_ids:
        work_budget.check("looking for ordering cycles")
        cycle = ordering_cycle(spec.formulas[n], set(spec.children[n]))
        if cycle:
            order = " before ".join(cycle + [cycle[0]])
            return PlanError(f"no plan: node {n} orders its children in a cycle ({order}); each "
                             "child is done once, so no order of events satisfies it", node=n)
    return None if spec.roles else _two_places(spec, world, semantics)


def _conjuncts(f: Formula) -> list[Formula]:
    return [g for a in f.args for g in _conjuncts(a)] if f.op == "&" else [f]


def ordering_cycle(f: Formula, children: set[str]) -> list[str]:
    """A cycle of "a before b" orders among ``children`` that ``f``'s conjuncts all require
    (``F(a & F(b & ...))`` chains), as a list of child ids; [] when there is none."""
    after: dict[str, set[str]] = {}

    def chain(g: Formula) -> None:
        # g is F(x): x's conjuncts that are children come before every child in the rest
        if g.op != "F":
            return
        parts = _conjuncts(g.args[0])
        now = {p.name for p in parts if p.op == "ap" and p.name in children}
        later = [p for p in parts if not (p.op == "ap" and p.name in children)]
        for p in later:
            ids = {x for x in p.aps if x in children}
            for a in now:
                after.setdefault(a, set()).update(ids)
            chain(p)

    for c in _conjuncts(f):
        chain(c)
    # depth-first search for a cycle
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(a: str) -> list[str]:
        state[a] = 1
        stack.append(a)
        for b in sorted(after.get(a, ())):
            if state.get(b) == 1:
                return stack[stack.index(b):]
            if not state.get(b):
                found = visit(b)
                if found:
                    return found
        stack.pop()
        state[a] = 2
        return []

    for a in sorted(after):
        if not state.get(a):
            found = visit(a)
            if found:
                return list(found)
    return []


def _two_places(spec, world, semantics: str) -> PlanError | None:
    c = CompiledSpec(spec, world, semantics)
    nl = c.node_letters  # (A, N, K): robot i's share of node k's local letter on map node v
    for k, n in enumerate(c.node_ids):
        dfa = c.dfas[k]
        if not any(ab for ab in c.atom_bits[k]):
            continue
        free = 0
        for bit, _ in c.child_bits[k]:
            free |= bit
        shares = [sorted(set(int(x) for x in nl[i, :, k].tolist())) for i in range(nl.shape[0])]

        if _reachable(dfa, shares, free, None):
            continue
        for i, a in enumerate(spec.agent_ids):
            if _reachable(dfa, shares, free, i):
                return PlanError(f"no plan: node {n} needs robot {a} in two places at the same "
                                 f"instant ({spec.nodes[n]}); one robot is on one node at a time "
                                 "-- visit them one after the other, or give one to another robot",
                                 node=n)
    return None


def _reachable(dfa, shares: list[list[int]], free: int, loose: int | None) -> bool:
    """Can the node's automaton accept on letters the robots can make (robot ``loose`` may
    make any combination of its atoms, as if it could be in several places at once)?"""
    letters = {0}
    for i, sh in enumerate(shares):
        if i == loose:
            mask = 0
            for x in sh:
                mask |= x
            sh = _subsets(mask)
        letters = {a | b for a in letters for b in sh}
    letters = {a | f for a in letters for f in _subsets(free)}
    allowed = np.zeros(1 << len(dfa.aps), dtype=bool)
    allowed[sorted(letters)] = True
    return bool(np.isfinite(dfa.distances(allowed)[0]))


def _subsets(mask: int) -> list[int]:
    out, s = [], mask
    while True:
        out.append(s)
        if s == 0:
            return out
        s = (s - 1) & mask
