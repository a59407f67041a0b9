"""Task allocation: choose which robot plays each role (one role is one robot, one robot plays
at most one role), as the anchor planner does for its 6-robot, 3-type experiments.

Bindings are enumerated (robots of the role's type; a role without a type takes any robot);
bindings that put the same start nodes in the same roles are the same problem and are solved
once. When there are few, every binding is planned and the shortest plan wins (with the exact
planner this is the optimum over allocations; the fast planner makes a first plan for each and
spends its improvement time on the best); otherwise the bindings are ranked by a cheap
estimate (distance from the robot's start to the regions its role mentions) and the best few
are planned. The fast planner makes first plans for the 4 best-estimated bindings only.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

from hltl_env.errors import PlanError
from hltl_env.planning.effort import Effort
from hltl_env.planning.model import Budget
from hltl_env.spec import Spec

MAX_FULL = 64
MAX_RANKED = 8
MAX_FIRST = 4  # anytime (fast) solver: first plans for the 4 best-estimated bindings


def candidates(spec: Spec) -> dict[str, list[str]]:
    out = {}
    for role, r in spec.roles.items():
        c = [a for a, ag in spec.agents.items() if r.type is None or ag.type == r.type]
        if not c:
            types = sorted({ag.type for ag in spec.agents.values() if ag.type})
            raise PlanError(f"no robot of type {r.type!r} for role {role} (robot types: "
                            f"{', '.join(types) or 'none'})", node=spec.root)
        out[role] = c
    return out


def bindings(spec: Spec, starts: dict[str, int]) -> list[dict[str, str]]:
    roles = list(spec.roles)
    cand = candidates(spec)
    seen, out = set(), []
    for combo in itertools.product(*(cand[r] for r in roles)):
        if len(set(combo)) < len(combo):
            continue
        sig = tuple(starts[a] for a in combo)
        if sig in seen:
            continue
        seen.add(sig)
        out.append(dict(zip(roles, combo, strict=True)))
    if not out:
        raise PlanError(f"cannot give each of the roles {', '.join(roles)} its own robot "
                        f"(candidates: {cand})", node=spec.root)
    return out


def _estimate(spec: Spec, world, starts: dict[str, int], binding: dict[str, str]) -> float:
    total = 0.0
    for role, agent in binding.items():
        regions = {ap.rpartition("_")[0] for n in spec.node_ids for ap in spec.atoms(n)
                   if ap.endswith("_" + role)}
        ds = [world.region_distance(starts[agent], r) for r in regions if r in world.region_index]
        total += min(ds, default=0.0) + max(ds, default=0.0)
    return total


def _cost(paths: dict[str, list[int]], objective: str) -> tuple[int, int]:
    T = max(len(p) for p in paths.values()) - 1
    travel = sum(sum(1 for a, b in zip(p, p[1:], strict=False) if a != b) for p in paths.values())
    return (T, travel) if objective == "makespan" else (travel, T)


def solve_roles(spec: Spec, world, starts: dict[str, int], solver: Callable, *, deadline: float,
                **kw) -> tuple[dict[str, str], Spec, dict[str, list[int]]]:
    """Best (binding, bound spec, paths) over the allocations tried."""
    options = bindings(spec, starts)
    two_phase = getattr(solver, "anytime", False)
    if two_phase and len(options) > MAX_FIRST:
        options = sorted(options, key=lambda b: _estimate(spec, world, starts, b))[:MAX_FIRST]
    if len(options) > MAX_FULL:
        options = sorted(options, key=lambda b: _estimate(spec, world, starts, b))[:MAX_RANKED]
    best = None
    errors = []
    effort = kw.pop("effort", None) or Effort(deadline)
    for n, b in enumerate(options):
        bound = spec.bind(b)
        # an anytime solver gives a first plan per binding; the improvement then goes to the
        # best binding. Every search is bounded by work; the deadline is an outer stop only.
        first = {**kw, "pilot": False} if two_phase else kw
        if effort.over(f"after {n} of {len(options)} role allocations"):
            break
        try:
            paths = solver(bound, world, starts, deadline=deadline, effort=effort, **first)
        except PlanError as e:
            errors.append(e)
            continue
        T = _cost(paths, kw.get("objective", "makespan"))
        if best is None or best[0] > T:
            best = (T, b, bound, paths)
    if best is None and not errors:
        raise Budget("no plan found within the budget (before a first role allocation was "
                     "planned)", node=spec.root)
    if best is None:
        e = errors[0]
        raise PlanError(f"no allocation of robots to roles works: {e}", node=e.node)
    if two_phase and kw.get("pilot", True) and not effort.over("before improving the best role allocation's plan"):
        paths = solver(best[2], world, starts, deadline=deadline, effort=effort, **kw)
        if _cost(paths, kw.get("objective", "makespan")) <= best[0]:
            best = (best[0], best[1], best[2], paths)
    return best[1], best[2], best[3]
