"""``MarketVecEnv``: SB3's VecEnv contract over the compiled vector env, checked against N
single envs (observations, rewards, ends, terminal observations across resets, masks)."""

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")

from hltl_env.rl import sb3  # noqa: E402
from hltl_env.rl.evaluate import agent_views  # noqa: E402
from hltl_env.rl.vec import MarketVecEnv  # noqa: E402


def _random_actions(rng, masks, A, n):
    """A random allowed action per robot and sub-env, from the flat masks."""
    m = masks.reshape(len(masks), A, n)
    return np.array([[rng.choice(np.flatnonzero(row)) for row in env] for env in m])


@pytest.mark.parametrize("mode", ["neighbor", "region", "option"])
def test_rows_match_single_envs_across_resets(two_robots, mode):
    kw = dict(spec=two_robots, max_steps=6, action_mode=mode)
    N = 3
    venv = MarketVecEnv(N, **kw)
    venv.seed(5)
    obs = venv.reset()
    envs = [sb3.make_env(**kw) for _ in range(N)]
    single = [e.reset(seed=5 + i)[0] for i, e in enumerate(envs)]
    A, n = venv.A, venv.n
    rng = np.random.default_rng(0)
    ends = prim = 0
    for _ in range(30):
        for i in range(N):
            assert np.array_equal(obs["observation"][i], single[i]["observation"])
            assert np.array_equal(obs["action_mask"][i], single[i]["action_mask"])
        masks = np.stack(venv.env_method("action_masks"))
        assert masks.dtype == bool and masks.shape == (N, A * n)
        a = _random_actions(rng, masks, A, n)
        obs, rew, done, infos = venv.step(a)
        for i, e in enumerate(envs):
            o, r, term, trunc, info = e.step(a[i])
            prim += info.get("duration", 1)
            assert rew[i] == pytest.approx(r) and done[i] == (term or trunc)
            assert infos[i]["duration"] == info.get("duration", 1)
            if term or trunc:
                ends += 1
                last = infos[i]["terminal_observation"]
                assert np.array_equal(last["observation"], o["observation"])
                assert infos[i]["TimeLimit.truncated"] == (trunc and not term)
                assert infos[i]["episode"]["l"] == info["step"]
                o, _ = e.reset()  # SB3: the row already shows the next episode's start
            single[i] = o
    assert ends > 0 and venv.episodes == ends
    assert venv.primitive_steps == prim


def test_per_agent_rows_are_each_robots_own_view(two_robots):
    kw = dict(spec=two_robots, max_steps=8, action_mode="option")
    venv = MarketVecEnv(2, per_agent=True, **kw)
    venv.seed(3)
    obs = venv.reset()
    env = sb3.make_env(**kw)
    joint, _ = env.reset(seed=3)
    assert venv.num_envs == 4 and venv.action_space.n == venv.n
    views = agent_views(joint, env)
    for j, v in enumerate(views):
        assert np.array_equal(obs["observation"][j], v["observation"])
        assert np.array_equal(obs["action_mask"][j], v["action_mask"])
    assert venv.observation_space["observation"].shape == views[0]["observation"].shape
    # row (env i, robot j) = i * A + j; one action per row, stepped jointly
    acts = np.array([1, 2, 1, 2])
    _, rew, done, infos = venv.step(acts)
    _, r, *_ = env.step(acts[:2])
    assert rew[0] == rew[1] == pytest.approx(r)
    assert infos[0]["duration"] == infos[1]["duration"]


def test_busy_robots_mask_allows_only_stay_in_option_mode(two_robots):
    venv = MarketVecEnv(4, **dict(spec=two_robots, action_mode="option"))
    venv.seed(0)
    venv.reset()
    A, n = venv.A, venv.n
    # r1 heads to a far region, r2 stays: r2's option ends first, r1 is still busy
    far = 1 + list(venv.core.world.region_names).index("grocery")
    venv.step(np.tile([far, 0], (4, 1)))
    busy = ~venv.last_info["choosing"]
    assert busy[:, 0].all() and not busy[:, 1].any()
    m = venv.action_masks().reshape(4, A, n)
    assert (m[:, 0, 1:] == 0).all() and m[:, 1, 1:].any(axis=1).all()
    assert m[:, :, 0].all()  # staying is always allowed
    venv.step(np.tile([far, far], (4, 1)))  # r1's new action is ignored, not an error
    assert venv.last_info["ignored"][:, 0].all()


def test_maskable_ppo_learns_on_the_adapter_in_option_mode(tmp_path, two_step):
    kw = sb3.env_kwargs(two_step, max_steps=60, action_mode="option")
    r = sb3.train_vec_ppo(kw, 40_000, tmp_path / "m", n_envs=16, eval_every=10_000,
                          ppo={"n_steps": 16, "batch_size": 128, "n_epochs": 10})
    assert r.steps >= 40_000  # primitive steps
    model = sb3.load_maskable_ppo(r.path)
    greedy = sb3.evaluate_model(sb3.maskable_policy(model), kw, episodes=10)
    rng = np.random.default_rng(0)

    def random_policy(obs, env):
        return _random_actions(rng, env.unwrapped.action_masks()[None], 1, venv_n)[0]

    venv_n = MarketVecEnv(1, **kw).n
    rand = sb3.evaluate_model(random_policy, kw, episodes=10)
    assert greedy.success_rate >= 0.9 > rand.success_rate
    assert greedy.mean_steps == pytest.approx(np.mean(greedy.steps))  # primitive steps
