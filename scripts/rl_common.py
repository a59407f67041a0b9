"""Command-line plumbing the RL scripts share: env arguments, planner comparison, reports.

The planner comparison lives here (scripts may import ``hltl_env.planning``; ``hltl_env.rl`` does
not): every evaluation start is planned with the fast planner and the learner's steps are set
against the plan's makespan on the same start.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hltl_env.rl.evaluate import EvalResult, attach_makespans

REWARDS = ("progress", "potential", "sparse")


def env_parser(description: str, default_steps: int = 200_000) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--spec", default="opp_task2", help="shipped spec name or path")
    p.add_argument("--map", default=None, help="map (default: the spec's); e.g. supermarket_regions")
    p.add_argument("--reward", default="progress", choices=REWARDS)
    p.add_argument("--action-mode", default="neighbor", choices=("neighbor", "region", "option"))
    p.add_argument("--max-steps", type=int, default=500, help="episode truncation length")
    p.add_argument("--steps", type=int, default=default_steps,
                   help="training budget (env steps: primitive steps, an option counts its "
                        "duration)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None, help="checkpoint path (default runs/<learner>/<name>)")
    p.add_argument("--eval", metavar="CHECKPOINT", default=None,
                   help="skip training: load CHECKPOINT and evaluate it")
    p.add_argument("--eval-episodes", type=int, default=20)
    p.add_argument("--eval-seed", type=int, default=10_000,
                   help="evaluation episode i is reset with eval-seed + i (same starts for all)")
    p.add_argument("--no-planner", action="store_true", help="skip the planner comparison")
    p.add_argument("--json", default=None, help="write the metrics to this JSON file")
    return p


def default_out(learner: str, args: argparse.Namespace) -> Path:
    name = f"{Path(str(args.spec)).stem}-{args.map or 'specmap'}-{args.reward}-{args.action_mode}" \
           f"-s{args.seed}"
    return Path("runs") / learner / name


_MAKESPANS: dict[tuple[str, str | None, tuple], float] = {}


def planner_makespans(spec: Any, map: str | None, starts: list[dict[str, int]]) -> list[float]:
    """Fast-planner makespan from each start (nan where it finds no plan)."""
    from hltl_env.errors import HLTLError
    from hltl_env.planning.plan import plan

    out = []
    for s in starts:
        key = (str(spec), map, tuple(sorted(s.items())))
        if key not in _MAKESPANS:
            try:
                _MAKESPANS[key] = float(plan(spec, map, planner="fast", starts=s,
                                             budget=10.0).makespan)
            except HLTLError:
                _MAKESPANS[key] = math.nan
        out.append(_MAKESPANS[key])
    return out


def finish(args: argparse.Namespace, learner: str, result: EvalResult,
           train: dict[str, Any] | None = None,
           sampled: EvalResult | None = None) -> dict[str, Any]:
    """Attach planner makespans, print one line, write ``--json``; returns the metrics.

    ``result`` is the greedy evaluation, ``sampled`` the same starts with sampled actions."""
    if not args.no_planner:
        attach_makespans(result, planner_makespans(args.spec, args.map, result.starts))
    metrics = {"learner": learner, "spec": str(args.spec), "map": args.map,
               "reward": args.reward, "action_mode": args.action_mode, "seed": args.seed,
               "max_steps": args.max_steps, "train": train, "eval": result.to_dict(),
               "eval_sampled": sampled.to_dict() if sampled else None}
    head = f"{learner} {args.spec} {args.map or ''} {args.reward}"
    if train:
        head += f"  trained {train['steps']} steps in {train['seconds']:.0f}s " \
                f"({train['steps_per_second']:.0f} steps/s)"
    print(head)
    print("  eval (greedy):", result.line())
    if sampled:
        print("  eval (sampled):", sampled.line())
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(metrics, indent=1, default=float) + "\n")
    return metrics


def sb3_main(argv: list[str] | None, description: str, learner: str, train: Callable,
             load: Callable, policy: Callable, legacy: tuple[str, Callable, Callable] | None
             = None) -> dict:
    """Train (unless ``--eval CHECKPOINT``), load and evaluate one SB3 learner; see ``finish``.

    ``train`` is the fast path (``sb3.train_vec_ppo``-like: ``MarketVecEnv``, budget in
    primitive steps, learning curve); ``legacy = (flag, train, policy)`` the previous
    8-Python-env path behind ``--flag``. ``policy(model, deterministic)`` gives greedy and
    sampled evaluations on the same starts. The env kwargs of a checkpoint come from its
    ``.json`` when it has one (``--eval``), so an option-mode model runs in option mode."""
    from hltl_env.rl import sb3

    p = env_parser(description)
    p.add_argument("--n-envs", type=int, default=32, help="sub-envs (8 with the legacy flag)")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--verbose", type=int, default=0)
    p.add_argument("--eval-every", type=int, default=0,
                   help="learning-curve point every N primitive steps (fast path)")
    p.add_argument("--ppo", default=None, help="JSON of PPO settings over the defaults")
    if legacy:
        p.add_argument(f"--{legacy[0]}", action="store_true",
                       help="the previous setup: 8 Python envs (DummyVecEnv/SuperSuit)")
    args = p.parse_args(argv)
    kw = sb3.env_kwargs(args.spec, args.map, args.reward, args.action_mode, args.max_steps)
    old = bool(legacy) and getattr(args, legacy[0].replace("-", "_"))
    if old:
        train, policy = legacy[1], legacy[2]
    train_info = None
    path = args.eval
    ppo = json.loads(args.ppo) if args.ppo else None
    if path is None:
        out = args.out or default_out(learner, args)
        extra = {} if old else {"eval_every": args.eval_every}
        r = train(kw, args.steps, out, seed=args.seed, n_envs=8 if old else args.n_envs,
                  threads=args.threads, verbose=args.verbose, ppo=ppo, **extra)
        path = r.path
        train_info = {"steps": r.steps, "seconds": r.seconds,
                      "steps_per_second": r.steps_per_second, "checkpoint": str(r.path)}
        meta = Path(r.path).with_suffix(".json")
        if meta.exists():
            train_info["curve"] = json.loads(meta.read_text()).get("curve")
    meta = Path(path).with_suffix(".json")
    if meta.exists():
        kw = {**kw, **json.loads(meta.read_text())["env"]}
    model = load(path)
    result = sb3.evaluate_model(policy(model, True), kw, args.eval_episodes, args.eval_seed)
    sampled = sb3.evaluate_model(policy(model, False), kw, args.eval_episodes, args.eval_seed)
    return finish(args, learner, result, train_info, sampled)
