"""The lexical grounding of leaves and the checks on LLM leaf formulas."""

from __future__ import annotations

import pytest

from hltl_env.logic import equivalent
from hltl_env.nl.grounding import GroundingError, Lexicon, check_leaf_formula, ground_leaf
from hltl_env.nl.tree import parse_outline
from hltl_env.world import load_map

WORLD = load_map("supermarket")
LEX3 = Lexicon.from_world(WORLD, {"r1": "dock", "r2": "dock", "r3": "dock"})
LEX1 = Lexicon.from_world(WORLD, {"r1": "dock"})


def leaf(text: str, lex=LEX3, parent: str = "Do it", cond: str = "") -> str:
    c = f" ({cond})" if cond else ""
    tree = parse_outline(f"1. {parent}{c}\n  1.1 {text}\n")
    return ground_leaf(tree, "1.1", lex).formula


@pytest.mark.parametrize("text, formula", [
    ("Robot_1 goes to the medicine area", "F health_r1"),
    ("Collect pharmaceutical items", "F health_r1"),
    ("Collect groceries", "F grocery_r1"),
    # The start region is a place like any other: a leaf starts only when it is needed.
    ("Move to the docking zone", "F dock_r1"),
    ("Go to the dock, then the pet area", "F(dock_r1 & F pet_r1)"),
    ("Collect furniture and outdoor goods", "F furniture_r1 & F outdoor_r1"),
    ("Visit the pet aisle, then the electronics section", "F(pet_r1 & F electronics_r1)"),
    ("Go to the grocery or the health area", "F grocery_r1 | F health_r1"),
    ("Reach the packing zone while avoiding the pet area", "!pet_r1 U packing_r1"),
    ("Go to packing after visiting the furniture area", "F(furniture_r1 & F packing_r1)"),
])
def test_lexical_grounding(text, formula):
    assert equivalent(leaf(text, LEX1), formula)


def test_robot_comes_from_the_leaf_or_its_ancestors():
    assert leaf("Collect medicine", parent="Robot_3 tasks") == "F health_r3"
    assert leaf("Robot_1 and Robot_3 retrieve furniture together") == \
        "F(furniture_r1 & furniture_r3)"
    assert leaf("Robot_1 goes to the furniture area",
                cond="Robot_1 will remain in the furniture area until Robot_3 arrives") == \
        "F(furniture_r1 & !furniture_r3 & (furniture_r1 U (furniture_r1 & furniture_r3)))"


@pytest.mark.parametrize("text, message", [
    ("Robot_1 visits the bakery", r"names no place of the map \(known: "),
    ("Robot_4 goes to the pet area", r"Robot_4 is not one of the agents"),
    ("Go to the pet area", r"names no robot, and there are 3"),
])
def test_grounding_errors(text, message):
    with pytest.raises(GroundingError, match=message):
        leaf(text)


def test_mapless_propositions():
    lex = Lexicon({}, {}, {"plates_lower": "", "cups_upper": "", "plates_upper": ""})
    assert leaf("Put plates into the lower rack", lex) == "F plates_lower"


@pytest.mark.parametrize("formula, message", [
    ("F (pet_r1 &", "does not parse"),
    ("F furnture_r1", "did you mean 'furniture_r1'"),
    ("G pet_r1", "not co-safe"),
    ("F t1_2", "may not mention task"),
])
def test_leaf_formula_checks(formula, message):
    with pytest.raises(GroundingError, match=message):
        check_leaf_formula("1.1", formula, LEX1, composite=["t1", "t1_2"])


@pytest.mark.parametrize("text", [
    "Robot_1 goes to the furniture section and does not visit the pet area on the way",
    "Robot_1 goes to the furniture section, but don't enter the pet area",
    "Robot_1 heads to the furniture section and keeps away from the pet area",
    "Robot_1 goes to the furniture section; it must not go through the pet area",
    "Robot_1 goes to the furniture section (not through the pet area)",
    "Robot_1 goes to the furniture section without entering the pet area",
    "Robot_1 goes to the furniture section, steering clear of the pet area",
    "Robot_1 reaches the furniture section; it is not allowed to enter the pet area",
    "Robot_1 goes to the furniture section, skipping the pet area",
])
def test_every_common_negation_is_an_avoidance(text):
    tree = parse_outline(f"1. Do it\n  1.1 {text}\n")
    assert equivalent(ground_leaf(tree, "1.1", LEX1).formula, "!pet_r1 U furniture_r1")


