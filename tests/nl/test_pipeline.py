"""The closed loop against a fake OpenAI-compatible server: good answers, bad answers repaired
through feedback, and bad answers that end in a clear error with nothing written."""

from __future__ import annotations

import argparse
import json

import pytest
from nl_fakes import classify, paper_answers, scripted

from hltl_env.errors import PlanError, TranslationError
from hltl_env.logic import equivalent
from hltl_env.nl.client import OpenAIChat
from hltl_env.nl.command import add_translate_command
from hltl_env.nl.pipeline import translate
from hltl_env.spec import load_spec
from hltl_env.world import load_map

WORLD = load_map("supermarket")
GOLD2 = load_spec("opp_task2")


def same_spec(spec, gold) -> bool:
    return (dict(spec.children) == dict(gold.children)
            and all(equivalent(spec.formulas[n], gold.formulas[n]) for n in gold.node_ids))


def run2(url: str, **kw):
    llm = OpenAIChat("fake", url, api_key="dummy", max_retries=0, timeout=10)
    return translate(GOLD2.instruction, world=WORLD, agents={"r1": "dock"}, llm=llm,
                     name="opp_task2", **kw)


def cli(argv: list[str], verify_plan=None) -> int:
    parser = argparse.ArgumentParser()
    add_translate_command(parser.add_subparsers(), verify_plan=verify_plan)
    args = parser.parse_args(["translate", *argv])
    return args.func(args)


def test_happy_path_over_http_reproduces_the_shipped_spec(fake_server):
    srv = fake_server(scripted(paper_answers("opp_task1")))
    llm = OpenAIChat("fake", srv.url, api_key="dummy", max_retries=0)
    gold = load_spec("opp_task1")
    tr = translate(gold.instruction, world=WORLD, agents={a: "dock" for a in gold.agents},
                   llm=llm, name="opp_task1")
    assert same_spec(tr.spec, gold)
    stages = [classify(b)[0] for b in srv.requests]
    assert stages.count("decompose") == 1 and stages.count("relations") == 5
    assert all("response_format" in b for b in srv.requests if classify(b)[0] != "decompose")


GOOD_REL_11 = json.loads(paper_answers("opp_task2")[("relations", "Task_1.1")])
GOOD_GND = json.loads(paper_answers("opp_task2")[("grounding", "Task_1.1.1")])


def rel(**change) -> str:
    return json.dumps({**GOOD_REL_11, **change})


def gnd(leaves) -> str:
    return json.dumps({"reasoning": "", "leaves": leaves})


