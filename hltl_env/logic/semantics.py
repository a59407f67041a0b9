"""LTLf reference semantics on explicit finite traces (the oracle the automata are tested against).

A trace is a sequence of letters; each letter is the set of atomic propositions true at that
position. Semantics (De Giacomo & Vardi): the empty trace is never accepted; ``X`` is strong (a
next position must exist), ``WX`` weak; ``G``, ``R``, ``W`` only look up to the last position.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from typing import Any

from hltl_env.argtypes import ArgumentError
from hltl_env.logic.formula import Formula
from hltl_env.logic.parser import parse


def evaluate(f: Formula | str, trace: Sequence[AbstractSet[str]]) -> bool:
    """Whether the finite ``trace`` satisfies ``f`` at position 0 (False for the empty trace)."""
    if isinstance(f, str):
        f = parse(f)
    if not isinstance(f, Formula):
        raise ArgumentError(f"evaluate() needs a Formula or a formula string, got "
                            f"{type(f).__name__}")
    trace = _letters(trace)
    n = len(trace)
    if n == 0:
        return False
    vals: dict[Formula, list[bool]] = {}
    for g in f.subformulas():
        vals[g] = _eval_node(g, trace, n, vals)
    return vals[f][0]


def _letters(trace: Any) -> list[AbstractSet[str]]:
    """The trace as a list of sets of proposition names (a string is not a letter: ``"a" in
    "ab"`` would test a substring)."""
    if isinstance(trace, str | bytes | Mapping) or not isinstance(trace, Iterable):
        raise ArgumentError(f"evaluate() trace must be a sequence of letters (sets of "
                            f"proposition names), got {type(trace).__name__}")
    out = []
    for i, letter in enumerate(trace):
        if isinstance(letter, str | bytes | Mapping) or not isinstance(letter, Iterable) or \
                not all(isinstance(a, str) for a in letter):
            raise ArgumentError(f"evaluate() trace[{i}] must be a set of proposition names "
                                f"(strings), got {type(letter).__name__} {letter!r:.40}")
        out.append(letter if isinstance(letter, AbstractSet) else frozenset(letter))
    return out


def _eval_node(g: Formula, trace: Sequence[AbstractSet[str]], n: int,
               vals: dict[Formula, list[bool]]) -> list[bool]:
    op = g.op
    if op == "ap":
        return [g.name in letter for letter in trace]
    if op == "true":
        return [True] * n
    if op == "false":
        return [False] * n
    a = vals[g.args[0]]
    if op == "!":
        return [not v for v in a]
    if op == "X":
        return a[1:] + [False]
    if op == "WX":
        return a[1:] + [True]
    out = [False] * n
    if op == "F":
        acc = False
        for i in range(n - 1, -1, -1):
            acc = acc or a[i]
            out[i] = acc
        return out
    if op == "G":
        acc = True
        for i in range(n - 1, -1, -1):
            acc = acc and a[i]
            out[i] = acc
        return out
    if op in ("&", "|"):
        cols = [vals[c] for c in g.args]
        fn = all if op == "&" else any
        return [fn(c[i] for c in cols) for i in range(n)]
    b = vals[g.args[1]]
    if op == "->":
        return [(not x) or y for x, y in zip(a, b, strict=True)]
    if op == "<->":
        return [x == y for x, y in zip(a, b, strict=True)]
    if op == "xor":
        return [x != y for x, y in zip(a, b, strict=True)]
    # Binary temporal operators, by their one-step unfoldings read right to left.
    # After the last position: U, M need the future (False); R, W are satisfied (True).
    nxt = op in ("R", "W")
    # U: b | (a & X(a U b)); W: b | (a & WX(a W b)); R: b & (a | WX(a R b)); M: b & (a | X(a M b)).
    until_like = op in ("U", "W")
    for i in range(n - 1, -1, -1):
        nxt = (b[i] or (a[i] and nxt)) if until_like else (b[i] and (a[i] or nxt))
        out[i] = nxt
    return out
