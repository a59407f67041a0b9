"""The evaluation dataset and script: targets met offline, paper set through the cassettes."""

from __future__ import annotations

import subprocess
import sys

from hltl_env.data import data_dir
from hltl_env.nl.cassettes import resolve_cassette
from hltl_env.nl.client import Cassette, CassetteLLM
from hltl_env.nl.evaluation import (
    EVAL_DIR,
    evaluate_case,
    load_cases,
    summarize,
    trace_disagreement,
)
from hltl_env.spec import load_spec
from hltl_env.spec.monitor import Monitor
from hltl_env.world import load_map


def test_dataset_shape():
    cases = load_cases()
    own = [c for c in cases if c.group == "own"]
    assert len([c for c in cases if c.group == "paper"]) == 4 and len(own) >= 20
    depths, robots = set(), set()
    for c in own:
        gold = load_spec(c.gold_path)
        assert gold.instruction and c.outline_path.is_file()
        depths.add(gold.depth)
        robots.add(len(gold.agents))
    assert {2, 3, 4} <= depths and {1, 2, 3} <= robots


def test_adversarial_set_shape():
    cases = [c for c in load_cases() if c.group == "adversarial"]
    assert len(cases) >= 40
    depths, robots = set(), set()
    for c in cases:
        gold = load_spec(c.gold_path)
        depths.add(gold.depth)
        robots.add(len(gold.agents))
    assert {2, 3} <= depths and {1, 2, 3} <= robots
    assert sum(c.outline_path is None for c in cases) >= 5          # free text for the splitter
    first = (EVAL_DIR / "adversarial" / "FIRST_SCORE.md").read_text()
    assert "2/47 (4%)" in first and "WRONG SPEC WRITTEN" in first


def test_holdout_set_was_scored_before_the_reader_saw_it():
    cases = [c for c in load_cases() if c.group == "holdout"]
    assert len(cases) >= 15
    first = (EVAL_DIR / "holdout" / "FIRST_SCORE.md").read_text()
    assert "5/16 (31%)" in first


def test_freetext_set_shape_and_first_score():
    """The free-text holdout: text beside every gold, 1-3 robots, 2-3 levels, scored before use."""
    cases = [c for c in load_cases() if c.group == "freetext"]
    assert len(cases) >= 40
    depths, robots = set(), set()
    for c in cases:
        gold = load_spec(c.gold_path)
        assert c.outline_path is None
        assert gold.instruction == c.gold_path.with_suffix(".txt").read_text().strip()
        Monitor(gold)
        depths.add(gold.depth)
        robots.add(len(gold.agents))
    assert depths == {2, 3} and robots == {1, 2, 3}
    first = (EVAL_DIR / "freetext" / "FIRST_SCORE.md").read_text()
    assert "2/48 (4%)" in first and "WRONG SPEC WRITTEN" in first


def test_offline_targets():
    results = [evaluate_case(c) for c in load_cases()]
    paper = summarize([r for r in results if r.case.group == "paper"])
    own = summarize([r for r in results if r.case.group == "own"])
    adv = summarize([r for r in results if r.case.group == "adversarial"])
    assert paper["nodes"].pct == 100.0
    assert own["nodes"].pct >= 90.0
    assert adv["specs"].pct >= 95.0
    assert adv["silent misses"].correct == 0      # every miss fails loudly
    held = summarize([r for r in results if r.case.group == "holdout"])
    assert held["silent misses"].correct == 0


def test_trace_judge_tells_orders_apart():
    world = load_map("supermarket")
    gold = load_spec({"name": "g", "map": "supermarket", "agents": {"r1": {"start": "dock"}},
                      "root": "t1", "nodes": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F pet_r1",
                                              "t1_2": "F dock_r1"}}, world=world)
    loose = load_spec({**gold.to_dict(), "nodes": {**gold.nodes, "t1": "F t1_1 & F t1_2"}},
                      world=world)
    assert trace_disagreement(gold, gold, world) is None
    assert "root done/failed at step" in trace_disagreement(loose, gold, world)


def test_paper_set_through_the_cassettes():
    for c in load_cases():
        if c.group == "paper":
            r = evaluate_case(c, llm_for=lambda case: CassetteLLM(
                Cassette.load(resolve_cassette(case.name)), "replay"))
            assert r.ok, (c.name, r.error, r.nodes)


def test_script_prints_the_table():
    script = data_dir("specs").parent / "scripts" / "eval_translation.py"
    out = subprocess.run([sys.executable, str(script), "--set", "paper"], capture_output=True,
                         text=True, env={"COLUMNS": "160", "PATH": ""}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "Per-stage accuracy" in out.stdout and "55/55 (100%)" in out.stdout
