"""Evaluation shared by every learner: episodes in ``HLTLMarket-v0`` on seeded starts.

The policy decides greedy or sampled (the scripts report both); steps are primitive steps.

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

from hltl_env.envs.market import HLTLMarketVectorEnv

Policy = Callable[[dict[str, np.ndarray], Any], Any]
BatchPolicy = Callable[[dict[str, np.ndarray], np.ndarray], np.ndarray]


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
    """Run ``episodes`` episodes; ``policy(obs, env)`` returns the joint action.

    Steps are primitive steps: an option action (``action_mode="option"``) counts its
    ``info["duration"]``, so every mode is measured against the planner's makespan alike.
    """
    steps, success, violation, truncated, returns, starts = [], [], [], [], [], []
    agent_ids = env.unwrapped.agent_ids
    for i in range(episodes):
        obs, info = env.reset(seed=seed + i)
        starts.append(dict(zip(agent_ids, env.unwrapped.positions, strict=True)))
        total, t = 0.0, 0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs, env))
            total += float(r)
            t += int(info.get("duration", 1))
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


def evaluate_vec(act: BatchPolicy, kwargs: dict[str, Any], episodes: int = 20,
                 seed: int = 10_000) -> EvalResult:
    """``evaluate`` for a batched policy, all episodes at once in ``HLTLMarketVectorEnv``.

    Sub-env ``i`` is reset with ``seed + i``, which gives the single env's starts for that seed
    (the vector env's contract), so the numbers are those of ``evaluate`` on the same starts;
    only each sub-env's first episode counts. ``act(obs, masks)`` maps the batched ``Dict``
    observation and the ``(episodes, sum(nvec))`` bool masks to ``(episodes, num_agents)``
    actions. Used for the learning curves, where the single env would dominate training time.
    """
    venv = HLTLMarketVectorEnv(episodes, **kwargs)
    obs, _ = venv.reset(seed=seed)
    ids = venv.agent_ids
    starts = [dict(zip(ids, map(int, p), strict=True)) for p in venv.positions]
    E = episodes
    live = np.ones(E, dtype=bool)
    steps, returns = np.zeros(E, dtype=np.int64), np.zeros(E)
    success, violation, truncated = (np.zeros(E, dtype=bool) for _ in range(3))
    while live.any():
        obs, r, term, trunc, info = venv.step(np.asarray(act(obs, obs["action_mask"] > 0)))
        dur = np.asarray(info.get("duration", np.ones(E)), dtype=np.int64)
        steps[live] += dur[live]
        returns[live] += r[live]
        end = live & (term | trunc)
        success[end], violation[end] = info["success"][end], info["violation"][end]
        truncated[end] = trunc[end] & ~term[end]
        live &= ~end
    venv.close()
    ok = steps[success]
    return EvalResult(episodes=E, success_rate=float(success.mean()),
                      violation_rate=float(violation.mean()),
                      truncation_rate=float(truncated.mean()),
                      mean_steps=float(ok.mean()) if ok.size else math.nan,
                      mean_return=float(returns.mean()), steps=steps.tolist(),
                      success=success.tolist(), starts=starts)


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
