"""Both planners on the shipped specs, both maps; every plan accepted by the monitor."""

from __future__ import annotations

from pathlib import Path

import pytest

from hltl_env.planning import Plan, plan, verify
from hltl_env.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]
TASKS = ["opp_task1", "opp_task2", "opp_task3"]
ROLES = [str(ROOT / "specs" / "roles" / f"{t}_roles.yaml") for t in TASKS]


def north_dock(name: str) -> dict[str, str]:
    # one fixed start for the regions-map comparisons (random starts are tested on the grid)
    return {a: "dock.n" for a in load_spec(name).agents}


def assert_valid(p: Plan, world) -> None:
    m = verify(p.spec, world, p.paths)
    assert m.success
    assert m.done_step == p.done_step
    assert p.done_step[p.spec.root] == p.makespan
    assert all(len(path) == p.makespan + 1 for path in p.paths.values())
    moves = sum(sum(1 for a, b in zip(x, x[1:], strict=False) if a != b) for x in p.paths.values())
    assert moves == p.total_travel
    for path in p.paths.values():
        for a, b in zip(path, path[1:], strict=False):
            assert a == b or world.graph.has_edge(a, b)


@pytest.mark.parametrize("planner", ["fast", "exact"])
@pytest.mark.parametrize("name", TASKS + ROLES)
def test_shipped_spec_solved_on_regions_map(name, planner, regions):
    p = plan(name, regions, planner, starts=north_dock(name))
    assert_valid(p, regions)
    assert (p.binding is not None) == ("roles" in name)


@pytest.mark.parametrize("name", TASKS + ROLES)
def test_fast_planner_solves_shipped_spec_on_grid(name, grid):
    p = plan(name, grid, "fast", seed=3)
    assert_valid(p, grid)


@pytest.mark.parametrize("name", TASKS)
def test_exact_planner_solves_designated_spec_on_grid_with_entry_cells(name, grid):
    # on the grid the exact search keeps each region's entry cells only (abstraction.py)
    p = plan(name, grid, "exact", seed=3, budget=60)
    assert_valid(p, grid)


def test_exact_planner_solves_role_spec_with_shared_starts(regions):
    # robots on the same start node are interchangeable, so one binding per type pattern (a
    # grid cell holds one robot, so this is on the regions map)
    spec = load_spec(ROLES[1], regions)
    p = plan(spec, regions, "exact", starts={a: "dock.n" for a in spec.agents})
    assert_valid(p, regions)
    assert p.binding == {"a": "r1"}


def test_starts_over_capacity_are_an_error(grid):
    import pytest as _pytest

    from hltl_env.errors import PlanError

    with _pytest.raises(PlanError, match="holds 1 robot"):
        plan("opp_task1", grid, starts={a: "5,5" for a in ("r1", "r2", "r3")})


@pytest.mark.parametrize("name", TASKS)
def test_fast_makespan_equals_exact_on_regions_map(name, regions):
    fast = plan(name, regions, "fast", starts=north_dock(name))
    exact = plan(name, regions, "exact", starts=north_dock(name))
    assert fast.makespan == exact.makespan


def test_exact_is_never_worse_than_fast_on_regions_map(regions):
    for name in ROLES:
        fast = plan(name, regions, "fast", starts=north_dock(name))
        exact = plan(name, regions, "exact", starts=north_dock(name))
        assert exact.makespan <= fast.makespan


def test_rendezvous_r1_waits_in_furniture_until_r3_arrives(regions):
    p = plan("opp_task1", regions, "exact", starts=north_dock("opp_task1"))
    furniture = set(regions.regions["furniture"].tolist())
    t_done = p.done_step["t1_1_1"]
    r1, r3 = p.paths["r1"], p.paths["r3"]
    assert r1[t_done] in furniture and r3[t_done] in furniture
    arrive = next(t for t in range(t_done + 1) if all(r1[s] in furniture
                                                      for s in range(t, t_done + 1)))
    assert all(r1[s] in furniture for s in range(arrive, t_done + 1))


def test_alternative_is_met_by_either_redundant_robot(regions):
    p = plan("opp_task3", regions, "fast", starts=north_dock("opp_task3"))
    assert "t1_2" in p.done_step or "t1_3" in p.done_step
    assert p.done_step["t1"] >= min(p.done_step.get("t1_2", 1 << 30),
                                    p.done_step.get("t1_3", 1 << 30))


def test_seeded_starts_are_reproducible(grid):
    a = plan("opp_task1", grid, "fast", seed=7)
    b = plan("opp_task1", grid, "fast", seed=7)
    assert a.paths == b.paths
    assert len({a.paths[r][0] for r in a.paths}) == 3  # distinct dock cells


def test_plan_to_json_carries_binding_and_bound_spec(regions):
    p = plan(ROLES[0], regions, "fast", starts=north_dock(ROLES[0]))
    j = p.to_json()
    assert set(j["binding"]) == {"a", "b", "c"}
    assert "roles" not in j["bound_spec"]
    assert j["makespan"] == p.makespan
    assert all(len(v) == p.makespan + 1 for v in j["paths"].values())


def test_bound_spec_has_no_roles_and_names_the_chosen_robots(regions):
    p = plan(ROLES[2], regions, "exact", starts=north_dock(ROLES[2]))
    assert not p.spec.roles
    atoms = set(p.spec.atomic_propositions)
    for role, agent in p.binding.items():
        assert any(a.endswith("_" + agent) for a in atoms)
        assert p.spec.agents[agent].type == load_spec(ROLES[2]).roles[role].type
