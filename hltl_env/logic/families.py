"""Scalable formula families for benchmarks and tests (as Spot's ``genltl`` provides).

>>> from hltl_env.logic import translate
>>> from hltl_env.logic.families import and_f, nested_f
>>> nested_f(3), translate(nested_f(3)).num_states
('F(p1 & F(p2 & F p3))', 4)
>>> and_f(3), translate(and_f(3)).num_states
('F p1 & F p2 & F p3', 8)
"""

from __future__ import annotations


def nested_f(n: int) -> str:
    """``F(p1 & F(p2 & ... F pn))``: visit p1, ..., pn in order; a minimal DFA of n + 1 states."""
    text = f"p{n}"
    for i in range(n - 1, 0, -1):
        text = f"p{i} & F({text})" if i < n - 1 else f"p{i} & F {text}"
    return f"F({text})" if n > 1 else f"F {text}"


def and_f(n: int) -> str:
    """``F p1 & ... & F pn`` (genltl's ``--and-f``): any order; 2**n states and 3**n edges."""
    return " & ".join(f"F p{i}" for i in range(1, n + 1))
