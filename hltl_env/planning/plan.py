"""``plan(spec, world) -> Plan``: the one entry point of both planners.

Every returned plan has been replayed through ``hltl_env.spec.Monitor`` under the semantics it
was planned for (``semantics="activation"``, the default, or ``"event"``; docs/semantics.md)
and accepted; a plan the monitor rejects is never returned.
"""

from __future__ import annotations

import functools
import inspect
import json
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hltl_env import argtypes
from hltl_env import budget as work_budget
from hltl_env.errors import HLTLError, PlanError
from hltl_env.files import write_text_atomic
from hltl_env.planning import allocate, exact, fast
from hltl_env.planning.diagnose import diagnose_static
from hltl_env.planning.effort import Effort
from hltl_env.planning.scoring import cost
from hltl_env.spec import Monitor, Spec, load_spec, validate
from hltl_env.spec.monitor import check_semantics
from hltl_env.world import WorldMap, load_map
from hltl_env.world.occupancy import replay_blocked

PLANNERS = ("fast", "exact")
OBJECTIVES = ("makespan", "travel")
VERIFY_SHARE = 0.05  # of the budget, kept for the final replay


@dataclass
class Plan:
    """A timed multi-robot plan: every robot's node at every step, verified by the monitor."""

    paths: dict[str, list[int]]
    makespan: int
    total_travel: int
    done_step: dict[str, int]
    binding: dict[str, str] | None
    spec: Spec = field(repr=False)
    planner: str = "fast"
    runtime_s: float = 0.0
    world: WorldMap | None = field(default=None, repr=False)
    semantics: str = "activation"
    stopped: str | None = None
    """None when every search ran to its work bound (the plan is the same on any machine);
    else what the wall-clock budget cut, "stopped by the 30 s budget in the pilot search after
    12 of at most 40 rollouts" (the plan may differ on a faster or less loaded machine)."""
    work: dict[str, int] = field(default_factory=dict)
    """The work the searches did (rollouts, polish rounds, ...): the same on every machine."""

    def positions(self, t: int) -> list[int]:
        """Node of every agent (``spec.agent_ids`` order) at step ``t`` (clamped to the end)."""
        t = min(t, self.makespan)
        return [self.paths[a][t] for a in self.spec.agent_ids]

    def timeline(self, agent: str) -> list[tuple[int, str]]:
        """``(step, region)`` each time the agent enters a region (its start region at step 0)."""
        w = self.world
        out: list[tuple[int, str]] = []
        prev: tuple[str, ...] = ()
        for t, v in enumerate(self.paths[agent]):
            regs = w.regions_of(v) if w is not None else ()
            for r in regs:
                if r not in prev:
                    out.append((t, r))
            prev = regs
        return out

    def to_json(self) -> dict[str, Any]:
        """Plain data (node names as well as indices) for ``--json``: the same bytes on every
        machine for the same inputs unless ``stopped`` (so no run time in it)."""
        names = self.world.node_names if self.world is not None else None
        return {
            "spec": self.spec.name,
            "map": self.world.name if self.world is not None else self.spec.map,
            "planner": self.planner,
            "semantics": self.semantics,
            "makespan": self.makespan,
            "total_travel": self.total_travel,
            "stopped": self.stopped,
            "work": dict(sorted(self.work.items())),
            "binding": self.binding,
            "done_step": dict(sorted(self.done_step.items(), key=lambda kv: (kv[1], kv[0]))),
            "paths": {a: list(map(int, p)) for a, p in self.paths.items()},
            "path_names": ({a: [names[v] for v in p] for a, p in self.paths.items()}
                           if names is not None else None),
            "bound_spec": self.spec.to_dict(),
        }

    def save(self, path: str | Path) -> Path:
        """Write the plan as JSON, whole or not at all (``hltl_env.files``)."""
        return write_text_atomic(path, json.dumps(self.to_json(), indent=1) + "\n")


