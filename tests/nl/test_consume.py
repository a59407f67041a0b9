"""The consumption guarantee: a meaningful word nobody read stops the translation, named."""

from __future__ import annotations

import pytest

from hltl_env.errors import TranslationError
from hltl_env.nl.consume import Ledger
from hltl_env.nl.pipeline import translate
from hltl_env.world import load_map

WORLD = load_map("supermarket")
TWO = {"r1": "dock", "r2": "dock"}


def run(*lines: str, root: str = "Job") -> dict[str, str]:
    outline = f"1. {root}\n" + "".join(f"  - {x}\n" for x in lines)
    return translate(outline=outline, world=WORLD, agents=TWO).formulas


@pytest.mark.parametrize("lines, message", [
    (["1.1 Robot_1 goes to the pet section", "1.2 Robot_1 goes to the dock (in reverse order)"],
     r"could not read '\(in reverse order\)' in task 1.2 \(a constraint"),
    (["1.1 Robot_1 goes to the pet section", "1.2 Robot_1 goes to the dock (second)"],
     r"could not read '\(second\)' in task 1.2"),
    (["1.1 Robot_1 goes to the pet section if the dock is busy"],
     r"could not read 'if' in task 1.1 \(a condition word"),
    (["1.1 Robot_1 always stays in the pet section"], r"could not read 'always' in task 1.1"),
    (["1.1 Robot_1 goes to the pet section and stays there"], r"could not read 'stays there'"),
    (["1.1 Robot_1 goes to the pet section instead of the grocery section"],
     r"could not read 'instead' in task 1.1"),
    (["1.1 Robot_1 goes to the pet section or to the dock, but not both"],
     r"could not read 'not' in task 1.1 \(a negation word"),
    (["1.1 Robot_1 goes to the pet section and the bakery"],
     r"could not read 'and the bakery' in task 1.1 \(a place"),
    (["1.1 Robot_1 goes to the electronics section or the bakery section"],
     r"could not read 'bakery section' in task 1.1 \(a place.*no region of the map"),
    (["1.1 Robot_1 goes to the pet section", "1.2 Robot_1 goes to the dock (after 1.1, unless "
      "1.1 fails)"], r"could not read 'unless' in task 1.2"),
])
def test_an_unread_word_fails_naming_the_task_and_the_words(lines, message):
    with pytest.raises(TranslationError, match=message):
        run(*lines)


def test_the_error_says_what_was_understood_instead():
    with pytest.raises(TranslationError, match=r"understood instead: t1_1 = F pet_r1"):
        run("1.1 Robot_1 always stays in the pet section")


def test_an_unread_note_fails():
    outline = ("1. Job\n  1.1 Robot_1 goes to the pet section\n  1.2 Robot_2 goes to the dock\n"
               "Condition: 1.1 and 1.2 must never overlap.\n")
    with pytest.raises(TranslationError, match="could not read the note '1.1 and 1.2 must never"):
        translate(outline=outline, world=WORLD, agents=TWO)


def test_a_parent_instruction_is_a_summary_and_is_not_checked():
    got = run("1.1 Robot_1 goes to the pet section", "1.2 Robot_2 goes to the dock",
              root="Robot_1 and Robot_2 do their rounds, maybe twice if there is time")
    assert got["t1"] == "F t1_1 & F t1_2"


def test_ledger_marks_words_per_task():
    led = Ledger()
    led.mark("1.1", "grocery section Robot_1")
    assert led.unread("1.1", "Robot_1 goes to the grocery section, not the pet aisle") == [
        ("place", "pet aisle"), ("negation", "not")]
    assert led.unread("1.2", "Robot_1") == [("robot", "Robot_1")]
