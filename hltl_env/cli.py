"""The ``hltl`` command line: the one place that wires the layers together."""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence

from rich.console import Console
from rich.tree import Tree

from hltl_env import __version__, data
from hltl_env.errors import HLTLError, SpecWarning

console = Console(highlight=False)
err_console = Console(stderr=True, highlight=False)


def _spec_tree(spec) -> Tree:
    from hltl_env.logic import translate

    def label(n: str) -> str:
        dfa = translate(spec.formulas[n])
        return (f"[bold]{n}[/] [dim](level {spec.level[n]}, {dfa.num_states} states, "
                f"{len(dfa.edges)} edges)[/]  {spec.formulas[n]}")

    tree = Tree(label(spec.root))

    def grow(node: Tree, n: str) -> None:
        for c in spec.children[n]:
            grow(node.add(label(c)), c)

    grow(tree, spec.root)
    return tree


def cmd_check_spec(args: argparse.Namespace) -> int:
    from hltl_env.spec import load_spec

    names = args.specs or data.shipped("specs")
    failures = 0
    for name in names:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", SpecWarning)
            try:
                spec = load_spec(name)
            except HLTLError as e:
                err_console.print(f"[red]error[/] {e}")
                failures += 1
                continue
        where = spec.source or name
        agents = ", ".join(f"{a} (start {g.start})" if g.start else a
                           for a, g in spec.agents.items()) or "none"
        console.print(f"[green]ok[/] {where}: {spec.name}, {len(spec.node_ids)} nodes, "
                      f"{spec.depth} levels, map {spec.map or '-'}, agents {agents}")
        for w in caught:
            err_console.print(f"[yellow]warning[/] {w.message}")
        console.print(_spec_tree(spec))
    return 1 if failures else 0


def cmd_demo(args: argparse.Namespace) -> int:
    """Offline demo: validate and print every shipped spec."""
    return cmd_check_spec(argparse.Namespace(specs=[]))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hltl",
        description="Hierarchical LTL for multi-robot tasks: check specs, plan, run, record, "
                    "and translate instructions.",
        epilog="Shipped specs: " + ", ".join(data.shipped("specs")) +
               ".  Run 'hltl COMMAND --help' for a command's options and examples.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"hltl_env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "check-spec", help="validate specs and print their trees with automaton sizes",
        description="Validate hierarchical LTL spec files and print each tree: node, level, "
                    "formula, DFA states and edges.",
        epilog="examples:\n  hltl check-spec opp_task1\n  hltl check-spec specs/*.yaml\n"
               "  hltl check-spec            # every shipped spec",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("specs", nargs="*", metavar="SPEC", help="spec name or file (default: all)")
    p.set_defaults(func=cmd_check_spec)

    p = sub.add_parser("demo", help="the offline demo on the shipped specs and map",
                       description="Run the offline demo on the shipped specs.")
    p.set_defaults(func=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except HLTLError as e:
        err_console.print(f"[red]error[/] {e}")
        return 1
    except KeyboardInterrupt:
        err_console.print("interrupted")
        return 130


if __name__ == "__main__":
    sys.exit(main())
