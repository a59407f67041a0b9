#!/usr/bin/env python
"""How the envs' cost grows with the team and the spec: a grid of generated specs.

For robots x leaves (``hltl_env.planning.generate.generate``, seed 0, on the 40 x 15 grid by
default), uniformly random actions on one core: env-steps/s and robot-steps/s of the single
joint env and of the vector env (N sub-envs), the vector env's memory per sub-env (the
monitor's per-row arrays and one step's observation, mask and info), and the fast planner's
runtime (``--planner-budget`` seconds per cell, 60 by default; a cell over budget says so, the
planner returns a clear budget message instead of hanging). Every cell runs: the compiled
monitor reads letters of any number of atoms. Env timings are the best of ``--rounds`` (the
machine may be busy); the vector env's are CPU time (``time.process_time``), the single env's
and the planner's wall clock.

``--baseline REV`` compares the vector env with the code of git revision REV in the same run:
REV is exported (``git archive``) to a temporary directory (or REV names a directory holding
another checkout), and two worker processes, one on this checkout and one on REV, time the
same cells, their rounds alternating, so that both see the same load; the table then has both
rates and the speed-up.

    python scripts/bench_scale.py [--robots 3 10 30 100] [--leaves 6 30 90 300]
                                  [--num-envs 1024] [--no-planner] [--csv out.csv]
                                  [--plot docs/scale.png] [--baseline HEAD]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import csv  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv, MarketCore  # noqa: E402
from hltl_env.errors import HLTLError, SpecWarning  # noqa: E402
from hltl_env.planning.generate import generate  # noqa: E402

COLUMNS = ("robots", "leaves", "nodes", "atoms", "single_steps_s", "vector_steps_s",
           "vector_robot_steps_s", "us_per_env_step", "bytes_per_sub_env", "planner_s",
           "planner_ok", "baseline_vector_steps_s")
ROOT = Path(__file__).absolute().parent.parent  # the checkout this script is in


def _best_rate(run, rounds: int) -> float:
    """The best of ``rounds`` calls of ``run()`` -> (steps, seconds), as steps per second."""
    best = 0.0
    for _ in range(rounds):
        steps, seconds = run()
        best = max(best, steps / seconds)
    return best


def bench_single(core: MarketCore, seconds: float, rounds: int) -> float:
    env = HLTLMarketEnv(core=core)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, core.num_actions, (256, core.num_agents))

    def run():
        steps, t0 = 0, time.perf_counter()
        while True:
            for j in range(64):
                _, _, term, trunc, _ = env.step(actions[(steps + j) % 256])
                if term or trunc:
                    env.reset()
            steps += 64
            dt = time.perf_counter() - t0
            if dt >= seconds:
                return steps, dt

    run()  # warm up
    return _best_rate(run, rounds)


class VectorBench:
    """The vector env of one cell, timed a round at a time: ``round()`` -> env-steps per CPU
    second (``process_time``: other jobs on the machine count less than in wall time)."""

    def __init__(self, core: MarketCore, N: int, seconds: float):
        self.vec = vec = HLTLMarketVectorEnv(num_envs=N, core=core)
        self.N, self.seconds = N, seconds
        vec.reset(seed=0)
        rng = np.random.default_rng(0)
        self.actions = rng.integers(0, core.num_actions, (16, N, core.num_agents))
        for j in range(5):
            self.out = vec.step(self.actions[j % 16])
        self.round()  # warm up

    def round(self) -> float:
        vec, actions = self.vec, self.actions
        steps, t0 = 0, time.process_time()
        while True:
            for j in range(4):
                vec.step(actions[(steps + j) % 16])
            steps += 4
            dt = time.process_time() - t0
            if dt >= self.seconds:
                return steps * self.N / dt

    def bytes_per_sub_env(self) -> float:
        """The monitor's rows, the env's own rows, one step's outputs."""
        vec, m = self.vec, self.vec.monitor
        per_row = sum(a.nbytes for a in m.rows) + vec.positions.nbytes + vec.t.nbytes
        obs, rewards, term, trunc, info = self.out
        per_row += sum(np.asarray(x).nbytes for x in (*obs.values(), rewards, term, trunc))
        per_row += sum(v.nbytes for k, v in info.items() if not k.startswith("_"))
        return per_row / self.N


def bench_vector(core: MarketCore, N: int, seconds: float, rounds: int):
    """(env-steps/s, bytes per sub-env)."""
    bench = VectorBench(core, N, seconds)
    return max(bench.round() for _ in range(rounds)), bench.bytes_per_sub_env()


