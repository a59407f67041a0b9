"""``hltl check-spec [SPEC ...]``: validate spec files and print each one's tree."""

from __future__ import annotations

import argparse
import warnings
from typing import Any

from hltl_env import data
from hltl_env.argtypes import add_semantics
from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter
from hltl_env.errors import HLTLError, SpecWarning
from hltl_env.spec import CompiledSpec, load_spec
from hltl_env.viz.spec_text import spec_tree


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "check-spec", help="validate specs and print their trees with automaton sizes",
        description="Validate hierarchical LTL spec files and print each tree: node, level, "
                    "formula, DFA states and edges; under activation semantics the nodes that "
                    "do not run from the start are marked inactive, and a parent that needs two "
                    "children done at the same step is an error. Exit status 1 if any spec is "
                    "invalid.",
        epilog="examples:\n  hltl check-spec opp_task1\n  hltl check-spec specs/*.yaml\n"
               "  hltl check-spec            # every shipped spec\n"
               "  hltl check-spec mine.yaml --semantics event",
        formatter_class=HelpFormatter)
    p.add_argument("specs", nargs="*", metavar="SPEC", help="spec name or file (default: all)")
    add_semantics(p, "to check under")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    names = args.specs or data.shipped("specs")
    failures = 0
    for name in names:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", SpecWarning)
            try:
                spec = load_spec(name)
                if not spec.roles:  # what only the compiled spec checks (activation: rule 4)
                    CompiledSpec(spec, None, args.semantics)
            except HLTLError as e:
                output.error_line(str(e))  # whole lines, also on a pipe
                failures += 1
                continue
        where = spec.source or name
        agents = ", ".join(f"{a} (start {g.start})" if g.start else a
                           for a, g in spec.agents.items()) or "none"
        output.console.print(f"[green]ok[/] {where}: {spec.name}, {len(spec.node_ids)} nodes, "
                      f"{spec.depth} levels, map {spec.map or '-'}, agents {agents}")
        for w in caught:
            output.err_console.print(f"[yellow]warning[/] {w.message}")
        output.console.print(spec_tree(spec, semantics=args.semantics))
    return 1 if failures else 0
