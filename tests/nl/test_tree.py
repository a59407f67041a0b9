"""The outline parser (the structure stage) and the paper's JSON form."""

from __future__ import annotations

import json
import re

import pytest

from hltl_env.data import data_dir
from hltl_env.nl.tree import (
    OutlineError,
    format_outline,
    node_id,
    number_of,
    parse_outline,
    tree_from_json,
    tree_to_json,
)

PAPER = data_dir("specs") / "eval" / "paper"


@pytest.mark.parametrize("name", ["opp_task1", "opp_task2", "opp_task3", "dishwasher"])
def test_paper_outlines_parse_and_round_trip(name):
    tree = parse_outline((PAPER / f"{name}.outline").read_text())
    assert tree.root == "1"
    assert parse_outline(format_outline(tree)) == tree
    assert tree_from_json(json.dumps(tree_to_json(tree))).shape() == tree.shape()


def test_constraint_in_parentheses_and_numbering_variants():
    tree = parse_outline("""HTN - ignored header
1) Sort things
  - 1.1. Place blocks (after 1.2 finished)
  * 1.2: Pile the boxes
    **1.2.1** First move the red box, then the green box (the box (red) first)
Condition: for 1.1 and 1.2, either is enough.
Some closing remark.
""")
    assert tree.shape() == {"t1": ("t1_1", "t1_2"), "t1_1": (), "t1_2": ("t1_2_1",), "t1_2_1": ()}
    assert tree["1.1"].condition == "after 1.2 finished"
    assert tree["1.2.1"].condition == "the box (red) first"
    assert tree.notes == ("for 1.1 and 1.2, either is enough.",)


@pytest.mark.parametrize("text, message", [
    ("just prose", "no numbered tasks"),
    ("1. A\n  1.1 B\n  1.1 C\n", "line 3: task 1.1 appears twice (first on line 2)"),
    ("1. A\n2. B\n", "exactly one top-level task, found 2: 1, 2"),
    ("1. A\n  1.1.1 B\n", "line 2: task 1.1.1 has no parent task 1.1"),
])
def test_malformed_outlines_are_errors(text, message):
    with pytest.raises(OutlineError, match=re.escape(message)):
        parse_outline(text)


def test_paper_json_with_either_subtasks_key_and_omitted_children():
    data = {
        "Task_1": {"task_id": "Task_1", "task_instruction": "Load dishwasher",
                   "task_related_description": "Place items", "sibling_nodes_condition": "",
                   "sub-tasks_of_this_node": ["Task_1.1"]},
        "Task_1.1": {"task_id": "Task_1.1", "task_instruction": "Lower rack",
                     "sibling_nodes_condition": "None", "subtasks_of_this_node": []},
        "Task_1.2": {"task_id": "Task_1.2", "task_instruction": "Upper rack",
                     "sibling_nodes_condition": "After loading items into the lower rack"},
    }
    tree = tree_from_json(data)
    assert tree["1"].children == ("1.1", "1.2")        # 1.2 was left out "for brevity"
    assert tree["1.1"].condition == "" and tree["1"].description == "Place items"


@pytest.mark.parametrize("data, message", [
    ("{not json", "not valid JSON"),
    ({"Task_1": {"task_id": "Task_1", "subtasks_of_this_node": ["Task_1.3"]}}, "unknown subtask"),
    ({"Task_1": {"task_id": "Task_1", "subtasks_of_this_node": ["Task_x"]}}, "not a task id"),
])
def test_bad_paper_json(data, message):
    with pytest.raises(OutlineError, match=message):
        tree_from_json(data)


def test_ids():
    assert node_id("1.1.2") == "t1_1_2"
    assert number_of("t1_1_2") == number_of("Task_1.1.2") == "1.1.2"


def test_a_note_is_read_by_the_deepest_task_it_fits():
    from hltl_env.nl.tree import note_pieces

    note = "1.1.2 happens after 1.1.1, and 1.2.2 only after 1.2.1."
    assert note_pieces(note) == ["1.1.2 happens after 1.1.1", "1.2.2 only after 1.2.1."]
    tree = parse_outline("1. A\n 1.1 B\n  1.1.1 C\n  1.1.2 D\n 1.2 E\n  1.2.1 F\n  1.2.2 G\n"
                         f"Note: {note}\n")
    assert tree.notes_about("1") == []
    assert tree.notes_about("1.1") == ["1.1.2 happens after 1.1.1"]
    scoped = "For 1.2 and 1.3, either is enough. Both robots must attempt the task."
    assert note_pieces(scoped) == [scoped]          # a piece without tasks stays with its scope
