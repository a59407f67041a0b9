"""The rule-based splitter: free text -> the numbered outline the offline reader reads."""

from __future__ import annotations

import pytest

from hltl_env.errors import TranslationError
from hltl_env.nl.splitter import split_text


def tasks(text: str) -> list[str]:
    return [line.strip() for line in split_text(text).splitlines()]


@pytest.mark.parametrize("text, outline", [
    ("Robot_1 goes to the grocery section. Then it goes to the pharmacy. Finally, it returns to "
     "the loading bay.",
     ["1. Carry out the instruction", "- 1.1 Robot_1 goes to the grocery section",
      "- 1.2 Robot_1 goes to the pharmacy (after 1.1)",
      "- 1.3 Robot_1 returns to the loading bay (after 1.2)"]),
    ("Robot_1 picks up electronics while Robot_2 collects pet supplies. After that, both robots "
     "go to the packing area.",
     ["1. Carry out the instruction", "- 1.1 Robot_1 picks up electronics",
      "- 1.2 Robot_2 collects pet supplies",
      "- 1.3 Both robots go to the packing area (after 1.1 and 1.2)"]),
    ("Robot_2 fetches groceries twice, then goes to the checkout, but it must never enter the "
     "pet section.",
     ["1. Carry out the instruction (Robot_2 must never enter the pet section)",
      "- 1.1 Robot_2 fetches groceries twice", "- 1.2 Robot_2 goes to the checkout (after 1.1)"]),
    ("Robot_3 visits the garden section and then the checkout, while Robot_1 goes to the "
     "pharmacy.",
     ["1. Carry out the instruction", "- 1.1 Robot_3 visits the garden section",
      "- 1.2 Robot_3 goes to the checkout (after 1.1)", "- 1.3 Robot_1 goes to the pharmacy"]),
    ("Robot_1 goes to the pet aisle. Meanwhile Robot_2 goes to the electronics section. Once both "
     "are there, Robot_1 goes to the dock.",
     ["1. Carry out the instruction", "- 1.1 Robot_1 goes to the pet aisle",
      "- 1.2 Robot_2 goes to the electronics section",
      "- 1.3 Robot_1 goes to the dock (after 1.1 and 1.2)"]),
    ("Robot_1 goes to the pharmacy unless Robot_2 goes to the pharmacy.",
     ["1. Carry out the instruction", "- 1.1 Robot_1 goes to the pharmacy",
      "- 1.2 Robot_2 goes to the pharmacy (either this or 1.1)"]),
])
def test_sentences_and_clauses_become_tasks(text, outline):
    assert tasks(text) == outline


def test_an_outline_passes_through():
    text = "1. Job\n  1.1 Robot_1 goes to the dock\n  1.2 Robot_1 goes to the pet area\n"
    assert split_text(text) == text


@pytest.mark.parametrize("text, message", [("  ", "empty"),
                                           ("Robot_1 must never enter the pet section.",
                                            "names no task to do")])
def test_nothing_to_do_is_an_error(text, message):
    with pytest.raises(TranslationError, match=message):
        split_text(text)


def test_ordinals_and_a_shared_subject():
    assert tasks("First Robot_1 picks up medicine. Second, it takes it to the checkout.")[1:] == [
        "- 1.1 Robot_1 picks up medicine", "- 1.2 Robot_1 takes it to the checkout (after 1.1)"]
    assert tasks("Robot_1 and Robot_2 both go to the grocery section, then Robot_1 returns to the "
                 "dock.")[1:] == ["- 1.1 Robot_1 and Robot_2 both go to the grocery section",
                                  "- 1.2 Robot_1 returns to the dock (after 1.1)"]


@pytest.mark.parametrize("text, outline", [
    ("While Robot_1 fetches groceries, Robot_2 fetches electronics.",
     ["- 1.1 Robot_1 fetches groceries", "- 1.2 Robot_2 fetches electronics"]),
    ("Robot_3 goes to the dock after Robot_1 has been to the checkout.",
     ["- 1.1 Robot_3 goes to the dock (after 1.2)", "- 1.2 Robot_1 has been to the checkout"]),
    ("Robot_1 goes to the grocery section. Robot_2 goes to the pet section. Both then go to the "
     "checkout.",
     ["- 1.1 Robot_1 goes to the grocery section", "- 1.2 Robot_2 goes to the pet section",
      "- 1.3 Both robots go to the checkout (after 1.1 and 1.2)"]),
    ("Have Robot_2 visit the garden section first and then the electronics section.",
     ["- 1.1 Have Robot_2 visit the garden section",
      "- 1.2 Robot_2 goes to the electronics section (after 1.1)"]),
])
def test_leading_while_after_a_robot_and_group_subjects(text, outline):
    assert tasks(text)[1:] == outline
