"""The ``hltl`` command line, through ``hltl_env.cli.main([...])``."""

from __future__ import annotations

import importlib.util
import re
import sys

import pytest
from rich.console import Console

import hltl_env.cli as cli
from hltl_env.cli import build_parser, main
from hltl_env.spec import load_spec
from tests.viz.hand import HAND_SPECS, write_spec

COMMANDS = ("check-spec", "show-spec", "demo", "run", "view")


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    for c in COMMANDS:
        assert f"    {c}" in out
    assert "examples:" in out and "hltl demo" in out


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
    assert "usage: hltl" in capsys.readouterr().out


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_examples(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    out = capsys.readouterr().out
    assert "examples:" in out
    assert f"hltl {command}" in out.split("examples:")[1]


def test_every_registered_subcommand_has_examples():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        assert "example" in (p.epilog or "") + (p.description or "") + (p.format_help()), name


@pytest.fixture
def wide(monkeypatch):
    """The CLI's console at 200 columns, so table rows are one line each."""
    monkeypatch.setattr(cli, "console", Console(highlight=False, width=200))


def test_show_spec_prints_tree_and_automata(capsys, wide):
    assert main(["show-spec", "opp_task2"]) == 0
    out = capsys.readouterr().out
    for n in load_spec("opp_task2").node_ids:
        assert f"{n}: " in out  # one automaton table per node
    assert "accepting" in out and "guard" in out and "activation semantics" in out


def _state_rows(out: str) -> dict[int, list[str]]:
    """state -> cells of the rows of a show-spec automaton table."""
    rows = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.split("│")]
        if len(cells) > 3 and cells[0].isdigit():
            rows[int(cells[0])] = cells
    return rows


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_show_spec_node_lists_the_active_children_per_state(tmp_path, capsys, wide,
                                                            semantics):
    spec = write_spec(tmp_path / "seq.yaml", "seq", HAND_SPECS["seq"])  # F(t1_1 & F t1_2)
    assert main(["show-spec", str(spec), "--node", "t1", "--semantics", semantics]) == 0
    out = capsys.readouterr().out
    head = next(line for line in out.splitlines() if "accepting" in line)
    assert [c.strip() for c in head.split("┃")] == ["state", "accepting", "distance", "active",
                                                   "inactive", "guard -> to"]
    rows = _state_rows(out)
    assert sorted(rows) == [0, 1, 2]
    if semantics == "activation":  # t1_2 starts only once t1_1 is done
        assert rows[0][3:5] == ["t1_1", "t1_2"] and rows[1][3:5] == ["t1_2", "t1_1"]
        assert re.search(r"t1_2 .*F outdoor_r1\s+\(inactive at start\)", out)
    else:  # every child runs from the start
        assert rows[0][3:5] == ["t1_1, t1_2", "-"] and "inactive at start" not in out
    assert rows[2][1] == "yes" and rows[2][3] == "- (node done)"
    assert rows[0][1] == rows[1][1] == "no"
    from hltl_env.logic import translate

    for _src, dst, guard in translate(HAND_SPECS["seq"]["t1"]).edges:  # every edge, once
        cell = re.compile(rf"│ {re.escape(guard)} -> {dst}\s*$", re.MULTILINE)
        assert len(cell.findall(out)) == 1, guard
    assert f"{semantics} semantics" in out


def test_show_spec_node_of_a_leaf_has_no_children_columns(tmp_path, capsys, wide):
    spec = write_spec(tmp_path / "seq.yaml", "seq", HAND_SPECS["seq"])
    assert main(["show-spec", str(spec), "--node", "t1_2"]) == 0
    out = capsys.readouterr().out
    head = next(line for line in out.splitlines() if "accepting" in line)
    assert [c.strip() for c in head.split("┃")] == ["state", "accepting", "distance",
                                                   "guard -> to"]


