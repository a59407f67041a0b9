"""Free text naming robots, read by the grammar into a tree: framing, ordering, waiting, carrying.

Each case checks the tree's shape and every node's formula by LTLf language equivalence.
"""

from __future__ import annotations

import pytest

from hltl_env.logic import equivalent
from hltl_env.nl.pipeline import infer_agents, lexicon_for, translate, vocabulary
from hltl_env.nl.reader import ReadError
from hltl_env.nl.reader.discourse import read_discourse
from hltl_env.world import load_map


@pytest.fixture(scope="module")
def world():
    return load_map("supermarket")


def spec_of(text: str, world) -> dict[str, str]:
    tr = translate(text, world=world, agents=infer_agents(text, world))
    assert tr.log[0].target == "reader", "the grammar reader did not read this text"
    return tr.formulas


def same(got: dict[str, str], want: dict[str, str]) -> None:
    assert set(got) == set(want), (got, want)
    for n, f in want.items():
        assert equivalent(got[n], f), (n, got[n], f)


def test_phases_become_groups_done_one_after_the_other(world) -> None:
    got = spec_of("The work has two phases. In the first phase, Robot_1 collects electronics "
                  "and Robot_2 visits the pet shop. In the second phase, both robots go to the "
                  "checkout.", world)
    same(got, {"t1": "F(t1_1 & F t1_2)", "t1_1": "F t1_1_1 & F t1_1_2",
               "t1_1_1": "F electronics_r1", "t1_1_2": "F pet_r2", "t1_2": "F t1_2_1",
               "t1_2_1": "F packing_r1 & F packing_r2"})


def test_options_become_groups_of_which_one_is_enough(world) -> None:
    got = spec_of("Robot_2 has two options. It can go to the pharmacy and then to the "
                  "checkout. Or it can visit the garden centre.", world)
    same(got, {"t1": "F t1_1 | F t1_2", "t1_1": "F(t1_1_1 & F t1_1_2)",
               "t1_1_1": "F health_r2", "t1_1_2": "F packing_r2", "t1_2": "F t1_2_1",
               "t1_2_1": "F outdoor_r2"})


def test_a_robot_waits_for_another_in_one_joint_leaf(world) -> None:
    got = spec_of("Robot_1 goes to the furniture section and stays there until Robot_2 "
                  "arrives. Then they go to the checkout together.", world)
    same(got, {"t1": "F(t1_1 & F t1_2)",
               "t1_1": "F(furniture_r1 & !furniture_r2 & (furniture_r1 U "
                       "(furniture_r1 & furniture_r2)))",
               "t1_2": "F(packing_r1 & packing_r2)"})


def test_a_thing_carried_from_where_the_robot_has_been_adds_no_visit(world) -> None:
    got = spec_of("Robot_1 collects groceries. After that, it takes the groceries to the "
                  "checkout. Then Robot_2 takes the medicine to the checkout.", world)
    same(got, {"t1": "F(t1_1 & F(t1_2 & F t1_3))", "t1_1": "F grocery_r1",
               "t1_2": "F packing_r1", "t1_3": "F(health_r2 & F packing_r2)"})


def test_avoiding_belongs_to_its_clause_and_a_constraint_to_the_whole(world) -> None:
    got = spec_of("Robot_1 goes to the pharmacy without passing through the pet shop. Then it "
                  "goes to the checkout.", world)
    same(got, {"t1": "F(t1_1 & F t1_2)", "t1_1": "!pet_r1 U health_r1",
               "t1_2": "F packing_r1"})
    got = spec_of("Robot_1 goes to the pharmacy and Robot_2 goes to the pet shop. Robot_2 "
                  "must never enter the checkout.", world)
    assert equivalent(got["t1_1"], "F health_r1") and equivalent(got["t1_2"], "F pet_r2")
    assert "packing_r2" in got["t1"]


def test_in_either_order_and_after_that(world) -> None:
    got = spec_of("Robot_1 visits the pharmacy and Robot_2 visits the pet shop, in either "
                  "order. After that, Robot_3 goes to the dock.", world)
    same(got, {"t1": "F(t1_1 & F t1_3) & F(t1_2 & F t1_3)", "t1_1": "F health_r1",
               "t1_2": "F pet_r2", "t1_3": "F dock_r3"})


def test_either_robot_for_several_steps_is_refused_not_guessed(world) -> None:
    lex = lexicon_for(world, {"r1": "dock", "r2": "dock"})
    with pytest.raises(ReadError, match="either robot"):
        read_discourse("Robot_1 or Robot_2 picks up groceries and then takes them to the "
                       "checkout.", vocabulary(lex), ("r1", "r2"))


def test_unknown_objects_are_read_only_as_things_carried(world) -> None:
    got = spec_of("Robot_2 picks up a lamp in the furniture section. Then it goes to the "
                  "checkout.", world)
    same(got, {"t1": "F(t1_1 & F t1_2)", "t1_1": "F furniture_r2", "t1_2": "F packing_r2"})
    lex = lexicon_for(world, {"r1": "dock"})
    with pytest.raises(ReadError, match="unknown word 'kitchen'"):
        read_discourse("Robot_1 goes to the kitchen.", vocabulary(lex), ("r1",))


def test_the_free_text_set_is_never_silently_wrong() -> None:
    from hltl_env.nl.evaluation import evaluate_case, load_cases

    results = [evaluate_case(c) for c in load_cases() if c.group == "freetext"]
    assert len(results) >= 40
    assert not [r.case.name for r in results if r.written and not r.ok]
    assert sum(r.ok for r in results) >= 29


def test_outline_leaves_the_grammar_reads_carry_in_order_and_gather_in_one_letter(world) -> None:
    outline = ("1. Deliver the order\n"
               "  1.1 Robot_1 takes the medicine to the packing zone\n"
               "  1.2 Robot_2 goes to the packing zone (after 1.1)\n"
               "  1.3 Robot_1, Robot_2 and Robot_3 gather at the packing zone (after 1.1 and "
               "1.2)\n")
    tr = translate(outline=outline, world=world,
                   agents={"r1": "dock", "r2": "dock", "r3": "dock"})
    same(tr.formulas, {"t1": "F(t1_1 & F(t1_2 & F t1_3))",
                       "t1_1": "F(health_r1 & F packing_r1)", "t1_2": "F packing_r2",
                       "t1_3": "F(packing_r1 & packing_r2 & packing_r3)"})
