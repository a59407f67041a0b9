"""Env-steps/s of the whole multi-task training loop (rollouts and PPO updates), settings of
the last release vs now, in the same run (the throughput target: >= 20,000).

Each configuration trains the graph policy (``rl.multitask.train_multitask``) for ``--steps``
primitive env steps on a pool of level-3 sampled specs (the size of the opp tasks, up to 27
nodes), with the curve evaluations off; rounds alternate between configurations, and the best
of ``--repeats`` is kept. Wall time is what a user waits (the machine's load is printed with
it); CPU time is the process's (with 2 threads it counts both cores).

- ``before``: the settings the first multi-task runs used: 3 PPO epochs, SB3's random
  minibatches, 1 torch thread;
- ``sorted``: minibatches of similar spec size (``SizeSortedRolloutBuffer``), else the same;
- ``sorted, 2 epochs``: and 2 PPO epochs per rollout;
- ``... 2 threads``: and 2 torch threads (this machine's cores) for the updates;
- ``sorted, 1 epoch of 2048, 2 threads``: one PPO epoch in minibatches of 2048, so as many
  gradient steps per rollout as 2 epochs of 4096 at half the compute (the settings of the
  current runs, ``rl.multitask.MULTITASK_PPO``).

    .venv/bin/python scripts/bench_train_loop.py [--steps 200000] [--repeats 2] [--maps M ...]
        [--configs NAME ...]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

CONFIGS = {
    "before": dict(ppo={"n_epochs": 3}, sorted_batches=False, threads=1),
    "sorted": dict(ppo={"n_epochs": 3}, sorted_batches=True, threads=1),
    "sorted, 2 epochs": dict(ppo={"n_epochs": 2}, sorted_batches=True, threads=1),
    "sorted, 2 epochs, 2 threads": dict(ppo={"n_epochs": 2}, sorted_batches=True, threads=2),
    "sorted, 1 epoch of 2048, 2 threads": dict(ppo={"n_epochs": 1, "batch_size": 2048},
                                               sorted_batches=True, threads=2),
}


def source_of(map_: str, specs: int):
    """A one-level ``CurriculumSource`` of ``specs`` level-3 training samples."""
    from hltl_env.planning.sample import planner_check
    from hltl_env.rl import multitask as mt

    K = mt.max_nodes_of(map_, [0, 1, 2, 3], ("opp_task1", "opp_task2", "opp_task3"))
    pools, sampler = mt.sampled_pools(map_, [1, 1, 1, specs], "train", seed=0,
                                     cache="runs/multitask/pools", feasible=planner_check())
    return mt.CurriculumSource([pools[3]], sampler.agents, map_, K)


def run(source, map_: str, steps: int, config: dict) -> tuple[float, float]:
    """(wall, CPU) primitive env-steps/s of one training run."""
    from hltl_env.rl import multitask as mt

    kwargs = {"map": map_, "reward": "progress", "max_steps": 500, "action_mode": "option"}
    with tempfile.TemporaryDirectory() as tmp:
        r = mt.train_multitask(source, kwargs, steps, Path(tmp) / "m",
                               mt.Curriculum(2.0, [], [], 1), eval_every=0, progress=False,
                               **config)
    return r.steps_per_second, r.cpu_steps_per_second


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--specs", type=int, default=128, help="level-3 specs in the pool")
    ap.add_argument("--maps", nargs="+", default=["supermarket_regions", "supermarket"])
    ap.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS),
                    metavar="NAME", help="configurations to run (default: all; 'before' is "
                                         "always run, as the baseline)")
    args = ap.parse_args()
    configs = {k: v for k, v in CONFIGS.items() if k == "before" or k in args.configs}
    console = Console(width=150)
    table = Table(title=f"whole training loop, primitive env-steps/s (best of {args.repeats}, "
                        f"{args.steps:,} steps each, level-3 specs)")
    for col in ("map", "configuration", "wall steps/s", "CPU steps/s", "wall vs before",
                "load (1 min)"):
        table.add_column(col, justify="right")
    for map_ in args.maps:
        source = source_of(map_, args.specs)
        run(source, map_, 20_000, CONFIGS["before"])  # compile and warm up
        best = {k: (0.0, 0.0, 0.0) for k in configs}
        for _ in range(args.repeats):
            for name, config in configs.items():  # interleaved rounds
                t0 = time.perf_counter()
                wall, cpu = run(source, map_, args.steps, config)
                load = os.getloadavg()[0]
                console.print(f"  {map_} {name}: {wall:,.0f} wall, {cpu:,.0f} CPU steps/s "
                              f"({time.perf_counter() - t0:.0f} s, load {load:.1f})")
                if wall > best[name][0]:
                    best[name] = (wall, cpu, load)
        base = best["before"][0]
        for name, (wall, cpu, load) in best.items():
            table.add_row(map_, name, f"{wall:,.0f}", f"{cpu:,.0f}", f"{wall / base:.2f}x",
                          f"{load:.1f}")
    console.print(table)


if __name__ == "__main__":
    main()
