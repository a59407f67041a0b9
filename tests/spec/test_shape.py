"""``spec.shape``: node kinds recognised from formula shapes."""

from __future__ import annotations

import pytest

from hltl_env.logic import parse
from hltl_env.spec import load_spec
from hltl_env.spec.shape import COMPOSITE_KINDS, LEAF_KINDS, is_sequence, node_kind


@pytest.mark.parametrize(("text", "kind"), [
    ("F(a & F b)", "sequence"),
    ("F(a & F(b & F c))", "sequence"),
    ("F a & F b", "any_order"),
    ("F a & F b & F c", "any_order"),
    ("F a | F b", "either"),
    ("F c & (F a | F b) & F x_r2", "either"),  # opp_task3's root
    ("!b U a", "avoid_until"),
    ("(!v U a) & (!v U b)", "avoid_until"),
    ("F(a & F b) & F(a & F c)", "other"),  # a partial order
    ("F a", "other"),
    ("G a", "other"),
    ("F(a & b)", "other"),
])
def test_composite_kinds(text, kind):
    assert node_kind(parse(text), leaf=False) == kind


@pytest.mark.parametrize(("text", "kind"), [
    ("F grocery_r1", "visit"),
    ("F(pet_r1 & pet_r3)", "joint_visit"),
    ("F health_r1 & F pet_r1", "several_visits"),
    ("F(health_r1 & F pet_r1)", "several_visits"),
    ("F(furniture_r1 & !furniture_r3 & (furniture_r1 U (furniture_r1 & furniture_r3)))",
     "wait_for"),
    ("F(a U b)", "other"),
    ("!a U b", "other"),
    ("G a", "other"),
])
def test_leaf_kinds(text, kind):
    assert node_kind(parse(text), leaf=True) == kind


def test_sequence_needs_two_steps_and_propositions():
    assert not is_sequence(parse("F a"))
    assert not is_sequence(parse("F(a & b & F c)"))
    assert not is_sequence(parse("F((a | b) & F c)"))
    assert is_sequence(parse("F(a & F(b & F(c & F d)))"))


def test_shipped_specs():
    kinds = {}
    for name in ("opp_task1", "opp_task2", "opp_task3"):
        s = load_spec(name)
        for n in s.node_ids:
            k = node_kind(s.formulas[n], leaf=not s.children[n])
            assert k in (LEAF_KINDS if not s.children[n] else COMPOSITE_KINDS)
            kinds[f"{name}:{n}"] = k
    assert kinds["opp_task1:t1_1_1"] == "wait_for"
    assert kinds["opp_task1:t1_1_3"] == "joint_visit"
    assert kinds["opp_task1:t1_4"] == "sequence"
    assert kinds["opp_task1:t1"] == "other"  # a partial order
    assert kinds["opp_task2:t1_1_1"] == "any_order"
    assert kinds["opp_task3:t1"] == "either"
