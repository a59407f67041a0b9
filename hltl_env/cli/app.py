"""The ``hltl`` parser (every command's ``add_command``, plus ``plan`` and ``translate`` from
their layers) and ``main``, which turns errors into exit statuses (see ``hltl_env.cli``)."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Sequence
from typing import Any

from hltl_env import __version__, data, planning
from hltl_env.cli import check_spec, demo, listing, output, run, show_spec, view, warmup
from hltl_env.cli.output import HelpFormatter
from hltl_env.errors import HLTLError, missing_extra
from hltl_env.nl.command import add_translate_command
from hltl_env.planning.command import add_plan_command

COMMANDS = (check_spec, show_spec, demo, run, view, listing, warmup)  # add_command(sub), run(args)


def _add_layer_commands(sub: Any) -> None:
    """``plan`` and ``translate`` live with their layers; the planner is the translator's
    semantic verifier (a spec with no plan is sent back to the LLM)."""

    def verify_plan(spec: Any) -> Any:
        return planning.plan(spec)

    add_plan_command(sub)
    add_translate_command(sub, verify_plan=verify_plan)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hltl",
        description="Hierarchical LTL for multi-robot tasks: check and show specs, plan, run "
                    "policies in the supermarket, record runs for the Rerun viewer, and "
                    "translate instructions into specs.",
        epilog="Shipped specs: " + ", ".join(data.shipped("specs")) +
               "; maps: " + ", ".join(data.shipped("maps")) + ".\n\n"
               "examples:\n"
               "  hltl demo                              # plan, record and plot the OPP tasks\n"
               "  hltl show-spec opp_task1\n"
               "  hltl run opp_task2 --policy planner --rrd out/run.rrd\n"
               "  hltl view out/opp_task1.rrd\n\n"
               "Run 'hltl COMMAND --help' for a command's options and examples.",
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"hltl_env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        command.add_command(sub)
    _add_layer_commands(sub)
    return parser


EXIT_BROKEN_PIPE = 141  # what a shell reports for a tool killed by SIGPIPE (128 + 13)


def _stdout_gone() -> int:
    """stdout was closed under us (``| head``): stop quietly, and keep Python's exit-time
    flush of stdout from failing again (the recipe of the ``signal`` module's docs)."""
    with contextlib.suppress(Exception):  # no real stdout (tests capture it): nothing to do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    return EXIT_BROKEN_PIPE


def main(argv: Sequence[str] | None = None) -> int:
    """The ``hltl`` entry point: returns the exit status (see the module docstring)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        try:
            return int(args.func(args) or 0)
        except BrokenPipeError:
            raise
        except HLTLError as e:
            output.error_line(str(e))
            return 1
        except OSError as e:  # a file the user named, outside the layers' own checks
            where = f"{e.filename}: " if e.filename else ""
            output.error_line(f"{where}{e.strerror or e}")
            return 1
        except ImportError as e:  # an optional library: say which extra brings it
            extra = missing_extra(e)
            if extra is None:
                raise
            output.error_line(str(extra))
            return 1
        except RecursionError:
            output.error_line("the input is nested too deeply to process")
            return 1
        except KeyboardInterrupt:
            output.err_console.print("interrupted")
            return 130
        finally:
            sys.stdout.flush()
    except BrokenPipeError:
        return _stdout_gone()


