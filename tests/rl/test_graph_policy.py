"""The graph policy: shapes, masking, padding and node order, and learning on a tiny spec list."""

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")

import torch as th  # noqa: E402
from gymnasium import spaces  # noqa: E402

from hltl_env.errors import HLTLError  # noqa: E402
from hltl_env.rl.graph_policy import (  # noqa: E402
    GraphActorCriticPolicy,
    GraphLayout,
    graph_space,
)

K, R, G = 6, 3, 4
F = 8 + R + G + R * G          # some features, the names, then the advance table (contract order)
FR = G + 2 + G + (G + 1) + 2 + G + 1  # ... option, blocked, clock, ahead, named


def _policy(k=K, seed=0):
    th.manual_seed(seed)
    space = graph_space(k, R, G, F, FR)
    return GraphActorCriticPolicy(space, spaces.MultiDiscrete([G + 1] * R), lambda _: 3e-4,
                                  d=16, layers=2)


def _batch(B=5, seed=0, k=K, real=4):
    """Random trees of ``real`` nodes (BFS order: parent index < own index), padded to ``k``."""
    rng = np.random.default_rng(seed)
    nodes = np.zeros((B, k, F), np.float32)
    nodes[:, :real] = rng.random((B, real, F)) < 0.4
    parent = np.full((B, k), -1, np.int64)
    for b in range(B):
        for i in range(1, real):
            parent[b, i] = rng.integers(i)
    mask = np.zeros((B, k), np.int8)
    mask[:, :real] = 1
    robots = rng.random((B, R, FR)).astype(np.float32)
    amask = (rng.random((B, R * (G + 1))) < 0.5).astype(np.int8)
    amask[:, ::G + 1] = 1  # stay is always allowed
    return {"nodes": nodes, "node_mask": mask, "parent": parent, "robots": robots,
            "action_mask": amask}


def _logits(policy, obs):
    with th.no_grad():
        return policy.net({k: th.as_tensor(v) for k, v in obs.items()})


def test_shapes_of_actions_values_and_log_probs():
    policy, obs = _policy(), _batch(B=7)
    t, _ = policy.obs_to_tensor(obs)
    actions, values, logp = policy(t, action_masks=obs["action_mask"])
    assert actions.shape == (7, R) and values.shape == (7, 1) and logp.shape == (7,)
    logits, v = _logits(policy, obs)
    assert logits.shape == (7, R * (G + 1)) and v.shape == (7,)


def test_a_masked_action_is_never_sampled():
    policy, obs = _policy(), _batch(B=64, seed=1)
    t, _ = policy.obs_to_tensor(obs)
    # make the masked-out actions the most likely ones: the mask must still win
    with th.no_grad():
        policy.net.go_out.bias.fill_(5.0)
    for _ in range(20):
        actions, _, _ = policy(t, action_masks=obs["action_mask"])
        a = actions.numpy()
        chosen = obs["action_mask"].reshape(64, R, G + 1)[
            np.arange(64)[:, None], np.arange(R)[None, :], a]
        assert chosen.all()
    greedy = policy._predict(t, deterministic=True, action_masks=obs["action_mask"]).numpy()
    chosen = obs["action_mask"].reshape(64, R, G + 1)[
        np.arange(64)[:, None], np.arange(R)[None, :], greedy]
    assert chosen.all()


def test_padding_nodes_change_nothing():
    small, big = _policy(k=K, seed=3), _policy(k=K + 5, seed=3)
    big.load_state_dict(small.state_dict())
    obs = _batch(B=4, seed=2, k=K, real=4)
    padded = _batch(B=4, seed=2, k=K + 5, real=4)
    for key in ("robots", "action_mask"):
        padded[key] = obs[key]
    padded["nodes"][:, :K], padded["parent"][:, :K] = obs["nodes"], obs["parent"]
    # garbage in the padding rows must not leak either
    padded["nodes"][:, 4:] = 1.0
    obs["nodes"][:, 4:] = 1.0
    (l1, v1), (l2, v2) = _logits(small, obs), _logits(big, padded)
    np.testing.assert_allclose(l1, l2, atol=1e-5)
    np.testing.assert_allclose(v1, v2, atol=1e-5)


def test_renumbering_non_root_nodes_changes_nothing():
    policy, obs = _policy(), _batch(B=3, seed=4, real=5)
    perm = np.array([0, 3, 1, 4, 2, 5])        # new row j holds old node perm[j]
    inv = np.argsort(perm)
    moved = dict(obs)
    moved["nodes"] = obs["nodes"][:, perm]
    moved["node_mask"] = obs["node_mask"][:, perm]
    old_parent = obs["parent"][:, perm]
    moved["parent"] = np.where(old_parent >= 0, inv[np.maximum(old_parent, 0)], -1)
    (l1, v1), (l2, v2) = _logits(policy, obs), _logits(policy, moved)
    np.testing.assert_allclose(l1, l2, atol=1e-5)
    np.testing.assert_allclose(v1, v2, atol=1e-5)


