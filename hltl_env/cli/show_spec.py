"""``hltl show-spec SPEC``: a spec's tree and every node's automaton (text, DOT or HOA)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from hltl_env.argtypes import add_semantics
from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter
from hltl_env.errors import SpecError, did_you_mean
from hltl_env.logic import translate
from hltl_env.spec import load_spec
from hltl_env.spec.activity import active_children
from hltl_env.viz.spec_text import automaton_table, spec_dot, spec_tree


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "show-spec", help="a spec's tree and every node's automaton (text, DOT or HOA)",
        description="Print a spec: instruction, agents, the tree of nodes with formulas (nodes "
                    "that do not run from the start marked inactive), and each node's minimal "
                    "DFA as one row per state: accepting, distance to acceptance, the children "
                    "active in that state (the ones whose completion counts there; the others "
                    "are inactive: what they do is ignored and a started one is reset), and "
                    "the outgoing edges (guard -> to). Activity depends on --semantics: under "
                    "event every child is always active. --dot prints Graphviz source "
                    "instead: the tree, or with --node the nodes' automata; --hoa prints the "
                    "automata in HOA v1 (Spot's autfilt reads it).",
        epilog="examples:\n  hltl show-spec opp_task1\n"
               "  hltl show-spec opp_task1 --node t1          # t1's states, active children\n"
               "  hltl show-spec opp_task1 --node t1 --semantics event\n"
               "  hltl show-spec opp_task1 --dot | dot -Tsvg > tree.svg\n"
               "  hltl show-spec opp_task1 --node t1 --dot | dot -Tpng > t1.png\n"
               "  hltl show-spec specs/opp_task2.yaml --node t1 --hoa | autfilt --stats=%s",
        formatter_class=HelpFormatter)
    p.add_argument("spec", metavar="SPEC", help="spec name or file")
    p.add_argument("--node", "-n", action="append", metavar="ID",
                   help="only this node's automaton and active children (repeatable)")
    add_semantics(p, "for the active children")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--dot", action="store_true", help="Graphviz source (tree, or --node DFAs)")
    fmt.add_argument("--hoa", action="store_true", help="HOA v1 of the automata")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    nodes = list(spec.node_ids)
    if args.node:
        unknown = [n for n in args.node if n not in spec.nodes]
        if unknown:
            raise SpecError(f"no node {unknown[0]!r} in spec {spec.name} "
                            f"{did_you_mean(unknown[0], spec.node_ids)}", file=spec.source)
        nodes = list(args.node)
    if args.hoa:
        for n in nodes:
            sys.stdout.write(translate(spec.formulas[n]).to_hoa().rstrip("\n") + "\n")
        return 0
    if args.dot:
        if args.node:
            for n in nodes:
                sys.stdout.write(translate(spec.formulas[n]).to_dot().rstrip("\n") + "\n")
        else:
            sys.stdout.write(spec_dot(spec))
        return 0
    agents = ", ".join(f"{a} (start {g.start})" if g.start else a
                       for a, g in spec.agents.items()) or "none"
    output.console.print(f"[bold]{spec.name}[/]  {spec.source or ''}")
    if spec.instruction:
        output.console.print(f"[dim]{spec.instruction}[/]")
    output.console.print(f"map {spec.map or '-'}, agents {agents}, {len(spec.node_ids)} nodes, "
                  f"{spec.depth} levels, {args.semantics} semantics")
    output.console.print(spec_tree(spec, semantics=args.semantics))
    active = active_children(spec, args.semantics)
    for n in nodes:
        output.console.print(automaton_table(spec, n, active[n], args.semantics))
    return 0
