"""Ordering words without task numbers: First / Then / After that / Finally / (first) / (last)."""

from __future__ import annotations

import pytest

from hltl_env.errors import TranslationError
from hltl_env.logic import equivalent
from hltl_env.nl.pipeline import translate
from hltl_env.world import load_map

WORLD = load_map("supermarket")


def root(*lines: str) -> str:
    outline = "1. Round\n" + "".join(f"  - {x}\n" for x in lines)
    return translate(outline=outline, world=WORLD, agents={"r1": "dock", "r2": "dock"}
                     ).formulas["t1"]


@pytest.mark.parametrize("lines, formula", [
    (["1.1 First, Robot_1 goes to the grocery section", "1.2 After that, Robot_1 goes to the "
      "pharmacy", "1.3 Finally, Robot_1 goes to the checkout"], "F(t1_1 & F(t1_2 & F t1_3))"),
    (["1.1 Robot_1 goes to the electronics section", "1.2 Robot_1 goes to the outdoor section",
      "1.3 Robot_1 goes to the packing area (last)"], "F(t1_1 & F t1_3) & F(t1_2 & F t1_3)"),
    (["1.1 Robot_1 goes to the pharmacy (first)", "1.2 Robot_1 goes to the grocery section",
      "1.3 Robot_1 goes to the pet section"], "F(t1_1 & F t1_2) & F(t1_1 & F t1_3)"),
    (["1.1 Robot_1 goes to the health section", "1.2 Robot_1 then goes to the checkout area"],
     "F(t1_1 & F t1_2)"),
    (["1.1 Robot_1 goes to the health section", "1.2 Next, Robot_2 goes to the loading bay"],
     "F(t1_1 & F t1_2)"),
    (["1.1 Robot_1 goes to the pet section", "1.2 Robot_1 heads to the dock at the very end"],
     "F(t1_1 & F t1_2)"),
    # "then" after a place joins places inside the leaf, not siblings
    (["1.1 Robot_1 goes to the pet section, then the dock", "1.2 Robot_2 goes to the dock"],
     "F t1_1 & F t1_2"),
    # an ordinal robot is no ordering word
    (["1.1 The first robot goes to the health area", "1.2 The second robot goes to the dock"],
     "F t1_1 & F t1_2"),
])
def test_ordering_words_order_the_siblings(lines, formula):
    assert equivalent(root(*lines), formula)


def test_then_on_the_first_sibling_asks_after_which_task():
    with pytest.raises(TranslationError, match="says 'Then' but is the first of its siblings"):
        root("1.1 Then Robot_1 goes to the pet section", "1.2 Robot_1 goes to the dock")


@pytest.mark.parametrize("lines", [
    ["1.1 First Robot_1 picks up medicine", "1.2 Second, Robot_1 takes it to the checkout"],
    ["1.1 Robot_1 goes to the pharmacy", "1.2 Robot_1 goes back to the loading bay afterwards"],
])
def test_ordinals_and_a_trailing_afterwards_follow_the_sibling_above(lines):
    assert equivalent(root(*lines), "F(t1_1 & F t1_2)")
