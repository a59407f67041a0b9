"""hltl_market_v0, the PettingZoo parallel env: PettingZoo's own tests, determinism, agent
lifecycle, actions, and agreement with the joint env."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test
from pettingzoo.utils.conversions import parallel_to_aec

from hltl_env.envs import HLTLMarketEnv, InvalidActionError, MarketParallelEnv, env, parallel_env
from hltl_env.errors import HLTLError
from tests.envs.scripted import COMBOS, SEMANTICS, assert_same, core


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("spec, map", COMBOS)
def test_passes_parallel_api_test(spec, map, semantics):
    parallel_api_test(parallel_env(spec=spec, map=map, semantics=semantics), num_cycles=300)


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("spec, map", COMBOS)
def test_passes_api_test_of_the_aec_conversion(spec, map, semantics):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # Dict observations, agent names
        api_test(parallel_to_aec(parallel_env(spec=spec, map=map, semantics=semantics)),
                 num_cycles=100)
        api_test(env(spec=spec, map=map, semantics=semantics), num_cycles=20)


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("spec, map", COMBOS)
def test_passes_parallel_seed_test(spec, map, semantics):
    parallel_seed_test(lambda: parallel_env(core=core(spec, map, semantics=semantics)),
                       num_cycles=100)


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("spec, map", [*COMBOS, ("seq", "supermarket")])
def test_same_seed_and_actions_give_identical_trajectories(spec, map, semantics):
    def rollout():
        e = parallel_env(core=core(spec, map, max_steps=50, semantics=semantics))
        out = [e.reset(seed=9)]
        for a in e.possible_agents:
            e.action_space(a).seed(4)
        for _ in range(200):
            if not e.agents:
                out.append(e.reset())
            acts = {a: e.action_space(a).sample() for a in e.agents}
            out.append(e.step(acts))
        return out

    a, b = rollout(), rollout()
    for x, y in zip(a, b, strict=True):
        assert_same(list(x), list(y))


def test_one_agent_per_robot_and_spaces_are_the_same_object_every_call():
    e = parallel_env(spec="opp_task1")
    assert e.possible_agents == ["r1", "r2", "r3"] and e.metadata["name"] == "hltl_market_v0"
    assert e.observation_space("r2") is e.observation_space("r2")
    assert e.action_space("r2") is e.action_space("r2")
    assert e.action_space("r1").n == e.world.max_degree + 1
    obs, infos = e.reset(seed=0)
    assert obs["r1"]["action_mask"].dtype == np.int8 and obs["r1"]["action_mask"][0] == 1
    assert e.state_space.contains(e.state())


def test_terminations_are_python_bools_and_agents_leave_after_their_final_step():
    e = parallel_env(core=core("opp_task1", max_steps=3))
    e.reset(seed=0)
    for _ in range(3):
        _, rew, term, trunc, _ = e.step(dict.fromkeys(e.agents, 0))
        assert all(type(v) is bool for v in (*term.values(), *trunc.values()))
        assert len(set(rew.values())) == 1  # team reward
    assert all(trunc.values()) and e.agents == []
    with pytest.raises(HLTLError, match="episode is over"):
        e.step({})


def test_agent_observation_is_the_joint_vector_with_its_own_position_first():
    c = core("opp_task1")
    p, j = MarketParallelEnv(core=c), HLTLMarketEnv(core=c)
    obs, infos = p.reset(seed=5)
    jobs, jinfo = j.reset(seed=5)
    g = jobs["observation"]
    assert (obs["r1"]["observation"] == g).all() and (p.state() == g).all()
    assert (obs["r3"]["observation"][:2] == g[4:6]).all()
    assert (obs["r3"]["observation"][2:6] == g[:4]).all()
    assert (np.concatenate([obs[a]["action_mask"] for a in p.agents]) == jobs["action_mask"]).all()
    acts = np.array([1, 2, 3])
    obs, rew, term, trunc, infos = p.step(dict(zip(p.agents, acts.tolist(), strict=True)))
    jobs, jr, jterm, jtrunc, jinfo = j.step(acts)
    assert rew["r2"] == jr and term["r2"] == jterm
    assert [infos[a]["invalid_move"] for a in p.possible_agents] == list(jinfo["invalid_move"])
    assert all(infos[a]["node_state"] == jinfo["node_state"] for a in p.possible_agents)
    assert all(infos[a]["node_active"] == jinfo["node_active"] for a in p.possible_agents)


def test_invalid_and_missing_actions():
    e = parallel_env(core=core("opp_task1"))
    e.reset(seed=0)
    with pytest.raises(InvalidActionError, match=r"agent r2: action 5 is not in Discrete\(5\)"):
        e.step({"r2": 5})
    with pytest.raises(HLTLError, match="unknown agent 'r7'"):
        e.step({"r7": 0})
    before = e.positions
    e.step({"r1": 0})  # r2 and r3 have no orders: they stay
    assert e.positions == before


def test_max_cycles_is_an_alias_of_max_steps():
    e = parallel_env(core=core("opp_task2"))
    e.max_cycles = 4
    assert e.core.max_steps == 4 and core("opp_task2").max_steps == 500  # shared core untouched
    e.reset(seed=0)
    for _ in range(4):
        _, _, _, trunc, _ = e.step({"r1": 0})
    assert trunc == {"r1": True}
