"""The registered variant ids, the error without ``spec=``, and named actions."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hltl_env  # noqa: F401  (registers the ids)
from hltl_env.envs import ENV_ID, ENV_IDS, SAMPLED_IDS, TASK_IDS, parallel_env
from hltl_env.errors import HLTLError


def test_every_variant_is_registered_with_a_vector_twin():
    assert len(ENV_IDS) == 1 + 6 + 8
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.vector_entry_point is not None, env_id


@pytest.mark.parametrize("env_id", sorted(TASK_IDS))
def test_task_ids_pass_the_gymnasium_checker(env_id):
    env = gym.make(env_id)
    want = TASK_IDS[env_id]
    u = env.unwrapped
    assert (u.hltl_spec.name, u.world.name) == (want["spec"], want["map"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(u, skip_render_check=True)


@pytest.mark.parametrize("env_id", ["HLTLMarket-Sampled-L0-v0", "HLTLMarket-Regions-Sampled-L3-v0"])
def test_sampled_ids_pass_the_checker_and_draw_a_spec_per_reset(env_id):
    env = gym.make(env_id)
    u = env.unwrapped
    assert u.world.name == SAMPLED_IDS[env_id]["map"]
    check_env(u, skip_render_check=True)
    names = {env.reset(seed=s)[1]["spec"] for s in range(3)}
    assert len(names) == 3 and all(n.startswith("sample_") for n in names)


@pytest.mark.parametrize("env_id", ["HLTLMarket-Sampled-L1-v0", "HLTLMarket-Regions-Sampled-L2-v0",
                                    "HLTLMarket-Sampled-L3-v0", "HLTLMarket-Regions-Sampled-L0-v0"])
def test_sampled_levels_grow_and_have_vector_twins(env_id):
    level = SAMPLED_IDS[env_id]["level"]
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point",
                        action_mode="option", observation_mode="graph", pool_size=2)
    obs, info = envs.reset(seed=0)
    assert len(info["spec"]) == 2
    assert envs.unwrapped.core.max_nodes == _max_nodes(level)
    envs.step(envs.action_space.sample())
    envs.close()


def _max_nodes(level: int) -> int:
    from hltl_env.planning.sample import Knobs

    return Knobs.level(level).max_nodes()


def test_without_spec_the_error_lists_the_shipped_specs_and_the_ids():
    """(PettingZoo's test suites build ``parallel_env()`` with no arguments, so the
    PettingZoo env keeps ``opp_task1`` as its default; ``spec=None`` is the error there.)"""
    for make in (lambda: gym.make(ENV_ID), lambda: parallel_env(spec=None),
                 lambda: gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")):
        with pytest.raises(HLTLError) as e:
            make()
        msg = str(e.value)
        assert "needs spec=" in msg and "opp_task1" in msg and "HLTLMarket-OPP1-v0" in msg
        assert "HLTLMarket-Regions-Sampled-L3-v0" in msg


def test_neighbour_action_names_are_the_compass_directions_they_move(grid):
    env = gym.make("HLTLMarket-OPP1-v0")
    env.reset(seed=0)
    u = env.unwrapped
    xy = np.asarray(u.world.positions)
    for _ in range(20):
        names = u.action_names
        before = list(u.positions)
        act = []
        for i, a in enumerate(u.agent_ids):
            assert names[a][0] == "stay" and len(names[a]) == u.core.num_actions
            ok = [k for k, n in enumerate(names[a]) if n in ("north", "south", "east", "west")]
            act.append(ok[(i + len(before)) % len(ok)])
        env.step(np.array(act))
        for i, a in enumerate(u.agent_ids):
            if u.positions[i] == before[i]:
                continue  # blocked by another robot
            d = xy[u.positions[i]] - xy[before[i]]
            want = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
            assert tuple(int(x) for x in d) == want[names[a][act[i]]]


def test_region_and_option_action_names_are_the_region_names():
    for mode in ("region", "option"):
        env = gym.make("HLTLMarket-Regions-OPP2-v0", action_mode=mode)
        names = env.unwrapped.action_names  # known before reset
        assert names["r1"] == ["stay", *env.unwrapped.world.region_names]
    p = parallel_env(spec="opp_task1", action_mode="option")
    p.reset(seed=0)
    assert set(p.action_names) == {"r1", "r2", "r3"}


def test_neighbour_action_names_need_a_reset():
    with pytest.raises(HLTLError, match="reset"):
        _ = gym.make("HLTLMarket-OPP2-v0").unwrapped.action_names
