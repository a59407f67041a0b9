"""The exact corpus judge, and the score on the public CleanUp half when it is present."""

from __future__ import annotations

from pathlib import Path

import pytest

from hltl_env.nl.corpus import (
    CorpusError,
    disagreement,
    physical_letters,
    read_corpus,
    score_corpus,
)
from hltl_env.spec import load_spec
from hltl_env.world import load_map

CORPORA = Path(__file__).resolve().parents[3] / "shared" / "corpora"


@pytest.fixture(scope="module")
def world():
    return load_map("supermarket_regions")


def _flat(formula: str, world):
    return load_spec({"name": "x", "map": world.name, "agents": {"r1": {}}, "root": "t1",
                      "nodes": {"t1": formula}}, world=world)


def test_physical_letters_hold_one_region_or_none(world) -> None:
    letters = physical_letters(world, ("r1",))
    assert frozenset() in letters
    assert all(len(x) <= 1 for x in letters)
    assert {next(iter(x)) for x in letters if x} == {f"{r}_r1" for r in world.region_names}


def test_order_is_told_apart_from_any_order(world) -> None:
    letters = physical_letters(world, ("r1",))
    trace = disagreement(_flat("F health_r1 & F pet_r1", world), "F(health_r1 & F pet_r1)",
                         world, letters)
    assert trace is not None
    # the disagreeing trace visits pet before health
    seen = [next(iter(x)) for x in trace if x]
    assert seen.index("pet_r1") < seen.index("health_r1")


def test_never_as_a_task_agrees_with_the_guarded_until(world) -> None:
    letters = physical_letters(world, ("r1",))
    spec = _flat("!pet_r1 U (health_r1 & !pet_r1)", world)
    assert disagreement(spec, "F health_r1 & G !pet_r1", world, letters) is None
    assert disagreement(_flat("F health_r1", world), "F health_r1 & G !pet_r1", world,
                        letters) is not None


def test_a_hierarchy_is_judged_through_the_monitor(world) -> None:
    spec = load_spec({"name": "x", "map": world.name, "agents": {"r1": {}}, "root": "t1",
                      "nodes": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F health_r1",
                                "t1_2": "F pet_r1"}}, world=world)
    letters = physical_letters(world, ("r1",))
    assert disagreement(spec, "F(health_r1 & F pet_r1)", world, letters) is None
    assert disagreement(spec, "F(pet_r1 & F health_r1)", world, letters) is not None


def test_bad_corpus_files_name_the_line(tmp_path) -> None:
    p = tmp_path / "c.tsv"
    p.write_text("text\tltl\ngo to red\tF(red_r1\n")
    with pytest.raises(CorpusError, match=r"c.tsv:2: the gold formula does not parse"):
        read_corpus(p)
    p.write_text("command\tformula\n")
    with pytest.raises(CorpusError, match="header"):
        read_corpus(p)


@pytest.mark.skipif(not (CORPORA / "cleanup_dev.tsv").is_file(),
                    reason="the public CleanUp half is not beside the checkout (../shared/corpora)")
def test_cleanup_half_scores_as_reported() -> None:
    from hltl_env.nl.pipeline import infer_agents, translate

    world = load_map(CORPORA / "cleanup.yaml")
    rows = read_corpus(CORPORA / "cleanup_dev.tsv")
    verdicts = score_corpus(rows, world, lambda text: translate(
        text, world=world, agents=infer_agents(text, world)).spec)
    n = len(verdicts)
    right = sum(v.verdict == "right" for v in verdicts) / n
    wrong = sum(v.verdict == "silently wrong" for v in verdicts) / n
    assert not [v for v in verdicts if v.verdict == "crashed"]
    assert right >= 0.93 and wrong <= 0.01, (right, wrong)
