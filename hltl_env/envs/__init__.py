"""The environments: ``HLTLMarket-v0`` (joint Gymnasium env + vector twin) and PettingZoo's
``hltl_market_v0`` (one agent per robot). Thin adapters of ``spec.monitor`` and ``world``.

``register_envs()`` registers ``HLTLMarket-v0`` and its variants (``ENV_IDS``); ``import
hltl_env`` calls it. The env classes load lazily (on first attribute access) and entry points
are strings, so registering costs only the Gymnasium import.

Variant ids, one rule: ``HLTLMarket-<task>-v0`` runs on the 40 x 15 grid (``supermarket``, the
paper's map), ``HLTLMarket-Regions-<task>-v0`` on its region graph (``supermarket_regions``).
``<task>`` is ``OPP1``..``OPP3`` (the paper's order-picking tasks, ``opp_task1``..3) or
``Sampled-L0``..``Sampled-L3`` (a new random spec at every reset, from the planning layer's
``SpecSampler`` at that curriculum level; the entry point lives there, named by a string).
"""

from __future__ import annotations

import importlib
from typing import Any

ENV_ID = "HLTLMarket-v0"
_MAPS = {"": "supermarket", "Regions-": "supermarket_regions"}
SAMPLED_LEVELS = 4
# id -> the kwargs it fixes (gym.make's own kwargs override them)
TASK_IDS: dict[str, dict[str, Any]] = {
    f"HLTLMarket-{prefix}OPP{k}-v0": {"spec": f"opp_task{k}", "map": world}
    for prefix, world in _MAPS.items() for k in (1, 2, 3)}
SAMPLED_IDS: dict[str, dict[str, Any]] = {
    f"HLTLMarket-{prefix}Sampled-L{k}-v0": {"level": k, "map": world}
    for prefix, world in _MAPS.items() for k in range(SAMPLED_LEVELS)}
ENV_IDS = (ENV_ID, *TASK_IDS, *SAMPLED_IDS)
_SAMPLED_ENTRY = "hltl_env.planning.variants:"

_LAZY = {
    "ACTION_MODES": "core", "InvalidActionError": "core", "MarketCore": "core",
    "OBSERVATION_MODES": "core", "SpecPool": "pool",
    "HLTLMarketEnv": "market", "HLTLMarketVectorEnv": "market",
    "MarketParallelEnv": "parallel", "env": "parallel", "parallel_env": "parallel",
    "raw_env": "parallel", "MarketAECEnv": "parallel", "NotResetError": "parallel",
    "UnknownArgumentError": "core",
    "RENDER_MODES": "render", "Frame": "render", "register_renderer": "render",
}

__all__ = ["ENV_ID", "ENV_IDS", "SAMPLED_IDS", "TASK_IDS", "register_envs", *_LAZY]


def register_envs() -> None:
    """Register ``ENV_IDS`` (entry point and vector entry point) with Gymnasium; idempotent."""
    import gymnasium

    if ENV_IDS[-1] in gymnasium.registry:
        return
    for env_id, kwargs in ((ENV_ID, {}), *TASK_IDS.items()):
        gymnasium.register(id=env_id, entry_point="hltl_env.envs.market:HLTLMarketEnv",
                           vector_entry_point="hltl_env.envs.market:HLTLMarketVectorEnv",
                           kwargs=dict(kwargs))
    for env_id, kwargs in SAMPLED_IDS.items():
        gymnasium.register(id=env_id, entry_point=_SAMPLED_ENTRY + "sampled_env",
                           vector_entry_point=_SAMPLED_ENTRY + "sampled_vector_env",
                           kwargs=dict(kwargs))


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'hltl_env.envs' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"hltl_env.envs.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
