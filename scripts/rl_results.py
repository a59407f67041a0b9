"""Produce the README's RL results table and learning curves: learner x reward mode on opp_task1,
opp_task2, opp_task3, regions map and grid, one seed; run once, commit the output.

    python scripts/rl_results.py                   # all cells, 2 at a time -> docs/rl_results.*
    python scripts/rl_results.py --only maskable_ppo --spec opp_task2   # a subset
    python scripts/rl_results.py --report          # only rebuild tables and plots from the cache

Each cell is one run of ``train_ppo.py`` / ``train_ppo_shared.py`` / ``train_crm.py`` /
``train_dqn.py`` (or ``train_rllib.py`` under ``.venv-rllib/bin/python``, skipped with a note
when that venv is missing) in its own process, single-threaded torch, writing a JSON into
``runs/rl_results/`` (a cache: rerun with ``--force``) and its checkpoint into
``runs/rl_results/ckpt/``. Budgets count *primitive* env steps (an option counts its duration).
The fast planner's makespan on the same evaluation starts is computed here once per start.
Outputs: ``docs/rl_results.md`` / ``.csv`` and ``docs/rl_curves_<learner>.png`` (greedy success
vs primitive env steps, one panel per spec and map, one line per reward).
"""

from __future__ import annotations

import argparse
import csv
import itertools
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
SPECS = ("opp_task1", "opp_task2", "opp_task3")
MAPS = ("supermarket_regions", "supermarket")
REWARDS = ("progress", "potential", "sparse")
BUDGET = {"supermarket_regions": 1_000_000, "supermarket": 5_000_000}  # primitive steps
SEED = 0
EVAL_EPISODES = 20
RLLIB_PYTHON = HERE.parent / ".venv-rllib" / "bin" / "python"
MULTI = ("opp_task1", "opp_task3")  # more than one robot: parameter sharing applies

# why a row failed, written after reading the runs (cells without an entry get the numbers only)
NOTES: dict[tuple[str, ...], str] = {
    ("crm", "opp_task1", "supermarket_regions", "progress"):
        "three robots with neighbour moves: 85^3 joint positions x automaton configurations, "
        "and 300k steps visit a sliver of that table (it learns the automaton-only progress)",
    ("dqn_crm", "sparse"):
        "sparse reward with single-step region moves: a success is ~110 right moves away; the "
        "replay buffer holds counterfactual successes, but 1-step DQN targets do not carry "
        "them back over that horizon in 100k steps (every greedy episode truncated)",
    ("dqn", "sparse"): "as dqn_crm, without even the counterfactual successes",
    ("maskable_ppo", "opp_task1", "supermarket_regions", "sparse"):
        "nothing pays before the whole task is done (three robots, nine sub-tasks with orders "
        "between them) and no sampled episode got there in 1M steps: no signal",
    ("shared_ppo", "opp_task1", "supermarket_regions", "sparse"):
        "as maskable_ppo / sparse: no sampled success, so no signal",
    ("shared_ppo", "opp_task1", "supermarket_regions", "potential"):
        "75% greedy at 1.8x the makespan: each robot decides from its own view, and r1 and r3 "
        "must meet at furniture; the joint policy sees and times both",
    ("rllib_ppo", "opp_task1", "supermarket_regions", "progress"):
        "sampled 100%, greedy 35% at 1.9x: RLlib discounts per decision, not gamma ** "
        "duration, so a long option costs what a short one does; the argmax idles in 65%",
    ("shared_ppo", "opp_task1", "supermarket_regions", "progress"):
        "solved, but 1.7x the makespan: training stops at the first solving policy (3 curve "
        "points at 100%), and a robot's view does not show where the others are heading",
}
REFUSED = ("refused (by design): the reward now includes map distances, so the automaton "
           "cannot replay it and counterfactual transitions would be wrong; sparse only")


