"""The shipped cassettes and outlines reproduce the shipped specs, offline."""

from __future__ import annotations

import argparse

import pytest

from hltl_env.data import data_dir
from hltl_env.logic import equivalent
from hltl_env.nl.cassettes import resolve_cassette, run_replay
from hltl_env.nl.client import Cassette, CassetteLLM
from hltl_env.nl.command import add_translate_command
from hltl_env.nl.pipeline import translate
from hltl_env.spec import load_spec
from hltl_env.world import load_map

NAMES = ["opp_task1", "opp_task2", "opp_task3", "dishwasher"]


def assert_same(spec, gold):
    assert spec.node_ids == gold.node_ids and dict(spec.children) == dict(gold.children)
    for n in gold.node_ids:
        assert equivalent(spec.formulas[n], gold.formulas[n]), (n, spec.nodes[n], gold.nodes[n])


@pytest.mark.parametrize("name", NAMES)
def test_cassette_replay_reproduces_the_shipped_spec(name):
    cas = Cassette.load(resolve_cassette(name))
    tr = run_replay(CassetteLLM(cas, "replay"), cas.meta["args"])
    assert_same(tr.spec, load_spec(name))


@pytest.mark.parametrize("name", NAMES)
def test_cassette_labels_whose_text_each_answer_is(name):
    cas = Cassette.load(resolve_cassette(name))
    sources = {e["stage"]: e["source"] for e in cas.entries.values()}
    assert sources["decompose"].startswith("paper: GPT-4's outline")
    assert "LTL_description: paper" in sources["relations"]
    assert "written for this cassette" in sources["relations"]
    assert sources["grounding"].startswith("written for this cassette")


@pytest.mark.parametrize("name", NAMES)
def test_offline_path_reproduces_the_shipped_spec_from_the_outline(name):
    gold = load_spec(name)
    outline = (data_dir("specs") / "eval" / "paper" / f"{name}.outline").read_text()
    world = load_map(gold.map) if gold.map else None
    props = {p: q.description for p, q in gold.propositions.items()} or None
    tr = translate(gold.instruction, outline=outline, world=world,
                   agents={a: g.start for a, g in gold.agents.items()}, propositions=props)
    assert_same(tr.spec, gold)


def test_cli_replay_writes_the_spec(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_translate_command(parser.add_subparsers())
    out = tmp_path / "t2.yaml"
    args = parser.parse_args(["translate", "--replay", "opp_task2", "-o", str(out)])
    assert args.func(args) == 0
    assert_same(load_spec(out), load_spec("opp_task2"))
    err = capsys.readouterr().err
    assert "decompose" in err and "t1_1_1_1" in err and "wrote" in err


def test_cli_replay_miss_writes_nothing(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_translate_command(parser.add_subparsers())
    out = tmp_path / "x.yaml"
    args = parser.parse_args(["translate", "Robot_1 goes to the pet area.", "--map",
                              "supermarket", "--agents", "r1", "--replay", "opp_task2", "-o",
                              str(out)])
    assert args.func(args) == 1 and not out.exists()
    err = " ".join(capsys.readouterr().err.split())
    assert "no recorded answer for stage 'decompose'" in err and "Robot_1 goes to the pet" in err
