"""``hltl plan SPEC [--map M] [--planner exact|fast] [--objective makespan|travel] [--seed S]
[--json OUT]``.

``hltl_env.cli.app`` wires it in::

    from hltl_env.planning.command import add_plan_command
    add_plan_command(subparsers)        # sets func=run_plan on the "plan" sub-parser

Prints a table (robot, binding, timeline of regions entered) and the per-node completion
steps; ``--json`` is checked before planning and written atomically.
"""

from __future__ import annotations

import argparse

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from hltl_env.argtypes import BUDGET, SEED, add_semantics
from hltl_env.errors import HLTLError
from hltl_env.files import check_writable
from hltl_env.planning.plan import OBJECTIVES, PLANNERS, Plan, plan


def add_plan_command(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "plan", help="plan a spec: timed multi-robot paths, verified by the monitor",
        description="Plan a hierarchical LTL spec: every robot's node at every step, the makespan, "
                    "and the step at which each spec node is done. Every plan is replayed "
                    "through the monitor before it is printed.",
        epilog="examples:\n  hltl plan opp_task1\n"
               "  hltl plan opp_task2 --map supermarket_regions --planner exact\n"
               "  hltl plan specs/roles/opp_task3_roles.yaml --seed 4 --json plan.json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", help="shipped spec name or path (YAML)")
    p.add_argument("--map", dest="map", default=None,
                   help="map name or path (default: the spec's map)")
    p.add_argument("--planner", choices=PLANNERS, default="fast")
    p.add_argument("--objective", choices=OBJECTIVES, default="makespan",
                   help="what to minimise: makespan (steps) or travel (every robot's moves, "
                        "what H-LTL v1 minimises); the other breaks ties")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the random start cells")
    p.add_argument("--budget", type=BUDGET, default=30.0,
                   help="seconds the planning may take (default 30): an outer stop only, the "
                        "searches are bounded by work, so the plan is the same on any machine "
                        "unless the output says the budget stopped it")
    add_semantics(p, "to plan under (the plan is verified by a monitor with the same)")
    p.add_argument("--json", dest="json_out", default=None, metavar="OUT",
                   help="write the plan as JSON to OUT")
    p.set_defaults(func=run_plan)
    return p


def run_plan(args: argparse.Namespace, console: Console | None = None) -> int:
    console = console or Console()
    if args.json_out:
        check_writable(args.json_out)  # before planning, not after
    try:
        result = plan(args.spec, args.map, args.planner, seed=args.seed, budget=args.budget,
                      semantics=args.semantics, objective=args.objective)
    except HLTLError as e:  # one error line on stderr, as every other command's
        message = str(e) if str(e).startswith("no plan") else f"no plan: {e}"
        err = console if console.stderr or console.record else Console(stderr=True)
        err.print(f"[red]error[/] {escape(message)}", soft_wrap=True, highlight=False)
        return 1
    print_plan(result, console)
    if args.json_out:
        result.save(args.json_out)
        console.print(f"plan written to {args.json_out}")
    return 0


def print_plan(p: Plan, console: Console) -> None:
    title = (f"{p.spec.name} on {p.world.name if p.world else p.spec.map}: {p.planner} planner, "
             f"{p.semantics} semantics, makespan {p.makespan}, travel {p.total_travel}, "
             f"{p.runtime_s:.3f} s")
    t = Table(title=title)
    t.add_column("robot")
    if p.binding:
        t.add_column("role")
    t.add_column("moves", justify="right")
    t.add_column("timeline (step: region entered)")
    roles = {a: r for r, a in (p.binding or {}).items()}
    for a in p.spec.agent_ids:
        path = p.paths[a]
        moves = sum(1 for i in range(1, len(path)) if path[i] != path[i - 1])
        line = "  ".join(f"{s}:{r}" for s, r in p.timeline(a))
        row = [a] + ([roles.get(a, "-")] if p.binding else []) + [str(moves), line]
        t.add_row(*row)
    console.print(t)
    if p.stopped:
        console.print(f"[yellow]note:[/yellow] {p.stopped}; the plan may differ on a faster or "
                      "less loaded machine (a larger --budget lets every search finish)")
    d = Table(title="node completion (step)")
    d.add_column("node")
    d.add_column("level", justify="right")
    d.add_column("done at", justify="right")
    d.add_column("formula")
    for n in sorted(p.spec.node_ids, key=lambda n: (p.done_step.get(n, 1 << 30), n)):
        d.add_row(n, str(p.spec.level[n]), str(p.done_step.get(n, "-")), p.spec.nodes[n])
    console.print(d)
