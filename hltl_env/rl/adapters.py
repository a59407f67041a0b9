"""Observation adapters between the market's PettingZoo env and the multi-agent RL libraries.

- ``FlatObsParallelEnv`` (SuperSuit + SB3 parameter sharing): SuperSuit's vector-env conversion
  and ``black_death`` want ``Box`` observations, so each agent's ``{"observation",
  "action_mask"}`` becomes one float32 vector ``[observation, action_mask]``. The mask stays in
  the input (the policy can learn which moves exist) but is not enforced: plain PPO samples any
  action, and the env treats a masked-out move as "stay" (``info["invalid_move"]``). All agents
  terminate and truncate together (team task), which is what ``pettingzoo_env_to_vec_env_v1``
  needs; no ``black_death`` is required.
- ``RLlibObsParallelEnv`` (RLlib action masking): RLlib's action-masking module reads the keys
  ``observations`` and ``action_mask``; this renames ``observation`` and keeps the mask (as
  float32: the module takes its log). RLlib's
  PettingZoo wrapper sets ``__all__`` only when every returned flag is true; the market already
  marks every remaining agent truncated at ``max_steps``.

Both are thin ``ParallelEnv``s over ``hltl_env.envs.parallel_env(**kwargs)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from hltl_env.envs import parallel_env


def flat_obs(obs: dict[str, np.ndarray]) -> np.ndarray:
    """``[observation, action_mask]`` as one float32 vector (the ``FlatObsParallelEnv`` form)."""
    return np.concatenate([obs["observation"], obs["action_mask"].astype(np.float32)])


class _Wrapper(ParallelEnv):
    """Forwards everything to the market's parallel env; subclasses map observations."""

    def __init__(self, env: Any = None, **kwargs: Any):
        if env is None:
            env = parallel_env(**kwargs)
        self.env = env
        self.metadata = dict(env.metadata)
        self.possible_agents = list(env.possible_agents)
        self.render_mode = env.render_mode

    @property
    def agents(self) -> list[str]:
        return self.env.agents

    @property
    def unwrapped(self) -> Any:
        return self.env

    def _map(self, obs: dict[str, dict[str, np.ndarray]]) -> dict[str, Any]:
        raise NotImplementedError

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, infos = self.env.reset(seed=seed, options=options)
        return self._map(obs), infos

    def step(self, actions: dict[str, Any]):
        obs, rew, term, trunc, infos = self.env.step(actions)
        return self._map(obs), rew, term, trunc, infos

    def action_space(self, agent: str) -> spaces.Discrete:
        return self.env.action_space(agent)

    def state(self) -> np.ndarray:
        return self.env.state()

    def render(self):
        return self.env.render()

    def close(self) -> None:
        self.env.close()


class FlatObsParallelEnv(_Wrapper):
    """Per-agent ``Box`` observation ``[observation, action_mask]`` (see the module docstring)."""

    def __init__(self, env: Any = None, **kwargs: Any):
        super().__init__(env, **kwargs)
        a0 = self.possible_agents[0]
        inner = self.env.observation_space(a0)
        n = inner["observation"].shape[0] + inner["action_mask"].shape[0]
        self._space = spaces.Box(0.0, 1.0, (n,), dtype=np.float32)

    def observation_space(self, agent: str) -> spaces.Box:
        return self._space  # the same object every call, as PettingZoo's tests want

    def _map(self, obs: dict[str, dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        return {a: flat_obs(o) for a, o in obs.items()}


class RLlibObsParallelEnv(_Wrapper):
    """Per-agent ``Dict(observations=Box, action_mask=Box)``, the keys RLlib's masking wants.

    ``primitive_steps`` (a class counter: RLlib builds the envs itself) adds up every step's
    ``duration`` (1 without options), so a driver that samples in its own process
    (``num_env_runners=0``) can budget and report primitive env steps.
    """

    primitive_steps = 0

    def __init__(self, env: Any = None, **kwargs: Any):
        super().__init__(env, **kwargs)
        self._spaces = {}
        for a in self.possible_agents:
            inner = self.env.observation_space(a)
            self._spaces[a] = spaces.Dict({
                "observations": inner["observation"],
                "action_mask": spaces.Box(0.0, 1.0, inner["action_mask"].shape, np.float32)})

    def observation_space(self, agent: str) -> spaces.Dict:
        return self._spaces[agent]

    def step(self, actions: dict[str, Any]):
        out = super().step(actions)
        infos = out[-1]
        first = next(iter(infos.values()), {}) if infos else {}
        RLlibObsParallelEnv.primitive_steps += int(first.get("duration", 1))
        return out

    def _map(self, obs: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, np.ndarray]]:
        return {a: {"observations": o["observation"],
                    "action_mask": o["action_mask"].astype(np.float32)} for a, o in obs.items()}
