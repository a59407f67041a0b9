"""The ``hltl`` command line, through ``hltl_env.cli.main([...])``."""

from __future__ import annotations

import importlib.util
import sys

import pytest

from hltl_env.cli import build_parser, main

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


def test_show_spec_prints_tree_and_automata(capsys):
    assert main(["show-spec", "opp_task2"]) == 0
    out = capsys.readouterr().out
    assert "t1_1_1_1" in out and "F furniture_r1" in out
    assert "accepting" in out and "guard" in out


def test_show_spec_dot_is_graphviz(capsys):
    assert main(["show-spec", "opp_task2", "--dot"]) == 0
    out = capsys.readouterr().out
    assert out.startswith('digraph "opp_task2" {') and '"t1" -> "t1_1";' in out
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
    for word in ("task", "makespan", "nodes done", "success", "opp_task2", "13/13", "yes"):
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
