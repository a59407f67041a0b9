"""The ``hltl`` command line, through ``hltl_env.cli.main([...])``."""

from __future__ import annotations

import importlib.util
import io
import json
import os
import re
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from rich.console import Console

import hltl_env.cli as cli
from hltl_env.cli import build_parser, main, output
from hltl_env.rl.policies import RandomPolicy
from hltl_env.spec import load_spec
from hltl_env.viz.spec_text import MAX_TREE_LEVELS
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
    monkeypatch.setattr(output, "console", Console(highlight=False, width=200))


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
    assert "--semantics {activation,event}" in out and "docs/semantics.md" in out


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


def test_demo_writes_recordings_plot_and_table(tmp_path, capsys, wide):
    from tests.viz.conftest import Recording

    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--tasks", "opp_task2", "--budget", "2"]) == 0
    text = capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["opp_task2.rrd", "progress.png",
                                                      "store.png"]
    assert (out / "progress.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "store.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    k = len(load_spec("opp_task2").node_ids)
    row = next(line for line in text.splitlines() if line.startswith("│ opp_task2"))
    cells = [c.strip() for c in row.split("│")[1:-1]]
    task, robots, makespan, travel, done, success = cells  # no seconds: the same everywhere
    assert robots == "1" and success == "yes" and re.fullmatch(rf"\d+/{k}", done)
    assert makespan == "112" and travel == "112"  # the README's table, on any machine
    assert "planning took" in text
    rec = Recording(out / "opp_task2.rrd")  # the recording holds the plan the table reports
    assert max(rec.series("/world/robots", "Points2D:positions")) == int(makespan)
    assert [t for _, t in rec.texts() if t.startswith("success")] == \
        [f"success: root t1 done at step {makespan}"]
    assert "activation semantics" in text


def _episode_rows(out: str) -> list[list[str]]:
    """The cells of the rows of ``hltl run``'s episode table."""
    rows = []
    for line in out.splitlines():
        cells = [c.strip() for c in line.split("│")[1:-1]]
        if len(cells) == 5 and cells[0].isdigit():
            rows.append(cells)
    return rows


def test_run_random_records_one_file_per_episode(tmp_path, capsys, wide):
    from tests.viz.conftest import Recording

    rrd = tmp_path / "r.rrd"
    assert main(["run", "opp_task2", "--policy", "random", "--episodes", "2",
                 "--max-steps", "15", "--rrd", str(rrd), "--seed", "3", "-q"]) == 0
    out = capsys.readouterr().out
    files = [tmp_path / "r-ep0.rrd", tmp_path / "r-ep1.rrd"]
    assert sorted(tmp_path.iterdir()) == files
    rows = _episode_rows(out)
    assert [r[0] for r in rows] == ["0", "1"]
    k = len(load_spec("opp_task2").node_ids)
    for (ep, steps, ret, done, outcome), f in zip(rows, files, strict=True):
        assert outcome in ("success", "violation", "truncated")
        assert outcome != "truncated" or steps == "15"  # the step limit was applied
        assert 1 <= int(steps) <= 15 and re.fullmatch(rf"\d+/{k}", done)
        rec = Recording(f)  # the file is the episode the table reports
        assert rec.recordings[0].recording_id == f"opp_task2-ep{ep}"
        assert sorted(rec.series("/world/robots", "Points2D:positions")) == \
            list(range(int(steps) + 1))
        ret_logged = rec.series("/reward/return", "Scalars:scalars")
        assert f"{ret_logged[int(steps)][0]:+.3f}" == ret
    wins = sum(r[4] == "success" for r in rows)
    assert f"success {wins}/2" in out and f"recordings: {files[0]}, {files[1]}" in out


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
    f.write_bytes(b"RRF2" + bytes(12))  # a Rerun header: what view checks
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["view", str(f)]) == 1
    err = " ".join(capsys.readouterr().err.split())
    assert "--web" in err and "rerun" in err


def test_view_starts_the_rerun_binary(tmp_path, capsys, monkeypatch):
    f = tmp_path / "x.rrd"
    f.write_bytes(b"RRF2" + bytes(12))  # a Rerun header: what view checks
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


