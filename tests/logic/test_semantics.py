"""The LTLf reference semantics on explicit finite traces."""

from __future__ import annotations

import pytest

from hltl_env.logic import evaluate, parse

A, B, NONE, AB = {"a"}, {"b"}, set(), {"a", "b"}


def test_empty_trace_is_never_accepted():
    for text in ["true", "G a", "!a", "WX false", "a W b"]:
        assert not evaluate(parse(text), [])


def test_strong_next_needs_a_next_position():
    assert not evaluate(parse("X true"), [NONE])
    assert evaluate(parse("X true"), [NONE, NONE])
    assert evaluate(parse("X a"), [NONE, A])


def test_weak_next_holds_at_the_last_position():
    assert evaluate(parse("WX false"), [NONE])
    assert not evaluate(parse("WX false"), [NONE, NONE])
    assert not evaluate(parse("N a"), [NONE, B])


@pytest.mark.parametrize(("text", "trace", "expected"), [
    ("G a", [A, A], True),
    ("G a", [A, NONE], False),
    ("F a", [NONE, NONE, A], True),
    ("F a", [NONE, NONE], False),
    ("a U b", [A, A, B], True),
    ("a U b", [A, A], False),           # U needs b eventually
    ("a W b", [A, A], True),            # W is satisfied at the trace end
    ("b R a", [A, A], True),            # R only looks up to the end
    ("b R a", [A, NONE], False),
    ("b R a", [A, AB, NONE], True),     # released by b
    ("b M a", [A, A], False),           # M needs the release
    ("b M a", [A, AB, NONE], True),
    ("G(a -> X b)", [A, B], True),
    ("G(a -> X b)", [B, A], False),     # strong X at the end
    ("G(a -> WX b)", [B, A], True),
    ("a xor b", [AB], False),
    ("a <-> b", [NONE], True),
])
def test_operators_on_small_traces(text, trace, expected):
    assert evaluate(parse(text), trace) is expected


def test_evaluate_accepts_formula_text_and_ignores_unknown_atoms():
    assert evaluate("F(a & F b)", [{"a", "zzz"}, {"b"}])
