"""``hltl demo``: plan the order-picking tasks offline, replay, record and plot them."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import JustifyMethod
from rich.table import Table

from hltl_env import planning
from hltl_env.argtypes import BUDGET, SEED, add_semantics
from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter
from hltl_env.errors import HLTLError
from hltl_env.files import check_writable, ensure_dir
from hltl_env.viz.plot import plot_progress, snapshot
from hltl_env.viz.rollout import replay
from hltl_env.world import load_map

OPP_TASKS = ("opp_task1", "opp_task2", "opp_task3")


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "demo", help="plan, record and plot the three order-picking tasks (offline)",
        description="The offline demo: plan the three order-picking tasks of the paper on the "
                    "supermarket map, replay each plan through the hierarchy monitor, write one "
                    "Rerun recording per task (OUT/<task>.rrd), a plot of every node's "
                    "progress over time (OUT/progress.png) and a frame of the store half-way "
                    "through the first task (OUT/store.png), and print a summary table. No "
                    "network, no viewer needed.",
        epilog="examples:\n  hltl demo\n  hltl demo --out /tmp/demo --seed 3\n"
               "  hltl demo --tasks opp_task2 --budget 2\n"
               "  hltl demo --map supermarket_regions --planner exact\n"
               "  hltl demo --semantics event      # the completion-event reading, to compare",
        formatter_class=HelpFormatter)
    p.add_argument("--out", "-o", default="out", metavar="DIR",
                   help="output directory (default: out/)")
    p.add_argument("--tasks", nargs="+", default=list(OPP_TASKS), metavar="SPEC",
                   help="specs to run (default: the three OPP tasks)")
    p.add_argument("--map", default="supermarket", help="map (default: supermarket)")
    p.add_argument("--planner", default="fast", choices=("fast", "exact"),
                   help="planner (default: fast)")
    p.add_argument("--budget", type=BUDGET, default=10.0, metavar="SECONDS",
                   help="planning time budget per task (default: 10)")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the start cells (default: 0)")
    add_semantics(p, "to plan and replay under")
    p.set_defaults(func=run)


def recording_names(tasks: list[str]) -> dict[str, str]:
    """Per task its recording's file name in OUT: ``<name>.rrd``, the name of a spec file
    without its directory and ``.yaml`` (a spec given by path is recorded under OUT too,
    not beside the spec); two tasks that would share a name are an error."""
    names: dict[str, str] = {}
    for task in tasks:
        p = Path(task)
        stem = p.stem if p.suffix.lower() in (".yaml", ".yml") else p.name
        names[task] = f"{stem or 'spec'}.rrd"
    seen: dict[str, str] = {}
    for task, name in names.items():
        if name in seen and seen[name] != task:
            raise HLTLError(f"--tasks {seen[name]} and {task} would both be recorded as "
                            f"{name}; run them in two demos with different --out")
        seen[name] = task
    return names


def run(args: argparse.Namespace) -> int:
    """Plan the OPP tasks offline, replay them through the monitor, record and plot."""
    from hltl_env.viz.rerun import record_rollout  # loads rerun-sdk: only commands that record

    out = ensure_dir(args.out)
    names = recording_names(args.tasks)
    for f in [*names.values(), "progress.png", "store.png"]:
        check_writable(out / f)  # before planning, not after
    world = load_map(args.map)
    rows, rollouts = [], []
    with output.console.status("planning") as status:
        for task in args.tasks:
            status.update(f"planning {task} ({args.planner}, budget {args.budget:g} s)")
            p = planning.plan(task, world, planner=args.planner, seed=args.seed,
                              budget=args.budget, semantics=args.semantics)
            ro = replay(p.spec, world, p.paths, name=task, semantics=args.semantics)
            rrd = record_rollout(ro, out / names[task])
            rollouts.append(ro)
            rows.append((task, len(p.spec.agent_ids), ro, p, rrd))
    png = plot_progress(rollouts, out / "progress.png",
                        title=f"per-node progress of the planned tasks ({world.name} map)")
    frame = snapshot(rollouts[0], out / "store.png")
    output.console.print(f"hltl demo: {args.planner} planner on {world.name}, seed {args.seed}, "
                         f"{args.semantics} semantics", soft_wrap=True)
    t = Table()
    columns: tuple[tuple[str, JustifyMethod], ...] = (
        ("task", "left"), ("robots", "right"), ("makespan", "right"), ("travel", "right"),
        ("nodes done", "right"), ("success", "center"))
    for col, just in columns:
        t.add_column(col, justify=just)
    ok = True
    for task, n_agents, ro, p, _rrd in rows:
        ok &= ro.success
        t.add_row(task, str(n_agents), str(ro.makespan if ro.makespan is not None else "-"),
                  str(p.total_travel), f"{ro.nodes_done}/{len(ro.spec.node_ids)}",
                  "[green]yes[/]" if ro.success else "[red]no[/]")
    output.console.print(t)  # the same on every machine: the plans are (unless stopped)
    for task, _, _, p, _ in rows:
        if p.stopped:
            output.console.print(f"[yellow]note:[/yellow] {task}: {p.stopped}")
    output.console.print(f"planning took {sum(r[3].runtime_s for r in rows):.2f} s on this machine")
    output.console.print("recordings: " + ", ".join(str(r[4]) for r in rows))
    output.console.print(f"progress plot: {png}; a frame of {rows[0][0]} half-way: {frame}")
    output.console.print(f"open the recordings: [bold]hltl view {rows[0][4]}[/]  (or: rerun "
                  f"{out}/*.rrd)")
    return 0 if ok else 1
