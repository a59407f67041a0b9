"""SMDP-correct PPO for option actions: discount ``gamma ** duration`` per decision in GAE.

With ``action_mode="option"`` one decision lasts ``d`` primitive steps and the env already
discounts the reward inside the option, so the value after the decision is worth
``gamma ** d``, not ``gamma``. SB3's GAE uses one ``gamma`` per step; this module makes the
discount per decision, without copying ``collect_rollouts``:

- ``SMDPDictRolloutBuffer`` (a ``MaskableDictRolloutBuffer``) keeps the duration of every stored
  decision and computes ``delta = r + gamma**d V' - V`` and
  ``A = delta + gamma**d lambda A'`` (lambda per decision, not per primitive step);
- ``SMDPCallback`` (runs after each ``env.step``, before the buffer's ``add``) writes the
  durations of ``MarketVecEnv.last_duration`` into the buffer and does SB3's time-limit
  bootstrap itself with ``gamma**d`` (SB3 would add ``gamma * V(terminal)``; the callback clears
  ``TimeLimit.truncated`` after adding the right amount to the reward in place).

With every duration 1 (neighbour or region actions) this is exactly SB3's PPO. The callback
also stops training after a budget of *primitive* steps and records a learning curve
(``curve``: greedy and sampled success on fixed seeded starts, ``evaluate.evaluate_vec``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch as th
from sb3_contrib.common.maskable.buffers import MaskableDictRolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback


class SMDPDictRolloutBuffer(MaskableDictRolloutBuffer):
    """GAE with the discount ``gamma ** duration`` of each stored decision."""

    def reset(self) -> None:
        self.durations = np.ones((self.buffer_size, self.n_envs), dtype=np.float32)
        super().reset()

    def compute_returns_and_advantage(self, last_values: th.Tensor, dones: np.ndarray) -> None:
        last_values = last_values.clone().cpu().numpy().flatten()
        discount = self.gamma ** self.durations
        last_gae_lam = 0
        for step in reversed(range(self.buffer_size)):
            if step == self.buffer_size - 1:
                next_non_terminal = 1.0 - dones.astype(np.float32)
                next_values = last_values
            else:
                next_non_terminal = 1.0 - self.episode_starts[step + 1]
                next_values = self.values[step + 1]
            g = discount[step]
            delta = self.rewards[step] + g * next_values * next_non_terminal - self.values[step]
            last_gae_lam = delta + g * self.gae_lambda * next_non_terminal * last_gae_lam
            self.advantages[step] = last_gae_lam
        self.returns = self.advantages + self.values


class SMDPCallback(BaseCallback):
    """Durations into the buffer, ``gamma**d`` time-limit bootstrap, budget, learning curve.

    ``budget``: stop after this many primitive steps (``MarketVecEnv.primitive_steps``);
    ``evaluate(model) -> (greedy, sampled)`` success rates, called every ``eval_every``
    primitive steps and at the end; the points go to ``curve`` as
    ``(primitive steps, greedy, sampled)``. ``patience``: also stop once that many points in a
    row show 100% greedy success (0: never; the budget is an upper bound, not a target).
    """

    def __init__(self, budget: int, evaluate: Callable[[Any], tuple[float, float]] | None = None,
                 eval_every: int = 0, verbose: int = 0, patience: int = 0):
        super().__init__(verbose)
        self.budget, self.evaluate, self.eval_every = int(budget), evaluate, int(eval_every)
        self.patience = int(patience)
        self.curve: list[tuple[int, float, float]] = []
        self._next_eval = 0

    def _on_step(self) -> bool:
        env = self.training_env
        buf = self.model.rollout_buffer
        d = np.asarray(env.last_duration, dtype=np.float32)
        if isinstance(buf, SMDPDictRolloutBuffer):
            buf.durations[buf.pos] = d
        rewards, infos = self.locals["rewards"], self.locals["infos"]
        gamma = self.model.gamma
        for i, info in enumerate(infos):
            if info.get("TimeLimit.truncated") and "terminal_observation" in info:
                obs = self.model.policy.obs_to_tensor(info["terminal_observation"])[0]
                with th.no_grad():
                    value = float(self.model.policy.predict_values(obs)[0])
                rewards[i] += gamma ** d[i] * value
                info["TimeLimit.truncated"] = False  # done: SB3 must not add gamma * V again
        self._maybe_eval(env.primitive_steps)
        p = self.patience
        solved = p > 0 and len(self.curve) >= p and all(g >= 1.0 for _, g, _ in self.curve[-p:])
        return env.primitive_steps < self.budget and not solved

    def _maybe_eval(self, steps: int, force: bool = False) -> None:
        if self.evaluate is None or not (force or (self.eval_every and steps >= self._next_eval)):
            return
        greedy, sampled = self.evaluate(self.model)
        self.curve.append((int(steps), float(greedy), float(sampled)))
        if self.verbose:
            print(f"primitive steps {steps:9d}  greedy {greedy:.2f}  sampled {sampled:.2f}",
                  flush=True)
        while self.eval_every and self._next_eval <= steps:
            self._next_eval += self.eval_every

    def _on_training_end(self) -> None:
        steps = self.training_env.primitive_steps
        if not self.curve or self.curve[-1][0] != steps:
            self._maybe_eval(steps, force=True)
