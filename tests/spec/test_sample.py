"""``spec.sample.SpecSampler`` below the planners: its feasibility check is a callable."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.errors import HLTLError
from hltl_env.spec.sample import Knobs, SpecSampler


def test_the_check_sees_every_draw_and_a_rejection_is_a_counted_redraw():
    seen = []

    def every_other(spec, world):
        seen.append((spec.name, world.name))
        return len(seen) % 2 == 0

    s = SpecSampler("supermarket_regions", knobs=Knobs.level(1), split="all",
                    feasible=every_other)
    spec = s.sample(np.random.default_rng(0))
    assert len(seen) == 2 and seen[-1] == (spec.name, "supermarket_regions")
    assert s.redraw_reasons["planner"] == 1


def test_a_grid_spec_is_checked_on_its_regions_twin():
    worlds = set()
    s = SpecSampler("supermarket", knobs=Knobs.level(1), split="all", check_map="regions",
                    feasible=lambda spec, world: worlds.add(world.name) is None)
    assert s.sample(np.random.default_rng(0)).map == "supermarket"
    assert worlds == {"supermarket_regions"}


def test_a_check_that_rejects_everything_ends_in_one_error():
    s = SpecSampler("supermarket_regions", knobs=Knobs.level(0), split="all", max_tries=5,
                    feasible=lambda spec, world: False)
    with pytest.raises(HLTLError, match="no acceptable spec in 5 draws"):
        s.sample(np.random.default_rng(0))


def test_without_a_check_every_valid_draw_is_taken():
    s = SpecSampler("supermarket_regions", knobs=Knobs.level(1), split="all")
    s.sample(np.random.default_rng(0))
    assert s.redraw_reasons["planner"] == 0
