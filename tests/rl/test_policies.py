"""``hltl run --policy MODEL.zip`` for the trained models: the env is rebuilt from the model's
``.json`` (an option-mode model runs in option mode), and each learner's actions are read."""

import json

import pytest

pytest.importorskip("sb3_contrib")

from hltl_env import cli  # noqa: E402
from hltl_env.errors import HLTLError  # noqa: E402
from hltl_env.rl import sb3  # noqa: E402
from hltl_env.rl.policies import load_policy, run_env_kwargs  # noqa: E402

SPEC = ("name: two_robots\nmap: supermarket_regions\n"
        "agents: {r1: {start: dock}, r2: {start: dock}}\nroot: t1\n"
        "nodes: {t1: 'F t1_1 & F t1_2', t1_1: 'F grocery_r1', t1_2: 'F health_r2'}\n")
TINY = {"n_steps": 16, "batch_size": 32, "n_epochs": 1}


@pytest.fixture
def spec_file(tmp_path):
    p = tmp_path / "two_robots.yaml"
    p.write_text(SPEC)
    return p


@pytest.mark.parametrize("per_agent", [False, True])
def test_run_drives_an_option_mode_model_in_an_option_mode_env(tmp_path, spec_file, per_agent,
                                                               capsys):
    kw = sb3.env_kwargs(str(spec_file), action_mode="option", max_steps=30)
    r = sb3.train_vec_ppo(kw, 200, tmp_path / "m", n_envs=2, per_agent=per_agent, ppo=TINY)
    got = run_env_kwargs(r.path, {"spec": str(spec_file), "reward": "progress"})
    assert got["action_mode"] == "option" and got["max_steps"] == 30
    assert cli.main(["run", str(spec_file), "--policy", str(r.path), "--episodes", "2",
                     "-q"]) == 0
    assert "episode" in capsys.readouterr().out


def test_a_model_refuses_an_env_of_another_action_mode(tmp_path, spec_file):
    kw = sb3.env_kwargs(str(spec_file), action_mode="option", max_steps=10)
    r = sb3.train_vec_ppo(kw, 50, tmp_path / "m", n_envs=1, ppo=TINY)
    with pytest.raises(HLTLError, match="action_mode"):
        run_env_kwargs(r.path, {"action_mode": "neighbor"})


def test_a_checkpoint_without_json_is_left_to_the_plain_sb3_loader(tmp_path):
    assert load_policy(tmp_path / "none.zip", env=None) is None
    bad = tmp_path / "x.json"
    bad.write_text(json.dumps({"eval": {}}))
    with pytest.raises(HLTLError, match="not a model settings file"):
        load_policy(tmp_path / "x.zip", env=None)
