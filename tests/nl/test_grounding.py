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
