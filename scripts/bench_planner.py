"""Benchmark the planners on the order-picking tasks against the published H-LTL numbers.

For each task (designated robots, and the 6-robot role versions with allocation) on the 40x15
grid (capacity 1 per cell: every plan is collision-free, no two robots on a cell, no swaps),
over 20 seeded random dock starts, both planners under ``--objective`` (default ``travel``,
what the anchor minimises): total travel (the sum of every robot's moves, what H-LTL v1's
published "horizon" measures, so compared like for like with it), makespan (steps until the
root is done) beside it, runtime; the exact planner where it finishes within its budget (on the
grid: optimal on the entry-cell abstraction without collisions, made collision-free, never
worse than the fast plan it starts from, see the README). On the regions map from the dock.n
starts: fast and exact travel / makespan. Task 3 has a row for ``opp_task3_table4``, the
published (Table IV) formulas, the one that compares like for like with the published task 3
(the shipped ``opp_task3`` also makes the redundant robot visit outdoor). A scale row plans generated specs with 30 robots and
30 leaves; ``--big`` adds 30 robots x 90 leaves and 100 robots x 200 leaves under a 60 s budget
(a plan or the budget message within it, never a hang). Targets (the exit code), on the three
rows that compare like for like with the published runs (tasks 1 and 2 designated, task 3 with
the Table IV formulas): fast travel <= published and fast runtime <= published / 100 (the
published runtimes are on an Apple M2 Pro; this machine differs and may be shared). Runtime is
per seed, in-process, after one untimed warm-up plan per row (the numba kernels' compilation is
excluded); the target is checked on CPU time (``time.process_time``, which other jobs on a shared
machine do not inflate), the wall clock is shown beside it.

Plans are made and checked under ``--semantics`` (default ``activation``, docs/semantics.md:
"a, then b" counts b only after a is done). ``event`` is the Hierarchical-LTL-STAP reading; the
shipped specs are written for activation (a plain ``F dock_rX`` is done at reset under event),
so under ``event`` those rows show "-".

    .venv/bin/python scripts/bench_planner.py [--seeds 20] [--exact-budget 60]
                                              [--objective travel] [--semantics event] [--big]
"""

from __future__ import annotations

import argparse
import statistics as st
import time
from pathlib import Path

from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from hltl_env.errors import PlanError
from hltl_env.planning import plan
from hltl_env.planning.generate import generate
from hltl_env.spec import load_spec
from hltl_env.world import load_map

ROOT = Path(__file__).resolve().parent.parent
PUBLISHED = {1: (18.4, 0.8, 237.5, 3.3), 2: (24.8, 0.4, 114.8, 1.6), 3: (21.4, 0.5, 147.7, 2.1)}


