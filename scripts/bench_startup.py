"""Start-up of whole processes: imports, the first plan of a fresh install, a warm ``hltl plan``.

Every row is a new Python process, timed from outside (wall seconds, and the CPU seconds of the
process, which other jobs on the machine stretch less), median of ``--repeats`` runs, beside
the baselines of the same run: ``python -c pass`` and ``import numpy``.

- *cold, no warm-up*: the numba kernels compile on first use (an empty ``NUMBA_CACHE_DIR``,
  as a fresh clone before ``hltl warmup``); ``--cold-repeats`` runs, each with its own empty
  cache (each compiles for many seconds).
- *first plan after ``hltl warmup``*: what ``make`` does after installing (the warm-up itself is
  timed once too), then the first ``hltl plan`` process and the median of the next ones.

    python scripts/bench_startup.py [--repeats 5] [--cold-repeats 1] [--spec opp_task1]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable
HLTL = [PY, "-m", "hltl_env.cli"]


def run(argv: list[str], env: dict[str, str] | None = None) -> tuple[float, float]:
    """(wall, CPU) seconds of one process running ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    r = subprocess.run(argv, env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({r.returncode}): {r.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def median(argv: list[str], n: int, env: dict[str, str] | None = None) -> tuple[float, float]:
    runs = [run(argv, env) for _ in range(n)]
    return statistics.median(w for w, _ in runs), statistics.median(c for _, c in runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cold-repeats", type=int, default=1)
    ap.add_argument("--spec", default="opp_task1")
    args = ap.parse_args()
    n = args.repeats
    plan = [*HLTL, "plan", args.spec, "--seed", "0"]
    rows: list[tuple[str, float, float]] = []

    def row(name: str, wall: float, cpu: float) -> None:
        rows.append((name, wall, cpu))
        print(f"  {name}: {wall:.2f} s wall, {cpu:.2f} s CPU", file=sys.stderr)

    load = os.getloadavg()[0]
    row("baseline: python -c pass", *median([PY, "-c", "pass"], n))
    row("baseline: python -c 'import numpy'", *median([PY, "-c", "import numpy"], n))
    row("python -c 'import hltl_env'", *median([PY, "-c", "import hltl_env"], n))
    row("hltl --help", *median([*HLTL, "--help"], n))
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.cold_repeats):
            env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / f"cold{k}")}
            row(f"cold: first {args.spec} plan, no warm-up", *run(plan, env))
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "warm")}
        row("hltl warmup (once, part of make)", *run([*HLTL, "warmup"], env))
        row(f"first {args.spec} plan after hltl warmup", *run(plan, env))
        row(f"warm: hltl plan {args.spec} --seed 0", *median(plan, n, env))
        row("warm: hltl plan opp_task2 --seed 0",
            *median([*HLTL, "plan", "opp_task2", "--seed", "0"], n, env))
    base = rows[0][1]
    print(f"\nstart-up, whole processes, median of {n} (load average {load:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end, {os.cpu_count()} cores)\n")
    print(f"| {'process':<46} | {'wall s':>7} | {'CPU s':>6} | {'wall - python':>13} |")
    print(f"|{'-' * 48}|{'-' * 9}|{'-' * 8}|{'-' * 15}|")
    for name, wall, cpu in rows:
        print(f"| {name:<46} | {wall:>7.2f} | {cpu:>6.2f} | {wall - base:>13.2f} |")


if __name__ == "__main__":
    main()
