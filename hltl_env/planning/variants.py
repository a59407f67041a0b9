"""Entry points of ``HLTLMarket-Sampled-L<k>-v0`` and ``HLTLMarket-Regions-Sampled-L<k>-v0``.

The env layer registers these ids (``hltl_env.envs.SAMPLED_IDS``) by the strings of the two
functions below, since its specs come from this layer: a ``SpecSampler`` at curriculum level
``k`` (``Knobs.level``), so every reset draws a new planner-checked spec. On the grid the
sampler checks feasibility on the regions twin (``check_map="regions"``), as training does.
"""

from __future__ import annotations

from typing import Any

from hltl_env.envs.market import HLTLMarketEnv, HLTLMarketVectorEnv
from hltl_env.planning.sample import Knobs, SpecSampler


def sampler(level: int, map: str) -> SpecSampler:
    """The spec source of the ``Sampled-L<level>`` ids on ``map``."""
    return SpecSampler(map, knobs=Knobs.level(level),
                       check_map="own" if map == "supermarket_regions" else "regions")


def sampled_env(level: int = 0, map: str = "supermarket", **kwargs: Any) -> HLTLMarketEnv:
    """``HLTLMarketEnv`` whose spec is drawn anew at every reset (``sampler``)."""
    return HLTLMarketEnv(spec=sampler(level, map), map=map, **kwargs)


def sampled_vector_env(num_envs: int = 1, level: int = 0, map: str = "supermarket",
                       **kwargs: Any) -> HLTLMarketVectorEnv:
    """The vector twin of ``sampled_env`` (a pool of drawn specs, ``HLTLMarketVectorEnv``)."""
    return HLTLMarketVectorEnv(num_envs, spec=sampler(level, map), map=map, **kwargs)
