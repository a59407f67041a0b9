"""Negation over a task: "never", "stay out of X until 1.1", "after 1.1 never X"."""

from __future__ import annotations

import pytest

from hltl_env.logic import equivalent, parse
from hltl_env.nl.negation import guard
from hltl_env.nl.pipeline import translate
from hltl_env.world import load_map

WORLD = load_map("supermarket")
TWO = {"r1": "dock", "r2": "dock"}


@pytest.mark.parametrize("formula, guarded", [
    ("F a", "!p U (a & !p)"),
    ("F(a & F b)", "!p U (a & !p & (!p U (b & !p)))"),
    ("F a | F b", "(!p U (a & !p)) | (!p U (b & !p))"),
    ("!b U a", "(!b & !p) U (a & !p)"),
])
def test_guard_forbids_the_condition_until_the_formula_is_met(formula, guarded):
    assert equivalent(guard(parse(formula), parse("p")), guarded)


def root(outline: str, agents=TWO) -> str:
    return translate(outline=outline, world=WORLD, agents=agents).formulas["t1"]


def test_global_never_guards_the_parent():
    got = root("1. Shop (Robot_1 must never enter the pet section)\n"
               "  1.1 Robot_1 goes to the grocery section\n"
               "  1.2 Robot_1 goes to the electronics section\n")
    assert equivalent(got, "(!pet_r1 U (t1_1 & !pet_r1)) & (!pet_r1 U (t1_2 & !pet_r1))")


def test_never_at_the_same_time_forbids_the_pair_only():
    got = root("1. Drop off (they must never be at the packing area at the same time)\n"
               "  1.1 Robot_1 goes to the packing area\n  1.2 Robot_2 goes to the packing area\n")
    bad = "(packing_r1 & packing_r2)"
    assert equivalent(got, f"(!{bad} U (t1_1 & !{bad})) & (!{bad} U (t1_2 & !{bad}))")


def test_after_a_task_never_starts_the_letter_after_it():
    got = root("1. Food run (after 1.1, Robot_1 never returns to the grocery section)\n"
               "  1.1 Robot_1 goes to the grocery section\n"
               "  1.2 Robot_1 goes to the health section (after 1.1)\n")
    assert equivalent(got, "F(t1_1 & X(!grocery_r1 U (t1_2 & !grocery_r1)))")


@pytest.mark.parametrize("words", ["Robot_1 must stay out of the packing area until 1.1 is done",
                                   "Robot_1 avoids the packing area until 1.1 is finished",
                                   "Robot_1 keeps away from the packing area until 1.1 is done"])
def test_avoid_until_a_sibling_is_done_is_a_keep_out(words):
    got = root("1. Careful\n  1.1 Robot_2 goes to the packing area\n"
               f"  1.2 Robot_1 goes to the packing area ({words})\n")
    assert equivalent(got, "(!packing_r1 U t1_1) & F t1_2")


def test_a_condition_line_without_tasks_is_a_constraint_on_the_whole_task():
    got = root("1. Shop\n  1.1 Robot_1 goes to the grocery section\n"
               "Condition: Robot_1 must never enter the pet section.\n")
    assert equivalent(got, "!pet_r1 U (t1_1 & !pet_r1)")


def test_not_leaving_a_place_forbids_being_elsewhere():
    got = root("1. Guard (Robot_1 must not leave the dock)\n  1.1 Robot_2 goes to the pet section\n")
    assert equivalent(got, "dock_r1 U (t1_1 & dock_r1)")


def test_a_leaf_avoidance_stays_in_the_leaf():
    tr = translate(outline="1. Go\n  1.1 Robot_2 drives to the garden section (not through the "
                           "pet area)\n", world=WORLD, agents=TWO)
    assert tr.formulas == {"t1": "F t1_1", "t1_1": "(!pet_r2 U outdoor_r2)"}
