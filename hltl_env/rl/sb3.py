"""The two Stable-Baselines3 learners, as functions the scripts and tests share (``rl`` extra).

- ``train_maskable_ppo``: sb3-contrib ``MaskablePPO`` on ``HLTLMarket-v0``, one policy choosing
  the joint move (``MultiDiscrete``) from the flat ``Dict`` observation; the env's
  ``action_masks()`` is enforced.
- ``train_shared_ppo``: SB3 ``PPO`` with one set of weights for every robot, trained on the
  PettingZoo env through SuperSuit (``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1``);
  each robot is one row of the vector env. Observations are flattened to
  ``[observation, action_mask]`` (``adapters.FlatObsParallelEnv``); the mask is an input, not
  enforced (``MaskablePPO`` does not run on SuperSuit's vector envs), and a masked-out move is a
  "stay".

``train_vec_ppo`` is the fast path for both: ``MaskablePPO`` on ``vec.MarketVecEnv`` (hundreds
of sub-envs of the compiled vector env in one process), joint (``per_agent=False``) or with one
shared policy over every robot's own view and mask (``per_agent=True``), SMDP-correct for
option actions (``smdp``), budgeted in primitive env steps, with a learning curve.

All evaluate in the joint env (``hltl_env.rl.evaluate``) so the results are comparable with
each other and with the tabular learner. Torch runs single-threaded by default (``threads``),
so two trainings can share a 2-core machine.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hltl_env.envs import ENV_ID, register_envs
from hltl_env.files import write_text_atomic
from hltl_env.rl.adapters import FlatObsParallelEnv, flat_obs
from hltl_env.rl.evaluate import (
    BatchPolicy,
    EvalResult,
    Policy,
    agent_views,
    evaluate,
    evaluate_vec,
)
from hltl_env.rl.smdp import SMDPCallback, SMDPDictRolloutBuffer
from hltl_env.rl.vec import MarketVecEnv

PPO_DEFAULTS: dict[str, Any] = {"n_steps": 256, "batch_size": 256, "n_epochs": 4,
                                "gamma": 0.99, "gae_lambda": 0.95, "learning_rate": 3e-4,
                                "ent_coef": 0.01, "clip_range": 0.2}


@dataclass
class TrainResult:
    """What a training run did and where it saved the model."""

    learner: str
    steps: int
    seconds: float
    path: Path

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.seconds if self.seconds > 0 else float("nan")


def env_kwargs(spec: Any, map: Any = None, reward: str = "progress", action_mode: str = "neighbor",
               max_steps: int = 500) -> dict[str, Any]:
    """The market kwargs both learners and the evaluation env use."""
    out = {"spec": spec, "reward": reward, "action_mode": action_mode, "max_steps": max_steps}
    if map is not None:
        out["map"] = map
    return out


def make_env(**kwargs: Any):
    """``gym.make("HLTLMarket-v0", **kwargs)`` (registers the id if needed)."""
    import gymnasium as gym

    register_envs()
    return gym.make(ENV_ID, **kwargs)


def torch_threads(threads: int) -> None:
    """Torch's intra-op threads for training (the learners' ``threads``)."""
    import torch

    torch.set_num_threads(threads)


def save_meta(path: Path, meta: dict[str, Any]) -> None:
    """``MODEL.json`` beside the checkpoint (``rl.policies`` reads it back), atomically."""
    write_text_atomic(path.with_suffix(".json"), json.dumps(meta, indent=1, default=str) + "\n")


# -- MaskablePPO, joint control ------------------------------------------------------------------

def train_maskable_ppo(kwargs: dict[str, Any], steps: int, path: str | Path, seed: int = 0,
                       n_envs: int = 8, ppo: dict[str, Any] | None = None, threads: int = 1,
                       verbose: int = 0) -> TrainResult:
    """Train ``MaskablePPO`` for ``steps`` env steps; saves ``path`` (.zip) and ``path``.json."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch_threads(threads)
    venv = DummyVecEnv([lambda: make_env(**kwargs) for _ in range(n_envs)])
    venv.seed(seed)
    model = MaskablePPO("MultiInputPolicy", venv, seed=seed, verbose=verbose, device="cpu",
                        **{**PPO_DEFAULTS, **(ppo or {})})
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    seconds = time.perf_counter() - t0
    path = Path(path).with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    venv.close()
    done = int(model.num_timesteps)
    save_meta(path, {"learner": "maskable_ppo", "env": kwargs, "steps": done,
                      "seconds": seconds, "seed": seed, "n_envs": n_envs,
                      "ppo": {**PPO_DEFAULTS, **(ppo or {})}})
    return TrainResult("maskable_ppo", done, seconds, path)