def cells() -> list[dict]:
    out = []
    for spec in SPECS:
        for mp in MAPS:
            steps = BUDGET[mp]
            every = str(steps // 20)
            for reward in REWARDS:
                out.append(dict(learner="maskable_ppo", script="train_ppo.py", spec=spec, map=mp,
                                reward=reward, steps=steps, mode="option",
                                extra=["--eval-every", every]))
                if spec in MULTI:
                    out.append(dict(learner="shared_ppo", script="train_ppo_shared.py",
                                    spec=spec, map=mp, reward=reward, steps=steps,
                                    mode="option", extra=["--eval-every", every]))
    for spec, mp, steps in (("opp_task2", "supermarket_regions", 300_000),
                            ("opp_task1", "supermarket_regions", 300_000),
                            ("opp_task2", "supermarket", 1_000_000)):
        for reward in REWARDS:
            out.append(dict(learner="crm", script="train_crm.py", spec=spec, map=mp,
                            reward=reward, steps=steps, mode="neighbor",
                            extra=["--eval-every", str(steps // 10)]
                            + (["--replays", "16"] if spec == "opp_task1" else [])))
    for spec, steps in (("opp_task2", 100_000), ("opp_task1", 100_000)):
        for reward in REWARDS:
            out.append(dict(learner="dqn_crm", script="train_dqn.py", spec=spec,
                            map="supermarket_regions", reward=reward, steps=steps,
                            mode="region", extra=["--eval-every", str(steps // 10)]))
    out.append(dict(learner="dqn", script="train_dqn.py", spec="opp_task2",
                    map="supermarket_regions", reward="sparse", steps=100_000, mode="region",
                    extra=["--eval-every", "10000", "--replays", "0"]))
    for spec in ("opp_task2", "opp_task1"):  # RLlib PPO (shared masked policy), regions map
        for reward in REWARDS:
            out.append(dict(learner="rllib_ppo", script="train_rllib.py", spec=spec,
                            map="supermarket_regions", reward=reward, steps=1_000_000,
                            mode="option", python=str(RLLIB_PYTHON),
                            env={"OMP_NUM_THREADS": "1"},
                            extra=["--train-batch", "4000", "--num-env-runners", "0",
                                   "--eval-every", "2"]))
    return out


def priority(cell: dict) -> tuple:
    """Run order on a small machine: the targets (option PPO, progress) first, then one
    row per other learner, then the other reward modes; the regions map before the grid."""
    grid = cell["map"] == "supermarket"
    if cell["learner"] == "maskable_ppo" and cell["reward"] == "progress":
        return (0, grid)
    if cell["reward"] == "progress" or cell["learner"] in ("dqn_crm", "dqn"):
        return (1, grid)
    return (2 + grid, cell["learner"] != "maskable_ppo")


def cell_name(cell: dict) -> str:
    return f"{cell['learner']}-{cell['spec']}-{cell['map']}-{cell['reward']}"


def run(cell: dict, outdir: Path, force: bool) -> dict:
    name = cell_name(cell)
    js = outdir / f"{name}.json"
    if js.exists() and not force:
        return json.loads(js.read_text())
    if cell.get("python") and not Path(cell["python"]).exists():
        print(f"SKIPPED {name}: no {cell['python']}", flush=True)
        return {"failed": "no .venv-rllib", **cell}
    cmd = [cell.get("python", sys.executable), str(HERE / cell["script"]), "--spec",
           cell["spec"], "--map", cell["map"], "--reward", cell["reward"], "--action-mode",
           cell["mode"], "--steps", str(cell["steps"]), "--seed", str(SEED),
           "--eval-episodes", str(EVAL_EPISODES), "--no-planner",
           "--out", str(outdir / "ckpt" / name), "--json", str(js), *cell["extra"]]
    lock = outdir / f"{name}.lock"  # several drivers may share one queue
    try:
        lock.touch(exist_ok=False)
    except FileExistsError:
        return {"failed": "running in another driver", **cell}
    try:
        return _train(cell, name, js, cmd, outdir)
    finally:
        lock.unlink(missing_ok=True)


def _train(cell: dict, name: str, js: Path, cmd: list[str], outdir: Path) -> dict:
    t0 = time.time()
    log = outdir / "logs" / f"{name}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("w") as f:  # a file, not a pipe: a cell outlives this process
        proc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, text=True,
                              env={**os.environ, "OMP_NUM_THREADS": "1", **cell.get("env", {})})
    if proc.returncode or not js.exists():
        lines = [x for x in log.read_text().splitlines() if x.strip()]
        print(f"FAILED {name}: see {log}", flush=True)
        res = {"failed": lines[-1] if lines else f"exit {proc.returncode}", **cell}
        js.with_suffix(".failed.json").write_text(json.dumps(res, indent=1) + "\n")
        return res
    print(f"{name}: done ({time.time() - t0:.0f}s)", flush=True)
    return json.loads(js.read_text())


def fmt(x: float | None, spec: str = ".0f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def pct(x: float | None) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.0%}"


def row_of(cell: dict, res: dict) -> dict:
    base = {"spec": cell["spec"], "map": cell["map"], "learner": cell["learner"],
            "reward": cell["reward"], "actions": cell["mode"], "seed": SEED}
    if "failed" in res:
        why = str(res["failed"]).removeprefix("hltl_env.errors.HLTLError: ")
        return {**base, "budget_steps": cell["steps"],
                "note": why if why.startswith("not run") else REFUSED if "CRM replay" in why
                else f"failed: {why}"}
    ev, tr, sm = res["eval"], res["train"], res.get("eval_sampled") or {}
    ms = planner_makespans(cell["spec"], cell["map"], [dict(s) for s in ev["starts"]])
    ratios = [s / m for s, ok, m in zip(ev["steps"], ev["success"], ms, strict=True)
              if ok and not math.isnan(m) and m]
    ok_ms = [m for m in ms if not math.isnan(m)]
    note = NOTES.get((cell["learner"], cell["spec"], cell["map"], cell["reward"])) \
        or NOTES.get((cell["learner"], cell["reward"])) or ""
    if cell["learner"] == "crm" and cell["reward"] != "sparse" and not note:
        note = "learns the automaton-only version of this reward (no travel term)"
    return {**base, "budget_steps": tr["steps"],
            "greedy_success": ev["success_rate"], "sampled_success": sm.get("success_rate"),
            "violation_rate": ev["violation_rate"], "truncation_rate": ev["truncation_rate"],
            "mean_steps": ev["mean_steps"],
            "planner_makespan": sum(ok_ms) / len(ok_ms) if ok_ms else math.nan,
            "steps_over_makespan": sum(ratios) / len(ratios) if ratios else math.nan,
            "train_seconds": tr["seconds"], "steps_per_second": tr["steps_per_second"],
            "note": note, "curve": tr.get("curve") or []}


def plot_curves(rows: list[dict], docs: Path) -> list[Path]:
    """One PNG per learner: greedy success vs primitive env steps, a panel per spec x map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for learner in dict.fromkeys(r["learner"] for r in rows):
        mine = [r for r in rows if r["learner"] == learner and r.get("curve")]
        if not mine:
            continue
        specs = [sp for sp in SPECS if any(r["spec"] == sp for r in mine)]
        maps = [m for m in MAPS if any(r["map"] == m for r in mine)]
        fig, axes = plt.subplots(len(maps), len(specs), figsize=(3.4 * len(specs),
                                                                 2.6 * len(maps) + 0.6),
                                 squeeze=False)
        for (i, mp), (j, spec) in itertools.product(enumerate(maps), enumerate(specs)):
            ax = axes[i][j]
            here = [r for r in mine if (r["spec"], r["map"]) == (spec, mp)]
            if not here:
                ax.axis("off")
                continue
            for r in here:
                ax.plot([p[0] for p in r["curve"]], [p[1] for p in r["curve"]],
                        label=r["reward"], marker=".", markersize=3)
            ax.set_title(f"{spec} / {mp}", fontsize=9)
            ax.set_ylim(-0.05, 1.05)
            ax.set_xlabel("primitive env steps", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        for row in axes:
            row[0].set_ylabel("greedy success", fontsize=8)
        fig.suptitle(f"{learner}: greedy success on {EVAL_EPISODES} fixed starts (seed {SEED})",
                     fontsize=10)
        fig.tight_layout()
        path = docs.parent / f"rl_curves_{learner}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths


HEAD = (f"Seed {SEED}; evaluation: {EVAL_EPISODES} episodes on seeded starts (episode i reset "
        "with seed 10000 + i, the same for every learner), greedy and sampled; mean steps are "
        "primitive steps of the greedy successes (an option counts its duration), beside the "
        "fast planner's makespan on the same starts. Budgets are primitive env steps. "
        "Generated by `python scripts/rl_results.py` on a 2-core CPU shared with other jobs, "
        "two cells at a time (train s and steps/s are wall-clock under that load). "
        "PPO (`maskable_ppo` joint, `shared_ppo` one policy per robot view): sb3-contrib "
        "MaskablePPO on `MarketVecEnv` (32 sub-envs of the compiled vector env), option "
        "actions, SMDP discount gamma ** duration in GAE and time-limit bootstraps, n_steps "
        "64, batch 256, 10 epochs, lr 3e-4, ent_coef 0.01, gamma 0.99, MLP 64x64; a PPO run "
        "stops early once 3 curve points in a row are at 100% greedy success (the budget "
        "column is what it used). The grid `supermarket` has capacity 1 per cell (robots "
        "block each other); `progress` is the env's steps-to-go estimate. `crm`: "
        "tabular Q-learning with counterfactual automaton updates (alpha 0.5, epsilon 0.1, "
        "Q0 = 5, up to 64 replays per step, 16 for opp_task1), neighbour actions. `dqn_crm`: SB3 "
        "DQN (region actions, joint action flattened) whose replay buffer also gets 16 "
        "counterfactual transitions per step; `dqn`: the same without them. `rllib_ppo`: RLlib "
        "PPO, one shared masked policy, option actions, per-decision gamma (RLlib has no "
        "SMDP discount). Full numbers: `docs/rl_results.csv`; curves: `docs/rl_curves_*.png`.")


def report(rows: list[dict], docs: Path) -> None:
    docs.parent.mkdir(parents=True, exist_ok=True)
    fields = [k for k in rows[0] if k != "curve"]
    for r in rows:
        fields += [k for k in r if k not in fields and k != "curve"]
    with docs.with_suffix(".csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    lines = ["| spec | map | learner | reward | actions | budget (primitive steps) | greedy | "
             "sampled | violations | mean steps | planner makespan | steps / makespan | "
             "train s | note |",
             "|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        if "greedy_success" not in r:
            lines.append(f"| {r['spec']} | {r['map']} | {r['learner']} | {r['reward']} | "
                         f"{r['actions']} | {r['budget_steps']:,} | - | - | - | - | - | - | - "
                         f"| {r['note']} |")
            continue
        lines.append(
            f"| {r['spec']} | {r['map']} | {r['learner']} | {r['reward']} | {r['actions']} | "
            f"{r['budget_steps']:,} | {r['greedy_success']:.0%} | "
            f"{pct(r['sampled_success'])} | "
            f"{r['violation_rate']:.0%} | {fmt(r['mean_steps'], '.1f')} | "
            f"{fmt(r['planner_makespan'], '.1f')} | {fmt(r['steps_over_makespan'], '.2f')} | "
            f"{r['train_seconds']:.0f} | {r['note']} |")
    docs.with_suffix(".md").write_text("# RL baselines: results\n\n" + HEAD + "\n\n"
                                       + "\n".join(lines) + "\n")
    print("\n".join(lines))
    for p in plot_curves(rows, docs):
        print("wrote", p)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default=None, help="learner name to run (others from cache)")
    ap.add_argument("--spec", default=None, help="only cells of this spec")
    ap.add_argument("--map", default=None, help="only cells of this map")
    ap.add_argument("--force", action="store_true", help="rerun cached cells")
    ap.add_argument("--report", action="store_true", help="no training: cached cells only")
    ap.add_argument("--outdir", default="runs/rl_results")
    ap.add_argument("--docs", default="docs/rl_results")
    args = ap.parse_args()
    outdir = Path(args.outdir)
    (outdir / "ckpt").mkdir(parents=True, exist_ok=True)
    todo = [c for c in cells() if args.only in (None, c["learner"])
            and args.spec in (None, c["spec"]) and args.map in (None, c["map"])]
    if not args.report:
        todo.sort(key=priority)
        with ThreadPoolExecutor(args.jobs) as pool:
            list(pool.map(lambda c: run(c, outdir, args.force), todo))
    rows = []
    for cell in cells():  # the report always covers every cached cell
        js = outdir / f"{cell_name(cell)}.json"
        bad = js.with_suffix(".failed.json")
        if js.exists():
            rows.append(row_of(cell, json.loads(js.read_text())))
        elif bad.exists():
            rows.append(row_of(cell, json.loads(bad.read_text())))
        elif not args.spec and not args.map and not args.only:
            rows.append(row_of(cell, {"failed": "not run yet"}))
    order = ("maskable_ppo", "shared_ppo", "rllib_ppo", "crm", "dqn_crm", "dqn")
    rows.sort(key=lambda r: (SPECS.index(r["spec"]), MAPS.index(r["map"]),
                             order.index(r["learner"]), REWARDS.index(r["reward"])))
    if rows:
        report(rows, Path(args.docs))


if __name__ == "__main__":
    main()
