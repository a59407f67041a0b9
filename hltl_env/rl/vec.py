"""An SB3 ``VecEnv`` over the compiled ``HLTLMarketVectorEnv``: hundreds of sub-envs, one process.

Today's PPO scripts step 8 Python envs through ``DummyVecEnv``; the market's vector env steps
thousands of copies in compiled loops. ``MarketVecEnv`` gives it the interface SB3 and
sb3-contrib want:

- **Observations** stay the single env's ``Dict(observation, action_mask)`` (``per_agent=False``,
  one row per sub-env, joint ``MultiDiscrete`` action), so a model trained here loads and runs
  in ``HLTLMarket-v0`` (``hltl run --policy``). With ``per_agent=True`` every (sub-env, robot)
  is a row with that robot's PettingZoo observation (own position first) and its own
  ``Discrete`` action: one set of weights for all robots (parameter sharing) with masking,
  which SuperSuit's vector envs cannot give ``MaskablePPO``.
- **Masks**: ``env_method("action_masks")`` (what ``MaskablePPO`` calls) returns the masks of
  the observations just returned, as bools.
- **Auto-reset**: SB3 wants the reset observation at once, with the last one in
  ``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]`` on truncation; the
  Gymnasium vector env resets on the *next* step instead. After a step, the sub-envs that ended
  are reset at once (``reset(options={"reset_mask": done})``), which draws the same next start
  the next-step reset would (tested against the single env).
- **Durations** (``action_mode="option"``): one step may take many primitive steps;
  ``last_duration`` (per row) and ``info["duration"]`` give them, ``primitive_steps`` counts
  them (per sub-env, not per row) -- the "env steps" of every budget and curve here.

- **Specs and the graph observation**: ``spec=`` may be a ``SpecSource`` (a new spec per
  episode from the vector env's bounded pool of compiled specs) and ``observation_mode="graph"``
  gives the spec-graph ``Dict`` (``nodes``, ``node_mask``, ``parent``, ``robots``,
  ``action_mask``), passed through row for row (``graph_policy`` reads it); with a source the
  finished episode's info also carries ``spec`` (the name of the spec it ran). The graph
  observation is joint only (``per_agent=False``).

Finished episodes put SB3's ``info["episode"] = {"r", "l", "t"}`` (return, primitive length,
seconds) and ``success`` / ``violation`` into the row's info; ``last_info`` is the vector env's
own info of the last step (before those resets: ``choosing``, ``ignored``, ...).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from hltl_env.envs.market import HLTLMarketVectorEnv
from hltl_env.errors import HLTLError


class MarketVecEnv(VecEnv):
    """SB3 ``VecEnv`` over ``HLTLMarketVectorEnv(num_envs, **kwargs)`` (module docstring)."""

    def __init__(self, num_envs: int, per_agent: bool = False, **kwargs: Any):
        if per_agent and kwargs.get("observation_mode", "flat") != "flat":
            raise HLTLError("MarketVecEnv(per_agent=True) gives each robot its flat PettingZoo "
                            f"view; observation_mode={kwargs['observation_mode']!r} is joint "
                            "only (per_agent=False)")
        self.venv = v = HLTLMarketVectorEnv(num_envs, **kwargs)
        self.core = c = v.core
        self.n_sub, self.per_agent = num_envs, bool(per_agent)
        self.A, self.n = c.num_agents, c.num_actions
        single = v.single_observation_space
        if per_agent:
            obs_space = spaces.Dict({
                "observation": single["observation"],
                "action_mask": spaces.Box(0, 1, (self.n,), dtype=np.int8)})
            act_space: spaces.Space = spaces.Discrete(self.n)
            rows = num_envs * self.A
            self._gather = np.stack(c.agent_index)  # (A, obs_size)
        else:
            obs_space, act_space, rows = single, v.single_action_space, num_envs
        self.render_mode = None
        super().__init__(rows, obs_space, act_space)
        self.primitive_steps = 0
        self.episodes = 0
        self.last_duration = np.ones(rows, dtype=np.int64)
        self._ret = np.zeros(num_envs)
        self._len = np.zeros(num_envs, dtype=np.int64)
        self._t0 = time.time()
        self._actions: np.ndarray | None = None
        self.last_info: dict[str, Any] = {}  # the vector env's info of the last step
        self._masks = np.ones((rows, self.n if per_agent else c.mask_size), dtype=bool)

    # -- observation rows ------------------------------------------------------------------------

    def _rows(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The env's batched ``Dict`` as this VecEnv's rows (per robot when ``per_agent``)."""
        if not self.per_agent:
            out = obs
        else:
            N, A, n = self.n_sub, self.A, self.n
            out = {"observation": obs["observation"][:, self._gather].reshape(N * A, -1),
                   "action_mask": obs["action_mask"].reshape(N * A, n)}
        self._masks = out["action_mask"].astype(bool)
        return out

    def _per_row(self, x: np.ndarray) -> np.ndarray:
        return np.repeat(x, self.A) if self.per_agent else x

    # -- VecEnv interface ------------------------------------------------------------------------

    def reset(self):
        seed = self._seeds[0]
        obs, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        self._ret[:] = 0
        self._len[:] = 0
        return self._rows(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.int64).reshape(self.n_sub, self.A)

    def step_wait(self):
        obs, rew, term, trunc, info = self.venv.step(self._actions)
        self.last_info = info
        dur = np.asarray(info.get("duration", np.ones(self.n_sub)), dtype=np.int64)
        self.primitive_steps += int(dur.sum())
        self._ret += rew
        self._len += dur
        done = term | trunc
        rows = self._rows(obs)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():
            last = {k: v.copy() for k, v in rows.items()}
            # the spec each finished row ran (read before the reset reassigns pool slots)
            slots = info.get("spec") if getattr(self.venv, "spec_source", None) else None
            names = self.venv.pool_names if slots is not None else None
            fresh, _ = self.venv.reset(options={"reset_mask": done})
            for k in obs:
                obs[k][done] = fresh[k][done]
            rows = self._rows(obs)
            A = self.A if self.per_agent else 1
            for i in np.flatnonzero(done):
                ep = {"r": float(self._ret[i]), "l": int(self._len[i]),
                      "t": round(time.time() - self._t0, 6)}
                for j in range(i * A, (i + 1) * A):
                    infos[j].update(
                        terminal_observation={k: v[j] for k, v in last.items()},
                        episode=ep, success=bool(info["success"][i]),
                        violation=bool(info["violation"][i]),
                        **{"TimeLimit.truncated": bool(trunc[i] and not term[i])})
                    if names is not None:
                        infos[j]["spec"] = names[int(slots[i])]
            self.episodes += int(done.sum())
            self._ret[done] = 0
            self._len[done] = 0
        self.last_duration = self._per_row(dur)
        for j, d in enumerate(self.last_duration.tolist()):
            infos[j]["duration"] = d
        return (rows, self._per_row(rew).astype(np.float32), self._per_row(done), infos)

    def action_masks(self) -> np.ndarray:
        """``(rows, mask width)`` bools: the masks of the last observations returned."""
        return self._masks

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        if method_name == "action_masks":
            return list(self._masks[self._indices(indices)])
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def has_attr(self, attr_name: str) -> bool:
        return hasattr(self, attr_name)

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)
