"""Planners: an H-LTL spec + a world -> a timed multi-robot plan, verified by the monitor.

>>> from hltl_env.planning import plan
>>> p = plan("opp_task2", "supermarket_regions", planner="exact",
...          starts={"r1": "dock.n"})
>>> p.makespan, p.done_step["t1"]
(110, 110)

``planner="exact"``: A* on the abstraction for ``objective="makespan"|"travel"`` (optimal on the
regions map, see ``exact``); ``planner="fast"``: hierarchical dispatch with timing repair (see
``fast``). On maps with capacities both return collision-free plans (``mapf``). Both return only
plans that ``spec.Monitor`` accepts, and raise ``PlanError`` naming the node (or the budget)
otherwise (``diagnose``).
"""

from hltl_env.errors import PlanError
from hltl_env.planning.plan import OBJECTIVES, PLANNERS, Plan, plan, resolve_starts, verify
from hltl_env.planning.sample import SpecSampler

__all__ = ["OBJECTIVES", "PLANNERS", "Plan", "PlanError", "SpecSampler", "plan", "resolve_starts",
           "verify"]
