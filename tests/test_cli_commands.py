"""``hltl list``, ``hltl warmup``'s kernel list, ``hltl run --action-mode``, and error lines a
pipe gets whole."""

from __future__ import annotations

import subprocess
import sys

from rich.console import Console

from hltl_env.cli import main, output
from hltl_env.cli.warmup import kernels
from hltl_env.envs import ENV_IDS


def test_list_shows_specs_maps_and_every_env_id(monkeypatch):
    console = Console(highlight=False, width=300, record=True)
    monkeypatch.setattr(output, "console", console)
    assert main(["list"]) == 0
    text = console.export_text()
    for name in ("opp_task1", "dishwasher", "supermarket_regions", *ENV_IDS):
        assert name in text
    assert "pretrained models" in text


def test_warmup_finds_every_kernel_of_the_package():
    found = kernels()
    assert len(found) >= 15
    for name in ("planning.st_search._search", "world.occupancy.resolve_moves",
                 "envs.kernel.option_rows", "envs.pool.pool_advance", "spec.kernel.advance_rows"):
        assert f"hltl_env.{name}" in found


def test_run_takes_the_action_mode(monkeypatch):
    console = Console(highlight=False, width=300, record=True)
    monkeypatch.setattr(output, "console", console)
    assert main(["run", "opp_task2", "--map", "supermarket_regions", "--policy", "random",
                 "--action-mode", "option", "--max-steps", "30", "-q"]) == 0


def test_an_error_on_a_pipe_is_not_wrapped(tmp_path):
    bad = tmp_path / "bad.yaml"
    long = "_".join(["very_long_region_name"] * 6)
    bad.write_text(f"name: b\nmap: supermarket\nagents: [r1]\nroot: t\nnodes:\n"
                   f"  t: \"F {long}_r1 & F also_{long}_r1\"\n")
    for cmd in (["check-spec", str(bad)], ["plan", str(bad)]):
        r = subprocess.run([sys.executable, "-m", "hltl_env.cli", *cmd], capture_output=True,
                           text=True, timeout=600)
        assert r.returncode == 1
        lines = [ln for ln in (r.stdout + r.stderr).splitlines() if "unknown proposition" in ln]
        assert len(lines) == 2 and all(long in ln for ln in lines), r.stdout + r.stderr
