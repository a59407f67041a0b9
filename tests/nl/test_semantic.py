"""The semantic verifier with the project's real planner (injected, as the CLI does)."""

from __future__ import annotations

import json

import pytest
from nl_fakes import paper_answers

from hltl_env.data import data_dir
from hltl_env.errors import TranslationError
from hltl_env.logic import equivalent
from hltl_env.nl.client import ScriptedLLM
from hltl_env.nl.pipeline import translate
from hltl_env.spec import load_spec
from hltl_env.world import load_map

planning = pytest.importorskip("hltl_env.planning")
WORLD = load_map("supermarket")
GOLD = load_spec("opp_task2")
WRONG = json.dumps({"reasoning": "", "leaves": [
    {"task_id": "Task_1.1.1.1", "formula": "F(furniture_r1 & outdoor_r1)"},
    {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}]})


def verify_plan(spec):
    planning.plan(spec, WORLD)


def test_planner_rejection_is_repaired_by_grounding():
    answers: dict = dict(paper_answers("opp_task2"))
    answers[("grounding", "Task_1.1.1")] = [WRONG, answers[("grounding", "Task_1.1.1")]]
    llm = ScriptedLLM(answers)
    tr = translate(GOLD.instruction, world=WORLD, agents={"r1": "dock"}, llm=llm,
                   verify_plan=verify_plan)
    assert all(equivalent(tr.spec.formulas[n], GOLD.formulas[n]) for n in GOLD.node_ids)
    fb = [c for c in llm.calls if c.stage == "grounding" and c.target == "Task_1.1.1"][-1]
    assert "semantic verifier at node t1_1_1_1" in fb.messages[-1]["content"]


def test_planner_rejection_offline_is_a_clear_error():
    outline = "1. Shop\n  1.1 Robot_1 goes to the grocery section\n"
    with pytest.raises(TranslationError, match="did not verify"):
        translate(outline=outline, world=WORLD, agents={"r1": "dock"},
                  verify_plan=lambda spec: (_ for _ in ()).throw(
                      planning.PlanError("no plan: node t1_1 blocked", node="t1_1")))


def test_offline_translation_passes_the_planner():
    outline = (data_dir("specs") / "eval" / "paper" / "opp_task1.outline").read_text()
    tr = translate(outline=outline, world=WORLD, agents={f"r{i}": "dock" for i in (1, 2, 3)},
                   verify_plan=verify_plan)
    assert tr.spec.root == "t1"