def load_maskable_ppo(path: str | Path, trust: bool = False):
    """A ``MaskablePPO`` checkpoint, read without unpickling code (``rl.checkpoint``)."""
    from sb3_contrib import MaskablePPO

    from hltl_env.rl.checkpoint import load_sb3, read_checkpoint

    return load_sb3(MaskablePPO, read_checkpoint(Path(path).with_suffix(".zip"), trust))


def maskable_policy(model: Any, deterministic: bool = True) -> Policy:
    """Joint action of a ``MaskablePPO`` model (greedy, or sampled), masked by the env."""
    def act(obs: dict[str, np.ndarray], env: Any) -> np.ndarray:
        a, _ = model.predict(obs, action_masks=env.unwrapped.action_masks(),
                             deterministic=deterministic)
        return np.asarray(a, dtype=np.int64)
    return act


def shared_masked_policy(model: Any, deterministic: bool = True) -> Policy:
    """Joint action of a per-robot ``MaskablePPO`` model (``train_vec_ppo(per_agent=True)``):
    the shared policy on every robot's own view and mask."""
    def act(obs: dict[str, np.ndarray], env: Any) -> np.ndarray:
        views = agent_views(obs, env)
        batch = {k: np.stack([v[k] for v in views]) for k in ("observation", "action_mask")}
        a, _ = model.predict(batch, action_masks=batch["action_mask"] > 0,
                             deterministic=deterministic)
        return np.asarray(a, dtype=np.int64).reshape(-1)
    return act


def batch_policy(model: Any, core: Any, per_agent: bool = False,
                 deterministic: bool = True) -> BatchPolicy:
    """A ``MaskablePPO`` model as ``evaluate_vec`` wants it (``core``: the env's ``MarketCore``)."""
    gather = np.stack(core.agent_index)
    A, n = core.num_agents, core.num_actions

    def act(obs: dict[str, np.ndarray], masks: np.ndarray) -> np.ndarray:
        E = masks.shape[0]
        if per_agent:
            obs = {"observation": obs["observation"][:, gather].reshape(E * A, -1),
                   "action_mask": obs["action_mask"].reshape(E * A, n)}
            masks = masks.reshape(E * A, n)
        a, _ = model.predict(obs, action_masks=masks, deterministic=deterministic)
        return np.asarray(a, dtype=np.int64).reshape(E, A)
    return act


# -- MaskablePPO on the compiled vector env (fast path) ------------------------------------------

VEC_PPO_DEFAULTS: dict[str, Any] = {"n_steps": 64, "batch_size": 256, "n_epochs": 10,
                                    "gamma": 0.99, "gae_lambda": 0.95, "learning_rate": 3e-4,
                                    "ent_coef": 0.01, "clip_range": 0.2}


def train_vec_ppo(kwargs: dict[str, Any], steps: int, path: str | Path, seed: int = 0,
                  n_envs: int = 32, per_agent: bool = False, ppo: dict[str, Any] | None = None,
                  threads: int = 1, verbose: int = 0, eval_every: int = 0,
                  eval_episodes: int = 20, eval_seed: int = 10_000,
                  patience: int = 3) -> TrainResult:
    """``MaskablePPO`` on ``MarketVecEnv(n_envs)`` for ``steps`` *primitive* env steps.

    SMDP discounting (``smdp``) with the env's ``gamma`` (set ``kwargs["gamma"]`` to the PPO
    one). Every ``eval_every`` primitive steps, greedy and sampled success on ``eval_episodes``
    seeded starts go into the saved ``curve``; training stops early once ``patience`` points in a
    row are at 100% greedy success (``smdp.SMDPCallback``; 0: use the whole budget). Saves ``path`` (.zip) and ``path``.json, which
    holds the env kwargs ``hltl run --policy`` rebuilds the env from.
    """
    from sb3_contrib import MaskablePPO

    torch_threads(threads)
    params = {**VEC_PPO_DEFAULTS, **(ppo or {})}
    kwargs = {**kwargs, "gamma": params["gamma"]}
    venv = MarketVecEnv(n_envs, per_agent=per_agent, **kwargs)
    venv.seed(seed)
    model = MaskablePPO("MultiInputPolicy", venv, seed=seed, verbose=verbose, device="cpu",
                        rollout_buffer_class=SMDPDictRolloutBuffer, **params)

    def curve_point(m: Any) -> tuple[float, float]:
        return tuple(evaluate_vec(batch_policy(m, venv.core, per_agent, det), kwargs,
                                  eval_episodes, eval_seed).success_rate
                     for det in (True, False))

    cb = SMDPCallback(steps, curve_point if eval_every else None, eval_every, verbose, patience)
    t0 = time.perf_counter()
    model.learn(total_timesteps=10**12, callback=cb)
    seconds = time.perf_counter() - t0
    path = Path(path).with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    venv.close()
    learner = "shared_ppo" if per_agent else "maskable_ppo"
    save_meta(path, {"learner": learner, "per_agent": per_agent, "env": kwargs,
                      "steps": venv.primitive_steps, "decisions": int(model.num_timesteps),
                      "episodes": venv.episodes, "seconds": seconds, "seed": seed,
                      "n_envs": n_envs, "ppo": params, "patience": patience,
                      "curve": cb.curve})
    return TrainResult(learner, venv.primitive_steps, seconds, path)


