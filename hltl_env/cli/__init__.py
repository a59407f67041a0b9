"""The ``hltl`` command line: the one place that wires the layers together.

One module per sub-command (``check_spec``, ``show_spec``, ``demo``, ``run``, ``view``: each
an ``add_command(sub)`` and a ``run(args)``), plus ``plan`` (``hltl_env.planning.command``) and
``translate`` (``hltl_env.nl.command``); ``app`` builds the parser and holds ``main``.
``import hltl_env`` already loads the layers (it registers the envs); only rerun-sdk (about a
second) loads inside the commands that record, so ``hltl --help`` stays quick.

Errors and exit status (``main``): a bad option value is an argparse error (usage line, exit 2);
an ``HLTLError`` (bad spec, map, output file, ...) or an ``OSError`` is one ``error ...`` line
on stderr and exit 1; Ctrl-C exits 130 (``run`` first prints the episodes so far and closes
the recording of the interrupted one); a closed stdout (``hltl show-spec X | head -1``) ends
the command quietly with exit 141, as a Unix tool killed by SIGPIPE. Every file is written
through ``hltl_env.files`` (temporary file + rename, the user's umask), and outputs are checked
before long work starts, so a bad ``-o`` fails at once and nothing half-written is left.
"""

from hltl_env.cli.app import EXIT_BROKEN_PIPE, build_parser, main

__all__ = ["EXIT_BROKEN_PIPE", "build_parser", "main"]
