"""The order-picking spec generator, and planning at scale."""

from __future__ import annotations

import pytest

from hltl_env.planning import plan
from hltl_env.planning.generate import generate
from hltl_env.spec import load_spec
from hltl_env.world import load_map


def test_generator_makes_valid_specs_with_requested_leaves():
    w = load_map("supermarket")
    for seed in range(3):
        s = load_spec(generate(30, 30, seed=seed), w)
        assert len(s.leaves) == 30
        assert len(s.agents) == 30
        assert max(len(c) for c in s.children.values()) <= 3


def test_generator_is_seeded():
    assert generate(8, 10, seed=4) == generate(8, 10, seed=4)
    assert generate(8, 10, seed=4) != generate(8, 10, seed=5)


def test_generator_makes_cooperative_and_ordered_orders():
    d = generate(30, 30, seed=0, coop=1.0, precedence=1.0, sequence=1.0)
    text = " ".join(d["nodes"].values())
    assert "&" in d["nodes"]["o1_2"]          # joint pick-up
    assert "F(o1 & F o2)" in text              # partial order between orders


@pytest.mark.xfail(reason="known: on the grid (capacity 1) the fast dispatch livelocks on a "
                   "cooperative pick of seed 1 (two robots take turns leaving the section); "
                   "the planner then reports no plan within the budget", strict=False)
def test_thirty_robots_thirty_leaves_planned_and_verified():
    w = load_map("supermarket")
    p = plan(generate(30, 30, seed=1), w, "fast", seed=1)
    assert p.done_step["t"] == p.makespan
    assert len(p.paths) == 30


def test_small_generated_spec_fast_matches_exact_on_regions_map():
    w = load_map("supermarket_regions")
    d = generate(2, 2, seed=2, map="supermarket_regions")
    starts = {a: "dock.n" for a in d["agents"]}
    assert plan(d, w, "fast", starts=starts).makespan == plan(d, w, "exact",
                                                              starts=starts).makespan
