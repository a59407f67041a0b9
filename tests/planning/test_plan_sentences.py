"""Every plan of the order-picking tasks respects each sentence of its task (issue 12).

Fast and exact plans of opp_task1-3 (and their role versions, fast), several seeded dock starts,
both maps, under the activation semantics: the monitor (same semantics) accepts each plan, and
the per-sentence checks of ``tests/spec/sentences.py`` -- written over the plan's region trace,
independently of the monitor and of the spec files -- all hold. The event semantics still plans
(with specs in its own idiom) and its plans are accepted by the event monitor.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pytest

from hltl_env.planning import Plan, plan, verify
from hltl_env.spec import load_spec
from hltl_env.world import load_map
from tests.spec.sentences import failed_sentences, region_trace

ROOT = Path(__file__).resolve().parents[2]
TASKS = ["opp_task1", "opp_task2", "opp_task3"]
ROLE_OF = {"a": "r1", "b": "r2", "c": "r3"}  # the role specs' Robot_1, Robot_2, Robot_3


@cache
def world(name: str):
    return load_map(name)


def trace_of(p: Plan) -> dict[str, list]:
    """The plan's region trace, keyed by the task's robots (r1, r2, r3): for a role spec the
    robot bound to role a plays Robot_1, b Robot_2, c Robot_3."""
    w = p.world
    if p.binding:
        robots = {ROLE_OF[role]: agent for role, agent in p.binding.items()}
    else:
        robots = {a: a for a in p.spec.agent_ids}
    names = sorted(robots)
    steps = [[p.paths[robots[r]][t] for r in names] for t in range(p.makespan + 1)]
    return region_trace(w, steps, names)


def check(p: Plan, task: str, semantics: str = "activation") -> None:
    w = p.world
    m = verify(p.spec, w, p.paths, semantics)
    assert m.success, (task, p.planner, m.info())
    assert m.done_step == p.done_step
    assert p.done_step[p.spec.root] == p.makespan
    assert p.semantics == semantics
    for path in p.paths.values():
        assert len(path) == p.makespan + 1
        assert all(a == b or w.graph.has_edge(a, b) for a, b in zip(path, path[1:], strict=False))
    if semantics == "activation":
        assert failed_sentences(task, trace_of(p)) == [], (task, p.planner, p.paths)


# regions map: 3 dock cells, so seeds give different start assignments; the exact search is fast
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("planner", ["fast", "exact"])
@pytest.mark.parametrize("task", TASKS)
def test_regions_map_plans_respect_every_sentence(task, planner, seed):
    p = plan(task, world("supermarket_regions"), planner, seed=seed)
    check(p, task)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("task", TASKS)
def test_grid_fast_plans_respect_every_sentence(task, seed):
    p = plan(task, world("supermarket"), "fast", seed=seed)
    check(p, task)


# task 1's exact search on the grid takes seconds: one seed here (test_plan.py plans seed 3)
@pytest.mark.parametrize("task, seed", [("opp_task1", 0), ("opp_task2", 0), ("opp_task2", 5),
                                        ("opp_task3", 0), ("opp_task3", 5)])
def test_grid_exact_plans_respect_every_sentence(task, seed):
    p = plan(task, world("supermarket"), "exact", seed=seed, budget=60)
    check(p, task)


@pytest.mark.parametrize("map_name, seed", [("supermarket_regions", 0), ("supermarket", 1)])
@pytest.mark.parametrize("task", TASKS)
def test_role_plans_respect_every_sentence(task, map_name, seed):
    name = str(ROOT / "specs" / "roles" / f"{task}_roles.yaml")
    p = plan(name, world(map_name), "fast", seed=seed)
    assert set(p.binding) <= set(ROLE_OF)
    check(p, task)


def test_exact_regions_optimum_from_the_north_dock():
    """The strict reading's optimum from dock.n: task 2 is 110 (an independent computation
    agrees); task 1 is 86, two steps above the independent 84: Robot_1 must be in furniture
    before Robot_3 (both start at dock.n, at the same distance, so Robot_3 arrives a step after
    Robot_1), and the joint retrieval t1_1_3 starts only after Robot_3's arrival t1_1_2 (Table
    II "after which"), so it is read the step after the meeting. With the arrival allowed at the
    same step and the retrieval at the arrival, the exact planner gives 84 too."""
    w = world("supermarket_regions")
    got = {}
    for task in ("opp_task1", "opp_task2"):
        p = plan(task, w, "exact", starts={a: "dock.n" for a in load_spec(task).agents})
        check(p, task)
        got[task] = p.makespan
    assert got == {"opp_task1": 86, "opp_task2": 110}


def test_early_visits_do_not_count_in_task2_plans():
    """Issue 12: every event-reading plan entered grocery first; under activation a grocery
    visit counts only after furniture and outdoor are both done."""
    p = plan("opp_task2", world("supermarket_regions"), "exact", seed=0)
    grocery = p.done_step["t1_1_2_2"]
    assert grocery > max(p.done_step["t1_1_1_1"], p.done_step["t1_1_1_2"])


# -- event semantics ---------------------------------------------------------------------------

# opp_task2 in the event idiom ("go back to the dock" must leave it first: a plain F dock would
# be done at reset, in the dock), as shipped before activation
EVENT_TASK2 = {
    "name": "opp_task2_event", "map": "supermarket", "agents": {"r1": {"start": "dock"}},
    "root": "t1",
    "nodes": {
        "t1": "F(t1_1 & F(t1_2 & F t1_3))",
        "t1_1": "F(t1_1_1 & F(t1_1_2 & F t1_1_3))",
        "t1_1_1": "F t1_1_1_1 & F t1_1_1_2", "t1_1_1_1": "F furniture_r1",
        "t1_1_1_2": "F outdoor_r1",
        "t1_1_2": "F t1_1_2_1 & F t1_1_2_2", "t1_1_2_1": "F health_r1",
        "t1_1_2_2": "F grocery_r1",
        "t1_1_3": "F t1_1_3_1 & F t1_1_3_2", "t1_1_3_1": "F electronics_r1",
        "t1_1_3_2": "F pet_r1",
        "t1_2": "F packing_r1", "t1_3": "F(!dock_r1 & F dock_r1)",
    },
}
EVENT_TASK3 = {
    "name": "opp_task3_event", "map": "supermarket",
    "agents": {a: {"start": "dock"} for a in ("r1", "r2", "r3")}, "root": "t1",
    "nodes": {
        "t1": "F t1_1 & (F t1_2 | F t1_3) & F outdoor_r2 & F outdoor_r3",
        "t1_1": "(!t1_1_5 U t1_1_1) & (!t1_1_5 U t1_1_2) & (!t1_1_5 U t1_1_3) "
                "& (!t1_1_5 U t1_1_4) & F(t1_1_5 & F t1_1_6)",
        "t1_1_1": "F health_r1", "t1_1_2": "F grocery_r1", "t1_1_3": "F electronics_r1",
        "t1_1_4": "F pet_r1", "t1_1_5": "F packing_r1", "t1_1_6": "F(!dock_r1 & F dock_r1)",
        "t1_2": "F(t1_2_1 & F(t1_2_2 & F t1_2_3))", "t1_2_1": "F outdoor_r2",
        "t1_2_2": "F packing_r2", "t1_2_3": "F(!dock_r2 & F dock_r2)",
        "t1_3": "F(t1_3_1 & F(t1_3_2 & F t1_3_3))", "t1_3_1": "F outdoor_r3",
        "t1_3_2": "F packing_r3", "t1_3_3": "F(!dock_r3 & F dock_r3)",
    },
}


EVENT_CASES = [(spec, planner, map_name) for spec in (EVENT_TASK2, EVENT_TASK3)
               for planner in ("fast", "exact")
               for map_name in ("supermarket_regions", "supermarket")
               if not (spec is EVENT_TASK3 and planner == "exact" and map_name == "supermarket")]


@pytest.mark.parametrize("spec, planner, map_name", EVENT_CASES,
                         ids=[f"{s['name']}-{p}-{m}" for s, p, m in EVENT_CASES])
def test_event_semantics_still_plans(spec, planner, map_name):
    p = plan(spec, world(map_name), planner, seed=0, semantics="event", budget=60)
    check(p, spec["name"], "event")


def test_event_regions_optimum_of_task2_is_below_the_strict_reading():
    """The event reading lets grocery count on the way to furniture: 98 < 110."""
    p = plan(EVENT_TASK2, world("supermarket_regions"), "exact", starts={"r1": "dock.n"},
             semantics="event")
    assert p.makespan == 98
    assert p.done_step["t1_1_2_2"] < p.done_step["t1_1_1"]


def test_event_plan_is_not_an_activation_plan():
    """The event optimum counts its early grocery visit; the activation monitor does not."""
    p = plan(EVENT_TASK2, world("supermarket_regions"), "exact", starts={"r1": "dock.n"},
             semantics="event")
    assert not verify(p.spec, p.world, p.paths, "activation").success
