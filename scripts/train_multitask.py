"""Train one graph-conditioned policy on sampled specs with a curriculum.

    python scripts/train_multitask.py --map supermarket_regions --steps 20000000 \
        --out runs/multitask/regions-s0          # MODEL.zip, MODEL.json, MODEL.csv (the curve)

The specs come from ``hltl_env.planning.sample.SpecSampler`` (``split="train"``), pre-drawn
per curriculum level (``--pools``); held-out specs of each level (``split="test"``) and
``opp_task1``-``3`` (never sampled) are measured at every curve point (``--eval-every``
primitive steps). The level moves up when held-out greedy success reaches ``--threshold`` or
after ``--level-steps`` at a level. Budgets are primitive env steps (an option counts its
duration). The loop's throughput (rollouts and updates, without the evaluations) is printed.
Needs the ``rl`` extra.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

OPP = ("opp_task1", "opp_task2", "opp_task3")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", default="supermarket_regions")
    p.add_argument("--steps", type=int, default=20_000_000, help="budget in primitive env steps")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-envs", type=int, default=512)
    p.add_argument("--max-steps", type=int, default=500)
    p.add_argument("--reward", default="progress", choices=("progress", "potential", "sparse"))
    p.add_argument("--pools", default="64,400,800,800",
                   help="train specs pre-drawn per curriculum level (comma list; its length "
                        "is the number of levels)")
    p.add_argument("--flatten", type=float, default=0.0,
                   help="sampler Knobs.flatten: probability that a node over single visits is "
                        "written as one node with the visits inline (train and held-out specs)")
    p.add_argument("--heldout", type=int, default=24, help="held-out test specs per level")
    p.add_argument("--heldout-episodes", type=int, default=1)
    p.add_argument("--opp-episodes", type=int, default=2)
    p.add_argument("--threshold", type=float, default=0.8)
    p.add_argument("--level-steps", default="500000,1000000,2000000",
                   help="primitive steps after which a level moves up anyway (comma list)")
    p.add_argument("--start-level", type=int, default=0)
    p.add_argument("--replay", type=float, default=0.25,
                   help="probability of a spec from an earlier level")
    p.add_argument("--eval-every", type=int, default=500_000)
    p.add_argument("--pool-size", type=int, default=None,
                   help="the vector env's compiled spec pool (default: the env's)")
    p.add_argument("--ppo", default=None, help="JSON of PPO settings over the defaults")
    p.add_argument("--policy", default=None, help="JSON of policy settings (d, layers)")
    p.add_argument("--init", default=None, help="start from this checkpoint's weights")
    p.add_argument("--out", default=None, help="checkpoint path (default runs/multitask/...)")
    p.add_argument("--threads", type=int, default=2,
                   help="torch threads for the updates (this machine has 2 cores)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--verbose", type=int, default=1)
    p.add_argument("--plot", nargs="+", default=None, metavar="CSV",
                   help="only plot these runs' curves into docs/multitask_curves.png")
    return p


def plot(csvs: list[Path], out: Path) -> Path:
    """Held-out and opp_task1-3 greedy success vs primitive env steps, one panel per run."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(csvs), figsize=(4.6 * len(csvs), 3.2), squeeze=False)
    for ax, path in zip(axes[0], csvs, strict=True):
        with open(path) as f:
            rows = list(csv.DictReader(f))
        x = [int(r["steps"]) / 1e6 for r in rows]
        ax.plot(x, [float(r["heldout"]) for r in rows], marker=".",
                label="held-out samples, current level")
        ax.plot(x, [float(r["opp"]) for r in rows], marker=".", label="opp_task1-3 (zero-shot)")
        moves = [i for i in range(1, len(rows)) if rows[i]["level"] != rows[i - 1]["level"]]
        for j, i in enumerate(moves):
            ax.axvline(x[i], color="grey", lw=0.8, ls=":")
            ax.text(x[i], 0.02 + 0.09 * (j % 3), f" level {rows[i]['level']}", fontsize=7,
                    color="grey")
        ax.set_title(path.stem.replace("multitask_curve_", "map "), fontsize=9)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("primitive env steps (M)", fontsize=8)
        ax.set_ylabel("greedy success", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("graph-conditioned MaskablePPO on sampled specs", fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> dict:
    from hltl_env.files import check_writable
    from hltl_env.planning.sample import planner_check
    from hltl_env.rl import multitask as mt

    args = parser().parse_args(argv)
    if args.plot:
        print("wrote", plot([Path(p) for p in args.plot], Path("docs/multitask_curves.png")))
        return {"plot": args.plot}
    out = Path(args.out or f"runs/multitask/{args.map}-s{args.seed}")
    check_writable(out.with_suffix(".zip"))  # before drawing the specs (minutes), not after
    sizes = [int(x) for x in args.pools.split(",")]
    levels = list(range(len(sizes)))
    K = mt.max_nodes_of(args.map, levels, OPP)
    t0 = time.process_time()
    pools, sampler = mt.sampled_pools(args.map, sizes, "train", seed=args.seed,
                                     cache="runs/multitask/pools", flatten=args.flatten,
                                     feasible=planner_check())
    held, _ = mt.sampled_pools(args.map, [args.heldout] * len(sizes), "test", seed=10_000,
                               cache="runs/multitask/pools", flatten=args.flatten,
                               feasible=planner_check())
    print(f"drew {sum(sizes)} train + {args.heldout * len(sizes)} held-out specs in "
          f"{time.process_time() - t0:.0f} s CPU; max_nodes {K}", flush=True)
    source = mt.CurriculumSource(pools, sampler.agents, args.map, K, args.start_level,
                                 args.replay)
    kwargs = {"map": args.map, "reward": args.reward, "max_steps": args.max_steps,
              "action_mode": "option"}
    curriculum = mt.Curriculum(args.threshold, [int(x) for x in args.level_steps.split(",")],
                               held, args.heldout_episodes)
    extra = {} if args.pool_size is None else {"pool_size": args.pool_size}
    r = mt.train_multitask(source, kwargs, args.steps, out, curriculum,
                           [mt.EvalSet("opp", list(OPP), args.opp_episodes)], seed=args.seed,
                           n_envs=args.n_envs, eval_every=args.eval_every,
                           ppo=json.loads(args.ppo) if args.ppo else None,
                           policy=json.loads(args.policy) if args.policy else None,
                           threads=args.threads, progress=not args.no_progress,
                           verbose=args.verbose, init=args.init, env_extra=extra)
    print(f"trained {r.steps:,} primitive steps in {r.seconds:.0f} s: "
          f"{r.steps_per_second:,.0f} env-steps/s wall, {r.cpu_steps_per_second:,.0f} per CPU "
          f"second (rollouts + updates, evaluations excluded); saved {r.path}", flush=True)
    return {"path": str(r.path), "steps": r.steps, "seconds": r.seconds,
            "steps_per_second": r.steps_per_second, "rows": r.rows}


if __name__ == "__main__":
    from hltl_env.errors import HLTLError

    try:
        sys.exit(0 if main() else 1)
    except HLTLError as e:  # a bad argument or output path: one line, not a traceback
        sys.exit(f"train_multitask.py: {e}")