def serve() -> None:
    """Worker mode (``--serve``): JSON lines on stdin, one answer line each on stdout.
    ``{"cell": [robots, leaves, map, N, seconds]}`` builds the cell's vector env;
    ``{"round": true}`` times one round of it."""
    bench = None
    for line in sys.stdin:
        msg = json.loads(line)
        if "cell" in msg:
            r, leaves, world, N, seconds = msg["cell"]
            core = MarketCore(generate(r, leaves, seed=0, map=world), map=world)
            bench = VectorBench(core, N, seconds)
            answer = {"ok": True}
        else:
            answer = {"rate": bench.round()}
        print(json.dumps(answer), flush=True)


class Worker:
    """A ``--serve`` process on the code under ``root`` (its ``hltl_env`` first on the path)."""

    def __init__(self, root: Path):
        env = dict(os.environ, PYTHONPATH=str(root))
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).absolute()), "--serve"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                     env=env, cwd=str(root))

    def ask(self, msg: dict) -> dict:
        self.proc.stdin.write(json.dumps(msg) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"bench worker exited with {self.proc.wait()}")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def export_revision(rev: str, into: str) -> Path:
    """``git archive`` of ``rev`` of this repository, unpacked under ``into``."""
    out = Path(into) / "baseline"
    out.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(out)], input=archive, check=True)
    return out


def compare_vector(workers: dict[str, Worker], cell: list, rounds: int) -> dict[str, float]:
    """Best rate per worker on ``cell``, the workers' rounds alternating."""
    for w in workers.values():
        w.ask({"cell": cell})
    best = dict.fromkeys(workers, 0.0)
    for _ in range(rounds):
        for name, w in workers.items():
            best[name] = max(best[name], w.ask({"round": True})["rate"])
    return best


def bench_planner(spec: dict, world_name: str, budget: float) -> tuple[float, str]:
    """(seconds, outcome): "ok" (a verified, collision-free plan), "budget" (no plan within
    the budget) or "no plan" (another diagnosis)."""
    from hltl_env.planning import plan

    t0 = time.perf_counter()
    try:
        plan(spec, world_name, "fast", seed=0, budget=budget)
    except HLTLError as e:
        return time.perf_counter() - t0, "budget" if "budget" in str(e) else "no plan"
    return time.perf_counter() - t0, "ok"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", type=int, nargs="+", default=[3, 10, 30, 100])
    ap.add_argument("--leaves", type=int, nargs="+", default=[6, 30, 90, 300])
    ap.add_argument("--map", default="supermarket")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--seconds", type=float, default=0.5, help="per timed round")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-single", action="store_true", help="skip the single env")
    ap.add_argument("--no-planner", action="store_true", help="skip the fast planner")
    ap.add_argument("--planner-budget", type=float, default=60.0,
                    help="seconds the fast planner may take per cell (default 60)")
    ap.add_argument("--csv", help="write the rows here")
    ap.add_argument("--plot", help="write a log-log plot (cost per env-step) here")
    ap.add_argument("--baseline", metavar="REV",
                    help="also time the vector env of git revision REV, rounds alternating")
    ap.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    warnings.simplefilter("ignore", SpecWarning)
    if args.serve:
        serve()
        return

    rows = []
    console = Console()
    tmp = tempfile.TemporaryDirectory() if args.baseline else None
    workers: dict[str, Worker] = {}
    if args.baseline:
        given = Path(args.baseline)
        base = given if given.is_dir() else export_revision(args.baseline, tmp.name)
        workers = {"now": Worker(ROOT), "baseline": Worker(base)}
    for r in args.robots:
        for leaves in args.leaves:
            spec = generate(r, leaves, seed=0, map=args.map)
            core = MarketCore(spec, map=args.map)
            single = float("nan") if args.no_single else bench_single(core, args.seconds,
                                                                     args.rounds)
            base_rate = float("nan")
            if workers:
                _, mem = bench_vector(core, args.num_envs, 0.05, 1)
                best = compare_vector(workers, [r, leaves, args.map, args.num_envs,
                                                args.seconds], args.rounds)
                vec, base_rate = best["now"], best["baseline"]
            else:
                vec, mem = bench_vector(core, args.num_envs, args.seconds, args.rounds)
            row = dict(robots=r, leaves=leaves, nodes=core.num_tree_nodes,
                       atoms=len(core.compiled.atoms), single_steps_s=single,
                       vector_steps_s=vec, vector_robot_steps_s=vec * r,
                       us_per_env_step=1e6 / vec, bytes_per_sub_env=mem,
                       planner_s=float("nan"), planner_ok="-",
                       baseline_vector_steps_s=base_rate)
            if not args.no_planner:
                row["planner_s"], row["planner_ok"] = bench_planner(spec, args.map,
                                                                    args.planner_budget)
            rows.append(row)
            console.log(f"{r} robots x {leaves} leaves: {row['nodes']} nodes, "
                        f"{row['atoms']} atoms, vector {vec / 1e6:.2f} M env-steps/s"
                        + (f" (baseline {base_rate / 1e6:.2f} M)" if workers else ""))
    for w in workers.values():
        w.close()
    if tmp is not None:
        tmp.cleanup()

    table = Table(title=f"generated specs on {args.map}: env-steps/s on one core (vector env "
                        f"N={args.num_envs}, random actions, best of {args.rounds})")
    names = ["robots", "leaves", "nodes", "atoms", "single env-steps/s", "vector env-steps/s",
             "vector robot-steps/s", "us / env-step (vector)", "KB / sub-env", "fast planner s"]
    if workers:
        names[6:6] = [f"vector at {args.baseline}", "speed-up"]
    for name in names:
        table.add_column(name, justify="right")

    def fmt(x, spec):
        return "-" if x != x else format(x, spec)

    for row in rows:
        versus = [fmt(row["baseline_vector_steps_s"], ",.0f"),
                  fmt(row["vector_steps_s"] / row["baseline_vector_steps_s"], ".2f") + "x"
                  ] if workers else []
        table.add_row(str(row["robots"]), str(row["leaves"]), str(row["nodes"]),
                      str(row["atoms"]), fmt(row["single_steps_s"], ",.0f"),
                      fmt(row["vector_steps_s"], ",.0f"), *versus,
                      fmt(row["vector_robot_steps_s"], ",.0f"),
                      fmt(row["us_per_env_step"], ".3f"),
                      fmt(row["bytes_per_sub_env"] / 1024, ".1f"),
                      fmt(row["planner_s"], ".2f") + ("" if row["planner_ok"] in ("ok", "-")
                                                      else f" ({row['planner_ok']})"))
    Console(width=max(console.width, 150)).print(table)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(rows)
    if args.plot:
        plot(rows, args.plot, args.num_envs)