@pytest.mark.parametrize("text, formula", [
    ("Both robots go to the packing area", "F packing_r1 & F packing_r2 & F packing_r3"),
    ("Each robot returns to the dock", "F dock_r1 & F dock_r2 & F dock_r3"),
    ("Any robot inspects the health section", "F health_r1 | F health_r2 | F health_r3"),
    ("One of the robots goes to the outdoor section", "F outdoor_r1 | F outdoor_r2 | F outdoor_r3"),
    ("Finally, both robots meet at the packing area", "F(packing_r1 & packing_r2 & packing_r3)"),
])
def test_team_words_are_roles_over_the_agents(text, formula):
    assert equivalent(leaf(text), formula)


@pytest.mark.parametrize("text, formula", [
    ("Robot_1 visits the electronics section twice",
     "F(electronics_r1 & F(!electronics_r1 & F electronics_r1))"),
    ("Robot_1 goes to the packing area two times", "F(packing_r1 & F(!packing_r1 & F packing_r1))"),
    ("Robot_1 goes to the grocery section at least 3 times",
     "F(grocery_r1 & F(!grocery_r1 & F(grocery_r1 & F(!grocery_r1 & F grocery_r1))))"),
    ("Robot_1 goes to the packing area (otherwise go to the dock)", "F packing_r1 | F dock_r1"),
    ("Robot_1 ends at the electronics section or the loading bay", "F electronics_r1 | F dock_r1"),
    ("Robot_1 picks up plants in the garden section", "F outdoor_r1"),
    ("Robot_1 goes to the checkout area", "F packing_r1"),
])
def test_counts_otherwise_and_map_synonyms(text, formula):
    assert equivalent(leaf(text, LEX1), formula)


@pytest.mark.parametrize("text, message", [
    ("Robot_1 goes to the pet section at most twice", "'at most twice' .* is not co-safe"),
    ("Robot_1 goes to the pet section and the dock twice", "a count applies to one place"),
    ("Robot_1 goes to the grocey section", r"names no place of the map \(did you mean 'grocery'"),
    ("Robot_1 goes to the bakery section", r"names no place of the map \(known: appliances"),
])
def test_counts_that_are_not_co_safe_and_unknown_places_fail(text, message):
    with pytest.raises(GroundingError, match=message):
        leaf(text, LEX1)


@pytest.mark.parametrize("text, formula", [
    ("Robot_2 brings snacks from the grocery section to the checkout",
     "F(grocery_r2 & F packing_r2)"),
    ("Robot_1 stops at the pharmacy on the way to the electronics section",
     "F(health_r1 & F electronics_r1)"),
    ("Robot_1 fetches a gift from the electronics section", "F electronics_r1"),
    ("Either Robot_1 or Robot_2 should fetch the medicine", "F health_r1 | F health_r2"),
    ("Robot_1 waits at the packing area until Robot_2 comes",
     "F(packing_r1 & !packing_r2 & (packing_r1 U (packing_r1 & packing_r2)))"),
    ("Robot_1 leaves through the loading bay", "F dock_r1"),
])
def test_routes_alternative_robots_and_waiting_in_a_leaf(text, formula):
    assert equivalent(leaf(text), formula)


def test_a_second_action_after_and_is_in_order():
    assert equivalent(leaf("Robot_1 picks up a TV from the electronics section and drops it at "
                           "the checkout"), "F(electronics_r1 & F packing_r1)")
    assert equivalent(leaf("Robot_1 visits the grocery section and the pet aisle"),
                      "F grocery_r1 & F pet_r1")


def test_two_robots_doing_different_things_are_two_tasks():
    with pytest.raises(GroundingError, match="has Robot_1 doing something else than Robot_3"):
        leaf("Robot_3 goes to the dock after Robot_1 has been to the checkout")
