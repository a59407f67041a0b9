"""Specs without a plan: a clear PlanError naming the node, within a bounded budget."""

from __future__ import annotations

import time

import pytest

from hltl_env.errors import PlanError, SpecError
from hltl_env.planning import plan
from hltl_env.spec import SpecWarning


def spec(nodes: dict[str, str], agents=("r1",), **extra) -> dict:
    return {"name": "bad", "map": "supermarket_regions",
            "agents": {a: {"start": "dock"} for a in agents},
            "root": next(iter(nodes)), "nodes": nodes, **extra}


CASES = {
    "contradictory order": (spec({"t": "F(t1 & F t2) & F(t2 & F t1)", "t1": "F furniture_r1",
                                  "t2": "F pet_r1"}), {"t"}),
    "leaf in two places at once": (spec({"t": "F t1", "t1": "F(furniture_r1 & outdoor_r1)"}),
                                   {"t1"}),
}


@pytest.mark.parametrize("planner", ["fast", "exact"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_infeasible_spec_raises_plan_error_naming_node(case, planner, regions):
    d, nodes = CASES[case]
    t0 = time.process_time()  # CPU seconds: not stretched by other jobs on the machine
    with pytest.raises(PlanError) as e:
        plan(d, regions, planner, starts={"r1": "dock.n"}, budget=10)
    assert time.process_time() - t0 < 30
    assert e.value.node in nodes
    assert f"node {e.value.node}" in str(e.value)


TWO_AT_ONCE = spec({"t": "F(t1 & t2)", "t1": "F furniture_r1", "t2": "F outdoor_r1"})


@pytest.mark.parametrize("planner", ["fast", "exact"])
def test_two_children_at_once_is_a_spec_error_under_activation(planner, regions):
    # a child starts only when its parent needs it, so two never finish together on purpose:
    # the compiler says so (naming the node) before any search
    with pytest.warns(SpecWarning), pytest.raises(SpecError) as e:
        plan(TWO_AT_ONCE, regions, planner, starts={"r1": "dock.n"}, budget=10)
    assert e.value.node == "t"
    assert "node t" in str(e.value)


@pytest.mark.parametrize("planner", ["fast", "exact"])
def test_two_places_at_once_has_no_plan_under_event(planner, regions):
    t0 = time.process_time()  # CPU seconds: not stretched by other jobs on the machine
    with pytest.warns(SpecWarning), pytest.raises(PlanError) as e:
        plan(TWO_AT_ONCE, regions, planner, starts={"r1": "dock.n"}, budget=10,
             semantics="event")
    assert time.process_time() - t0 < 30
    assert e.value.node == "t"
    assert "node t" in str(e.value)


@pytest.mark.parametrize("planner", ["fast", "exact"])
def test_unreachable_region_names_the_leaf(planner):
    # a two-component map: the robot's component has no packing node
    world = {
        "name": "split",
        "nodes": {"a": [0, 0], "b": [1, 0], "c": [5, 0]},
        "edges": [["a", "b"]],
        "regions": {"dock": {"nodes": ["a"]}, "shelf": {"nodes": ["b"]},
                    "packing": {"nodes": ["c"]}},
    }
    from hltl_env.world import build_world, parse_map

    w = build_world(parse_map(world))
    d = {"name": "unreach", "agents": {"r1": {"start": "dock"}}, "root": "t",
         "nodes": {"t": "F(t1 & F t2)", "t1": "F shelf_r1", "t2": "F packing_r1"}}
    with pytest.raises(PlanError) as e:
        plan(d, w, planner, budget=10)
    assert e.value.node == "t2"


def test_unknown_planner_is_an_error(regions):
    from hltl_env.errors import HLTLError

    with pytest.raises(HLTLError, match="allowed: fast, exact"):
        plan("opp_task2", regions, "milp")
