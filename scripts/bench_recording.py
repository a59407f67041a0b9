#!/usr/bin/env python
"""Recording overhead: env steps per second with and without the Rerun recorder and frames.

The baseline is the bare ``HLTLMarket-v0`` env, measured in the same run on the same actions:
every episode replays the fast planner's plan for the OPP task from fixed start cells (episodes
as long as real ones, ~80-110 steps), then resets. Variants: ``RerunRecorder`` (one ``.rrd`` per
episode, written to a temporary directory), ``render_mode="rgb_array"`` with ``render()`` every
step (what ``RecordVideo`` does), and both. Rounds alternate variants; the best round counts.

    python scripts/bench_recording.py [--spec opp_task1] [--episodes 20] [--rounds 3]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from rich.console import Console
from rich.table import Table

import hltl_env.envs as envs
import hltl_env.viz  # noqa: F401 -- registers render_mode="rgb_array" / "rerun"
from hltl_env.planning.plan import plan
from hltl_env.viz.rerun import RerunRecorder


def plan_actions(spec: str, map_name: str, seed: int) -> tuple[dict, list[np.ndarray]]:
    """Start cells and the joint action per step that follow the planner's paths."""
    from hltl_env.world import load_map

    world = load_map(map_name)
    p = plan(spec, world, seed=seed, budget=10)
    agents = p.spec.agent_ids
    starts = {a: p.paths[a][0] for a in agents}
    acts = []
    for t in range(p.makespan):
        row = []
        for a in agents:
            u, v = p.paths[a][t], p.paths[a][t + 1]
            row.append(0 if u == v else int(np.flatnonzero(world.neighbors[u] == v)[0]) + 1)
        acts.append(np.array(row))
    return starts, acts


def run(env: gym.Env, actions: list[np.ndarray], episodes: int, render: bool) -> float:
    """Seconds for ``episodes`` episodes of ``actions`` (reset included)."""
    t0 = time.perf_counter()
    for _ in range(episodes):
        env.reset(seed=0)
        if render:
            env.render()
        for a in actions:
            env.step(a)
            if render:
                env.render()
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default="opp_task1")
    ap.add_argument("--map", default="supermarket")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    envs.register_envs()
    starts, actions = plan_actions(args.spec, args.map, seed=0)
    steps = len(actions) * args.episodes
    tmpdir = tempfile.TemporaryDirectory(prefix="hltl-bench-")
    tmp = Path(tmpdir.name)

    def make(mode: str | None, record: bool) -> gym.Env:
        env = gym.make(envs.ENV_ID, spec=args.spec, map=args.map, start=starts,
                       max_steps=len(actions) + 10, render_mode=mode)
        return RerunRecorder(env, tmp / "ep.rrd") if record else env

    variants = [("bare env (baseline)", None, False), ("+ RerunRecorder (.rrd)", None, True),
                ("+ rgb_array render() every step", "rgb_array", False),
                ("+ both", "rgb_array", True)]
    best = {name: float("inf") for name, _, _ in variants}
    for _ in range(args.rounds):
        for name, mode, record in variants:
            env = make(mode, record)
            best[name] = min(best[name], run(env, actions, args.episodes, mode is not None))
            env.close()
    size = sum(f.stat().st_size for f in tmp.glob("*.rrd")) / max(1, len(list(tmp.glob("*.rrd"))))
    base = best[variants[0][0]]
    table = Table(title=f"recording overhead on {args.spec} / {args.map}: {args.episodes} planned "
                        f"episodes of {len(actions)} steps, best of {args.rounds} rounds")
    for col in ("variant", "steps/s", "vs baseline", "ms / episode", "extra ms / step"):
        table.add_column(col, justify="left" if col == "variant" else "right")
    for name, _, _ in variants:
        t = best[name]
        table.add_row(name, f"{steps / t:,.0f}", f"{base / t:.1%}",
                      f"{1e3 * t / args.episodes:.1f}", f"{1e3 * (t - base) / steps:.3f}")
    Console().print(table)
    Console().print(f"mean .rrd size: {size / 1024:.0f} KiB per episode")
    tmpdir.cleanup()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
