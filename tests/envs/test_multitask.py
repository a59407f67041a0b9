"""Envs that draw a new spec at every reset (``spec=SpecSource``) and the vector env's pool."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import hltl_env  # noqa: F401 -- registers HLTLMarket-v0
from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv, parallel_env
from hltl_env.errors import HLTLError
from hltl_env.spec.source import SpecList

SMALL = {"name": "small_r2", "map": "supermarket_regions", "agents": {"r2": {"start": "dock"}},
         "root": "t1", "nodes": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F grocery_r2",
                                 "t1_2": "F packing_r2"}}
EITHER = {"name": "either_r1", "map": "supermarket_regions",
          "agents": {"r1": {"start": "dock"}, "r3": {"start": "dock"}}, "root": "t1",
          "nodes": {"t1": "F t1_1 | F t1_2", "t1_1": "F pet_r1", "t1_2": "F(health_r1 & health_r3)"}}


def source(mp: str = "supermarket_regions") -> SpecList:
    return SpecList(["opp_task1", "opp_task2", "opp_task3", SMALL | {"map": mp},
                     EITHER | {"map": mp}], map=mp)


def random_actions(rng: np.random.Generator, mask: np.ndarray, N: int, A: int) -> np.ndarray:
    m = mask.reshape(N, A, -1)
    return (rng.random(m.shape) * m).argmax(-1)


def test_single_env_draws_a_spec_per_reset_with_fixed_spaces():
    src = source()
    env = HLTLMarketEnv(spec=src)
    space = env.observation_space
    assert space["observation"].shape == (2 * 3 + 4 * src.max_nodes + 1,)
    seen = set()
    obs, info = env.reset(seed=1)
    for _ in range(40):
        assert space.contains(obs)
        seen.add(info["spec"])
        assert env.hltl_spec.name == info["spec"]
        obs, info = env.reset()
    assert seen == {s.name for s in src.specs}
    # padded node entries are 0; a spec with fewer robots keeps the others in the world
    obs, info = env.reset(options={"spec": "small_r2"})
    K = 3
    assert not obs["observation"][6 + 4 * K:-1].any()
    assert env.unwrapped.core.for_spec(SMALL).agent_ids == ("r1", "r2", "r3")
    assert list(env.unwrapped.core.for_spec(SMALL).named) == [False, True, False]


def test_a_one_spec_source_names_its_spec_before_the_first_reset():
    # a recorder or ``hltl run`` reads ``hltl_spec`` before resetting; with one spec it is known
    for make in (lambda s: HLTLMarketEnv(spec=s), lambda s: parallel_env(spec=s)):
        env = make(SpecList([SMALL]))
        before = env.hltl_spec
        assert before is not None and before.agent_ids == ("r2",)
        env.reset(seed=0)
        assert env.hltl_spec is before
        assert make(source()).hltl_spec is None  # several specs: known only at reset


def test_seeded_resets_reproduce_the_spec_sequence():
    def names(seed):
        env = HLTLMarketEnv(spec=source())
        out = [env.reset(seed=seed)[1]["spec"]]
        out += [env.reset()[1]["spec"] for _ in range(15)]
        return out

    assert names(4) == names(4)
    assert names(4) != names(5)


def test_compiled_cores_are_cached_by_content():
    src = source()
    env = HLTLMarketEnv(spec=src)
    core = env.unwrapped.core
    a = core.for_spec(SMALL)
    renamed = core.for_spec(SMALL | {"name": "another_name"})
    assert a is renamed and a.compiled is renamed.compiled
    assert core.for_spec("opp_task1") is not a


def test_fixed_spec_refuses_a_spec_option():
    env = HLTLMarketEnv(spec="opp_task2")
    with pytest.raises(HLTLError, match="SpecSource"):
        env.reset(options={"spec": "opp_task1"})


@pytest.mark.parametrize("mp", ["supermarket_regions", "supermarket"])
@pytest.mark.parametrize("action_mode", ["option", "neighbor", "region"])
@pytest.mark.parametrize("observation_mode", ["graph", "flat"])
def test_pool_row_equals_single_env_with_the_same_specs(mp, action_mode, observation_mode):
    """Sub-env i of the pooled vector env = a single env given the same spec sequence (from
    ``info["spec"]``) and actions: every observation array, reward and end, across resets."""
    src, N = source(mp), 5
    kw = dict(spec=src, action_mode=action_mode, observation_mode=observation_mode,
              max_steps=40)
    venv = HLTLMarketVectorEnv(num_envs=N, **kw)
    obs, info = venv.reset(seed=3)
    names = venv.pool_names
    singles = [HLTLMarketEnv(**kw) for _ in range(N)]
    outs = [e.reset(seed=3 + i, options={"spec": names[info["spec"][i]]})[0]
            for i, e in enumerate(singles)]
    rng, done, resets = np.random.default_rng(0), np.zeros(N, bool), 0
    for _ in range(150):
        for i in range(N):
            for k, v in outs[i].items():
                assert np.array_equal(obs[k][i], v), (k, i)
        a = random_actions(rng, obs["action_mask"], N, 3)
        obs, r, te, tr, info = venv.step(a)
        for i, e in enumerate(singles):
            if done[i]:
                outs[i], _ = e.reset(options={"spec": names[info["spec"][i]]})
                assert r[i] == 0
                resets += 1
            else:
                outs[i], ri, tei, tri, inf = e.step(a[i])
                assert (ri, tei, tri) == (r[i], te[i], tr[i])
                assert inf["success"] == info["success"][i]
        done = te | tr
    assert resets >= 3


def test_pool_is_bounded_and_refreshed():
    """A source larger than the pool: the pool samples ``pool_size`` specs and replaces one
    every ``pool_refresh`` resets; retired slots drain, the slot count stays bounded."""
    specs = ["opp_task1", "opp_task2", "opp_task3"] + [
        SMALL | {"name": f"s{j}", "nodes": {**SMALL["nodes"], "t1_1": f"F {r}_r2"}}
        for j, r in enumerate(("grocery", "health", "outdoor", "pet", "furniture"))]
    src = SpecList(specs, map="supermarket_regions")
    N = 8
    venv = HLTLMarketVectorEnv(num_envs=N, spec=src, pool_size=3, pool_refresh=2, max_steps=5)
    obs = venv.reset(seed=0)[0]
    pool = venv.pool
    assert len(pool.live) == 3 and pool.sampled and pool.resets == N
    first = list(pool.names)
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(60):
        obs, *_ , info = venv.step(random_actions(rng, obs["action_mask"], N, 3))
        seen.update(venv.pool_names[s] for s in info["spec"])
        assert len(pool.slots) <= pool.size + pool.max_retired
        assert len(pool.live) == pool.size
        assert pool.count.sum() == N
        for s, slot in enumerate(pool.slots):
            assert slot.rows == (pool.slot_of == s).sum()
    assert pool.names != first
    assert len(seen) > 3


def test_pool_slot_grows_when_all_rows_draw_it():
    src = SpecList(["opp_task2"])
    N = 40
    venv = HLTLMarketVectorEnv(num_envs=N, spec=src, max_steps=3)
    obs, _ = venv.reset(seed=0)
    assert venv.pool.slots[0].capacity >= N
    rng = np.random.default_rng(1)
    for _ in range(10):
        obs, r, te, tr, info = venv.step(random_actions(rng, obs["action_mask"], N, 1))
    assert (info["spec"] == 0).all()


def test_make_and_make_vec_with_a_source():
    src = source()
    env = gym.make("HLTLMarket-v0", spec=src, observation_mode="graph", action_mode="option")
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and "spec" in info
    venv = gym.make_vec("HLTLMarket-v0", num_envs=4, vectorization_mode="vector_entry_point",
                        spec=src, action_mode="option", observation_mode="graph")
    obs, info = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    assert info["spec"].shape == (4,)


@pytest.mark.parametrize("observation_mode", ["flat", "graph"])
def test_gymnasium_check_env_with_a_source(observation_mode):
    check_env(HLTLMarketEnv(spec=source(), observation_mode=observation_mode,
                            action_mode="option"), skip_render_check=True)


@pytest.mark.parametrize("observation_mode", ["flat", "graph"])
def test_parallel_api_with_a_source(observation_mode):
    env = parallel_env(spec=source(), observation_mode=observation_mode, action_mode="option",
                       max_steps=30)
    parallel_api_test(env, num_cycles=60)
    obs, infos = env.reset(seed=0)
    assert {infos[a]["spec"] for a in env.agents} == {env.hltl_spec.name}
    if observation_mode == "graph":
        assert obs["r2"]["agent"].tolist() == [0, 1, 0]


def test_bad_pool_arguments_are_refused():
    with pytest.raises(HLTLError, match="pool_size"):
        HLTLMarketVectorEnv(num_envs=2, spec=source(), pool_size=0)
    with pytest.raises(HLTLError, match="observation_mode"):
        HLTLMarketEnv(spec=source(), observation_mode="image")


def test_pooled_vector_env_pickles_and_deep_copies():
    import copy
    import pickle

    venv = HLTLMarketVectorEnv(num_envs=4, spec=source(), observation_mode="graph",
                               action_mode="option")
    obs, _ = venv.reset(seed=0)
    a = np.zeros((4, 3), dtype=np.int64)
    for twin in (copy.deepcopy(venv), pickle.loads(pickle.dumps(venv))):
        base = copy.deepcopy(venv)
        for _ in range(20):
            o1, r1, *_ = base.step(a)
            o2, r2, *_ = twin.step(a)
            assert np.array_equal(r1, r2)
            assert all(np.array_equal(o1[k], o2[k]) for k in o1)


def test_seeded_sampled_pool_is_reproducible():
    specs = ["opp_task1", "opp_task2", "opp_task3", SMALL, EITHER]
    src = SpecList(specs, map="supermarket_regions")

    def trace(seed):
        venv = HLTLMarketVectorEnv(num_envs=6, spec=src, pool_size=2, pool_refresh=3,
                                   max_steps=8)
        obs, info = venv.reset(seed=seed)
        rng, out = np.random.default_rng(0), []
        for _ in range(30):
            obs, r, *_, info = venv.step(random_actions(rng, obs["action_mask"], 6, 3))
            out.append(([venv.pool_names[s] for s in info["spec"]], r.tolist()))
        return out

    assert trace(1) == trace(1)
    assert trace(1) != trace(2)