def test_the_advance_table_reaches_the_right_logit():
    """Setting bit (r, g) of a pending leaf changes robot r's logit for action g + 1 most."""
    policy, obs = _policy(seed=5), _batch(B=1, seed=5)
    with th.no_grad():
        policy.net.go_out.weight.normal_()
    layout = policy.graph_layout
    base, _ = _logits(policy, obs)
    obs["nodes"][0, 1, layout.advance_start:] = 0
    before, _ = _logits(policy, obs)
    obs["nodes"][0, 1, layout.advance_start + 2 * G + 1] = 1  # robot 2, region 1
    after, _ = _logits(policy, obs)
    change = (after - before).abs().reshape(R, G + 1)
    assert change[2, 2] > 0 and change[2, 2] == change[:, 1:].max()


@pytest.mark.parametrize("column", ["ahead_start", "distance_start"])
def test_a_robot_region_column_reaches_the_right_logit(column):
    """Robot r's ``ahead`` bit for region g (its next step toward g is into a full node), and
    its distance to g, change robot r's logit for action g + 1 most."""
    policy, obs = _policy(seed=6), _batch(B=1, seed=6)
    with th.no_grad():
        policy.net.go_out.weight.normal_()
    a0 = getattr(policy.graph_layout, column)
    assert policy.graph_layout.ahead_start == FR - 1 - G
    obs["robots"][0, :, a0:a0 + G] = 0
    before, _ = _logits(policy, obs)
    obs["robots"][0, 1, a0 + 3] = 1  # robot 1, region 3
    after, _ = _logits(policy, obs)
    change = (after - before).abs().reshape(R, G + 1)
    assert change[1, 4] > 0 and change[1, 4] == change[:, 1:].max()


def test_where_the_others_stand_reaches_each_robot():
    """Moving robot 1 changes robot 0's logits (the pair message), with everything robot 0
    sees of itself and of the nodes the same."""
    policy, obs = _policy(seed=7), _batch(B=1, seed=7)
    x0 = policy.graph_layout.xy_start
    before, _ = _logits(policy, obs)
    obs["robots"][0, 1, x0:x0 + 2] = obs["robots"][0, 0, x0:x0 + 2] + 0.025
    after, _ = _logits(policy, obs)
    assert (after - before).reshape(R, G + 1)[0].abs().max() > 1e-4


def test_bad_layouts_are_refused():
    space = graph_space(K, R, G, F, FR)
    with pytest.raises(HLTLError, match="actions per robot"):
        GraphActorCriticPolicy(space, spaces.MultiDiscrete([G + 3] * R), lambda _: 3e-4)
    flat = spaces.Dict({"observation": spaces.Box(0, 1, (3,)), "action_mask": space["action_mask"]})
    with pytest.raises(HLTLError, match="graph observation"):
        GraphLayout.from_space(flat)
    with pytest.raises(HLTLError, match="advance table"):
        GraphLayout.from_space(space, advance_start=F - 2)


# -- learning on a tiny spec list ---------------------------------------------------------------

TINY = [
    {"name": "tiny_seq", "map": "supermarket_regions", "agents": {"r1": {"start": "dock"}},
     "root": "t1", "nodes": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F grocery_r1",
                             "t1_2": "F pet_r1"}},
    {"name": "tiny_pair", "map": "supermarket_regions",
     "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}}, "root": "t1",
     "nodes": {"t1": "F t1_1 & F t1_2", "t1_1": "F health_r1", "t1_2": "F outdoor_r2"}},
]


