import numpy as np
from pettingzoo.test import parallel_api_test

from hltl_env.rl.adapters import FlatObsParallelEnv, RLlibObsParallelEnv, flat_obs


def test_flat_obs_env_passes_the_parallel_api_test(two_robots):
    parallel_api_test(FlatObsParallelEnv(spec=two_robots, max_steps=30), num_cycles=40)


def test_flat_obs_is_observation_then_mask(two_robots):
    from hltl_env.envs import parallel_env

    env = FlatObsParallelEnv(spec=two_robots)
    obs, _ = env.reset(seed=0)
    inner, _ = parallel_env(spec=two_robots).reset(seed=0)
    for a in env.possible_agents:
        np.testing.assert_array_equal(obs[a], flat_obs(inner[a]))
        assert env.observation_space(a).contains(obs[a])


def test_rllib_obs_env_uses_rllib_masking_keys(two_robots):
    env = RLlibObsParallelEnv(spec=two_robots)
    obs, _ = env.reset(seed=0)
    for a in env.possible_agents:
        assert set(obs[a]) == {"observations", "action_mask"}
        assert env.observation_space(a).contains(obs[a])
