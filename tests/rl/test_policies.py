"""``hltl run --policy MODEL.zip`` for the trained models: the env is rebuilt from the model's
``.json`` (an option-mode model runs in option mode), and each learner's actions are read."""

import json
import re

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


def test_a_missing_checkpoint_or_a_bad_settings_file_is_a_project_error(tmp_path):
    with pytest.raises(HLTLError, match="no such checkpoint file"):
        load_policy(tmp_path / "none.zip", env=None)
    bad = tmp_path / "x.json"
    bad.write_text(json.dumps({"eval": {}}))
    with pytest.raises(HLTLError, match="not a model settings file"):
        load_policy(tmp_path / "x.zip", env=None)


# -- the multi-task graph model: zero-shot on a spec it never saw --------------------------------

GRAPH_MAP = "supermarket_regions"
# never trained on: r3 is named by no training spec, the regions and their order are new
UNSEEN = {"name": "unseen_r3", "map": GRAPH_MAP, "agents": {"r3": {"start": "dock"}},
          "root": "t1", "nodes": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F grocery_r3",
                                  "t1_2": "F pet_r3"}}


@pytest.fixture(scope="module")
def graph_model(tmp_path_factory):
    """A tiny graph model (the two tiny specs of test_graph_policy, ~40k primitive steps),
    trained and saved by ``train_multitask``, so its MODEL.json is the real one."""
    import torch as th

    from hltl_env.rl import multitask as mt
    from hltl_env.spec.model import load_spec
    from hltl_env.spec.sample import DEFAULT_TEAM
    from tests.rl.test_graph_policy import TINY as TINY_SPECS

    th.manual_seed(0)
    source = mt.CurriculumSource([[load_spec(s) for s in TINY_SPECS]], DEFAULT_TEAM, GRAPH_MAP,
                                 max_nodes=5)
    kw = {"map": GRAPH_MAP, "action_mode": "option", "max_steps": 45, "reward": "progress"}
    r = mt.train_multitask(source, kw, 40_000, tmp_path_factory.mktemp("graph") / "m",
                           mt.Curriculum(), n_envs=32, eval_every=0, progress=False,
                           ppo={"n_steps": 16, "batch_size": 256, "n_epochs": 4,
                                "learning_rate": 1e-3}, policy={"d": 16, "layers": 1})
    return r.path


def _spec_file(tmp_path, spec):
    import yaml

    p = tmp_path / f"{spec['name']}.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


def test_run_drives_a_graph_model_zero_shot_on_an_unseen_spec(graph_model, tmp_path, capsys):
    import gymnasium as gym
    import numpy as np

    import hltl_env.envs as envs
    from hltl_env.spec import DONE

    spec = _spec_file(tmp_path, UNSEEN)
    given = {"spec": str(spec), "reward": "progress", "semantics": "activation"}
    kw = run_env_kwargs(graph_model, given)
    assert kw["observation_mode"] == "graph" and kw["action_mode"] == "option"
    assert kw["map"] == GRAPH_MAP and kw["max_steps"] == 45
    assert kw["spec"].max_nodes == 5 and list(kw["spec"].agents) == ["r1", "r2", "r3"]
    # the episodes, stepped here exactly as ``hltl run`` steps them (seed + k per episode)
    envs.register_envs()
    env = gym.make(envs.ENV_ID, **kw)
    policy = load_policy(graph_model, env)
    assert policy.learner == "graph_ppo"
    base = env.unwrapped
    assert base.core.graph_mode and base.agent_ids == ("r1", "r2", "r3")
    # known before reset (``hltl run`` reads it): the spec over the whole team, as reset gives
    assert base.hltl_spec.name == "unseen_r3" and base.hltl_spec.agent_ids == base.agent_ids
    rows = []
    for ep in range(2):
        obs, info = env.reset(seed=ep)
        assert obs["nodes"].shape[0] == 5 and obs["node_mask"].sum() == 3  # padded to 5
        # the whole team is in the world, though the spec names only r3 (last column: named)
        np.testing.assert_array_equal(obs["robots"][:, -1], [0, 0, 1])
        done = False
        while not done:
            a = policy(obs)
            mask = obs["action_mask"].reshape(3, -1)
            assert mask[np.arange(3), a].all()  # only valid options
            obs, r, term, trunc, info = env.step(a)
            done = term or trunc
        rows.append((info["step"], info["node_status"].count(DONE), info["success"]))
    env.close()
    assert all(ok for _, _, ok in rows), rows  # the tiny model transfers to this spec
    # ``hltl run`` reports those same episodes
    capsys.readouterr()
    rrd = tmp_path / "out" / "graph.rrd"
    assert cli.main(["run", str(spec), "--policy", str(graph_model), "--episodes", "2",
                     "-q", "--rrd", str(rrd)]) == 0
    out = capsys.readouterr().out
    assert "success 2/2" in out
    assert all((rrd.parent / f"graph-ep{k}.rrd").stat().st_size > 0 for k in range(2))
    for ep, (steps, done_nodes, _) in enumerate(rows):
        assert re.search(rf"│\s+{ep} │\s+{steps} │ [^│]+│\s+{done_nodes}/3 │ success", out), out


@pytest.mark.parametrize("spec, extra, match", [
    ("opp_task1", [], r"spec 'opp_task1' does not fit .*it has 18 nodes, the model takes at "
                      r"most 5 \(its max_nodes\)"),
    ({**UNSEEN, "agents": {"r4": {"start": "dock"}},
      "nodes": {"t1": "F grocery_r4"}}, [], r"robot\(s\) r4 outside the model's team r1, r2, r3"),
    ({**UNSEEN, "agents": {"r3": {"start": "packing"}}}, [],
     r"robot r3 starts at 'packing', in the model's team at 'dock'"),
    (UNSEEN, ["--map", "supermarket"],
     r"map 'supermarket' does not fit .*trained on map 'supermarket_regions'"),
])
def test_a_spec_that_does_not_fit_the_graph_model_is_refused_in_one_line(
        graph_model, tmp_path, capsys, spec, extra, match):
    arg = spec if isinstance(spec, str) else str(_spec_file(tmp_path, spec))
    given = {"spec": arg, "map": extra[1] if extra else None}
    with pytest.raises(HLTLError, match=match) as e:
        run_env_kwargs(graph_model, given)
    assert "\n" not in str(e.value)
    assert cli.main(["run", arg, "--policy", str(graph_model), "-q", *extra]) != 0
    err = capsys.readouterr().err
    assert "does not fit" in err and "Traceback" not in err
