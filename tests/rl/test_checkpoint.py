"""Checkpoints are read without running code from them (``rl.checkpoint``), and checked against
the env they should act in before Stable-Baselines3 builds anything (``rl.policies``)."""

import base64
import datetime
import json
import pickle
import shutil
import zipfile

import pytest

pytest.importorskip("sb3_contrib")

from hltl_env import cli  # noqa: E402
from hltl_env.rl import sb3  # noqa: E402
from hltl_env.rl.checkpoint import CheckpointError, read_checkpoint  # noqa: E402
from hltl_env.rl.policies import load_policy, run_env_kwargs  # noqa: E402


class _Payload:
    """Unpickling this runs ``exec``: it writes ``mark`` (what a hostile checkpoint would do)."""

    def __init__(self, mark):
        self.mark = str(mark)

    def __reduce__(self):
        return (exec, (f"open({self.mark!r}, 'w').write('ran')",))


def _zip_with(path, items, members=()):
    data = {k: {":serialized:": base64.b64encode(pickle.dumps(v)).decode()}
            for k, v in items.items()}
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("data", json.dumps(data))
        for name, raw in members:
            z.writestr(name, raw)
    return path


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    """A tiny MaskablePPO of opp_task2 with its MODEL.json (as scripts/train_* save them)."""
    path = tmp_path_factory.mktemp("ckpt") / "m2"
    r = sb3.train_maskable_ppo(sb3.env_kwargs("opp_task2", max_steps=20), steps=32, path=path,
                               n_envs=1, ppo={"n_steps": 32, "batch_size": 32, "n_epochs": 1})
    return r.path


def test_a_pickled_payload_in_data_is_refused_and_never_runs(tmp_path, capsys):
    mark = tmp_path / "PWNED"
    evil = _zip_with(tmp_path / "evil.zip", {"x": _Payload(mark)})
    with pytest.raises(CheckpointError, match=r"item 'x' .* refers to builtins\.exec.*refused"):
        read_checkpoint(evil)
    assert cli.main(["run", "opp_task2", "--policy", str(evil), "-q"]) != 0
    err = capsys.readouterr().err
    assert "refused" in err and "--trust-checkpoint" in err and "Traceback" not in err
    assert not mark.exists()  # the payload never ran


def test_trust_leaves_a_refused_item_to_sb3_and_only_then(tmp_path):
    other = _zip_with(tmp_path / "d.zip", {"when": datetime.date(2026, 1, 1)})
    with pytest.raises(CheckpointError, match="datetime.date"):
        read_checkpoint(other)
    assert read_checkpoint(other, trust=True).untrusted == ["when"]


def test_a_real_checkpoint_reads_safely_with_the_same_spaces_as_sb3(model):
    from sb3_contrib import MaskablePPO

    ckpt = read_checkpoint(model)
    assert ckpt.untrusted == [] and "observation_space" in ckpt.objects
    assert ckpt.policy_class.endswith("MaskableMultiInputActorCriticPolicy")
    plain = MaskablePPO.load(model, device="cpu")  # SB3's own (pickle) reading, for comparison
    assert ckpt.objects["observation_space"] == plain.observation_space
    assert ckpt.objects["action_space"] == plain.action_space
    assert set(ckpt.weights()) == set(plain.policy.state_dict())


def test_a_safely_read_model_acts_in_its_env(model, capsys):
    assert cli.main(["run", "opp_task2", "--policy", str(model), "-q", "--max-steps", "5"]) == 0
    assert "episode" in capsys.readouterr().out


@pytest.mark.parametrize("edit, spec, match", [
    (None, "opp_task1", r"does not fit .*trained on spec 'opp_task2'"),
    (lambda d: d.update(env=[]), "opp_task2", r"key 'env' must be an object"),
    (lambda d: d.update(learner="shared_ppo"), "opp_task2",
     r"learner 'shared_ppo', whose policy class is ActorCriticPolicy, but the zip holds "
     r"sb3_contrib\.\S+MaskableMultiInputActorCriticPolicy"),
    (lambda d: d.update(learner="ppo9"), "opp_task2", r"key 'learner' is 'ppo9'; allowed"),
    (lambda d: d["env"].update(max_steps="50"), "opp_task2", r"'env.max_steps' must be int"),
])
def test_a_checkpoint_that_does_not_fit_is_one_project_error(model, tmp_path, capsys, edit,
                                                              spec, match):
    path = tmp_path / "m.zip"
    shutil.copy(model, path)
    meta = json.loads(model.with_suffix(".json").read_text())
    if edit is not None:
        edit(meta)
    path.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(CheckpointError, match=match):
        import gymnasium as gym

        import hltl_env.envs as envs

        envs.register_envs()
        kw = run_env_kwargs(path, {"spec": spec})
        load_policy(path, gym.make(envs.ENV_ID, **kw))
    assert cli.main(["run", spec, "--policy", str(path), "-q"]) != 0
    err = capsys.readouterr().err
    assert err.startswith("error") and "Traceback" not in err


def test_spaces_of_another_spec_are_refused_before_sb3_builds_the_model(model, tmp_path):
    """Without the settings file (a plain SB3 zip) the spaces alone catch another spec."""
    import gymnasium as gym

    import hltl_env.envs as envs

    path = tmp_path / "plain.zip"
    shutil.copy(model, path)
    envs.register_envs()
    env = gym.make(envs.ENV_ID, spec="opp_task1", max_steps=5)
    with pytest.raises(CheckpointError, match=r"trained on other spaces .*observation"):
        load_policy(path, env)