def verify(spec: Spec, world: WorldMap, paths: Mapping[str, list[int]],
           semantics: str = "activation") -> Monitor:
    """Replay ``paths`` through the monitor (under ``semantics``); returns it (``.success``,
    ``.done_step``)."""
    agents = spec.agent_ids
    T = max(len(paths[a]) for a in agents) - 1
    for a in agents:
        p = paths[a]
        for t in range(1, len(p)):
            u, v = p[t - 1], p[t]
            if u != v and not world.graph.has_edge(u, v):
                raise PlanError(f"internal error: plan moves {a} from {u} to {v} at step {t}, "
                                "which is not an edge")
    m = Monitor(spec, world, reward="sparse", semantics=semantics)
    m.reset([paths[a][0] for a in agents])
    for t in range(1, T + 1):
        if m.terminated:
            break
        m.step([paths[a][min(t, len(paths[a]) - 1)] for a in agents])
    return m


def resolve_starts(spec: Spec, world: WorldMap, starts: Mapping[str, Any] | None,
                   seed: int | None) -> dict[str, int]:
    """Start node per agent: given explicitly, else seeded random distinct cells of its region."""
    starts = dict(starts or {})
    out: dict[str, int] = {}
    rng = np.random.default_rng(seed)
    by_region: dict[str, list[str]] = {}
    for a, ag in spec.agents.items():
        if a in starts:
            out[a] = world.node(starts[a])
        elif ag.start is None:
            raise PlanError(f"agent {a} has no start (give `start:` in the spec or starts=)")
        elif ag.start in world.region_index:
            by_region.setdefault(ag.start, []).append(a)
        else:
            out[a] = world.node(ag.start)
    for region, agents in by_region.items():
        for a, v in zip(agents, world.start_nodes(region, len(agents), rng), strict=True):
            out[a] = v
    cap = world.capacity
    if cap.any():
        count: dict[int, list[str]] = {}
        for a, v in out.items():
            count.setdefault(v, []).append(a)
        for v, who in count.items():
            if cap[v] and len(who) > cap[v]:
                raise PlanError(f"start: {', '.join(sorted(who))} start on node "
                                f"{world.node_names[v]}, which holds {cap[v]} robot(s)")
    unknown = set(starts) - set(spec.agents)
    if unknown:
        raise PlanError(f"starts given for unknown agent(s) {sorted(unknown)} "
                        f"(agents: {', '.join(spec.agent_ids)})")
    return out


def _within_budget(fn):
    """Run ``plan`` inside its budget (``hltl_env.budget``): the layers below it (spec
    validation, DFA translation, the monitor's compilation) check it in their loops, so a big
    spec ends at the budget too, as a ``PlanError`` that says what was being done."""
    default = inspect.signature(fn).parameters["budget"].default

    @functools.wraps(fn)
    def run(*args: Any, **kwargs: Any) -> Plan:
        seconds = argtypes.seconds(kwargs.get("budget", default), "plan() budget")
        try:
            with work_budget.until(seconds, f"budget of {seconds:g} s"):
                return fn(*args, **kwargs)
        except work_budget.OutOfTime as e:
            raise PlanError(f"no plan found within the budget of {seconds:g} s ({e})") from None

    return run


