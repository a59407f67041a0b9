"""RLlib smoke test: runs only in .venv-rllib (``make test-rllib``), never in the main suite."""

import sys
from pathlib import Path

import ray

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
SPEC = ("name: two_robots\nmap: supermarket_regions\n"
        "agents: {r1: {start: dock}, r2: {start: dock}}\nroot: t1\n"
        "nodes: {t1: 'F t1_1 & F t1_2', t1_1: 'F grocery_r1', t1_2: 'F health_r2'}\n")


def test_rllib_ppo_trains_two_iterations_saves_restores_and_evaluates(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(SCRIPTS))
    import train_rllib

    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    common = ["--spec", str(spec), "--max-steps", "25", "--eval-episodes", "2"]
    m = train_rllib.main([*common, "--iters", "2", "--train-batch", "200",
                          "--out", str(tmp_path / "ckpt")])
    assert m["train"]["iterations"] == 2 and m["train"]["steps"] >= 400
    assert len(m["eval"]["planner_makespan"]) == 2
    again = train_rllib.main([*common, "--eval", m["train"]["checkpoint"], "--no-planner"])
    assert again["eval"]["steps"] == m["eval"]["steps"]
    assert not ray.is_initialized()
    sys.modules.pop("train_rllib", None)
