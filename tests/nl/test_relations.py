"""The relation vocabulary, its compiler, and the rule-based reader of the paper's sentences."""

from __future__ import annotations

import pytest

from hltl_env.data import data_dir
from hltl_env.logic import equivalent
from hltl_env.nl.relations import (
    Relation,
    RelationError,
    compile_relations,
    outline_relations,
    read_relations,
)
from hltl_env.nl.tree import parse_outline
from hltl_env.spec import load_spec

# (spec, node, GPT-4's sentence from Tables I-IV)
TABLES = [
    ("dishwasher", "t1", "Always Task_1.1 must precede Task_1.2 and eventually Task_1.1 must be "
                         "executed."),
    ("dishwasher", "t1_1", "Eventually Task_1.1.1 is executed and eventually Task_1.1.2 is "
                           "executed and eventually Task_1.1.3 is executed."),
    ("dishwasher", "t1_2", "Always Task_1.2.1 precedes Task_1.2.2 and eventually Task_1.2.1 is "
                           "executed and eventually Task_1.2.2 is executed."),
    ("opp_task1", "t1", "Task_1.1 and Task_1.4 can be executed at any time, while Task_1.2 and "
                        "Task_1.3 must be executed after Task_1.1 is completed."),
    ("opp_task1", "t1_1", "Task_1.1.1 will keep on until Task_1.1.2 happens, after which "
                          "Task_1.1.3 will eventually happen."),
    ("opp_task1", "t1_2", "Task_1.2.1 can be executed independently, after which Task_1.2.2 can "
                          "be executed."),
    ("opp_task1", "t1_3", "Task_1.3.1 must be completed first, followed by Task_1.3.2, then "
                          "Task_1.3.3, and finally Task_1.3.4."),
    ("opp_task1", "t1_4", "Task_1.4.1 is always executed first, followed by Task_1.4.2, then "
                          "Task_1.4.3, and finally Task_1.4.4."),
    ("opp_task2", "t1", "Task_1.1 must be completed before Task_1.2 begins, and Task_1.2 must be "
                        "completed before Task_1.3 begins."),
    ("opp_task2", "t1_1", "Task_1.1.1 must be completed before Task_1.1.2 can begin, and "
                          "Task_1.1.2 must be completed before Task_1.1.3 can begin."),
    ("opp_task2", "t1_1_1", "Either Task_1.1.1.1 or Task_1.1.1.2 can be executed first, and their "
                            "completion is independent of each other, satisfying co-safe "
                            "properties."),
    ("opp_task2", "t1_1_2", "Either Task_1.1.2.1 or Task_1.1.2.2 can be performed first, and "
                            "completing one does not restrict the initiation or completion of "
                            "the other."),
    ("opp_task2", "t1_1_3", "Task_1.1.3.1 and Task_1.1.3.2 can be executed independently, and "
                            "both should eventually be completed."),
    ("opp_task3", "t1", "Task_1.1, Task_1.2, and Task_1.3 can execute in parallel, and either "
                        "Task_1.2 or Task_1.3 completing ensures the overall success of their "
                        "shared objective."),
    ("opp_task3", "t1_1", "Task_1.1.1, Task_1.1.2, Task_1.1.3, and Task_1.1.4 can execute in any "
                          "order, but Task_1.1.5 must occur after all these tasks are completed, "
                          "followed by Task_1.1.6."),
    ("opp_task3", "t1_2", "Task_1.2.1 must be completed before Task_1.2.2 can start, and "
                          "Task_1.2.2 must be completed before Task_1.2.3 can start."),
    ("opp_task3", "t1_3", "Task_1.3.1 must be completed before Task_1.3.2 can start, and "
                          "Task_1.3.2 must be completed before Task_1.3.3 can start."),
]


@pytest.mark.parametrize("spec, node, sentence", TABLES, ids=[f"{s}:{n}" for s, n, _ in TABLES])
def test_every_sentence_of_tables_1_to_4_is_read_correctly(spec, node, sentence):
    gold = load_spec(spec)
    kids = [c[1:].replace("_", ".") for c in gold.children[node]]
    parent = node[1:].replace("_", ".")
    got = compile_relations(parent, kids, read_relations(sentence, kids))
    want = gold.nodes[node]
    if (spec, node) == ("opp_task3", "t1"):
        # The shipped spec adds the instruction's "both must attempt", which Table IV drops.
        want = "F t1_1 & (F t1_2 | F t1_3)"
    assert equivalent(got, want), (got, want)


