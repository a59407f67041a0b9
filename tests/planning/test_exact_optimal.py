"""The exact planner is makespan-optimal on the regions map under both semantics: it agrees with
a brute-force breadth-first search over (every robot's map node, hierarchy state), one step at a
time with every joint move, on small hierarchies (each row of docs/semantics.md's table, a rendezvous
on entry, a "go back to the dock") and on opp_task2."""

from __future__ import annotations

import itertools
from collections import deque

import pytest

from hltl_env.planning import plan
from hltl_env.planning.model import Model
from hltl_env.spec import load_spec


def bfs_optimum(spec, world, starts, semantics):
    m = Model(spec, world, semantics)
    pos = tuple(world.node(starts[a]) for a in spec.agent_ids)
    s0 = m.initial(m.label(pos))
    if m.done(s0):
        return 0
    moves = [[v] + [int(world.neighbors[v, j]) for j in range(world.degree[v])]
             for v in range(world.num_nodes)]
    seen = {(pos, s0)}
    todo = deque([(pos, s0, 0)])
    while todo:
        pos, s, d = todo.popleft()
        for nxt in itertools.product(*(moves[v] for v in pos)):
            ns = m.step(s, m.label(nxt))
            if m.done(ns):
                return d + 1
            if not m.failed(ns) and (nxt, ns) not in seen:
                seen.add((nxt, ns))
                todo.append((nxt, ns, d + 1))
    return None


def spec(nodes, agents=("r1", "r2")):
    return {"name": "small", "map": "supermarket_regions",
            "agents": {a: {"start": "dock"} for a in agents},
            "root": next(iter(nodes)), "nodes": nodes}


SMALL = {
    "then": spec({"t": "F(a & F b)", "a": "F furniture_r1", "b": "F pet_r2"}),
    "then_same_region": spec({"t": "F(a & F b)", "a": "F furniture_r1", "b": "F furniture_r2"}),
    "veto": spec({"t": "!b U a", "a": "F outdoor_r1", "b": "F grocery_r2"}),
    "either": spec({"t": "F a | F b", "a": "F(a1 & F a2)", "a1": "F pet_r1", "a2": "F packing_r1",
                    "b": "F electronics_r2"}),
    "rendezvous": spec({"t": "F(m & F c)", "m": "F(!furniture_r2 & X(furniture_r2 & furniture_r1))",
                        "c": "F(health_r1 & F grocery_r2)"}),
    "groups": spec({"t": "F(g1 & F g2)", "g1": "F x & F y", "x": "F grocery_r1", "y": "F health_r2",
                    "g2": "F z & F u", "z": "F health_r1", "u": "F grocery_r2"}),
    "atom_then_child": spec({"t": "F(pet_r1 & F a)", "a": "F pet_r1"}, agents=("r1",)),
    "back_to_dock": spec({"t": "F(a & F b)", "a": "F packing_r1", "b": "F dock_r1"},
                         agents=("r1",)),
}


@pytest.mark.parametrize("semantics", ["activation", "event"])
@pytest.mark.parametrize("name", sorted(SMALL))
def test_exact_equals_brute_force_on_small_hierarchies(name, semantics, regions):
    s = load_spec(SMALL[name], regions)
    starts = {a: "dock.n" for a in s.agent_ids}
    best = bfs_optimum(s, regions, starts, semantics)
    if best is None:  # back_to_dock under event: F dock is done at reset, before packing
        assert (name, semantics) == ("back_to_dock", "event")
        return
    p = plan(s, regions, "exact", starts=starts, semantics=semantics)
    assert p.makespan == best


def test_exact_equals_brute_force_on_task2(regions):
    s = load_spec("opp_task2", regions)
    starts = {"r1": "dock.n"}
    assert plan(s, regions, "exact", starts=starts).makespan \
        == bfs_optimum(s, regions, starts, "activation") == 110


def test_task3_both_attempt_costs_exactly_the_second_outdoor_trip(regions):
    # opp_task3 = the Table IV formulas (opp_task3_table4) and "F outdoor_r2 & F outdoor_r3":
    # any opp_task3 plan without the robot that does not finish is a Table IV plan, so its
    # travel is at least the Table IV optimum plus that robot's trip to outdoor; the exact
    # travel optima meet the bound
    starts = {a: "dock.n" for a in ("r1", "r2", "r3")}
    shipped, table4 = (plan(n, regions, "exact", starts=starts, objective="travel").total_travel
                       for n in ("opp_task3", "opp_task3_table4"))
    trip = regions.region_distance("dock.n", "outdoor")
    assert (shipped, table4, trip) == (153, 140, 13)
    assert shipped == table4 + trip
