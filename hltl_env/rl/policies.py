"""A saved learner as a policy ``hltl run --policy MODEL`` can drive, built from its ``.json``.

Every training function here saves ``MODEL.zip`` beside ``MODEL.json``, whose ``env`` entry
holds the env kwargs the model was trained with (action mode, map, step limit, gamma) and
whose ``learner`` says how its actions are read: ``maskable_ppo`` (joint ``MultiDiscrete``),
``shared_ppo`` (one policy per robot's view; ``per_agent`` for the masked ``MarketVecEnv``
kind, else the SuperSuit kind), ``dqn`` / ``dqn_crm`` (flat joint index). An option-mode model
needs an option-mode env, so ``run_env_kwargs`` gives the kwargs to build the env with, and
``load_policy`` the policy for it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hltl_env.errors import HLTLError

RUN_KEYS = ("action_mode", "map", "max_steps", "gamma")  # what a model fixes about its env


def model_meta(path: str | Path) -> dict[str, Any] | None:
    """The ``.json`` saved beside a checkpoint, or None (e.g. a plain SB3 zip)."""
    meta = Path(path).with_suffix(".json")
    if not meta.is_file():
        return None
    try:
        data = json.loads(meta.read_text())
    except (OSError, ValueError) as e:
        raise HLTLError(f"{meta}: cannot read the model's settings ({e})") from None
    if not isinstance(data, dict) or "learner" not in data or "env" not in data:
        raise HLTLError(f"{meta}: not a model settings file (no 'learner' / 'env')")
    return data


def run_env_kwargs(path: str | Path, given: dict[str, Any]) -> dict[str, Any]:
    """``given`` env kwargs plus what the model fixes (``RUN_KEYS``); a map or step limit
    given explicitly wins, a different action mode is an error (the model cannot act)."""
    meta = model_meta(path)
    if meta is None:
        return dict(given)
    saved = {k: meta["env"][k] for k in RUN_KEYS if meta["env"].get(k) is not None}
    out = {**saved, **{k: v for k, v in given.items() if v is not None}}
    if "action_mode" in given and given["action_mode"] != saved.get("action_mode", "neighbor"):
        raise HLTLError(f"{path} was trained with action_mode={saved.get('action_mode')!r}, "
                        f"not {given['action_mode']!r}")
    out["action_mode"] = saved.get("action_mode", "neighbor")
    return out


class ModelPolicy:
    """A saved model acting in a running ``HLTLMarket-v0`` (greedy): ``policy(obs)``."""

    def __init__(self, env: Any, path: str | Path, meta: dict[str, Any]):
        from hltl_env.rl import sb3

        self.env, zip_path = env, Path(path).with_suffix(".zip")
        learner = meta["learner"]
        try:
            if learner in ("dqn", "dqn_crm"):
                from stable_baselines3 import DQN

                from hltl_env.rl.dqn import dqn_policy

                self._act = dqn_policy(DQN.load(zip_path, device="cpu"), env.unwrapped.core)
            elif learner == "maskable_ppo":
                self._act = sb3.maskable_policy(sb3.load_maskable_ppo(zip_path))
            elif learner == "shared_ppo" and meta.get("per_agent"):
                self._act = sb3.shared_masked_policy(sb3.load_maskable_ppo(zip_path))
            elif learner == "shared_ppo":
                self._act = sb3.shared_policy(sb3.load_shared_ppo(zip_path))
            else:
                raise HLTLError(f"{path}: unknown learner {learner!r} in its .json")
        except ImportError as e:
            raise HLTLError(f"cannot load {zip_path}: needs the rl extra ({e})") from None
        self.learner = learner

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        return self._act(obs, self.env)


def load_policy(path: str | Path, env: Any) -> ModelPolicy | None:
    """The policy of a checkpoint with a ``.json``, or None when it has none."""
    meta = model_meta(path)
    return None if meta is None else ModelPolicy(env, path, meta)