def test_either_or_first_is_any_order_but_either_alone_is_a_choice():
    kids = ["1.1", "1.2"]
    assert read_relations("Either Task_1.1 or Task_1.2 can be done first.", kids) == [
        Relation("any_order", ("1.1", "1.2"))]
    assert read_relations("Either Task_1.1 or Task_1.2 must happen.", kids) == [
        Relation("either", ("1.1", "1.2"))]


def test_negated_until_is_an_order():
    kids = ["1.1", "1.2"]
    rels = read_relations("Task_1.2 must not start until Task_1.1 is completed.", kids)
    assert compile_relations("1", kids, rels) == "F(t1_1 & F t1_2)"


@pytest.mark.parametrize("rels, formula", [
    ([Relation("sequence", ("1.1", "1.2", "1.3"))], "F(t1_1 & F(t1_2 & F t1_3))"),
    ([Relation("precedes", ("1.1",), ("1.2", "1.3"))], "F(t1_1 & F t1_2) & F(t1_1 & F t1_3)"),
    # One chain per predecessor (no veto): 1.3 starts once both are done.
    ([Relation("precedes", ("1.1", "1.2"), ("1.3",))], "F(t1_1 & F t1_3) & F(t1_2 & F t1_3)"),
    ([Relation("sequence", ("1.1", "1.3")), Relation("sequence", ("1.2", "1.3"))],
     "F(t1_1 & F t1_3) & F(t1_2 & F t1_3)"),
    ([Relation("avoid_until", ("1.3",), ("1.1",))], "(!t1_3 U t1_1) & F t1_2 & F t1_3"),
    ([Relation("together", ("1.1", "1.2"))], "F(t1_1 & t1_2) & F t1_3"),
    ([Relation("either", ("1.2", "1.3"))], "F t1_1 & (F t1_2 | F t1_3)"),
    ([Relation("until", ("1.1",), ("1.2",))], "F t1_1 & F t1_2 & F t1_3"),
    ([], "F t1_1 & F t1_2 & F t1_3"),
])
def test_compile_vocabulary(rels, formula):
    got = compile_relations("1", ["1.1", "1.2", "1.3"], rels)
    assert equivalent(got, formula), got


def test_attempt_uses_the_first_step():
    got = compile_relations("1", ["1.1", "1.2"], [Relation("either", ("1.1", "1.2")),
                                                  Relation("attempt", ("1.1", "1.2"))],
                            first_step=lambda n: f"F a{n[-1]}")
    assert got == "(F t1_1 | F t1_2) & F a1 & F a2"


@pytest.mark.parametrize("rels, message", [
    ([Relation("sequence", ("1.1", "1.2")), Relation("sequence", ("1.2", "1.1"))],
     r"cycle: Task_1.1 -> Task_1.2 -> Task_1.1"),
    ([Relation("sequence", ("1.1", "1.4"))], "Task_1.4 is not a child of Task_1"),
    ([Relation("precedes", ("1.1",))], "needs both 'tasks' and 'targets'"),
    ([Relation("later", ("1.1",))], "unknown relation kind 'later'"),
    ([Relation("either", ("1.1", "1.2")), Relation("sequence", ("1.2", "1.3"))],
     "cannot also be ordered"),
])
def test_bad_relations_are_errors(rels, message):
    with pytest.raises(RelationError, match=message):
        compile_relations("1", ["1.1", "1.2", "1.3"], rels)


@pytest.mark.parametrize("name", ["opp_task1", "opp_task2", "opp_task3", "dishwasher"])
def test_offline_reader_of_the_paper_outlines(name):
    tree = parse_outline((data_dir("specs") / "eval" / "paper" / f"{name}.outline").read_text())
    gold = load_spec(name)
    for p in tree.parents:
        rels = outline_relations(tree, p.number).relations
        got = compile_relations(p.number, p.children, rels, first_step=lambda n, g=gold:
                                g.nodes["t" + tree.first_leaf(n).number.replace(".", "_")])
        assert equivalent(got, gold.nodes[p.node]), (p.node, got)