def ms(xs: list[float], fmt: str = ".1f") -> str:
    if not xs:
        return "-"
    sd = st.pstdev(xs) if len(xs) > 1 else 0.0
    return f"{st.mean(xs):{fmt}} ± {sd:{fmt}}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--exact-budget", type=float, default=60.0,
                    help="seconds per exact run on the grid")
    ap.add_argument("--no-exact", action="store_true", help="skip the exact planner on the grid")
    ap.add_argument("--scale-seeds", type=int, default=5)
    ap.add_argument("--objective", choices=("travel", "makespan"), default="travel")
    ap.add_argument("--semantics", choices=("activation", "event"), default="activation")
    ap.add_argument("--big", action="store_true",
                    help="also plan 30 robots x 90 leaves and 100 robots x 200 leaves (60 s budget)")
    args = ap.parse_args()
    sem, obj = args.semantics, args.objective
    console = Console()
    grid, regions = load_map("supermarket"), load_map("supermarket_regions")
    cases = []  # (task, robots, spec, designated: the exact planner runs too, a target row)
    for t in (1, 2, 3):
        cases.append((t, "designated", f"opp_task{t}", True, t != 3))
        cases.append((t, "6 robots, roles",
                      str(ROOT / "specs" / "roles" / f"opp_task{t}_roles.yaml"), False, False))
    # the published task 3 formulas (Table IV), without the instruction's "both must attempt"
    cases.append((3, "designated, Table IV formulas", "opp_task3_table4", True, True))
    table = Table(title=f"Planner benchmark ({sem} semantics, objective {obj}): supermarket grid "
                        f"40x15, capacity 1 per cell, {args.seeds} seeded random dock starts")
    for col in ("task", "robots", "fast travel", "fast makespan", "fast CPU s", "fast wall s",
                "exact travel", "exact makespan", "exact CPU s",
                "regions fast / exact (travel, makespan)", "published horizon (= travel)",
                "published s", "fast travel vs published", "fast CPU s <= published / 100"):
        table.add_column(col, justify="left" if col == "robots" else "right")
    ok_all = True
    with Progress(console=console, transient=True) as progress:
        job = progress.add_task("planning", total=len(cases) * args.seeds + args.scale_seeds)
        for t, kind, name, designated, target in cases:
            spec = load_spec(name, grid)
            rt, wall, mk, tr, ert, emk, etr, notes = [], [], [], [], [], [], [], set()
            try:
                plan(spec, grid, "fast", seed=0, semantics=sem, objective=obj)  # warm-up
                for seed in range(args.seeds):
                    c0 = time.process_time()
                    p = plan(spec, grid, "fast", seed=seed, semantics=sem, objective=obj)
                    rt.append(time.process_time() - c0)
                    wall.append(p.runtime_s)
                    mk.append(p.makespan)
                    tr.append(p.total_travel)
                    if designated and not args.no_exact:
                        try:
                            c0 = time.process_time()
                            e = plan(spec, grid, "exact", seed=seed, budget=args.exact_budget,
                                     semantics=sem, objective=obj)
                            ert.append(time.process_time() - c0)
                            emk.append(e.makespan)
                            etr.append(e.total_travel)
                            if e.planner != "exact":
                                notes.add("a")
                        except PlanError:
                            pass
                    progress.advance(job)
            except PlanError as e:
                console.print(f"[yellow]{name}: no plan under {sem}: {e}[/yellow]")
                table.add_row(str(t), kind, *["-"] * 12)
                ok_all &= not target
                continue
            starts = {a: "dock.n" for a in spec.agents}
            on_regions = []
            for planner in ("fast", "exact"):
                try:
                    r = plan(load_spec(name, regions), regions, planner, starts=starts,
                             budget=60, semantics=sem, objective=obj)
                    on_regions.append(f"{r.total_travel}, {r.makespan}")
                except PlanError:
                    on_regions.append("-")
            pr, prs, ph, phs = PUBLISHED[t]
            fast_ok = st.mean(rt) <= pr / 100
            gap = st.mean(tr) - ph
            if target:
                ok_all &= fast_ok and gap <= 0
            ex = designated and not args.no_exact
            verdict = f"{gap:+.1f} ({'better' if gap <= 0 else 'worse'})"
            table.add_row(str(t), kind, ms(tr), ms(mk), ms(rt, ".3f"), ms(wall, ".3f"),
                          (ms(etr) + (f" ({len(etr)}/{args.seeds})" if len(etr) < args.seeds
                                      else "") + (" *" if notes else "")) if ex else "-",
                          ms(emk) if ex else "-", ms(ert, ".2f") if ex else "-",
                          " / ".join(on_regions), f"{ph} ± {phs}", f"{pr} ± {prs}",
                          verdict + ("" if target else " (no target)"),
                          (("PASS" if fast_ok else "FAIL") + f" (<= {pr / 100:.3f})")
                          if target else "-")
        rt, mk, tr, failed = [], [], [], 0
        for seed in range(args.scale_seeds):
            d = generate(30, 30, seed=seed)
            t0 = time.perf_counter()
            try:
                p = plan(d, grid, "fast", seed=seed, semantics=sem, objective=obj)
            except PlanError as e:
                console.print(f"[yellow]scale seed {seed}: {e}[/yellow]")
                failed += 1
            else:
                mk.append(p.makespan)
                tr.append(p.total_travel)
            rt.append(time.perf_counter() - t0)
            progress.advance(job)
    scale_ok = max(rt) < 10.0 and not failed
    ok_all &= scale_ok
    table.add_row("scale", f"30 robots, 30 leaves ({args.scale_seeds} generated specs"
                  + (f", {failed} without a plan" if failed else "") + ")",
                  ms(tr), ms(mk), "-", ms(rt, ".3f"), "-", "-", "-", "-", "-", "-", "-",
                  "PASS (< 10 s wall)" if scale_ok else "FAIL")
    if args.big:
        for robots, leaves in ((30, 90), (100, 200)):
            t0 = time.perf_counter()
            try:
                p = plan(generate(robots, leaves, seed=0), grid, "fast", seed=0, budget=60,
                         semantics=sem, objective=obj)
                outcome = f"plan: travel {p.total_travel}, makespan {p.makespan}"
            except PlanError as e:
                outcome = str(e) if "budget" in str(e) else f"no plan: {e}"
            took = time.perf_counter() - t0
            in_budget = took <= 60 * 1.1 and ("plan:" in outcome or "budget" in outcome)
            ok_all &= in_budget
            table.add_row("big", f"{robots} robots, {leaves} leaves (budget 60 s): {outcome}",
                          "-", "-", "-", f"{took:.1f}", "-", "-", "-", "-", "-", "-", "-",
                          "PASS (within the budget)" if in_budget else "FAIL")
    console.print(table)
    console.print("Published: H-LTL (Luo, Xu, Liu), Table I, hierarchical MILP with Gurobi on an "
                  "Apple M2 Pro, 20 runs with random dock starts; its horizon is the sum of "
                  "every robot's moves, i.e. our travel. Ours: in-process CPU time per seed "
                  "after a warm-up (numba compilation excluded) and the wall clock, on this "
                  "machine (shared; not an M2 Pro); makespan = steps until the root is done "
                  f"under docs/semantics.md ({sem} semantics); every plan replayed through "
                  "the monitor and the env's move rule (collision-free). Targets apply to "
                  "the rows with a bound in the last column; the shipped opp_task3 cannot reach "
                  "147.7 (see the README) and the role rows plan 6 robots, so they are shown "
                  "for comparison only. * some exact runs "
                  "returned the fast plan (anytime: the abstraction's optimum had no "
                  "collision-free version with the same labels even with waits, or was "
                  "not better).")
    return 0 if ok_all else 1


if __name__ == "__main__":
    raise SystemExit(main())
