"""Collision-free plans on maps with capacities, the objective switch, budgets and diagnoses."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from hltl_env.errors import HLTLError, PlanError
from hltl_env.logic import parse
from hltl_env.planning import plan
from hltl_env.planning.diagnose import ordering_cycle
from hltl_env.planning.generate import generate
from hltl_env.planning.mapf import pibt_step, repair, repair_with_waits, reroute
from hltl_env.planning.shorten import labels_in_order
from hltl_env.world.occupancy import plan_conflicts, replay_blocked

TASKS = ["opp_task1", "opp_task2", "opp_task3"]


def conflicts(p, world):
    return plan_conflicts([p.paths[a] for a in p.spec.agent_ids], world.capacity)


@pytest.mark.parametrize("objective", ["makespan", "travel"])
@pytest.mark.parametrize("name", TASKS)
def test_fast_grid_plans_are_collision_free(name, objective, grid):
    for seed in (0, 1):
        p = plan(name, grid, "fast", seed=seed, objective=objective)
        assert conflicts(p, grid) == []
        assert replay_blocked([p.paths[a] for a in p.spec.agent_ids], grid.capacity) is None


@pytest.mark.parametrize("name", ["opp_task1", "opp_task3"])
def test_exact_grid_plans_are_collision_free(name, grid):
    p = plan(name, grid, "exact", seed=0, budget=60, objective="travel")
    assert conflicts(p, grid) == []
    assert p.planner.startswith("exact")


def test_generated_thirty_robots_collision_free(grid):
    p = plan(generate(30, 30, seed=0), grid, "fast", seed=0)
    assert conflicts(p, grid) == []


def test_travel_objective_is_no_worse_for_one_robot(grid):
    # one robot: the travel polish finds the fewest moves with the same labels
    for seed in (0, 1, 2):
        a = plan("opp_task2", grid, "fast", seed=seed, objective="makespan")
        b = plan("opp_task2", grid, "fast", seed=seed, objective="travel")
        assert b.total_travel <= a.total_travel


def test_unknown_objective_is_an_error(regions):
    with pytest.raises(HLTLError, match="allowed: makespan, travel"):
        plan("opp_task2", regions, objective="energy")


def test_regions_map_has_no_capacity_so_robots_may_share_nodes(regions):
    p = plan("opp_task1", regions, "fast", starts={a: "dock.n" for a in ("r1", "r2", "r3")})
    assert not regions.capacity.any()
    assert p.makespan > 0


# -- PIBT and the repair on a tiny corridor ---------------------------------------------------

def test_pibt_pushes_a_holder_aside_and_never_swaps():
    cap = np.ones(4, np.int32)
    # line 0-1-2-3: robot 0 at 0 wants 1 where robot 1 holds (it may step to 2)
    assert pibt_step([0, 1], [[1, 0], [1, 2, 0]], cap, [0, 1]) == [1, 2]
    # robot 1 may only go back to 0: that is a swap, so nobody moves
    assert pibt_step([0, 1], [[1, 0], [1, 0]], cap, [0, 1]) == [0, 1]
    # three robots for one cell: the first in the order gets it
    nxt = pibt_step([1, 2, 3], [[0, 1], [0, 2], [0, 3]], np.ones(4, np.int32), [2, 0, 1])
    assert nxt == [1, 2, 0]


def test_repair_keeps_labels_and_removes_conflicts(map_from_text):
    w = map_from_text
    # a 3x2 grid; robots 0 and 1 cross through cell (1,0) at the same step
    bits = np.zeros((2, w.num_nodes), np.int64)
    a, b = w.node("0,0"), w.node("2,0")
    mid = w.node("1,0")
    paths = [[a, mid, b], [b, mid, a]]
    assert plan_conflicts(paths, w.capacity)
    fixed = repair(paths, bits, w)
    assert fixed is not None and plan_conflicts(fixed, w.capacity) == []


def test_repair_with_waits_lets_one_robot_pass_another(map_from_text):
    w = map_from_text
    # robots swap ends of the 3x2 grid's bottom row in two steps: no route with that timing;
    # with everybody pausing (twice) one goes round through the top row
    left, mid, right = w.node("0,0"), w.node("1,0"), w.node("2,0")
    bits = np.zeros((2, w.num_nodes), np.int64)
    bits[0, left], bits[0, right], bits[1, right], bits[1, left] = 1, 2, 1, 2
    paths = [[left, mid, right], [right, mid, left]]
    assert repair(paths, bits, w) is None
    fixed = repair_with_waits(paths, bits, w, math.inf, lambda ps: True)
    assert fixed is not None and plan_conflicts(fixed, w.capacity) == []
    for i in (0, 1):  # the same labels in the same order, ends included
        assert labels_in_order(fixed[i], bits[i]) == labels_in_order(paths[i], bits[i])
    assert repair_with_waits(paths, bits, w, math.inf, lambda ps: False) is None


def test_reroute_may_pass_through_a_region_in_transit(map_from_text):
    w = map_from_text
    # the path goes round the middle cell (another region of the robot) through the top row
    left, mid, right = w.node("0,0"), w.node("1,0"), w.node("2,0")
    bits = np.zeros((1, w.num_nodes), np.int64)
    bits[0, left], bits[0, mid], bits[0, right] = 1, 4, 2
    path = [left, w.node("0,1"), w.node("1,1"), w.node("2,1"), right]
    assert reroute([path], 0, bits, w) == path  # same labels: no shortcut
    short = reroute([path], 0, bits, w, through=True)
    assert mid in short and short[-1] == right and len(short) == len(path)
    assert sum(a != b for a, b in zip(short, short[1:], strict=False)) == 2


@pytest.fixture
def map_from_text():
    from hltl_env.world import build_world, parse_map

    return build_world(parse_map({"name": "g", "grid": {"width": 3, "height": 2},
                                  "regions": {}, "capacity": 1}))


# -- budgets -----------------------------------------------------------------------------------

def test_budget_is_honoured_on_a_hard_spec(grid):
    # 30 robots, 90 leaves: the exact search's joint moves are an astronomic product
    d = generate(30, 90, seed=0)
    budget = 4.0
    # the planner's budget is wall-clock seconds; its CPU seconds are at most those, and they
    # do not grow when other jobs share the machine (wall time does: the planner then stops
    # on time but the assertion would not hold)
    t0 = time.process_time()
    try:
        p = plan(d, grid, "exact", seed=0, budget=budget)
    except PlanError as e:
        assert "budget" in str(e)
    else:
        assert conflicts(p, grid) == []
    assert time.process_time() - t0 <= budget * 1.1


# -- diagnoses ---------------------------------------------------------------------------------

def spec(nodes, agents=("r1",)):
    return {"name": "bad", "map": "supermarket_regions",
            "agents": {a: {"start": "dock"} for a in agents},
            "root": next(iter(nodes)), "nodes": nodes}


@pytest.mark.parametrize("planner", ["fast", "exact"])
def test_ordering_cycle_is_named(planner, regions):
    d = spec({"t": "F(t1 & F t2) & F(t2 & F t1)", "t1": "F furniture_r1", "t2": "F pet_r1"})
    with pytest.raises(PlanError) as e:
        plan(d, regions, planner, starts={"r1": "dock.n"}, budget=5)
    assert e.value.node == "t"
    assert "cycle (t1 before t2 before t1)" in str(e.value)
    assert "each of its parts" not in str(e.value)


def test_ordering_cycle_through_three_children_and_not_in_a_choice():
    kids = {"a", "b", "c"}
    assert ordering_cycle(parse("F(a & F b) & F(b & F c) & F(c & F a)"), kids) == ["a", "b", "c"]
    assert ordering_cycle(parse("F(a & F b) | F(b & F a)"), kids) == []
    assert ordering_cycle(parse("F(a & F(b & F c))"), kids) == []


@pytest.mark.parametrize("planner", ["fast", "exact"])
def test_one_robot_in_two_places_is_named(planner, regions):
    d = spec({"t": "F t1", "t1": "F(health_r1 & grocery_r1)"})
    with pytest.raises(PlanError) as e:
        plan(d, regions, planner, starts={"r1": "dock.n"}, budget=5)
    assert e.value.node == "t1"
    assert "needs robot r1 in two places at the same instant" in str(e.value)
    assert "unreachable" not in str(e.value)


def test_two_robots_in_two_places_is_fine(regions):
    d = spec({"t": "F t1", "t1": "F(health_r1 & grocery_r2)"}, agents=("r1", "r2"))
    p = plan(d, regions, "fast", starts={"r1": "dock.n", "r2": "dock.n"})
    assert p.makespan > 0


def test_unreachable_region_is_named_as_unreachable():
    from hltl_env.world import build_world, parse_map

    w = build_world(parse_map({
        "name": "split", "nodes": {"a": [0, 0], "b": [1, 0], "c": [5, 0]}, "edges": [["a", "b"]],
        "regions": {"dock": {"nodes": ["a"]}, "shelf": {"nodes": ["b"]},
                    "packing": {"nodes": ["c"]}}}))
    d = {"name": "u", "agents": {"r1": {"start": "dock"}}, "root": "t",
         "nodes": {"t": "F(t1 & F t2)", "t1": "F shelf_r1", "t2": "F packing_r1"}}
    with pytest.raises(PlanError) as e:
        plan(d, w, "exact", budget=5)
    assert e.value.node == "t2" and "unreachable" in str(e.value)


def test_out_of_budget_says_so_and_not_unsatisfiable(grid):
    d = generate(30, 90, seed=0)
    try:
        plan(d, grid, "exact", seed=0, budget=0.5)
    except PlanError as e:
        assert "within the budget" in str(e)
        assert "cannot be satisfied" not in str(e)