def test_training_on_two_tiny_specs_raises_success(tmp_path):
    from sb3_contrib import MaskablePPO

    from hltl_env.rl.multitask import SizeSortedRolloutBuffer, evaluate_specs, padded
    from hltl_env.rl.smdp import SMDPCallback
    from hltl_env.rl.vec import MarketVecEnv

    th.set_num_threads(1)
    kw = {"map": "supermarket_regions", "action_mode": "option", "max_steps": 45,
          "gamma": 0.99}
    venv = MarketVecEnv(32, spec=padded(TINY, kw["map"], 4), observation_mode="graph",
                        pool_refresh=None, **kw)
    venv.seed(0)
    model = MaskablePPO(GraphActorCriticPolicy, venv, seed=0, device="cpu",
                        rollout_buffer_class=SizeSortedRolloutBuffer, n_steps=16, batch_size=256,
                        n_epochs=4, learning_rate=1e-3, policy_kwargs={"d": 16, "layers": 1})

    def success(deterministic):
        res = evaluate_specs(model.policy, TINY, kw, 4, episodes=8, seed=100,
                             deterministic=deterministic)
        return float(np.mean([r.success_rate for r in res]))

    before = success(False)
    model.learn(10**9, callback=SMDPCallback(40_000))
    after = success(False)
    assert after >= 0.9 and after >= before + 0.3, (before, after)
    assert success(True) == 1.0
    # the checkpoint round trip: same logits after save / load
    from hltl_env.rl.multitask import load_graph_policy
    from hltl_env.rl.pretrained import export_weights, read_weights

    model.save(tmp_path / "m.zip")
    again = load_graph_policy(tmp_path / "m.zip")
    meta = {"learner": "graph_ppo", "env": {**kw, "max_nodes": 4, "observation_mode": "graph"}}
    weights = read_weights(export_weights(model.policy, meta, tmp_path / "m.safetensors"))
    obs = venv.reset()
    t = {k: th.as_tensor(v) for k, v in obs.items()}
    with th.no_grad():
        want = model.policy.net(t)[0]
        np.testing.assert_allclose(want, again.net(t)[0], atol=1e-6)
        np.testing.assert_allclose(want, weights.net(t)[0], atol=1e-6)  # weights only
    assert again.graph_layout == model.policy.graph_layout == weights.net.layout
    # a checkpoint of an older net (a head of another shape) is refused in one line
    model.policy.net.h_scalars = th.nn.Linear(2, 16, bias=False)
    model.save(tmp_path / "old.zip")
    with pytest.raises(HLTLError, match="older graph policy or observation layout"):
        load_graph_policy(tmp_path / "old.zip")


def test_size_sorted_batches_cover_every_sample_once_in_size_bands():
    from hltl_env.rl.multitask import size_sorted_batches

    rng = np.random.default_rng(0)
    sizes = rng.integers(3, 28, 1000)
    batches = size_sorted_batches(sizes, 128, np.random.default_rng(1))
    assert sorted(np.concatenate(batches).tolist()) == list(range(1000))
    assert [len(b) for b in batches].count(128) == 7
    bands = sorted((sizes[b].min(), sizes[b].max()) for b in batches)
    for (_, hi), (lo, _) in zip(bands[:-1], bands[1:], strict=True):
        assert hi <= lo  # the bands do not overlap: a batch trims to its own largest spec
    assert np.mean([sizes[b].max() for b in batches]) < sizes.max() - 5
    again = size_sorted_batches(sizes, 128, np.random.default_rng(2))
    assert [b.tolist() for b in again] != [b.tolist() for b in batches]  # shuffled order


def test_curriculum_source_draws_the_current_level_and_replays_earlier_ones():
    from hltl_env.rl.multitask import CurriculumSource
    from hltl_env.spec.model import load_spec

    specs = [load_spec(s) for s in TINY]
    src = CurriculumSource([[specs[0]], [specs[1]]], {"r1": specs[1].agents["r1"],
                                                      "r2": specs[1].agents["r2"]},
                           "supermarket_regions", 4, level=0, replay=0.3)
    rng = np.random.default_rng(0)
    assert {src.sample(rng).name for _ in range(50)} == {"tiny_seq"}
    src.set_level(1)
    names = [src.sample(rng).name for _ in range(400)]
    assert 0.2 < names.count("tiny_seq") / 400 < 0.4  # the replay share
    with pytest.raises(HLTLError, match="levels are 0..1"):
        src.set_level(2)


def test_a_checkpoint_path_that_cannot_be_written_fails_before_training(tmp_path, monkeypatch):
    """``train_multitask`` to a path that is a directory: an ``OutputError`` naming it, before
    any env is built or step trained (not at the first save, minutes later)."""
    from hltl_env.files import OutputError
    from hltl_env.rl import multitask as mt
    from hltl_env.rl import vec
    from hltl_env.spec.model import load_spec
    from hltl_env.spec.sample import DEFAULT_TEAM

    def no_env(*args, **kwargs):
        raise AssertionError("the env was built before the output path was checked")

    monkeypatch.setattr(vec, "MarketVecEnv", no_env)
    (tmp_path / "m.zip").mkdir()
    source = mt.CurriculumSource([[load_spec(s) for s in TINY]], DEFAULT_TEAM,
                                 "supermarket_regions", max_nodes=5)
    kw = {"map": "supermarket_regions", "action_mode": "option", "max_steps": 45}
    with pytest.raises(OutputError, match="m.zip: it is a directory"):
        mt.train_multitask(source, kw, 10**9, tmp_path / "m", mt.Curriculum(), n_envs=4,
                           eval_every=0, progress=False)
