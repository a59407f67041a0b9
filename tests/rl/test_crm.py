import gymnasium as gym

from hltl_env.envs import ENV_ID, register_envs
from hltl_env.rl import CRMAgent, evaluate


def _eval(agent, spec, episodes=6):
    register_envs()
    env = gym.make(ENV_ID, spec=spec, max_steps=agent.core.max_steps)
    return evaluate(env, lambda obs, e: agent.act_env(e), episodes=episodes, seed=100)


def test_crm_learns_two_step_sequence_to_full_success(two_step):
    agent = CRMAgent(two_step, reward="progress", max_steps=100, q_init=2.0, seed=0)
    agent.train(20_000)
    result = _eval(agent, two_step)
    assert result.success_rate == 1.0
    assert result.violation_rate == 0.0


def test_crm_with_sparse_reward_and_optimism_learns_too(two_step):
    agent = CRMAgent(two_step, reward="sparse", max_steps=100, q_init=1.0, seed=0)
    agent.train(20_000)
    assert _eval(agent, two_step).success_rate == 1.0


def test_training_is_deterministic_for_a_seed(two_step):
    a = CRMAgent(two_step, max_steps=50, seed=3)
    b = CRMAgent(two_step, max_steps=50, seed=3)
    a.train(3_000)
    b.train(3_000)
    assert a.Q == b.Q
    assert a.stats.history == b.stats.history


def test_counterfactual_registry_holds_every_reachable_configuration(two_step):
    agent = CRMAgent(two_step, max_steps=20, seed=0)
    agent.train(50)
    # t1 waiting for t1_1; t1_1 done and t1 waiting for t1_2 (pet first fails the root)
    assert len(agent.registry) == 2
    plain = CRMAgent(two_step, max_steps=20, seed=0, counterfactual=False)
    st = plain.train(50)
    assert plain.registry == [] and st.updates == st.steps


def test_counterfactual_updates_cover_configurations_not_visited(two_step):
    agent = CRMAgent(two_step, max_steps=30, seed=0, epsilon=1.0)
    agent.train(30)  # too short to reach grocery: the second configuration is never real
    assert agent.stats.successes == 0
    configs = {c for _, c in agent.Q}
    assert set(agent.registry) <= configs


def test_save_load_round_trip_keeps_policy_and_resumes(tmp_path, two_robots):
    agent = CRMAgent(two_robots, max_steps=40, seed=1)
    agent.train(2_000)
    path = agent.save(tmp_path / "crm.pkl")
    back = CRMAgent.load(path)
    assert back.Q == agent.Q and back.kwargs == agent.kwargs
    assert _eval(back, two_robots, 3).steps == _eval(agent, two_robots, 3).steps
    agent.train(500)
    back.train(500)
    assert back.Q == agent.Q
