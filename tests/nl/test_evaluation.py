"""The evaluation dataset and script: targets met offline, paper set through the cassettes."""

from __future__ import annotations

import subprocess
import sys

from hltl_env.data import data_dir
from hltl_env.nl.cassettes import resolve_cassette
from hltl_env.nl.client import Cassette, CassetteLLM
from hltl_env.nl.evaluation import evaluate_case, load_cases, summarize
from hltl_env.spec import load_spec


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


def test_offline_targets():
    results = [evaluate_case(c) for c in load_cases()]
    paper = summarize([r for r in results if r.case.group == "paper"])
    own = summarize([r for r in results if r.case.group == "own"])
    assert paper["nodes"].pct == 100.0
    assert own["nodes"].pct >= 90.0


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
