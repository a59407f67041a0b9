"""Produce the README's RL results table: every learner x reward mode on opp_task2 / opp_task1,
regions map and grid, at a fixed budget of env steps and one seed; run once, commit the output.

    python scripts/rl_results.py                 # all cells, 2 at a time -> docs/rl_results.{md,csv}
    python scripts/rl_results.py --only crm      # a subset (cells are cached in runs/rl_results/)

RLlib cells run ``train_rllib.py`` under ``.venv-rllib/bin/python`` (its own venv); they are
skipped with a note when that venv is missing.

Each cell is one run of ``train_crm.py`` / ``train_ppo.py`` / ``train_ppo_shared.py`` in its own
process (single-threaded torch) writing a JSON; the fast planner's makespan on the same
evaluation starts is computed here once per start.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import planner_makespans  # noqa: E402

HERE = Path(__file__).resolve().parent
SPECS = ("opp_task2", "opp_task1")
MAPS = ("supermarket_regions", "supermarket")
REWARDS = ("sparse", "progress", "potential")
PPO_STEPS = 200_000
SEED = 0
EVAL_EPISODES = 20
RLLIB_PYTHON = HERE.parent / ".venv-rllib" / "bin" / "python"
RLLIB_ITERS, RLLIB_BATCH = 50, 2000  # 100,000 env steps


def cells() -> list[dict]:
    out = []
    for spec in SPECS:
        for mp in MAPS:
            for reward in REWARDS:
                # tabular: one robot on either map; three robots only on the regions map
                if spec == "opp_task2" or mp == "supermarket_regions":
                    steps = 300_000 if spec == "opp_task2" else 100_000
                    extra = [] if spec == "opp_task2" else ["--replays", "16"]
                    out.append(dict(learner="crm", script="train_crm.py", spec=spec, map=mp,
                                    reward=reward, steps=steps, extra=extra))
                    if spec == "opp_task2" and mp == "supermarket_regions":
                        out.append(dict(learner="qlearning", script="train_crm.py", spec=spec,
                                        map=mp, reward=reward, steps=steps,
                                        extra=["--no-counterfactual"]))
                for learner, script in (("maskable_ppo", "train_ppo.py"),
                                        ("shared_ppo", "train_ppo_shared.py")):
                    if learner == "shared_ppo" and spec == "opp_task2":
                        continue  # one robot: parameter sharing is plain PPO
                    out.append(dict(learner=learner, script=script, spec=spec, map=mp,
                                    reward=reward, steps=PPO_STEPS, extra=[]))
    for spec in SPECS:  # RLlib PPO (shared masked policy), regions map only; appended last
        for reward in REWARDS:
            out.append(dict(learner="rllib_ppo", script="train_rllib.py", spec=spec,
                            map="supermarket_regions", reward=reward,
                            steps=RLLIB_ITERS * RLLIB_BATCH, python=str(RLLIB_PYTHON),
                            env={"OMP_NUM_THREADS": "1"},
                            extra=["--iters", str(RLLIB_ITERS), "--train-batch",
                                   str(RLLIB_BATCH), "--num-env-runners", "0"]))
    return out


def run(cell: dict, outdir: Path, force: bool) -> dict:
    name = f"{cell['learner']}-{cell['spec']}-{cell['map']}-{cell['reward']}"
    js = outdir / f"{name}.json"
    if js.exists() and not force:
        return json.loads(js.read_text())
    if cell.get("python") and not Path(cell["python"]).exists():
        print(f"SKIPPED {name}: no {cell['python']}", flush=True)
        return {"failed": "no venv", **cell}
    cmd = [cell.get("python", sys.executable), str(HERE / cell["script"]), "--spec", cell["spec"], "--map",
           cell["map"], "--reward", cell["reward"], "--steps", str(cell["steps"]),
           "--seed", str(SEED), "--eval-episodes", str(EVAL_EPISODES), "--no-planner",
           "--out", str(outdir / "ckpt" / name), "--json", str(js), *cell["extra"]]
    t0 = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True,
                          env={**os.environ, **cell.get("env", {})})
    if proc.returncode:
        print(f"FAILED {name}:\n{proc.stderr[-2000:]}", flush=True)
        return {"failed": proc.stderr[-500:], **cell}
    print(f"{name}: {proc.stdout.strip().splitlines()[-1]}  ({time.time() - t0:.0f}s)",
          flush=True)
    return json.loads(js.read_text())


def fmt(x: float, spec: str = ".0f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default=None, help="learner name to run (others from cache)")
    ap.add_argument("--force", action="store_true", help="rerun cached cells")
    ap.add_argument("--outdir", default="runs/rl_results")
    ap.add_argument("--docs", default="docs/rl_results")
    args = ap.parse_args()
    outdir = Path(args.outdir)
    (outdir / "ckpt").mkdir(parents=True, exist_ok=True)
    todo = [c for c in cells() if args.only in (None, c["learner"])]
    with ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda c: run(c, outdir, args.force), todo))
    rows = []
    for cell, res in zip(todo, results, strict=True):
        if "failed" in res:
            continue
        ev, tr = res["eval"], res["train"]
        ms = planner_makespans(cell["spec"], cell["map"], [dict(s) for s in ev["starts"]])
        ok_ms = [m for m in ms if not math.isnan(m)]
        rows.append({
            "spec": cell["spec"], "map": cell["map"], "learner": cell["learner"],
            "reward": cell["reward"], "budget_steps": tr["steps"], "seed": SEED,
            "success_rate": ev["success_rate"], "violation_rate": ev["violation_rate"],
            "mean_steps": ev["mean_steps"],
            "planner_makespan": sum(ok_ms) / len(ok_ms) if ok_ms else math.nan,
            "train_seconds": tr["seconds"], "steps_per_second": tr["steps_per_second"],
        })
    docs = Path(args.docs)
    docs.parent.mkdir(parents=True, exist_ok=True)
    with docs.with_suffix(".csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["| spec | map | learner | reward | budget (env steps) | success | violations | "
             "mean steps (success) | planner makespan | train s | steps/s |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['spec']} | {r['map']} | {r['learner']} | {r['reward']} | "
                     f"{r['budget_steps']:,} | {r['success_rate']:.0%} | "
                     f"{r['violation_rate']:.0%} | {fmt(r['mean_steps'], '.1f')} | "
                     f"{fmt(r['planner_makespan'], '.1f')} | {r['train_seconds']:.0f} | "
                     f"{r['steps_per_second']:,.0f} |")
    head = (f"Seed {SEED}; evaluation: {EVAL_EPISODES} greedy episodes on seeded starts "
            "(same for every learner), max 500 steps, neighbour actions. Generated by "
            "`python scripts/rl_results.py` on a 2-core CPU machine, two cells at a time "
            "(throughput is wall-clock with the other core busy). Tabular: alpha 0.5, "
            "epsilon 0.1, optimistic Q0 = 5, gamma 0.99, up to 64 counterfactual replays per "
            "step (16 for opp_task1); not run for three robots on the grid (540^3 positions). "
            "PPO: SB3 defaults but n_steps 256 x 8 envs, batch 256, 4 epochs, ent_coef 0.01, "
            "lr 3e-4, gamma 0.99, MLP 64x64, one torch thread. RLlib PPO (`rllib_ppo`, "
            "`scripts/train_rllib.py` in `.venv-rllib`, regions map only): one shared "
            f"action-masked policy for all robots, {RLLIB_ITERS} iterations x train batch "
            f"{RLLIB_BATCH:,} env steps, minibatch 256, 4 epochs, lr 3e-4, gamma 0.99, MLP "
            "64x64, sampling in the driver (0 env runners), one torch thread; it is evaluated "
            "in the same joint env on the same seeded starts, and its planner makespan is "
            "computed here in the main venv from those starts, like every other row. Full "
            "numbers: "
            "`docs/rl_results.csv`.\n\n")
    docs.with_suffix(".md").write_text("# RL baselines: results\n\n" + head
                                       + "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