def test_plan_plans_and_verifies_under_the_semantics_given(tmp_path, capsys):
    # F(t1 & F t2) with t2 a visit of the start region: done at reset under event (so the
    # parent fails), started after t1 under activation
    spec = write_spec(tmp_path / "seq.yaml", "seq", {"t1": "F(t1_1 & F t1_2)",
                                                    "t1_1": "F grocery_r1", "t1_2": "F dock_r1"})
    out = tmp_path / "p.json"
    assert main(["plan", str(spec), "--map", "supermarket_regions", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["semantics"] == "activation"
    assert main(["plan", str(spec), "--map", "supermarket_regions", "--semantics",
                 "event"]) == 1
    out = capsys.readouterr()
    assert "error no plan" in out.err and "no plan" not in out.out


def test_plan_of_a_hand_spec_under_activation(tmp_path, capsys):
    spec = write_spec(tmp_path / "seq.yaml", "seq", HAND_SPECS["seq"])
    assert main(["plan", str(spec), "--map", "supermarket_regions"]) == 0
    assert "t1_2" in capsys.readouterr().out


# -- hardening: outputs, interrupts, pipes, option values (issue 16) ----------------------------

FAST_RUN = ["run", "opp_task2", "--map", "supermarket_regions", "--policy", "random",
            "--max-steps", "3", "-q"]
WRITERS = {  # command -> argv writing to OUT
    "run": [*FAST_RUN, "--rrd", "OUT"],
    "plan": ["plan", "opp_task2", "--map", "supermarket_regions", "--json", "OUT"],
    "translate": ["translate", "--replay", "opp_task2", "-o", "OUT"],
    "demo": ["demo", "--tasks", "opp_task2", "--map", "supermarket_regions", "--budget", "2",
             "-o", "OUT"],
}


def _argv(command: str, out: object) -> list[str]:
    return [str(out) if a == "OUT" else a for a in WRITERS[command]]


def _one_error_line(err: str) -> str:
    """stderr holds no traceback and exactly one error line; returns it."""
    assert "Traceback" not in err and "Error:" not in err.replace("error:", ""), err
    lines = [line for line in err.splitlines() if "error" in line.lower()]
    assert len(lines) == 1, err
    return lines[0]


def _files(d) -> list[str]:
    return sorted(str(p.relative_to(d)) for p in d.rglob("*"))


def _bad_output(kind: str, tmp_path, command: str):
    (tmp_path / "file").write_text("keep")
    if kind == "proc":
        return "/proc/hltl-x/out" if command == "demo" else "/proc/hltl-x.yaml"
    if kind == "directory":
        return tmp_path / "file" if command == "demo" else tmp_path  # demo's -o is a dir
    if kind == "under a file":
        return tmp_path / "file" / "x.out"
    return kind  # a device


# (a read-only directory is not among them: CI runs as root, which writes into one)
BAD_OUTPUTS = ["proc", "directory", "under a file", "/dev/full"]


@pytest.mark.parametrize("kind", BAD_OUTPUTS)
@pytest.mark.parametrize("command", list(WRITERS))
def test_an_unwritable_output_is_one_error_line_and_exit_1(tmp_path, capsys, command, kind):
    if kind in ("proc", "/dev/full") and not Path(kind if kind != "proc" else "/proc/self"
                                                  ).exists():
        pytest.skip(f"needs {kind}")
    out = _bad_output(kind, tmp_path, command)
    before = _files(tmp_path)
    assert main(_argv(command, out)) == 1
    line = _one_error_line(capsys.readouterr().err)
    assert "cannot" in line and str(out) in line
    assert _files(tmp_path) == before and (tmp_path / "file").read_text() == "keep"


def test_outputs_are_checked_before_the_work(tmp_path, capsys, monkeypatch):
    """A bad output fails at once: nothing is planned or run first."""
    def no_work(*a, **k):
        raise AssertionError("planned before checking the output")

    import hltl_env.planning as planning
    import hltl_env.planning.command as command

    monkeypatch.setattr(planning, "plan", no_work)
    monkeypatch.setattr(command, "plan", no_work)
    (tmp_path / "file").write_text("")
    bad = tmp_path / "file" / "x.out"
    for argv in (_argv("plan", bad), _argv("demo", bad),
                 ["run", "opp_task2", "--policy", "planner", "--rrd", str(bad), "-q"]):
        assert main(argv) == 1
        assert "cannot" in _one_error_line(capsys.readouterr().err)


@pytest.mark.parametrize("command", list(WRITERS))
def test_a_full_disk_leaves_no_file_and_no_temporary(tmp_path, capsys, monkeypatch, command):
    """The disk fills up as the file is finished (fsync reports it): one error line, and
    neither the output nor a temporary file is left behind -- whatever Rerun's file sink,
    matplotlib or yaml would have done."""
    import errno

    import hltl_env.files as files

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, "fsync", full)
    out = tmp_path / "out" / ("demo" if command == "demo" else "result.out")
    assert main(_argv(command, out)) == 1
    line = _one_error_line(capsys.readouterr().err)
    assert "No space left on device" in line and str(out) in line
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


@pytest.mark.parametrize("command", list(WRITERS))
def test_files_are_written_with_the_users_umask(tmp_path, capsys, command):
    old = os.umask(0o022)
    try:
        assert main(_argv(command, tmp_path / "sub" / ("demo" if command == "demo"
                                                       else "result.out"))) == 0
    finally:
        os.umask(old)
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert written and {oct(p.stat().st_mode & 0o777) for p in written} == {oct(0o644)}


def test_ctrl_c_during_run_prints_a_summary_and_closes_the_recording(tmp_path, capsys, wide,
                                                                     monkeypatch):
    from rerun.chunk import RrdReader

    from tests.viz.conftest import Recording

    calls = {"n": 0}
    real = RandomPolicy.__call__

    def interrupted_at_step_7_of_episode_1(self, obs):
        calls["n"] += 1
        if calls["n"] == 10 + 7:  # episode 0 runs its 10 steps, then Ctrl-C
            raise KeyboardInterrupt
        return real(self, obs)

    monkeypatch.setattr(RandomPolicy, "__call__", interrupted_at_step_7_of_episode_1)
    rrd = tmp_path / "r.rrd"
    assert main(["run", "opp_task2", "--map", "supermarket_regions", "--policy", "random",
                 "--episodes", "3", "--max-steps", "10", "--rrd", str(rrd), "-q"]) == 130
    cap = capsys.readouterr()
    rows = _episode_rows(cap.out)
    assert [(r[0], r[1], r[4]) for r in rows][1] == ("1", "6", "interrupted")
    assert rows[0][:2] == ["0", "10"] and len(rows) == 2
    err = " ".join(cap.err.split())
    ep1 = tmp_path / "r-ep1.rrd"
    assert "interrupted (Ctrl-C) in episode 1 at step 6, after 1 of 3 episode(s)" in err
    assert f"closed at step 6: {ep1}" in err and "Traceback" not in err
    assert sorted(tmp_path.iterdir()) == [tmp_path / "r-ep0.rrd", ep1]  # no episode 2
    RrdReader(str(ep1)).store()  # a complete file: the footer is there (a cut one has none)
    rec = Recording(ep1)
    assert sorted(rec.series("/world/robots", "Points2D:positions")) == list(range(7))
    assert rec.texts()[-1] == (6, "interrupted (Ctrl-C) at step 6")


def test_ctrl_c_while_planning_exits_130_without_a_traceback(capsys, monkeypatch):
    def plan_forever(*a, **k):
        raise KeyboardInterrupt

    import hltl_env.planning as planning

    monkeypatch.setattr(planning, "plan", plan_forever)
    assert main(["run", "opp_task2", "--map", "supermarket_regions", "-q"]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "Traceback" not in err


class _ClosedPipe:
    """A stdout whose reader has gone (``| head -1`` after its line)."""

    encoding = "utf-8"

    def write(self, s):
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self):
        raise BrokenPipeError(32, "Broken pipe")

    def isatty(self):
        return False

    def fileno(self):
        raise OSError("no file descriptor")


@pytest.mark.parametrize("argv", [["show-spec", "opp_task1", "--hoa"],
                                  ["show-spec", "opp_task1", "--dot"],
                                  ["show-spec", "opp_task1"], ["check-spec", "opp_task1"]])
def test_a_closed_stdout_ends_quietly_with_141(argv, capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdout", _ClosedPipe())
    monkeypatch.setattr(output, "console", output.PipeConsole(highlight=False))  # on the closed pipe
    assert main(argv) == cli.EXIT_BROKEN_PIPE
    assert capsys.readouterr().err == ""


def test_show_spec_hoa_into_head_has_no_broken_pipe_error(tmp_path):
    import subprocess

    big = write_spec(tmp_path / "big.yaml", "big", {  # more HOA than a pipe buffer holds
        "t1": " & ".join(f"F t1_{i}" for i in range(1, 9)),
        **{f"t1_{i}": "F(furniture_r1 & F(outdoor_r1 & F(pet_r1 & F(dock_r1))))"
           for i in range(1, 9)}})
    cmd = f"{sys.executable} -m hltl_env.cli show-spec {big} --hoa | head -1"
    for _ in range(3):
        r = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True,
                           text=True, timeout=300)
        assert r.stdout == "HOA: v1\n" and r.stderr == ""
        assert r.returncode in (0, cli.EXIT_BROKEN_PIPE)


BAD_OPTIONS = [
    (["run", "opp_task2", "--seed", "-1"], "--seed", "out of range"),
    (["run", "opp_task2", "--seed", "x"], "--seed", "not an integer"),
    (["run", "opp_task2", "--max-steps", "0"], "--max-steps", "out of range"),
    (["run", "opp_task2", "--max-steps", "-5"], "--max-steps", "out of range"),
    (["run", "opp_task2", "--max-steps", str(10**7)], "--max-steps", "out of range"),
    (["run", "opp_task2", "--episodes", "0"], "--episodes", "out of range"),
    (["run", "opp_task2", "--episodes", "1e3"], "--episodes", "not an integer"),
    (["run", "opp_task2", "--budget", "0"], "--budget", "out of range"),
    (["run", "opp_task2", "--budget", "nan"], "--budget", "out of range"),
    (["run", "opp_task2", "--budget", "inf"], "--budget", "out of range"),
    (["run", "opp_task2", "--budget", "-1"], "--budget", "out of range"),
    (["demo", "--budget", "nan"], "--budget", "out of range"),
    (["demo", "--seed", "-3"], "--seed", "out of range"),
    (["plan", "opp_task2", "--seed", "-1"], "--seed", "out of range"),
    (["plan", "opp_task2", "--budget", "nan"], "--budget", "out of range"),
    (["translate", "x", "--timeout", "0"], "--timeout", "out of range"),
    (["translate", "x", "--attempts", "0"], "--attempts", "out of range"),
    (["translate", "x", "--rounds", "0"], "--rounds", "out of range"),
    (["translate", "x", "--max-retries", "-1"], "--max-retries", "out of range"),
]


@pytest.mark.parametrize(("argv", "option", "why"), BAD_OPTIONS,
                         ids=[" ".join(a[0][:1] + a[0][-2:]) for a in BAD_OPTIONS])
def test_bad_numbers_are_argparse_errors(argv, option, why, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: hltl") and "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert f"error: argument {option}" in last and why in last


def test_rrd_name_patterns_are_checked(tmp_path, capsys):
    for bad in ("{x}.rrd", "{episode:q}.rrd", "a{.rrd", "{spec}.rrd"):
        argv = [*FAST_RUN, "--episodes", "2", "--rrd", str(tmp_path / bad)]
        code = main(argv)
        if bad == "{spec}.rrd":  # no {episode}: -ep{episode} is added, one file per episode
            assert code == 0
            assert sorted(p.name for p in tmp_path.iterdir()) == ["opp_task2-ep0.rrd",
                                                                  "opp_task2-ep1.rrd"]
        else:
            assert code == 1
            assert "--rrd" in _one_error_line(capsys.readouterr().err)
    capsys.readouterr()


def test_translate_input_limits(tmp_path, capsys):
    from hltl_env.nl.command import MAX_INPUT_BYTES

    huge = tmp_path / "huge.txt"
    huge.write_bytes(b"a" * (MAX_INPUT_BYTES + 1))
    bomb = tmp_path / "props.yaml"
    bomb.write_text('a: &a ["x", "x"]\nb: &b [*a, *a]\nc: [*b, *b]\n')
    dup = tmp_path / "dup.yaml"
    dup.write_text("a: one\na: two\n")
    for argv, why in ((["-f", str(huge)], "larger than"),
                      (["--outline", str(tmp_path / "none.txt")], "cannot read"),
                      (["go", "--propositions", str(bomb)], "aliases"),
                      (["go", "--propositions", str(dup)], "duplicate key 'a'"),
                      (["go", "--agents", "0", "--map", "supermarket"], "1 to"),
                      (["go", "--agents", "9" * 30, "--map", "supermarket"], "1 to"),
                      (["go", "--agents", "r1,r1", "--map", "supermarket"], "named twice")):
        assert main(["translate", *argv, "-o", str(tmp_path / "out.yaml")]) == 1
        line = _one_error_line(capsys.readouterr().err)
        assert why in line, line
    assert not (tmp_path / "out.yaml").exists()


def test_view_a_directory_is_an_error(tmp_path, capsys):
    assert main(["view", str(tmp_path)]) == 1
    assert "a directory" in _one_error_line(capsys.readouterr().err)


def test_view_refuses_a_file_that_is_not_a_recording(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("DISPLAY", ":0")
    notes = tmp_path / "README.md"
    notes.write_text("# hltl_env\n")
    good = tmp_path / "x.rrd"
    good.write_bytes(b"RRF2" + bytes(12))
    assert main(["view", str(good), str(notes), "--print-command"]) == 1
    err = _one_error_line(capsys.readouterr().err)
    assert "README.md: not a Rerun recording" in err and "x.rrd" not in err


def test_demo_records_a_spec_given_by_path_under_out(tmp_path, capsys):
    import shutil

    from hltl_env.cli.demo import recording_names
    from hltl_env.data import data_dir

    mine = tmp_path / "mine"
    mine.mkdir()
    shutil.copy(data_dir("specs") / "opp_task2.yaml", mine / "opp_task2.yaml")
    out = tmp_path / "out"
    assert main(["demo", "--out", str(out), "--tasks", str(mine / "opp_task2.yaml"),
                 "--budget", "2"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["opp_task2.rrd", "progress.png",
                                                      "store.png"]
    assert sorted(p.name for p in mine.iterdir()) == ["opp_task2.yaml"]  # nothing beside it
    assert recording_names(["opp_task1", "a/b.yml", "c/d"]) == \
        {"opp_task1": "opp_task1.rrd", "a/b.yml": "b.rrd", "c/d": "d.rrd"}
    assert main(["demo", "--out", str(out), "--tasks", "a/x.yaml", "b/x.yaml"]) == 1
    assert "would both be recorded as x.rrd" in _one_error_line(capsys.readouterr().err)


# -- fuzz: generated command lines -----------------------------------------------------------

def _fuzz_argv():
    from hypothesis import strategies as st

    # about half the values are valid, so that commands also run to the end and write
    number = st.one_of(st.integers(1, 6).map(str), st.integers(-3, 6).map(str), st.sampled_from(
        ["0", "-0", "1.5", "nan", "inf", "-inf", "1e309", "x", "", " 2", "9" * 40]))
    out = st.sampled_from(["OK/a.rrd", "OK/sub/{episode}.rrd", "OK/b", "OK", "/proc/hltl-f",
                           "/dev/full", "FILE/x.rrd", "OK/{bad}.rrd", ""])
    spec = st.sampled_from(["opp_task2"] * 5 + ["nope", "FILE", "", "a" * 300])
    run = st.tuples(st.just("run"), spec, st.lists(st.one_of(
        st.tuples(st.just("--seed"), number), st.tuples(st.just("--max-steps"), number),
        st.tuples(st.just("--episodes"), st.sampled_from(["1", "2", "0", "-1", "x"])),
        st.tuples(st.just("--budget"), number), st.tuples(st.just("--rrd"), out),
        st.tuples(st.just("--reward"), st.sampled_from(["sparse", "bogus"]))), max_size=4))
    show = st.tuples(st.just("show-spec"), spec, st.lists(st.one_of(
        st.tuples(st.just("--node"), st.sampled_from(["t1", "t9", "", "t1_1"])),
        st.tuples(st.just("--semantics"), st.sampled_from(["event", "x"])),
        st.just(("--hoa",)), st.just(("--dot",))), max_size=3))
    plan = st.tuples(st.just("plan"), spec, st.lists(st.one_of(
        st.tuples(st.just("--seed"), number), st.tuples(st.just("--budget"), number),
        st.tuples(st.just("--json"), out)), max_size=3))

    def flat(t):
        cmd, sp, opts = t
        argv = [cmd, sp] + [x for o in opts for x in o]
        if cmd in ("run", "plan"):
            argv += ["--map", "supermarket_regions"]
        if cmd == "run":
            argv += ["--policy", "random", "-q"] + ([] if "--max-steps" in argv else
                                                     ["--max-steps", "3"])
            for i in range(1, len(argv)):  # keep every case short: at most 6 steps
                if argv[i - 1] == "--max-steps" and argv[i].strip().isdigit():
                    argv[i] = str(min(int(argv[i]), 6))
        return argv

    return st.one_of(run, show, plan).map(flat)


def test_fuzz_command_lines_end_in_an_exit_code_without_traceback_or_partial_files():
    """Generated command lines (bounded: short runs, small specs): every one ends with exit
    0, 1 or 2 (argparse), prints no traceback, and leaves no temporary or truncated file."""
    import tempfile

    from hypothesis import HealthCheck, event, given, settings
    from rerun.chunk import RrdReader

    @settings(max_examples=60, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow])
    @given(_fuzz_argv())
    def case(argv):
        with tempfile.TemporaryDirectory() as d:
            ok = Path(d) / "ok"
            ok.mkdir()
            (Path(d) / "file").write_text("")
            argv = [a.replace("OK", str(ok)).replace("FILE", str(Path(d) / "file"))
                    for a in argv]
            out, err = io.StringIO(), io.StringIO()
            with redirect_stdout(out), redirect_stderr(err):
                try:
                    code = main(argv)
                except SystemExit as e:
                    code = e.code
            text = err.getvalue()
            event(f"{argv[0]} exit {code}")
            assert code in (0, 1, 2), (argv, code, text)
            assert "Traceback" not in text, (argv, text)
            if code == 1:  # one error line, on stderr
                said = [x for x in text.splitlines() if "error" in x.lower()]
                assert len(said) == 1, (argv, text)
            for p in Path(d).rglob("*"):
                assert not p.name.endswith(".tmp"), (argv, p)
                if p.is_file() and p.name != "file":  # what was written is whole
                    if argv[0] == "run":
                        RrdReader(str(p)).store()  # a complete recording: it has its footer
                    else:
                        json.loads(p.read_text())

    import json

    case()


def test_a_thousand_levels_deep_spec_is_checked_and_drawn_to_a_depth(tmp_path, capsys):
    ids = ["t1"] + [f"t1_{i}" for i in range(1, 1000)]
    nodes = "".join(f'  {k}: "F {n}"\n' for k, n in zip(ids[:-1], ids[1:], strict=True))
    nodes += f'  {ids[-1]}: "F a"\n'
    spec = tmp_path / "deep.yaml"
    spec.write_text("name: deep\npropositions: {a: {description: a}}\nroot: t1\nnodes:\n" + nodes)
    assert main(["check-spec", str(spec)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "1000 levels" in out and f"t1_{MAX_TREE_LEVELS} and" in out


def test_plan_of_a_directory_is_one_error_line_on_stderr(tmp_path, capsys):
    assert main(["plan", str(tmp_path)]) == 1
    out = capsys.readouterr()
    assert out.out == "" and out.err.startswith("error no plan: no spec file")
