"""Benchmark the planners on the order-picking tasks against the published H-LTL numbers.

For each task (designated robots, and the 6-robot role versions with allocation) on the 40x15
grid, over 20 seeded random dock starts: fast-planner runtime (mean ± std), makespan, total
travel; the exact planner's makespan and travel where it finishes within its budget (on the
grid it is optimal over plans entering regions by their entry cells, see
``planning.abstraction``); on the regions map from the dock.n starts, the fast plan and the
exact optimum (makespan / travel); the published H-LTL numbers (Table I of the reference) beside
them. A scale row plans generated specs with 30 robots and 30 leaves. Targets (the exit code):
each task < 1 s, scale < 10 s. The published "horizon" is what H-LTL v1's code prints: the sum of
every robot's moves, so it is compared with our total travel (like for like), shown as the
difference; beating it is the target of the collision-free planning issue, not of this script.

Plans are made and checked under ``--semantics`` (default ``activation``, DESIGN.md section 5:
"a, then b" counts b only after a is done). ``event`` is the Hierarchical-LTL-STAP reading; the
shipped specs are written for activation (a plain ``F dock_rX`` is done at reset under event),
so under ``event`` those rows show "-".

    .venv/bin/python scripts/bench_planner.py [--seeds 20] [--exact-budget 15] [--semantics event]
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
    ap.add_argument("--exact-budget", type=float, default=15.0,
                    help="seconds per exact run on the grid (runs over budget show as '-')")
    ap.add_argument("--scale-seeds", type=int, default=5)
    ap.add_argument("--semantics", choices=("activation", "event"), default="activation")
    args = ap.parse_args()
    sem = args.semantics
    console = Console()
    grid, regions = load_map("supermarket"), load_map("supermarket_regions")
    cases = []
    for t in (1, 2, 3):
        cases.append((t, "designated", f"opp_task{t}"))
        cases.append((t, "6 robots, roles", str(ROOT / "specs" / "roles" / f"opp_task{t}_roles.yaml")))
    table = Table(title=f"Planner benchmark ({sem} semantics): supermarket grid 40x15, "
                        f"{args.seeds} seeded random dock starts (fast planner unless noted)")
    for col in ("task", "robots", "runtime s", "makespan", "travel", "exact (grid)",
                "exact travel (grid)", "fast (regions)", "exact (regions)",
                "published runtime s", "published horizon (travel)", "< 1 s",
                "travel vs published"):
        table.add_column(col, justify="right" if col not in ("robots",) else "left")
    ok_all = True
    with Progress(console=console, transient=True) as progress:
        job = progress.add_task("planning", total=len(cases) * args.seeds + args.scale_seeds)
        for t, kind, name in cases:
            spec = load_spec(name, grid)
            rt, mk, tr, ex, ext = [], [], [], [], []
            try:
                for seed in range(args.seeds):
                    p = plan(spec, grid, "fast", seed=seed, semantics=sem)
                    rt.append(p.runtime_s)
                    mk.append(p.makespan)
                    tr.append(p.total_travel)
                    if kind == "designated":
                        try:
                            e = plan(spec, grid, "exact", seed=seed, budget=args.exact_budget,
                                     semantics=sem)
                            ex.append(e.makespan)
                            ext.append(e.total_travel)
                        except PlanError:
                            pass
                    progress.advance(job)
            except PlanError as e:
                console.print(f"[yellow]{name}: no plan under {sem}: {e}[/yellow]")
                table.add_row(str(t), kind, *["-"] * 11)
                ok_all = False
                continue
            starts = {a: "dock.n" for a in spec.agents}
            on_regions = []
            for planner in ("fast", "exact"):
                try:
                    r = plan(load_spec(name, regions), regions, planner, starts=starts,
                             budget=60, semantics=sem)
                    on_regions.append(f"{r.makespan} / {r.total_travel}")
                except PlanError:
                    on_regions.append("-")
            pr, prs, ph, phs = PUBLISHED[t]
            fast_ok = st.mean(rt) < 1.0
            gap = st.mean(tr) - ph
            ok_all &= fast_ok
            designated = kind == "designated"
            table.add_row(str(t), kind, ms(rt, ".3f"), ms(mk), f"{st.mean(tr):.1f}",
                          f"{ms(ex)} ({len(ex)}/{args.seeds})" if designated else "-",
                          ms(ext) if designated else "-", *on_regions, f"{pr} ± {prs}",
                          f"{ph} ± {phs}", "PASS" if fast_ok else "FAIL",
                          f"{gap:+.1f} ({'better' if gap < 0 else 'worse'})")
        rt, mk, tr = [], [], []
        for seed in range(args.scale_seeds):
            d = generate(30, 30, seed=seed)
            t0 = time.perf_counter()
            p = plan(d, grid, "fast", seed=seed, semantics=sem)
            rt.append(time.perf_counter() - t0)
            mk.append(p.makespan)
            tr.append(p.total_travel)
            progress.advance(job)
    scale_ok = max(rt) < 10.0
    ok_all &= scale_ok
    table.add_row("scale", f"30 robots, 30 leaves ({args.scale_seeds} generated specs)",
                  ms(rt, ".3f"), ms(mk), f"{st.mean(tr):.1f}", "-", "-", "-", "-", "-", "-",
                  "PASS (< 10 s)" if scale_ok else "FAIL (< 10 s)", "-")
    console.print(table)
    console.print("Published: H-LTL (Luo, Xu, Liu), Table I, hierarchical MILP with Gurobi on an "
                  "Apple M2 Pro, 20 runs with random dock starts; its horizon is the sum of "
                  "every robot's moves. Ours: makespan = steps until the root is done "
                  f"under DESIGN.md section 5 ({sem} semantics), travel = every robot's moves; "
                  "every plan replayed through the monitor under the same semantics. Regions "
                  "columns: makespan / travel from the dock.n starts.")
    return 0 if ok_all else 1


if __name__ == "__main__":
    raise SystemExit(main())
