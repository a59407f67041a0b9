"""``hltl view FILE.rrd ...``: open recordings in the Rerun viewer, or say how to view them."""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter
from hltl_env.errors import HLTLError
from hltl_env.viz.rrd import check_recording


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "view", help="open recordings in the Rerun viewer",
        description="Open .rrd recordings in the Rerun viewer (the 'rerun' program that "
                    "rerun-sdk installs). Without a display, says how to view them: the web "
                    "viewer (--web) or another machine.",
        epilog="examples:\n  hltl view out/opp_task1.rrd\n  hltl view out/*.rrd"
               "                 # several recordings side by side\n"
               "  hltl view --web out/opp_task2.rrd     # serve the web viewer on :9090",
        formatter_class=HelpFormatter)
    p.add_argument("files", nargs="+", metavar="FILE.rrd", help="recordings")
    p.add_argument("--web", action="store_true", help="serve the web viewer instead")
    p.add_argument("--print-command", action="store_true",
                   help="print the viewer command instead of running it")
    p.set_defaults(func=run)


def rerun_binary() -> str | None:
    """The ``rerun`` viewer executable that ships with rerun-sdk (next to python, or on PATH)."""
    here = Path(sys.executable).parent / ("rerun.exe" if os.name == "nt" else "rerun")
    if here.exists():
        return str(here)
    return shutil.which("rerun")


def _rerun_version() -> str:
    try:
        return f", {version('rerun-sdk')}"
    except PackageNotFoundError:
        return ""


def _has_display() -> bool:
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def run(args: argparse.Namespace) -> int:
    files = [Path(f) for f in args.files]
    missing = [str(f) for f in files if not f.exists()]
    if missing:
        raise HLTLError(f"no such recording: {', '.join(missing)} "
                        "(write one with 'hltl demo' or 'hltl run SPEC --rrd FILE.rrd')")
    dirs = [str(f) for f in files if f.is_dir()]
    if dirs:
        raise HLTLError(f"{', '.join(dirs)}: a directory, not a recording (give the .rrd "
                        "files, e.g. out/*.rrd)")
    bad = []
    for f in files:  # by content: a file without Rerun's header is not opened
        try:
            check_recording(f)
        except HLTLError as e:
            bad.append(str(e))
    if bad:
        raise HLTLError("; ".join(bad))
    binary = rerun_binary()
    names = " ".join(str(f) for f in files)
    if binary is None:
        output.err_console.print("the Rerun viewer is not installed here. Install it with "
                          "[bold]pip install rerun-sdk[/] (the version that wrote the "
                          f"recording{_rerun_version()}), then run [bold]rerun {names}[/]; or "
                          "drag the files into the web viewer at https://rerun.io/viewer")
        return 1
    cmd = [binary, *map(str, files)]
    if args.web:
        cmd.append("--web-viewer")
    elif not _has_display():
        output.err_console.print(
            "no display here (DISPLAY/WAYLAND_DISPLAY unset), so the native viewer cannot "
            "start. Either\n"
            f"  - serve the web viewer:  [bold]hltl view --web {names}[/]  "
            "(then open the URL it prints; over ssh forward the ports first:\n"
            "    ssh -L 9090:localhost:9090 -L 9876:localhost:9876 HOST), or\n"
            f"  - copy the files to a machine with a display and run  [bold]rerun {names}[/]")
        return 1
    if args.print_command:
        output.console.print(" ".join(cmd))
        return 0
    output.console.print(f"starting the Rerun viewer: {' '.join(cmd)}")
    if args.web:
        return subprocess.call(cmd)
    subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)
    return 0
