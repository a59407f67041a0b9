"""The order-picking spec generator, and planning at scale."""

from __future__ import annotations

from hltl_env.planning import plan
from hltl_env.planning.generate import generate
from hltl_env.spec import load_spec
from hltl_env.world import load_map
from hltl_env.world.occupancy import replay_blocked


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


def test_thirty_robots_thirty_leaves_planned_and_verified():
    # seed 1 once livelocked on the grid: idle robots parked in the outdoor aisle pushed the
    # two robots of the cooperative pick o3_2 out of it in turn
    w = load_map("supermarket")
    p = plan(generate(30, 30, seed=1), w, "fast", seed=1)
    assert p.done_step["t"] == p.makespan
    assert len(p.paths) == 30
    assert replay_blocked([p.paths[a] for a in p.spec.agent_ids], w.capacity) is None


def test_small_generated_spec_fast_matches_exact_on_regions_map():
    w = load_map("supermarket_regions")
    d = generate(2, 2, seed=2, map="supermarket_regions")
    starts = {a: "dock.n" for a in d["agents"]}
    assert plan(d, w, "fast", starts=starts).makespan == plan(d, w, "exact",
                                                              starts=starts).makespan