# -- parameter-sharing PPO through SuperSuit -----------------------------------------------------

def shared_vec_env(kwargs: dict[str, Any], n_envs: int = 8, seed: int = 0):
    """SuperSuit vector env for SB3: ``n_envs`` copies x robots rows, Box observations.

    SuperSuit's own SB3 wrapper (``base_class="stable_baselines3"``) breaks on
    ``VecEnv.seed`` (its ``ConcatVecEnv`` has none) and reports truncation as termination; the
    wrapper here seeds the next reset and sets ``TimeLimit.truncated`` so PPO bootstraps at the
    step limit.
    """
    import supersuit as ss
    from supersuit.vector.sb3_vector_wrapper import SB3VecEnvWrapper

    class SeededSB3VecEnv(SB3VecEnvWrapper):
        _next_seed: int | None = None

        def seed(self, seed: int | None = None):
            self._next_seed = seed
            return [seed] * self.num_envs

        def reset(self, seed: int | None = None, options: dict | None = None):
            seed = self._next_seed if seed is None else seed
            self._next_seed = None
            observations, self.reset_infos = self.venv.reset(seed=seed, options=options)
            return observations

        def step_wait(self):
            obs, rewards, term, trunc, infos = self.venv.step_wait()
            for i, info in enumerate(infos):
                info["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            return obs, rewards, np.logical_or(term, trunc), infos

    par = FlatObsParallelEnv(**kwargs)
    venv = ss.pettingzoo_env_to_vec_env_v1(par)
    venv = ss.concat_vec_envs_v1(venv, n_envs, num_cpus=0, base_class="gymnasium")
    out = SeededSB3VecEnv(venv)
    out.seed(seed)
    return out


def train_shared_ppo(kwargs: dict[str, Any], steps: int, path: str | Path, seed: int = 0,
                     n_envs: int = 8, ppo: dict[str, Any] | None = None, threads: int = 1,
                     verbose: int = 0) -> TrainResult:
    """Train shared-weights ``PPO`` for ``steps`` *env* steps (each robot's row counts once per
    env step, so SB3's agent-step counter runs ``num_agents`` times faster)."""
    from stable_baselines3 import PPO

    torch_threads(threads)
    venv = shared_vec_env(kwargs, n_envs, seed)
    agents = venv.num_envs // n_envs
    model = PPO("MlpPolicy", venv, seed=seed, verbose=verbose, device="cpu",
                **{**PPO_DEFAULTS, **(ppo or {})})
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps * agents)
    seconds = time.perf_counter() - t0
    path = Path(path).with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    venv.close()
    done = int(model.num_timesteps) // agents
    save_meta(path, {"learner": "shared_ppo", "env": kwargs, "steps": done,
                      "agent_steps": int(model.num_timesteps), "seconds": seconds,
                      "seed": seed, "n_envs": n_envs, "ppo": {**PPO_DEFAULTS, **(ppo or {})}})
    return TrainResult("shared_ppo", done, seconds, path)


def train_vec_shared_ppo(kwargs: dict[str, Any], steps: int, path: str | Path,
                         **kw: Any) -> TrainResult:
    """``train_vec_ppo(per_agent=True)``: one shared masked policy over every robot's view."""
    return train_vec_ppo(kwargs, steps, path, per_agent=True, **kw)


def load_shared_ppo(path: str | Path, trust: bool = False):
    """A ``PPO`` checkpoint, read without unpickling code (``rl.checkpoint``)."""
    from stable_baselines3 import PPO

    from hltl_env.rl.checkpoint import load_sb3, read_checkpoint

    return load_sb3(PPO, read_checkpoint(Path(path).with_suffix(".zip"), trust))


def shared_policy(model: Any, deterministic: bool = True) -> Policy:
    """Joint action: the shared (SuperSuit-trained) policy applied to every robot's own view."""
    def act(obs: dict[str, np.ndarray], env: Any) -> np.ndarray:
        batch = np.stack([flat_obs(v) for v in agent_views(obs, env)])
        a, _ = model.predict(batch, deterministic=deterministic)
        return np.asarray(a, dtype=np.int64).reshape(-1)
    return act


def evaluate_model(policy: Policy, kwargs: dict[str, Any], episodes: int = 20,
                   seed: int = 10_000) -> EvalResult:
    """Greedy evaluation in the joint env on seeded starts (``evaluate``)."""
    env = make_env(**kwargs)
    try:
        return evaluate(env, policy, episodes=episodes, seed=seed)
    finally:
        env.close()