@pytest.mark.parametrize("rels, formula", [
    ([Relation("exclusive", ("1.1", "1.2"))], "(!t1_2 U (t1_1 & !t1_2)) | (!t1_1 U (t1_2 & !t1_1))"),
    ([Relation("keep_out", (), ("1.1",), "packing_r1")], "(!packing_r1 U t1_1) & F t1_2"),
    ([Relation("never", (), (), "pet_r1")], "(!pet_r1 U (t1_1 & !pet_r1)) & (!pet_r1 U (t1_2 & !pet_r1))"),
    ([Relation("precedes", ("1.1",), ("1.2",)), Relation("never", ("1.1",), (), "g")],
     "F(t1_1 & X(!g U (t1_2 & !g)))"),
    # "first" + "then" + "last" on three tasks: one chain, the shortcut 1.1 -> 1.3 is implied
    ([Relation("precedes", ("1.1",), ("1.2", "1.3")), Relation("precedes", ("1.1", "1.2"), ("1.3",))],
     "F(t1_1 & F(t1_2 & F t1_3))"),
])
def test_compile_new_kinds(rels, formula):
    kids = ["1.1", "1.2"] if all("1.3" not in r.tasks + r.targets for r in rels) else \
        ["1.1", "1.2", "1.3"]
    got = compile_relations("1", kids, rels)
    assert equivalent(got, formula), got


def test_never_after_a_task_nothing_follows_is_an_error():
    with pytest.raises(RelationError, match="nothing is ordered after t1_1"):
        compile_relations("1", ["1.1", "1.2"], [Relation("never", ("1.1",), (), "g")])


def _parent(cond1: str = "", cond2: str = "", root: str = "", inst2: str = "Robot_1 goes to the dock"):
    c = lambda x: f" ({x})" if x else ""  # noqa: E731
    return (f"1. Job{c(root)}\n  1.1 Robot_1 goes to the pet section{c(cond1)}\n"
            f"  1.2 {inst2}{c(cond2)}\n")


@pytest.mark.parametrize("outline, formula", [
    (_parent(cond2="has to wait for 1.1 to finish"), "F(t1_1 & F t1_2)"),
    (_parent(cond2="when 1.1 is done"), "F(t1_1 & F t1_2)"),
    (_parent(inst2="As soon as 1.1 is done, Robot_1 goes to the dock"), "F(t1_1 & F t1_2)"),
    (_parent(inst2="Robot_1 returns to the dock once 1.1 is done"), "F(t1_1 & F t1_2)"),
    (_parent(cond2="1.1 must be finished first"), "F(t1_1 & F t1_2)"),
    (_parent(cond2="1.1 comes before this"), "F(t1_1 & F t1_2)"),
    (_parent(root="1.1 and 1.2 one after the other"), "F(t1_1 & F t1_2)"),
    (_parent(root="1.1 and 1.2 in either order"), "F t1_1 & F t1_2"),
    (_parent(cond2="at the same time as 1.1"), "F t1_1 & F t1_2"),
    (_parent(root="1.1 and 1.2 can happen simultaneously"), "F t1_1 & F t1_2"),
    (_parent(root="in no particular order"), "F t1_1 & F t1_2"),
    (_parent(root="the order doesn't matter"), "F t1_1 & F t1_2"),
    (_parent(root="exactly one of 1.1 and 1.2"), "(!t1_2 U (t1_1 & !t1_2)) | (!t1_1 U (t1_2 & !t1_1))"),
    (_parent(root="1.1 or 1.2, not both"), "(!t1_2 U (t1_1 & !t1_2)) | (!t1_1 U (t1_2 & !t1_1))"),
    (_parent(root="only one of 1.1 and 1.2 is needed"), "F t1_1 | F t1_2"),
])
def test_outsider_phrasings_of_sibling_relations(outline, formula):
    from hltl_env.nl.grounding import Lexicon
    from hltl_env.world import load_map

    lex = Lexicon.from_world(load_map("supermarket"), {"r1": "dock"})
    got = compile_relations("1", ["1.1", "1.2"], outline_relations(
        parse_outline(outline), "1", lex).relations)
    assert equivalent(got, formula), got