@_within_budget
def plan(spec: Spec | str | Any, world: WorldMap | str | None = None, planner: str = "fast", *,
         starts: Mapping[str, Any] | None = None, seed: int | None = None,
         budget: float = 30.0, improve: bool = True, max_expansions: int = 400_000,
         restrict: bool | None = None, semantics: str = "activation",
         objective: str = "makespan") -> Plan:
    """Plan ``spec`` on ``world``; raise ``PlanError`` naming the node when there is no plan.

    ``planner``: ``"fast"`` (hierarchical dispatch, collision-free moves by PIBT, for big maps
    and many robots) or ``"exact"`` (A* on the abstraction, optimal for ``objective`` on the
    regions map, starting from the fast plan as its incumbent). ``objective``: ``"makespan"``
    (steps until the root is done) or ``"travel"`` (every robot's moves, what H-LTL v1
    minimises); the other is the tie-break. ``starts``: agent -> node (index or name); the rest
    start on seeded random distinct cells of their start region. Every search is bounded by
    work (rollouts, expansions, rounds; ``max_expansions`` for the exact search), so the same
    inputs give the same plan on any machine at any load. ``budget``: wall-clock seconds for
    the whole call, an outer stop only, checked inside the searches: when it cuts one,
    ``Plan.stopped`` says which and how far it got (anytime: out of time, the exact planner
    returns the fast plan, ``Plan.planner`` says so; without any plan the error says "within
    the budget", never that the spec is unsatisfiable). ``improve``: False gives the fast
    planner's first plan (no pilot search, exact search on one-robot parts or travel polish).
    On maps with node capacities every plan is collision-free (docs/envs.md; the replay also
    runs the env's move rule). Specs with ``roles`` are bound to
    robots (``Plan.binding``, ``Plan.spec`` is the bound spec). ``semantics``:
    ``"activation"`` (default) or ``"event"``; both planners plan under it and the monitor
    replay checks it.
    """
    t0 = time.perf_counter()
    budget = argtypes.seconds(budget, "plan() budget")
    if not isinstance(improve, bool | int) or isinstance(improve, int) and improve not in (0, 1):
        raise argtypes.ArgumentError(f"plan() improve must be True or False, got {improve!r:.40}")
    max_expansions = argtypes.integer(max_expansions, "plan() max_expansions", 1)
    seed = argtypes.seed(seed, "plan() seed")
    if starts is not None:
        argtypes.mapping(starts, "plan() starts (agent -> node)")
    check_semantics(semantics)
    if planner not in PLANNERS:
        raise HLTLError(f"unknown planner {planner!r} (allowed: {', '.join(PLANNERS)})")
    if objective not in OBJECTIVES:
        raise HLTLError(f"unknown objective {objective!r} (allowed: {', '.join(OBJECTIVES)})")
    if world is None or isinstance(world, str | Path):
        name = world
        if name is None:
            probe = load_spec(spec)
            if not probe.map:
                raise PlanError("the spec names no map; pass world=")
            name = probe.map
        world = load_map(name)
    spec = load_spec(spec, world)
    start_nodes = resolve_starts(spec, world, starts, seed)
    if world.capacity.any():
        # the final replay's move rule is compiled on its first call (up to a second): now,
        # so that the searches' deadlines account for it
        replay_blocked([[v, v] for v in start_nodes.values()], world.capacity)
    static = diagnose_static(spec, world, start_nodes, semantics)
    if static is not None:
        raise static
    # the searches stop a little early: the final replay through the monitor and the move
    # rule (below) is part of the budget too
    hard = t0 + budget * (1 - VERIFY_SHARE)
    effort = Effort(hard, budget)
    used = planner

    def run(solve, until: float, **extra):
        kw = dict(max_expansions=max_expansions, restrict=restrict, semantics=semantics,
                  objective=objective, effort=effort, **extra)
        if spec.roles:
            return allocate.solve_roles(spec, world, start_nodes, solve, deadline=until, **kw)
        return None, spec, solve(spec, world, start_nodes, deadline=until, **kw)

    def attempt(solve, until: float, **extra):
        try:
            return run(solve, until, **extra)
        except PlanError as e:
            return e

    # the fast plan first: the answer of "fast", the incumbent (and the anytime answer) of
    # "exact"
    result = attempt(fast.solve_spec, hard, pilot=bool(improve))
    if planner == "exact":
        inc = result
        extra = {}
        if not isinstance(inc, PlanError) and not spec.roles:
            extra["upper_bound"] = _cost(inc[2], objective)[0]
        result = attempt(exact.solve_spec, hard, **extra)
        if isinstance(result, PlanError) and not isinstance(inc, PlanError):
            # the spec has a plan (the incumbent): whatever stopped the search, return it
            result, used = inc, "exact (anytime: the fast plan; " + _short(result) + ")"
        elif not isinstance(inc, PlanError) and _cost(inc[2], objective) < \
                _cost(result[2], objective):
            result, used = inc, "exact (the fast plan, better than the abstraction's optimum)"
    elif isinstance(result, PlanError) and not isinstance(result, exact.Budget) and \
            time.perf_counter() < hard:
        # the fast planner is not complete: the exact search (same budget) gets a try
        second = attempt(exact.solve_spec, hard)
        if not isinstance(second, PlanError):
            result, used = second, "fast (exact fallback)"
        elif not isinstance(second, exact.Budget):
            result = second
    if isinstance(result, PlanError):
        if isinstance(result, exact.Budget) or time.perf_counter() >= hard:
            raise PlanError(f"no plan found within the budget of {budget:g} s "
                            f"({_short(result)})", node=result.node) from None
        raise _diagnose(spec, world, start_nodes, result, effort, semantics) from None
    binding, bound, paths = result
    m = verify(bound, world, paths, semantics)
    if not m.success:
        raise PlanError(f"internal error: the {planner} planner produced a plan the monitor "
                        f"rejects (pending: {sorted(n for n in bound.node_ids if n not in m.done_step)})",
                        node=bound.root)
    T = m.done_step[bound.root]
    paths = {a: list(map(int, p[:T + 1])) + [int(p[-1])] * max(0, T + 1 - len(p))
             for a, p in paths.items()}
    travel = sum(sum(1 for t in range(1, len(p)) if p[t] != p[t - 1]) for p in paths.values())
    bad = replay_blocked([paths[a] for a in bound.agent_ids], world.capacity)
    if bad is not None:
        raise PlanError(f"internal error: the {planner} planner produced a plan in which the env "
                        f"blocks {bound.agent_ids[bad[1]]} at step {bad[0]} (a collision)",
                        node=bound.root)
    return Plan(paths=paths, makespan=T, total_travel=travel, done_step=dict(m.done_step),
                binding=binding, spec=bound, planner=used,
                runtime_s=time.perf_counter() - t0, world=world, semantics=semantics,
                stopped=effort.stopped, work=dict(effort.work))


