"""``hltl plan``: table output and --json."""

from __future__ import annotations

import argparse
import json

from rich.console import Console

from hltl_env.planning.command import add_plan_command


def run(argv):
    ap = argparse.ArgumentParser()
    add_plan_command(ap.add_subparsers())
    args = ap.parse_args(argv)
    console = Console(record=True, width=200)
    return args.func(args, console), console.export_text()


def test_plan_command_prints_timeline_and_completion_steps(tmp_path):
    out = tmp_path / "p.json"
    rc, text = run(["plan", "opp_task2", "--map", "supermarket", "--seed", "1",
                    "--json", str(out)])
    assert rc == 0
    assert "furniture" in text and "node completion" in text
    data = json.loads(out.read_text())
    assert data["makespan"] == data["done_step"]["t1"]
    assert data["planner"] == "fast"


def test_plan_command_reports_no_plan_with_node(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nmap: supermarket_regions\nagents: {r1: {start: dock}}\n"
                   "root: t\nnodes:\n  t: \"F t1\"\n  t1: \"F(furniture_r1 & outdoor_r1)\"\n")
    rc, text = run(["plan", str(bad), "--planner", "exact"])
    assert rc == 1
    assert "node t1" in text


def test_plan_command_plans_under_the_semantics_given(tmp_path):
    spec = tmp_path / "ev.yaml"
    spec.write_text("name: ev\nmap: supermarket_regions\nagents: {r1: {start: dock}}\n"
                    "root: t\nnodes:\n  t: \"F(t1 & F t2)\"\n  t1: \"F grocery_r1\"\n"
                    "  t2: \"F(!dock_r1 & F dock_r1)\"\n")
    out = tmp_path / "p.json"
    ap = argparse.ArgumentParser()
    add_plan_command(ap.add_subparsers())
    args = ap.parse_args(["plan", str(spec), "--json", str(out), "--semantics", "event"])
    console = Console(record=True, width=200)
    assert args.func(args, console) == 0
    assert "event" in console.export_text()
    assert json.loads(out.read_text())["semantics"] == "event"
