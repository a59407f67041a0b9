"""Planner-checked spec sampling: ``hltl_env.spec.sample.SpecSampler`` whose draws the fast
planner must solve (``planner_check``), so infeasible specs never reach a learner."""

from __future__ import annotations

from typing import Any

from hltl_env import argtypes
from hltl_env.errors import PlanError
from hltl_env.planning.plan import plan
from hltl_env.spec import sample
from hltl_env.spec.model import Spec
from hltl_env.spec.sample import (
    DEFAULT_TEAM,
    EXCLUDED,
    LEAF_KINDS,
    LEVELS,
    REGIONS_TWIN,
    RELATIONS,
    SPLITS,
    Feasible,
    Knobs,
    build,
    canonical_key,
    flatten_nodes,
    split_of,
    structure_key,
)
from hltl_env.world import WorldMap

__all__ = ["DEFAULT_TEAM", "EXCLUDED", "LEAF_KINDS", "LEVELS", "REGIONS_TWIN", "RELATIONS",
           "SPLITS", "Knobs", "SpecSampler", "build", "canonical_key", "flatten_nodes",
           "planner_check",
           "split_of", "structure_key"]


def planner_check(budget: float = 10.0, max_expansions: int = 20_000) -> Feasible:
    """``feasible(spec, world)``: the fast planner finds a plan within ``budget`` seconds and
    ``max_expansions`` (seed 0, no improvement rounds)."""
    budget = argtypes.seconds(budget, "SpecSampler budget")
    max_expansions = argtypes.integer(max_expansions, "SpecSampler max_expansions", 1)

    def feasible(spec: Spec, world: WorldMap) -> bool:
        try:
            plan(spec, world, planner="fast", seed=0, budget=budget, improve=False,
                 max_expansions=max_expansions)
        except PlanError:
            return False
        return True

    return feasible


class SpecSampler(sample.SpecSampler):
    """``hltl_env.spec.sample.SpecSampler`` checked by the fast planner (``planner_check`` with
    ``budget`` seconds and ``max_expansions``)."""

    def __init__(self, map: str = "supermarket_regions", knobs: Knobs | None = None, *,
                 budget: float = 10.0, max_expansions: int = 20_000, **kwargs: Any):
        super().__init__(map, knobs, feasible=planner_check(budget, max_expansions), **kwargs)
        self.budget, self.max_expansions = float(budget), int(max_expansions)