def _cost(paths: Mapping[str, list[int]], objective: str) -> tuple[int, int]:
    return cost(max(len(p) for p in paths.values()) - 1, list(paths.values()), objective)


def _short(e: PlanError) -> str:
    return str(e).removeprefix("no plan found within the budget ").strip("()")


def _diagnose(spec: Spec, world: WorldMap, starts: dict[str, int], error: PlanError,
              effort, semantics: str = "activation") -> PlanError:
    """Name the deepest node whose own subtree has no plan (the node that cannot be met).

    Each subtree, deepest first, is planned alone by the exact search within what is left of
    the budget (each search bounded by expansions, the budget an outer stop); the first one
    without a plan is the culprit. If every proper subtree has a plan the root is named (its
    children cannot be combined as it asks).
    """
    if spec.roles:
        return error
    for n in spec.bottom_up:
        if n == spec.root:
            break
        if effort.over("in the diagnosis"):
            return error
        keep, todo = set(), [n]
        while todo:
            x = todo.pop()
            keep.add(x)
            todo.extend(spec.children[x])
        sub = validate(replace(spec, root=n, nodes={k: v for k, v in spec.nodes.items()
                                                    if k in keep}, source=None, lines={}),
                       world)
        try:
            exact.solve_spec(sub, world, starts, deadline=effort.deadline, effort=effort,
                             max_expansions=50_000, semantics=semantics)
        except exact.Budget:
            continue
        except PlanError as e:
            return PlanError(f"no plan: node {n} cannot be satisfied ({e})", node=n)
    root = spec.root
    if error.node == root:
        return error
    return PlanError(f"no plan: node {root} cannot be satisfied: each of its parts has a plan, "
                     f"but not together as {root} asks ({error})", node=root)