def test_check_spec_rejects_two_child_events_at_once_under_activation(tmp_path, capsys):
    nodes = {"t1": "F(t1_1 & t1_2)", "t1_1": "F furniture_r1", "t1_2": "F outdoor_r1"}
    spec = write_spec(tmp_path / "joint.yaml", "joint", nodes)
    assert main(["check-spec", str(spec)]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "joint.yaml" in err and "t1" in err and "same step" in err
    assert main(["check-spec", str(spec), "--semantics", "event"]) == 0


@pytest.mark.parametrize("command", ["show-spec", "check-spec", "demo", "run", "plan"])
def test_semantics_option_is_documented(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "--semantics {activation,event}" in out and "DESIGN.md section 5" in out


def test_semantics_is_passed_on_only_where_it_is_taken():
    from hltl_env.errors import HLTLError

    def new(spec, *, semantics="activation"):
        pass

    def old(spec):
        pass

    assert cli._semantics_kw(new, "event", "x") == {"semantics": "event"}
    assert cli._semantics_kw(old, "activation", "x") == {}
    with pytest.raises(HLTLError, match="semantics"):
        cli._semantics_kw(old, "event", "the planner")


def test_show_spec_dot_is_graphviz(capsys):
    spec = load_spec("opp_task2")
    assert main(["show-spec", "opp_task2", "--dot"]) == 0
    out = capsys.readouterr().out
    first = spec.children[spec.root][0]
    assert out.startswith('digraph "opp_task2" {') and f'"{spec.root}" -> "{first}";' in out
    assert out.rstrip().endswith("}")
    assert main(["show-spec", "opp_task2", "--node", "t1_2", "--dot"]) == 0
    assert "digraph" in capsys.readouterr().out
    assert main(["show-spec", "opp_task2", "--node", "t1_2", "--hoa"]) == 0
    assert "HOA: v1" in capsys.readouterr().out


def test_show_spec_unknown_node_is_an_error(capsys):
    assert main(["show-spec", "opp_task2", "--node", "t1_9"]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "t1_9" in err and "did you mean" in err


def test_check_spec_reports_errors_with_position(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nmap: supermarket\nagents: {r1: {start: dock}}\nroot: t1\n"
                   "nodes:\n  t1: \"F furnture_r1\"\n", encoding="utf-8")
    assert main(["check-spec", str(bad)]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "bad.yaml" in err and "furnture" in err and "furniture" in err
    assert main(["check-spec", "opp_task1"]) == 0


def test_demo_writes_recordings_plot_and_table(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--tasks", "opp_task2", "--budget", "2"]) == 0
    text = capsys.readouterr().out
    assert (out / "opp_task2.rrd").stat().st_size > 1000
    assert (out / "progress.png").read_bytes()[:4] == b"\x89PNG"
    k = len(load_spec("opp_task2").node_ids)
    assert re.search(rf"\b\d+/{k}\b", text)  # nodes done (an "or" may leave some undone)
    for word in ("task", "makespan", "nodes done", "success", "opp_task2", "yes",
                 "activation semantics"):
        assert word in text


def test_run_random_records_one_file_per_episode(tmp_path, capsys):
    rrd = tmp_path / "r.rrd"
    assert main(["run", "opp_task2", "--policy", "random", "--episodes", "2",
                 "--max-steps", "15", "--rrd", str(rrd), "--seed", "3", "-q"]) == 0
    out = capsys.readouterr().out
    assert (tmp_path / "r-ep0.rrd").exists() and (tmp_path / "r-ep1.rrd").exists()
    assert "truncated" in out or "violation" in out or "success" in out


def test_run_planner_succeeds(capsys):
    assert main(["run", "opp_task2", "--map", "supermarket_regions", "--policy", "planner",
                 "--budget", "3", "-q"]) == 0
    out = capsys.readouterr().out
    assert "success 1/1" in out


def test_run_unknown_policy_is_an_error(capsys):
    assert main(["run", "opp_task2", "--policy", "nope.zip", "-q"]) == 1
    assert "nope.zip" in capsys.readouterr().err


def test_run_checkpoint_without_sb3_says_how_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if missing
    ckpt = tmp_path / "model.zip"
    ckpt.write_bytes(b"PK\x05\x06" + b"\0" * 18)
    assert main(["run", "opp_task2", "--policy", str(ckpt), "-q"]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "stable-baselines3" in err and "pip install" in err and "torch==" in err


def test_view_missing_file_is_an_error(tmp_path, capsys):
    assert main(["view", str(tmp_path / "none.rrd")]) == 1
    assert "no such recording" in capsys.readouterr().err


def test_view_without_display_says_how(tmp_path, capsys, monkeypatch):
    f = tmp_path / "x.rrd"
    f.write_bytes(b"")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["view", str(f)]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "--web" in err and "rerun" in err


def test_view_starts_the_rerun_binary(tmp_path, capsys, monkeypatch):
    f = tmp_path / "x.rrd"
    f.write_bytes(b"")
    monkeypatch.setenv("DISPLAY", ":0")
    assert main(["view", str(f), "--print-command"]) == 0
    out = capsys.readouterr().out
    assert "rerun" in out and str(f) in out


@pytest.mark.skipif(importlib.util.find_spec("sb3_contrib") is None,
                    reason="needs sb3-contrib (the 'rl' extra)")
def test_run_loads_a_maskable_ppo_checkpoint(tmp_path, capsys):
    import gymnasium as gym
    from sb3_contrib import MaskablePPO

    import hltl_env.envs as envs

    envs.register_envs()
    env = gym.make(envs.ENV_ID, spec="opp_task2", map="supermarket_regions", max_steps=10)
    model = MaskablePPO("MultiInputPolicy", env, n_steps=16, batch_size=16, n_epochs=1,
                        device="cpu", seed=0)
    model.learn(16)
    model.save(tmp_path / "m.zip")
    assert main(["run", "opp_task2", "--map", "supermarket_regions", "--max-steps", "10",
                 "--policy", str(tmp_path / "m.zip"), "-q"]) == 0
    assert "opp_task2" in capsys.readouterr().out
    assert main(["run", "opp_task1", "--policy", str(tmp_path / "m.zip"), "-q"]) == 1
    assert "other spaces" in " ".join(capsys.readouterr().err.split())


def test_plan_passes_the_semantics_to_the_planner(tmp_path, capsys, monkeypatch):
    from hltl_env.errors import PlanError

    seen = {}

    def fake_plan(spec, world=None, planner="fast", *, seed=None, budget=30.0,
                  semantics="activation"):
        seen["semantics"] = semantics
        raise PlanError("stop here")

    import hltl_env.planning.command as command

    monkeypatch.setattr(cli, "_plan_function", lambda: fake_plan)
    monkeypatch.setattr(command, "plan", fake_plan)  # in case planning's own command runs
    spec = write_spec(tmp_path / "seq.yaml", "seq", HAND_SPECS["seq"])
    for semantics in ("event", "activation"):
        assert main(["plan", str(spec), "--semantics", semantics]) == 1
        out = capsys.readouterr()
        assert seen["semantics"] == semantics and "stop here" in out.out + out.err


def test_plan_of_a_hand_spec_under_activation(tmp_path, capsys):
    spec = write_spec(tmp_path / "seq.yaml", "seq", HAND_SPECS["seq"])
    assert main(["plan", str(spec), "--map", "supermarket_regions"]) == 0
    assert "t1_2" in capsys.readouterr().out
