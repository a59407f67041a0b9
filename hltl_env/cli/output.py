"""What the command line prints through: the two rich consoles, the one-line error, and the
help layout every sub-command shares.

Commands print through ``output.console`` / ``output.err_console`` (looked up at call time, so a
test can swap them)."""

from __future__ import annotations

import argparse
import textwrap

from rich.console import Console
from rich.markup import escape


class PipeConsole(Console):
    """rich's Console, except that a closed stdout ends the command through ``main`` (quiet,
    exit 141) like the plain writes do, instead of rich's own ``SystemExit(1)``."""

    def on_broken_pipe(self) -> None:
        raise BrokenPipeError(32, "Broken pipe")


console = PipeConsole(highlight=False)
err_console = PipeConsole(stderr=True, highlight=False)


def error_line(message: str) -> None:
    """``error MESSAGE`` on stderr, the message printed literally (no rich markup)."""
    err_console.print(f"[red]error[/] {escape(message)}", soft_wrap=True)


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Wraps prose paragraphs but keeps the examples' line breaks."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for para in text.split("\n\n"):
            lines = para.splitlines()
            if len(lines) > 1 or para.startswith((" ", "examples:")):
                out.append("\n".join(indent + line for line in lines))
            else:
                out.append(textwrap.fill(para, width, initial_indent=indent,
                                         subsequent_indent=indent))
        return "\n\n".join(out)

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30)
        # argparse measures sub-command names one indent short, which wraps "check-spec"
        # onto its own line; start the help column past the longest command name
        self._action_max_length = 18
