"""DQN + CRM: the counterfactual transitions the replay buffer gets, and a tiny training run."""

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from hltl_env.errors import HLTLError  # noqa: E402
from hltl_env.rl import dqn, sb3  # noqa: E402


def _env(spec, reward="sparse", **kw):
    return dqn.CRMEnv(sb3.make_env(**sb3.env_kwargs(spec, reward=reward, action_mode="region",
                                                    max_steps=80)), **kw)


def _region_action(env, name):
    return 1 + list(env.core.world.region_names).index(name)


def test_counterfactual_from_a_later_configuration_pays_what_the_automaton_would(two_step):
    env = _env(two_step, replays=64)
    prev, _ = env.reset(seed=0)
    assert len(env.registry) >= 2  # e.g. "grocery done, pet pending", reachable by map letters
    core, pet = env.core, _region_action(env, "pet")
    pos = slice(0, core.pos_size)
    K, root = core.num_tree_nodes, core.node_ids.index(core.spec.root)
    wins = []
    for _ in range(80):  # straight to pet, never to grocery first: the real run cannot succeed
        nxt, reward, term, trunc, info = env.step(pet)
        assert reward == 0.0 and not info["success"]
        for o, o2, a, r, _ in info["crm"]:
            assert a == pet and np.array_equal(o2[pos], nxt[pos])  # the real move, replayed
            assert np.array_equal(o[pos], prev[pos])
            if r == 1.0:
                wins.append(o2)
        if wins or term or trunc:
            break
        prev = nxt
    assert wins, "the configuration with grocery done must succeed on the pet letter"
    feats = wins[0][core.pos_size:core.pos_size + 4 * K].reshape(K, 4)
    assert feats[root, 1] == 1.0  # its root is done in the counterfactual observation


def test_replay_buffer_stores_the_real_and_every_counterfactual_transition(two_step):
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: _env(two_step, replays=4)])
    buf = dqn.CRMReplayBuffer(1000, venv.observation_space, venv.action_space, device="cpu")
    obs = venv.reset()
    stored = 0
    for _ in range(10):
        nxt, r, done, infos = venv.step(np.array([1]))
        buf.add(obs, nxt, np.array([[1]]), r, done, infos)
        stored += 1 + len(infos[0]["crm"])
        obs = nxt
    assert buf.size() == stored > 10


def test_a_reward_that_depends_on_positions_is_refused(two_step):
    env = _env(two_step, reward="progress")
    env.reset(seed=0)
    with pytest.raises(HLTLError, match="sparse"):
        for _ in range(80):
            env.step(_region_action(env, "grocery"))


def test_option_actions_are_refused(two_step):
    with pytest.raises(HLTLError, match="single-step"):
        dqn.CRMEnv(sb3.make_env(**sb3.env_kwargs(two_step, action_mode="option")))


def test_dqn_crm_trains_saves_and_evaluates(tmp_path, two_step):
    kw = sb3.env_kwargs(two_step, reward="sparse", action_mode="region", max_steps=40)
    r = dqn.train_dqn_crm(kw, 1500, tmp_path / "d", replays=8,
                          dqn={"learning_starts": 200, "buffer_size": 20_000})
    meta = json.loads(r.path.with_suffix(".json").read_text())
    assert meta["learner"] == "dqn_crm" and meta["env"]["action_mode"] == "region"
    from stable_baselines3 import DQN

    from hltl_env.envs.core import MarketCore

    model = DQN.load(r.path, device="cpu")
    res = sb3.evaluate_model(dqn.dqn_policy(model, MarketCore(**kw)), kw, episodes=2)
    assert res.episodes == 2 and all(s <= 40 for s in res.steps)
