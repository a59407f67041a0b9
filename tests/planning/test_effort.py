"""Plans do not depend on the clock: the searches are bounded by work, the budget is an outer
stop, and a plan the budget cut says so."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from hltl_env.planning import exact, plan
from hltl_env.planning.command import print_plan
from hltl_env.planning.effort import Effort


def _bytes(p) -> str:
    return json.dumps(p.to_json(), indent=1)


def _slow_clock(monkeypatch, factor: float) -> None:
    """A machine ``factor`` times slower (or that much more loaded): every interval the
    planners time is ``factor`` times as long."""
    real = time.perf_counter
    base = real()
    monkeypatch.setattr(time, "perf_counter", lambda: base + (real() - base) * factor)


# a budget no run reaches, even 50 times slower: the plan must not depend on the speed
# (the old 2 s cap on the fast planner's improvement made it)
HOUR = 3600.0


@pytest.mark.parametrize("task", ["opp_task1", "opp_task3"])
def test_plan_json_is_the_same_on_a_slow_machine(grid, monkeypatch, task):
    quick = plan(task, grid, seed=0, budget=HOUR)
    assert quick.stopped is None and quick.work["rollouts"] >= 1
    _slow_clock(monkeypatch, 50.0)
    slow = plan(task, grid, seed=0, budget=HOUR)
    assert slow.stopped is None
    assert _bytes(slow) == _bytes(quick)


def test_exact_plan_json_is_the_same_on_a_slow_machine(regions, monkeypatch):
    quick = plan("opp_task2", regions, "exact", seed=0, budget=HOUR)
    _slow_clock(monkeypatch, 50.0)
    assert _bytes(plan("opp_task2", regions, "exact", seed=0, budget=HOUR)) == _bytes(quick)


def test_a_budget_cut_is_said_in_the_plan_its_json_and_the_output(grid, monkeypatch):
    """The clock runs out as the one-robot part's exact search starts: the dispatch plan
    stands, and the plan says what the budget stopped."""
    real_solve, real_clock = exact.solve, time.perf_counter
    late = []
    monkeypatch.setattr(time, "perf_counter", lambda: real_clock() + (1e6 if late else 0.0))

    def solve(*a, **kw):
        late.append(True)
        return real_solve(*a, **kw)

    monkeypatch.setattr(exact, "solve", solve)
    p = plan("opp_task2", grid, seed=0)
    assert p.stopped is not None and p.stopped.startswith("stopped by the 30 s budget ")
    assert "exact search" in p.stopped
    assert json.loads(_bytes(p))["stopped"] == p.stopped
    from rich.console import Console

    console = Console(record=True, width=300)
    print_plan(p, console)
    assert p.stopped in console.export_text()


def test_a_plan_that_ran_to_its_work_bounds_says_nothing_was_stopped(regions):
    p = plan("opp_task2", regions, seed=0)
    assert p.stopped is None and json.loads(_bytes(p))["stopped"] is None
    assert "runtime_s" not in p.to_json()  # the one number that differs between runs


def test_without_improvement_no_rollout_is_made(grid):
    p = plan("opp_task1", grid, seed=0, improve=False)
    assert p.work.get("rollouts", 0) == 0 and p.work.get("polish rounds", 0) == 0
    assert p.makespan >= plan("opp_task1", grid, seed=0).makespan


def test_effort_keeps_the_first_cut_only():
    e = Effort(deadline=time.perf_counter() - 1, seconds=5)
    assert e.over("in the pilot search after 3 of at most 40 rollouts")
    assert e.over(lambda: "in the travel polish after 1 of at most 3 rounds")
    assert e.stopped == "stopped by the 5 s budget in the pilot search after 3 of at most 40 " \
                        "rollouts"
    assert not Effort(deadline=time.perf_counter() + 60).over("never")


def test_hltl_plan_json_is_byte_identical_across_processes_and_load(tmp_path):
    """Two ``hltl plan opp_task1 --seed 0 --json`` processes (other hash seeds), the second
    beside a busy CPU, write the same bytes."""
    outs = []
    for n, busy in enumerate((False, True)):
        out = tmp_path / f"p{n}.json"
        burner = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
        try:
            env = {**os.environ, "PYTHONHASHSEED": str(n + 1)}
            r = subprocess.run([sys.executable, "-m", "hltl_env.cli", "plan", "opp_task1",
                                "--seed", "0", "--json", str(out)], env=env,
                               capture_output=True, text=True, timeout=600)
        finally:
            if burner is not None:
                burner.kill()
                burner.wait()
        assert r.returncode == 0, r.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    assert json.loads(outs[0])["stopped"] is None
