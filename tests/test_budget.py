"""The cross-layer work budget (hltl_env.budget): loops below plan() stop when it runs out."""

from __future__ import annotations

import time

import pytest

from hltl_env import budget
from hltl_env.errors import PlanError


def past() -> float:
    return -1.0  # a budget that ended a second ago


def test_check_raises_only_inside_an_expired_budget():
    budget.check("nothing")  # no budget open
    assert budget.left() is None
    with budget.until(60, "outer"):
        budget.check()
        assert 0 < budget.left() <= 60
        with budget.until(past(), "inner"), pytest.raises(budget.OutOfTime,
                                                          match="the inner ran out while x"):
            budget.check("x")
        budget.check()  # the inner one is closed again
    with budget.until(past(), "early"), budget.until(60, "late"), \
            pytest.raises(budget.OutOfTime, match="early"):
        budget.check()  # the earliest deadline wins


def test_spec_validation_and_monitor_compilation_check_the_budget():
    from hltl_env.spec import CompiledSpec, load_spec

    nodes = {f"t{i}": f"F t{i + 1}" for i in range(1, 50)} | {"t50": "F dock_r1"}
    spec = {"map": "supermarket", "agents": {"r1": {"start": "dock"}}, "root": "t1",
            "nodes": nodes}
    with budget.until(past(), "test budget"), pytest.raises(budget.OutOfTime,
                                                            match="parsing the 50 nodes"):
        load_spec(spec)
    s = load_spec(spec)
    with budget.until(past(), "test budget"), pytest.raises(budget.OutOfTime,
                                                            match="translating the 50 nodes"):
        CompiledSpec(s)


def test_plan_of_a_big_spec_ends_at_its_budget_with_a_plan_error():
    from hltl_env.planning import plan

    nodes = {f"t{i}": f"F t{i + 1}" for i in range(1, 3000)} | {"t3000": "F dock_r1"}
    spec = {"map": "supermarket", "agents": {"r1": {"start": "dock"}}, "root": "t1",
            "nodes": nodes}
    cpu = time.process_time()
    with pytest.raises(PlanError, match=r"no plan found within the budget of 0.05 s \(the "
                                        r"budget of 0.05 s ran out while"):
        plan(spec, budget=0.05)
    assert time.process_time() - cpu < 5  # not the whole validation and compilation