BAD = {
    "outline is prose": (("decompose", "Task_1"), "First collect things, then go to packing.",
                         "no numbered tasks"),
    "duplicate task id in outline": (("decompose", "Task_1"), "1. Do it\n  1.1 A\n  1.1 B\n",
                                     "task 1.1 appears twice"),
    "two roots": (("decompose", "Task_1"), "1. A\n2. B\n", "exactly one top-level task"),
    "orphan task": (("decompose", "Task_1"), "1. A\n  1.2.1 B\n", "has no parent task 1.2"),
    "not JSON": (("relations", "Task_1.1"), "Task_1.1.1 comes first, then the others.",
                 "not JSON"),
    "missing field": (("relations", "Task_1.1"),
                      rel(relations=[{"kind": "sequence", "targets": []}]), "needs the fields"),
    "no relations at all": (("relations", "Task_1.1"), json.dumps({"reasoning": "hmm"}),
                            "neither 'relations' nor 'LTL_description'"),
    "unknown task id": (("relations", "Task_1.1"),
                        rel(relations=[{"kind": "sequence", "tasks": ["Task_1.1.1", "Task_1.1.9"],
                                        "targets": []}]), "Task_1.1.9 is not a child"),
    "unknown relation kind": (("relations", "Task_1.1"),
                              rel(relations=[{"kind": "meanwhile", "tasks": ["Task_1.1.1"],
                                              "targets": []}]), "unknown relation kind"),
    "cycle": (("relations", "Task_1.1"),
              rel(relations=[{"kind": "sequence", "tasks": ["Task_1.1.1", "Task_1.1.2"],
                              "targets": []},
                             {"kind": "precedes", "tasks": ["Task_1.1.2"],
                              "targets": ["Task_1.1.1"]}]), "cycle"),
    "unknown place": (("grounding", "Task_1.1.1"),
                      gnd([{"task_id": "Task_1.1.1.1", "formula": "F furnture_r1"},
                           {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}]),
                      "did you mean 'furniture_r1'"),
    "LTL syntax error": (("grounding", "Task_1.1.1"),
                         gnd([{"task_id": "Task_1.1.1.1", "formula": "F (furniture_r1 &"},
                              {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}]),
                         "does not parse"),
    "not co-safe": (("grounding", "Task_1.1.1"),
                    gnd([{"task_id": "Task_1.1.1.1", "formula": "G furniture_r1"},
                         {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}]),
                    "not co-safe"),
    "duplicate leaf": (("grounding", "Task_1.1.1"),
                       gnd([{"task_id": "Task_1.1.1.1", "formula": "F furniture_r1"},
                            {"task_id": "Task_1.1.1.1", "formula": "F outdoor_r1"}]),
                       "appears twice"),
    "missing leaf": (("grounding", "Task_1.1.1"),
                     gnd([{"task_id": "Task_1.1.1.1", "formula": "F furniture_r1"}]),
                     "missing formulas for Task_1.1.1.2"),
    "leaf mentions a task": (("grounding", "Task_1.1.1"),
                             gnd([{"task_id": "Task_1.1.1.1", "formula": "F t1_2"},
                                  {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}]),
                             "may not mention task"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_answer_is_repaired_through_feedback(fake_server, case):
    key, answer, problem = BAD[case]
    srv = fake_server(scripted(paper_answers("opp_task2"), {key: [answer]}))
    tr = run2(srv.url)
    assert same_spec(tr.spec, GOLD2)
    retried = [b for b in srv.requests if classify(b)[:2] == key and classify(b)[2] == 2]
    assert len(retried) == 1
    feedback = retried[0]["messages"][-1]["content"]
    assert problem in feedback and retried[0]["messages"][-2]["content"] == answer
    assert any(not e.ok and problem in e.message for e in tr.log)


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_answer_that_stays_bad_ends_in_a_clear_error_and_writes_nothing(
        fake_server, tmp_path, case, capsys):
    key, answer, problem = BAD[case]
    srv = fake_server(scripted(paper_answers("opp_task2"), {key: [answer] * 5}))
    out = tmp_path / "spec.yaml"
    code = cli([GOLD2.instruction, "--map", "supermarket", "--agents", "r1", "-o", str(out),
                "--model", "fake", "--base-url", srv.url, "--max-retries", "0", "--attempts", "2"])
    err = capsys.readouterr().err
    assert code == 1 and not out.exists() and list(tmp_path.iterdir()) == []
    assert f"{key[0]} of {key[1]}: no valid answer in 2 attempts" in " ".join(err.split())
    assert problem.split()[0] in err and "nothing written" in err


def infeasible(spec):
    """A stand-in semantic verifier: furniture and outdoor are disjoint regions."""
    for n, f in spec.nodes.items():
        if "furniture_r1 & outdoor_r1" in f:
            raise PlanError(f"no plan: node {n} cannot be satisfied", node=n)


def test_infeasible_spec_goes_back_to_grounding(fake_server):
    wrong = gnd([{"task_id": "Task_1.1.1.1", "formula": "F(furniture_r1 & outdoor_r1)"},
                 {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}])
    srv = fake_server(scripted(paper_answers("opp_task2"), {("grounding", "Task_1.1.1"): [wrong]}))
    tr = run2(srv.url, verify_plan=infeasible)
    assert same_spec(tr.spec, GOLD2)
    last = [b for b in srv.requests if classify(b)[:2] == ("grounding", "Task_1.1.1")][-1]
    assert "semantic verifier at node t1_1_1_1" in last["messages"][-1]["content"]
    assert [e.ok for e in tr.log if e.stage == "verify"] == [False, True]


def test_infeasible_spec_that_stays_infeasible_writes_nothing(fake_server, tmp_path, capsys):
    wrong = gnd([{"task_id": "Task_1.1.1.1", "formula": "F(furniture_r1 & outdoor_r1)"},
                 {"task_id": "Task_1.1.1.2", "formula": "F outdoor_r1"}])
    srv = fake_server(scripted(paper_answers("opp_task2"),
                               {("grounding", "Task_1.1.1"): [wrong] * 9}))
    out = tmp_path / "spec.yaml"
    code = cli([GOLD2.instruction, "--map", "supermarket", "--agents", "r1", "-o", str(out),
                "--model", "fake", "--base-url", srv.url, "--rounds", "2"], verify_plan=infeasible)
    err = " ".join(capsys.readouterr().err.split())
    assert code == 1 and not out.exists()
    assert "did not verify" in err and "node t1_1_1_1 cannot be satisfied" in err


def test_infeasible_parent_goes_back_to_relations(fake_server):
    def verify(spec):
        if spec.nodes["t1"].startswith("F(t1_1 & F(t1_3"):
            raise PlanError("no plan: node t1 cannot be satisfied", node="t1")

    wrong = json.dumps({"reasoning": "", "LTL_description": "", "relations": [
        {"kind": "sequence", "tasks": ["Task_1.1", "Task_1.3", "Task_1.2"], "targets": []}]})
    srv = fake_server(scripted(paper_answers("opp_task2"), {("relations", "Task_1"): [wrong]}))
    tr = run2(srv.url, verify_plan=verify)
    assert same_spec(tr.spec, GOLD2)


def test_server_errors_are_retried_inside_a_run(fake_server):
    answers = scripted(paper_answers("opp_task2"))
    seen = {"n": 0}

    def flaky(body):
        from nl_fakes import Reply
        seen["n"] += 1
        if seen["n"] in (1, 3):
            return Reply(status=429 if seen["n"] == 1 else 500, headers={"retry-after-ms": "1"})
        return answers(body)

    srv = fake_server(flaky)
    llm = OpenAIChat("fake", srv.url, api_key="dummy", max_retries=2)
    tr = translate(GOLD2.instruction, world=WORLD, agents={"r1": "dock"}, llm=llm, workers=1)
    assert same_spec(tr.spec, GOLD2)


def test_timeout_in_a_run_is_a_translation_error(fake_server):
    from nl_fakes import Reply
    srv = fake_server(lambda body: Reply("late", delay=1.0))
    llm = OpenAIChat("fake", srv.url, api_key="dummy", max_retries=0, timeout=0.2)
    with pytest.raises(TranslationError, match="decompose Task_1 .*no answer within the 0.2 s deadline"):
        translate(GOLD2.instruction, world=WORLD, agents={"r1": "dock"}, llm=llm)


def test_offline_free_text_goes_through_the_grammar_reader():
    tr = translate("Robot_1 goes to the pet area, then it returns to the dock.", world=WORLD,
                   agents={"r1": "dock"})
    assert "1.2. it returns to the dock" in tr.outline
    assert tr.formulas == {"t1": "F(t1_1 & F t1_2)", "t1_1": "F pet_r1", "t1_2": "F dock_r1"}
    assert tr.log[0].stage == "decompose" and tr.log[0].target == "reader"


def test_free_text_the_grammar_refuses_goes_through_the_splitter():
    text = ("Robot_3 collects outdoor products, staying away from the pet section, and then "
            "takes them to the packing area.")
    tr = translate(text, world=WORLD, agents={"r3": "dock"})
    assert tr.log[0].stage == "decompose" and tr.log[0].target == "splitter"
    assert "1.2 Robot_3 takes them to the packing area (after 1.1)" in tr.outline


def test_llm_stages_need_an_llm():
    with pytest.raises(TranslationError, match="no LLM given"):
        translate("go to the pet area", world=WORLD, agents={"r1": "dock"}, relations_by="llm")


def test_offline_error_is_not_retried_and_names_the_task():
    with pytest.raises(TranslationError, match=r"Task_1.2: 'Robot_1 visits the bakery' names no "
                                               r"place"):
        translate(outline="1. Shop\n  1.1 Robot_1 goes to pet\n  1.2 Robot_1 visits the bakery\n",
                  world=WORLD, agents={"r1": "dock"})


def test_per_parent_calls_run_concurrently(fake_server):
    import threading
    import time

    answers = scripted(paper_answers("opp_task1"))
    state = {"now": 0, "peak": 0}
    lock = threading.Lock()

    def respond(body):
        with lock:
            state["now"] += 1
            state["peak"] = max(state["peak"], state["now"])
        time.sleep(0.05)
        with lock:
            state["now"] -= 1
        return answers(body)

    srv = fake_server(respond)
    gold = load_spec("opp_task1")
    llm = OpenAIChat("fake", srv.url, api_key="dummy", max_retries=0)
    tr = translate(gold.instruction, world=WORLD, agents={a: "dock" for a in gold.agents},
                   llm=llm, workers=8)
    assert same_spec(tr.spec, gold) and state["peak"] >= 4


def test_cli_translates_free_text_offline_and_shows_the_outline(tmp_path, capsys):
    out = tmp_path / "spec.yaml"
    code = cli(["Robot_1 goes to the pharmacy, then to the checkout area.", "--map",
                "supermarket", "--agents", "r1", "--show-outline", "--no-plan", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "offline: grammar reader" in err and "decompose  reader" in err
    assert "1.1. Robot_1 goes to the pharmacy" in err and "1.2. to the checkout" in err
    assert load_spec(out).nodes["t1"] == "F(t1_1 & F t1_2)"


def test_siblings_that_must_finish_together_are_rejected_before_writing():
    outline = ("1. Meet (1.1 and 1.2 must be finished together)\n"
               "  1.1 Robot_1 goes to the pet section\n  1.2 Robot_1 goes to the dock\n")
    with pytest.raises(TranslationError, match="two children are done at the same step"):
        translate(outline=outline, world=WORLD, agents={"r1": "dock"})


def test_llm_relations_may_carry_an_atomic_condition():
    from hltl_env.nl.pipeline import _read_relations
    from hltl_env.nl.tree import parse_outline

    tree = parse_outline("1. Shop\n  1.1 Robot_1 goes to the grocery section\n")
    answer = json.dumps({"reasoning": "", "LTL_description": "never pet", "relations": [
        {"kind": "never", "tasks": [], "targets": [], "condition": "pet_r1"}]})
    rel = _read_relations(tree, "1", answer).relations[0]
    assert (rel.kind, rel.condition) == ("never", "pet_r1")


def test_a_relations_description_with_unread_words_goes_back_not_to_any_order():
    from hltl_env.nl.client import ScriptedLLM

    llm = ScriptedLLM({
        ("decompose", "Task_1"): "1. Do all\n  - 1.1. Robot_1 goes to the pharmacy\n"
                                 "  - 1.2. Robot_1 goes to the checkout\n",
        ("relations", "Task_1"): json.dumps({"LTL_description": "Task_1.2 is forbidden until "
                                             "Task_1.1 has been completed twice"}),
        ("grounding", "Task_1"): json.dumps({"leaves": [
            {"task_id": "Task_1.1", "formula": "F health_r1"},
            {"task_id": "Task_1.2", "formula": "F packing_r1"}]})})
    with pytest.raises(TranslationError, match="could not read the words 'twice'"):
        translate("Robot_1 goes to the pharmacy twice before the checkout.", world=WORLD,
                  agents={"r1": "dock"}, llm=llm)
