"""A sibling named by its place: rewritten into its task number before the readers run."""

from __future__ import annotations

from hltl_env.nl.grounding import Lexicon
from hltl_env.nl.references import resolve_place_references
from hltl_env.nl.tree import parse_outline
from hltl_env.world import load_map

LEX = Lexicon.from_world(load_map("supermarket"), {"r1": "dock"})


def test_a_place_named_sibling_becomes_its_number():
    tree = parse_outline("1. Delivery\n  1.1 Robot_1 goes to the electronics section\n"
                         "  1.2 Robot_1 goes to the packing area (only after the electronics "
                         "section is done)\n")
    assert resolve_place_references(tree, LEX)["1.2"].condition == "only after 1.1 is done"


def test_an_ambiguous_place_reference_is_left_alone():
    tree = parse_outline("1. Job\n  1.1 Robot_1 goes to the pet section\n"
                         "  1.2 Robot_1 goes to the pet section and the dock\n"
                         "  1.3 Robot_1 goes to packing (after the bakery is done)\n")
    assert resolve_place_references(tree, LEX)["1.3"].condition == "after the bakery is done"
