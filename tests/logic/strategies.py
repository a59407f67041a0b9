"""Hypothesis strategies shared by the logic tests: random formulas over four atoms, traces."""

from __future__ import annotations

import random

from hypothesis import strategies as st

from hltl_env.logic import formula as fm

ATOMS = ("a", "b", "c", "d")
UNARY = ("!", "X", "WX", "F", "G")
BINARY = ("&", "|", "->", "<->", "xor", "U", "R", "W", "M")

leaves = st.one_of(
    st.sampled_from(ATOMS).map(fm.atom),
    st.sampled_from([fm.TRUE, fm.FALSE]),
)


def _extend(children: st.SearchStrategy) -> st.SearchStrategy:
    unary = st.tuples(st.sampled_from(UNARY), children).map(
        lambda t: fm._BUILDERS[t[0]](t[1]))
    binary = st.tuples(st.sampled_from(BINARY), children, children).map(
        lambda t: fm._BUILDERS[t[0]](t[1], t[2]))
    return st.one_of(unary, binary)


formulas = st.recursive(leaves, _extend, max_leaves=8)
letters = st.frozensets(st.sampled_from(ATOMS))
traces = st.lists(letters, min_size=0, max_size=7)


def _random_traces(seed: int, count: int = 30, max_len: int = 7) -> list[list[frozenset[str]]]:
    rng = random.Random(seed)
    out = [[]]  # always include the empty trace
    for _ in range(count - 1):
        n = rng.randint(1, max_len)
        out.append([frozenset(x for x in ATOMS if rng.random() < 0.5) for _ in range(n)])
    return out


# Many traces per example, generated from one drawn seed (drawing each letter through hypothesis
# costs more than the whole check).
trace_lists = st.integers(0, 2**32 - 1).map(_random_traces)
