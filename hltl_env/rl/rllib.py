"""PPO on the PettingZoo env with Ray RLlib (new API stack), one shared policy with masking.

Needs the ``rllib`` extra, which pins ``gymnasium==1.2.2`` and so lives in its own virtual
environment (``make test-rllib`` builds ``.venv-rllib``). The env is registered with RLlib as
``hltl_market`` through ``ParallelPettingZooEnv`` over ``adapters.RLlibObsParallelEnv``; every
robot maps to the policy ``shared``, an ``ActionMaskingTorchRLModule`` (RLlib's example module:
the env's mask sets forbidden logits to -inf). ``ray.init()`` is the caller's: local by default,
``ray.init(address="auto")`` (or ``"ray://host:10001"``) joins an existing cluster, and
``num_env_runners`` spreads the rollouts over its CPUs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hltl_env.rl.adapters import RLlibObsParallelEnv
from hltl_env.rl.evaluate import Policy, agent_views

ENV_NAME = "hltl_market"
POLICY = "shared"


def register() -> None:
    """Register ``hltl_market`` with RLlib (env_config = the market's kwargs)."""
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    register_env(ENV_NAME, lambda cfg: ParallelPettingZooEnv(RLlibObsParallelEnv(**dict(cfg))))


def build_config(kwargs: dict[str, Any], num_env_runners: int = 0, seed: int = 0,
                 train_batch_size: int = 2000, minibatch_size: int = 256, num_epochs: int = 4,
                 lr: float = 3e-4, gamma: float = 0.99, hidden: tuple[int, ...] = (64, 64)):
    """A ``PPOConfig`` for the market (``kwargs``: spec, map, reward, action_mode, max_steps)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec
    from ray.rllib.examples.rl_modules.classes.action_masking_rlm import (
        ActionMaskingTorchRLModule,
    )

    register()
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=dict(kwargs))
        .framework("torch")
        # episodes_to_numpy=False: RLlib 2.61's MultiAgentEnvRunner re-converts every finished
        # episode of the batch on every env step (quadratic: ~19 steps/s here, where episodes
        # that end in a violation last a few steps); lists avoid it (200-360 steps/s)
        .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=1,
                     episodes_to_numpy=False)
        .multi_agent(policies={POLICY}, policy_mapping_fn=lambda agent_id, *a, **k: POLICY)
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs={
            POLICY: RLModuleSpec(module_class=ActionMaskingTorchRLModule,
                                 model_config={"head_fcnet_hiddens": list(hidden),
                                               "fcnet_hiddens": list(hidden)})}))
        .training(train_batch_size=train_batch_size,
                  minibatch_size=min(minibatch_size, train_batch_size),
                  num_epochs=num_epochs, lr=lr, gamma=gamma)
        .debugging(seed=seed)
    )


def env_steps(result: dict[str, Any]) -> int:
    """Env steps sampled so far, from a ``train()`` result."""
    runners = result.get("env_runners", {})
    for key in ("num_env_steps_sampled_lifetime", "num_env_steps_sampled"):
        if key in runners:
            return int(runners[key])
    return int(result.get("num_env_steps_sampled_lifetime", 0))


def greedy_policy(algo: Any, deterministic: bool = True, seed: int = 0) -> Policy:
    """Joint action in the joint env: the shared module's masked argmax per robot (or a sample
    of its masked softmax with ``deterministic=False``)."""
    import torch

    module = algo.get_module(POLICY)
    gen = torch.Generator().manual_seed(seed)

    def act(obs: dict[str, np.ndarray], env: Any) -> np.ndarray:
        views = agent_views(obs, env)
        batch = {"obs": {
            "observations": torch.as_tensor(np.stack([v["observation"] for v in views])),
            "action_mask": torch.as_tensor(np.stack([v["action_mask"] for v in views])
                                           .astype(np.float32))}}
        with torch.no_grad():
            logits = module.forward_inference(batch)["action_dist_inputs"]
        if deterministic:
            return logits.argmax(dim=-1).numpy().astype(np.int64)
        probs = torch.softmax(logits, dim=-1)
        return torch.multinomial(probs, 1, generator=gen).reshape(-1).numpy().astype(np.int64)
    return act
