"""SMDP discounting: GAE with ``gamma ** duration`` per decision, and the time-limit bootstrap."""

import numpy as np
import pytest
import torch as th

pytest.importorskip("sb3_contrib")

from gymnasium import spaces  # noqa: E402
from sb3_contrib.common.maskable.buffers import MaskableDictRolloutBuffer  # noqa: E402

from hltl_env.rl.smdp import SMDPCallback, SMDPDictRolloutBuffer  # noqa: E402

OBS = spaces.Dict({"observation": spaces.Box(0, 1, (2,), np.float32),
                   "action_mask": spaces.Box(0, 1, (3,), np.int8)})
ACT = spaces.Discrete(3)


def _fill(buf, rewards, values, starts):
    for r, v, s in zip(rewards, values, starts, strict=True):
        buf.add({"observation": np.zeros((1, 2)), "action_mask": np.ones((1, 3))},
                np.zeros((1, 1)), np.array([r]), np.array([s]), th.tensor([v]),
                th.tensor([0.0]), action_masks=np.ones((1, 3)))


def _buffers(n, gamma=0.9, lam=0.8):
    kw = dict(device="cpu", gamma=gamma, gae_lambda=lam, n_envs=1)
    return SMDPDictRolloutBuffer(n, OBS, ACT, **kw), MaskableDictRolloutBuffer(n, OBS, ACT, **kw)


def test_durations_of_one_give_sb3s_gae():
    ours, theirs = _buffers(4)
    rewards, values, starts = [1.0, 0.0, 0.5, 2.0], [0.3, 0.1, 0.7, 0.2], [1, 0, 0, 1]
    for b in (ours, theirs):
        _fill(b, rewards, values, starts)
        b.compute_returns_and_advantage(th.tensor([0.4]), np.array([False]))
    np.testing.assert_allclose(ours.advantages, theirs.advantages, rtol=1e-6)
    np.testing.assert_allclose(ours.returns, theirs.returns, rtol=1e-6)


def test_each_decision_discounts_by_gamma_to_its_duration():
    g, lam = 0.9, 0.8
    buf, _ = _buffers(2, g, lam)
    _fill(buf, [1.0, 2.0], [0.5, 0.25], [1, 0])
    buf.durations[:, 0] = [3, 5]
    last = 0.75
    buf.compute_returns_and_advantage(th.tensor([last]), np.array([False]))
    d1 = 2.0 + g**5 * last - 0.25
    d0 = 1.0 + g**3 * 0.25 - 0.5
    assert buf.advantages[1, 0] == pytest.approx(d1)
    assert buf.advantages[0, 0] == pytest.approx(d0 + g**3 * lam * d1)
    # an episode start cuts the bootstrap: the value after a terminal decision is 0
    buf2, _ = _buffers(2, g, lam)
    _fill(buf2, [1.0, 2.0], [0.5, 0.25], [1, 1])
    buf2.durations[:, 0] = [3, 5]
    buf2.compute_returns_and_advantage(th.tensor([last]), np.array([True]))
    assert buf2.advantages[0, 0] == pytest.approx(1.0 - 0.5)
    assert buf2.advantages[1, 0] == pytest.approx(2.0 - 0.25)


class _Policy:
    def obs_to_tensor(self, obs):
        return obs, None

    def predict_values(self, obs):
        return th.tensor([[10.0]])


class _Env:
    primitive_steps = 7
    last_duration = np.array([4, 2])


class _Model:
    gamma = 0.5
    num_timesteps = 0
    policy = _Policy()

    def __init__(self):
        self.rollout_buffer, _ = _buffers(3)
        self.rollout_buffer.n_envs = 2
        self.rollout_buffer.reset()

    def get_env(self):
        return _Env()


def test_callback_stores_durations_and_bootstraps_truncation_with_gamma_to_the_duration():
    model = _Model()
    cb = SMDPCallback(budget=10)
    cb.init_callback(model)
    rewards = np.array([1.0, 1.0], dtype=np.float32)
    infos = [{"TimeLimit.truncated": True, "terminal_observation": {}}, {}]
    cb.update_locals({"rewards": rewards, "infos": infos})
    assert cb.on_step()  # 7 primitive steps < budget 10
    assert model.rollout_buffer.durations[0].tolist() == [4, 2]
    assert rewards[0] == pytest.approx(1.0 + 0.5**4 * 10.0) and rewards[1] == 1.0
    assert infos[0]["TimeLimit.truncated"] is False  # SB3 must not add gamma * V on top
    _Env.primitive_steps = 10
    assert not cb.on_step()  # budget reached: training stops


def test_training_stops_once_greedy_success_holds_for_patience_points():
    model = _Model()
    rates = iter([(0.0, 0.2), (1.0, 1.0), (1.0, 0.9)])
    cb = SMDPCallback(budget=10**9, evaluate=lambda m: next(rates), eval_every=1, patience=2)
    cb.init_callback(model)
    cb.update_locals({"rewards": np.zeros(2, np.float32), "infos": [{}, {}]})
    _Env.primitive_steps = 1
    assert cb.on_step()
    _Env.primitive_steps = 2
    assert cb.on_step()  # one point at 100% is not enough
    _Env.primitive_steps = 3
    assert not cb.on_step()  # two in a row: solved, stop
    assert [p[0] for p in cb.curve] == [1, 2, 3]
