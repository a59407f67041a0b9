"""The formula AST: interning, simplifying constructors (sound for LTLf), NNF, co-safety, printing."""

from __future__ import annotations

import copy
import pickle

import pytest
from hypothesis import given, settings

from hltl_env.logic import (
    FALSE,
    TRUE,
    WX,
    And,
    F,
    G,
    M,
    Not,
    Or,
    R,
    U,
    W,
    X,
    atom,
    evaluate,
    parse,
)

from .strategies import formulas, trace_lists

a, b, c = atom("a"), atom("b"), atom("c")


def test_structurally_equal_formulas_are_the_same_object():
    assert parse("F(a & b)") is F(And(a, b))
    assert hash(parse("G a")) == hash(G(a))


def test_formula_is_immutable():
    with pytest.raises(AttributeError):
        a.op = "F"  # type: ignore[misc]


def test_formula_survives_pickle_and_copy_as_the_same_object():
    f = parse('F("x y" & X b) U !c')
    assert pickle.loads(pickle.dumps(f)) is f
    assert copy.deepcopy(f) is f


def test_and_or_flatten_sort_and_dedupe():
    assert And(b, And(a, b)) is And(a, b)
    assert And(a, b) is And(b, a)
    assert Or(a, Or(b, a)).args == (a, b)


def test_and_or_absorb_constants_and_complements():
    assert And(a, TRUE) is a
    assert And(a, FALSE) is FALSE
    assert Or(a, FALSE) is a
    assert Or(a, TRUE) is TRUE
    assert And(a, Not(a)) is FALSE
    assert Or(a, Not(a)) is TRUE
    assert And() is TRUE and Or() is FALSE


def test_double_negation_and_negated_next_become_weak_next():
    assert Not(Not(a)) is a
    assert Not(X(a)) is WX(Not(a))
    assert Not(WX(a)) is X(Not(a))


def test_idempotent_temporal_operators_collapse():
    assert F(F(a)) is F(a)
    assert G(G(a)) is G(a)
    assert U(a, a) is a and R(a, a) is a and W(a, a) is a and M(a, a) is a


def test_constant_rewrites_are_the_ltlf_sound_ones():
    assert X(FALSE) is FALSE
    assert WX(TRUE) is TRUE
    # X true = "a next position exists", WX false = "this is the last position": not constants.
    assert X(TRUE) is not TRUE
    assert WX(FALSE) is not FALSE
    assert U(TRUE, b) is F(b) and R(FALSE, b) is G(b)
    assert W(a, FALSE) is G(a) and M(a, TRUE) is F(a)
    assert F(TRUE) is TRUE and G(FALSE) is FALSE


def test_aps_and_is_propositional():
    f = parse("F(a & !b) | (c -> a)")
    assert f.aps == frozenset({"a", "b", "c"})
    assert parse("a & (b | !c) -> a xor b").is_propositional()
    assert not parse("a & X b").is_propositional()


def test_nnf_pushes_negation_to_atoms_with_finite_trace_dualities():
    assert str(parse("!F a").nnf()) == "G !a"
    assert str(parse("!(a U b)").nnf()) == "!a R !b"
    assert str(parse("!(a W b)").nnf()) == "!a M !b"
    assert str(parse("!X a").nnf()) == "!X a"  # WX !a, printed in Spot syntax
    assert parse("!(a -> b)").nnf() is And(a, Not(b))


@settings(max_examples=300, deadline=None)
@given(formulas, trace_lists)
def test_nnf_preserves_ltlf_semantics(f, traces):
    g = f.nnf()
    for t in traces:
        assert evaluate(g, t) == evaluate(f, t)


@pytest.mark.parametrize("text", [
    "F(t1_1 & F(t1_2 & F t1_3))", "F t1_1 & (F t1_2 | F t1_3) & F outdoor_r2",
    "F(furniture_r1 & (furniture_r1 U furniture_r3))", "F(!dock_r3 & F dock_r3)",
    "a M b", "X F a", "a & !b", "true", "F(a & X true)",
])
def test_cosafe_formulas_are_recognised(text):
    assert parse(text).is_cosafe()


@pytest.mark.parametrize("text", ["G a", "a R b", "a W b", "WX a", "!F a", "F G a", "!(a U b)"])
def test_non_cosafe_formulas_are_rejected(text):
    assert not parse(text).is_cosafe()


def test_cosafety_is_judged_after_nnf():
    assert parse("!G !a").is_cosafe()  # = F a
    assert parse("!(a R b)").is_cosafe()  # = !a U !b
    assert not parse("!(a -> F b)").is_cosafe()  # = a & G !b


def test_substitute_renames_atoms_and_inserts_formulas():
    f = parse("F(a & F b)")
    assert str(f.substitute({"a": "x"})) == "F(x & F b)"
    assert str(f.substitute({"b": parse("c | d")})) == "F(a & F(c | d))"
    assert f.substitute({"a": TRUE}) is parse("F F b")


def test_printer_quotes_names_spot_would_misread():
    for name in ["F", "G", "X", "U", "W", "R", "M", "N", "true", "false", "xor", "Up", "1",
                 "a b", 'q"uote', "back\\slash", "first_match", "a.b", "a-b"]:
        f = atom(name)
        assert str(f).startswith('"'), name
        assert parse(str(f)) is f


def test_printer_leaves_ordinary_names_bare():
    assert str(parse("F_x & xorb & trueish & t1_1")) == "t1_1 & trueish & xorb & F _x"


def test_printer_parenthesises_nested_binary_operators():
    assert str(parse("a & b | c")) == "c | (a & b)"
    assert str(parse("a U b U c")) == "a U (b U c)"
    assert str(parse("a -> b -> c")) == "a -> (b -> c)"
    assert str(parse("!(a & b)")) == "!(a & b)"


def test_spot_ltlf_spelling_swaps_next_operators():
    f = parse("X a & WX b")
    assert str(f) == "X a & !X !b"
    assert f.to_str(spot_ltlf=True) == "X[!] a & X b"


@settings(max_examples=500, deadline=None)
@given(formulas)
def test_printed_formula_reparses_to_the_same_formula(f):
    assert parse(str(f)) is f