def plot(rows: list[dict], path: str, N: int) -> None:
    """Log-log against robots + nodes, one line per team size. Left: cost per env-step (solid
    the vector env, dashed the single env). Right: the fast planner's runtime (hollow markers:
    over budget, plotted at the budget)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    for j, r in enumerate(sorted({row["robots"] for row in rows})):
        mine = sorted((x for x in rows if x["robots"] == r), key=lambda x: x["nodes"])
        size = [r + x["nodes"] for x in mine]
        color = f"C{j}"
        ax.loglog(size, [1e6 / x["vector_steps_s"] for x in mine], "o-", color=color,
                  label=f"{r} robots, vector env (N={N})")
        single = [x["single_steps_s"] for x in mine]
        if all(v == v for v in single):
            ax.loglog(size, [1e6 / v for v in single], "s--", color=color, alpha=0.6,
                      label=f"{r} robots, single env")
    size = [x["robots"] + x["nodes"] for x in rows]
    lo, hi = min(size), max(size)
    ref = min(1e6 / x["vector_steps_s"] for x in rows if x["robots"] + x["nodes"] == lo)
    ax.loglog([lo, hi], [ref, ref * hi / lo], "k:", lw=1, label="linear in robots + nodes")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("robots + spec nodes")
    ax.set_ylabel("us per env-step (one core)")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7, ncol=2)
    for j, r in enumerate(sorted({row["robots"] for row in rows})):
        mine = sorted((x for x in rows if x["robots"] == r and x["planner_s"] == x["planner_s"]),
                      key=lambda x: x["nodes"])
        if not mine:
            continue
        size = [r + x["nodes"] for x in mine]
        bx.loglog(size, [x["planner_s"] for x in mine], "-", color=f"C{j}", label=f"{r} robots")
        for x, sz in zip(mine, size, strict=True):
            ok = x["planner_ok"] == "ok"
            bx.loglog([sz], [x["planner_s"]], "o", color=f"C{j}",
                      markerfacecolor=f"C{j}" if ok else "none")
    bx.xaxis.set_minor_formatter(NullFormatter())
    bx.set_xlabel("robots + spec nodes")
    bx.set_ylabel("fast planner, s (hollow: no plan within budget)")
    bx.grid(True, which="both", lw=0.3)
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)

if __name__ == "__main__":
    main()
