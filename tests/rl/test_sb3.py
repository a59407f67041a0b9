"""Each deep learner for a tiny budget: trains, saves, loads, evaluates (needs the rl extra)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")  # the rl extra is part of `make test`; skip only without it

from hltl_env.rl import sb3  # noqa: E402

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
TINY = {"n_steps": 32, "batch_size": 32, "n_epochs": 1}


def test_maskable_ppo_trains_saves_loads_and_evaluates(tmp_path, two_step):
    kw = sb3.env_kwargs(two_step, max_steps=20)
    r = sb3.train_maskable_ppo(kw, 128, tmp_path / "m", seed=0, n_envs=2, ppo=TINY)
    assert r.path.exists() and r.steps >= 128
    assert json.loads(r.path.with_suffix(".json").read_text())["learner"] == "maskable_ppo"
    model = sb3.load_maskable_ppo(r.path)
    res = sb3.evaluate_model(sb3.maskable_policy(model), kw, episodes=2)
    assert res.episodes == 2 and len(res.starts) == 2
    assert 0.0 <= res.success_rate <= 1.0


def test_maskable_policy_never_picks_a_masked_move(tmp_path, two_robots):
    kw = sb3.env_kwargs(two_robots, max_steps=15)
    r = sb3.train_maskable_ppo(kw, 64, tmp_path / "m", seed=0, n_envs=1, ppo=TINY)
    model, env = sb3.load_maskable_ppo(r.path), sb3.make_env(**kw)
    act = sb3.maskable_policy(model)
    obs, _ = env.reset(seed=0)
    for _ in range(15):
        obs, _, term, trunc, info = env.step(act(obs, env))
        assert not info["invalid_move"].any()
        if term or trunc:
            break


def test_shared_ppo_trains_on_supersuit_and_evaluates_in_the_joint_env(tmp_path, two_robots):
    kw = sb3.env_kwargs(two_robots, max_steps=20)
    r = sb3.train_shared_ppo(kw, 128, tmp_path / "s", seed=0, n_envs=2, ppo=TINY)
    meta = json.loads(r.path.with_suffix(".json").read_text())
    assert meta["agent_steps"] == 2 * meta["steps"]  # one row per robot
    model = sb3.load_shared_ppo(r.path)
    res = sb3.evaluate_model(sb3.shared_policy(model), kw, episodes=2)
    assert res.episodes == 2 and all(s <= 20 for s in res.steps)


def test_shared_vec_env_has_one_row_per_robot_and_box_observations(two_robots):
    venv = sb3.shared_vec_env(sb3.env_kwargs(two_robots, max_steps=5), n_envs=2, seed=0)
    obs = venv.reset()
    assert venv.num_envs == 4 and obs.shape == (4, venv.observation_space.shape[0])
    for _ in range(5):
        obs, rew, done, infos = venv.step(np.zeros(4, dtype=np.int64))
    assert done.all() and all(i["TimeLimit.truncated"] for i in infos)
    venv.close()


@pytest.mark.parametrize("script", ["train_ppo", "train_ppo_shared", "train_crm", "train_dqn"])
def test_script_trains_then_evaluates_its_checkpoint(tmp_path, monkeypatch, script):
    monkeypatch.syspath_prepend(str(SCRIPTS))
    mod = __import__(script)
    spec = tmp_path / "spec.yaml"
    spec.write_text("name: two_robots\nmap: supermarket_regions\n"
                    "agents: {r1: {start: dock}, r2: {start: dock}}\nroot: t1\n"
                    "nodes: {t1: 'F t1_1 & F t1_2', t1_1: 'F grocery_r1', t1_2: 'F health_r2'}\n")
    common = ["--spec", str(spec), "--max-steps", "20", "--eval-episodes", "2", "--seed", "1"]
    extra = {"train_crm": [], "train_dqn": ["--reward", "sparse", "--action-mode", "region"]}.get(
        script, ["--n-envs", "1", "--action-mode", "option"])
    out = tmp_path / "ckpt"
    m = mod.main([*common, *extra, "--steps", "64", "--out", str(out),
                  "--json", str(tmp_path / "m.json")])
    assert m["train"]["steps"] >= 64
    assert len(m["eval"]["planner_makespan"]) == 2  # planner on the same starts
    again = mod.main([*common, "--eval", m["train"]["checkpoint"], "--no-planner"])
    assert again["eval"]["steps"] == m["eval"]["steps"]  # greedy policy, same starts
    sys.modules.pop(script, None)
