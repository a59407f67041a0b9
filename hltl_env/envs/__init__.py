"""The environments: ``HLTLMarket-v0`` (joint Gymnasium env + vector twin) and PettingZoo's
``hltl_market_v0`` (one agent per robot). Thin adapters of ``spec.monitor`` and ``world``.

``register_envs()`` registers ``HLTLMarket-v0``; ``import hltl_env`` calls it. The env classes
load lazily (on first attribute access), so registering costs only the Gymnasium import.
"""

from __future__ import annotations

import importlib
from typing import Any

ENV_ID = "HLTLMarket-v0"

_LAZY = {
    "ACTION_MODES": "core", "InvalidActionError": "core", "MarketCore": "core",
    "OBSERVATION_MODES": "core", "SpecPool": "pool",
    "HLTLMarketEnv": "market", "HLTLMarketVectorEnv": "market",
    "MarketParallelEnv": "parallel", "env": "parallel", "parallel_env": "parallel",
    "raw_env": "parallel", "MarketAECEnv": "parallel", "NotResetError": "parallel",
    "UnknownArgumentError": "core",
    "RENDER_MODES": "render", "Frame": "render", "register_renderer": "render",
}

__all__ = ["ENV_ID", "register_envs", *_LAZY]


def register_envs() -> None:
    """Register ``HLTLMarket-v0`` (entry point and vector entry point) with Gymnasium; idempotent."""
    import gymnasium

    if ENV_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=ENV_ID,
        entry_point="hltl_env.envs.market:HLTLMarketEnv",
        vector_entry_point="hltl_env.envs.market:HLTLMarketVectorEnv",
    )


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'hltl_env.envs' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"hltl_env.envs.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
