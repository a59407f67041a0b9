"""Evaluation shared by every learner: greedy episodes in ``HLTLMarket-v0`` on seeded starts.

Every learner is evaluated in the same joint env, episode ``i`` reset with ``seed + i``, so the
starts are the same for all learners and can be handed to a planner (the scripts compare with
``hltl_env.planning``; this module does not import it). A per-robot (parameter-shared) policy
acts through ``agent_views``, which rebuilds each robot's PettingZoo observation from the joint
env.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

Policy = Callable[[dict[str, np.ndarray], Any], Any]


@dataclass
class EvalResult:
    """Greedy evaluation: rates over episodes, steps of successful episodes, starts used."""

    episodes: int
    success_rate: float
    violation_rate: float
    truncation_rate: float
    mean_steps: float  # over successful episodes (nan when none succeeded)
    mean_return: float
    steps: list[int] = field(default_factory=list)
    success: list[bool] = field(default_factory=list)
    starts: list[dict[str, int]] = field(default_factory=list)
    planner_makespan: list[float] | None = None

    @property
    def mean_planner_makespan(self) -> float:
        ms = [m for m in self.planner_makespan or [] if not math.isnan(m)]
        return float(np.mean(ms)) if ms else math.nan

    @property
    def steps_over_makespan(self) -> float:
        """Mean of (learner steps / planner makespan) over successful episodes with a plan."""
        if not self.planner_makespan:
            return math.nan
        r = [s / m for s, ok, m in zip(self.steps, self.success, self.planner_makespan,
                                       strict=True) if ok and m and not math.isnan(m)]
        return float(np.mean(r)) if r else math.nan

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["mean_planner_makespan"] = self.mean_planner_makespan
        d["steps_over_makespan"] = self.steps_over_makespan
        return d

    def line(self) -> str:
        s = (f"success {self.success_rate:.0%}  violations {self.violation_rate:.0%}  "
             f"mean steps {self.mean_steps:.1f}  return {self.mean_return:.2f}")
        if self.planner_makespan:
            s += (f"  planner makespan {self.mean_planner_makespan:.1f}"
                  f"  steps/makespan {self.steps_over_makespan:.2f}")
        return s


def evaluate(env: Any, policy: Policy, episodes: int = 10, seed: int = 10_000) -> EvalResult:
    """Run ``episodes`` greedy episodes; ``policy(obs, env)`` returns the joint action."""
    steps, success, violation, truncated, returns, starts = [], [], [], [], [], []
    agent_ids = env.unwrapped.agent_ids
    for i in range(episodes):
        obs, info = env.reset(seed=seed + i)
        starts.append(dict(zip(agent_ids, env.unwrapped.positions, strict=True)))
        total, t = 0.0, 0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs, env))
            total += float(r)
            t += 1
            if term or trunc:
                break
        steps.append(t)
        success.append(bool(info["success"]))
        violation.append(bool(info["violation"]))
        truncated.append(bool(trunc))
        returns.append(total)
    ok = [s for s, good in zip(steps, success, strict=True) if good]
    return EvalResult(episodes=episodes, success_rate=float(np.mean(success)),
                      violation_rate=float(np.mean(violation)),
                      truncation_rate=float(np.mean(truncated)),
                      mean_steps=float(np.mean(ok)) if ok else math.nan,
                      mean_return=float(np.mean(returns)), steps=steps, success=success,
                      starts=starts)


def agent_views(obs: dict[str, np.ndarray], env: Any) -> list[dict[str, np.ndarray]]:
    """Each robot's PettingZoo observation (own position first, own mask), from the joint env."""
    core = env.unwrapped.core
    n = core.num_actions
    g, mask = obs["observation"], obs["action_mask"]
    return [{"observation": g[core.agent_index[i]], "action_mask": mask[i * n:(i + 1) * n]}
            for i in range(core.num_agents)]


def attach_makespans(result: EvalResult, makespans: Sequence[float]) -> EvalResult:
    """Record the planner's makespan on each evaluation start (nan where it found no plan)."""
    result.planner_makespan = [float(m) for m in makespans]
    return result
