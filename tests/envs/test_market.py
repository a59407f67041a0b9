"""HLTLMarket-v0 (joint Gymnasium env) and its vector twin: conformance, determinism, the
vector-vs-single differential, task semantics end to end, and a random-policy soak."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hltl_env  # noqa: F401 -- registers HLTLMarket-v0
from hltl_env.envs import (
    ENV_ID,
    HLTLMarketEnv,
    HLTLMarketVectorEnv,
    InvalidActionError,
    MarketCore,
    register_envs,
)
from hltl_env.envs.core import NODE_FEATURES
from hltl_env.errors import HLTLError
from hltl_env.planning.generate import generate
from hltl_env.spec import INACTIVE, PENDING
from tests.envs.scripted import (
    COMBOS,
    SEMANTICS,
    UNLIMITED,
    action_to,
    assert_same,
    core,
    run_phases,
    stay,
    world,
)

register_envs()  # until hltl_env/__init__.py calls it

NODE_KEYS = ("node_state", "node_distance", "node_status", "node_active", "node_progress")
INFO_KEYS = (*NODE_KEYS, "success", "violation", "invalid_move", "blocked", "step")


def events_by_step(steps):
    return {(node, what): t for t, (_, _, _, info) in enumerate(steps, 1)
            for node, what in info["events"]}


# -- conformance -------------------------------------------------------------------------------


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("spec, map", COMBOS)
def test_passes_gymnasium_check_env(spec, map, semantics):
    env = gym.make(ENV_ID, spec=spec, map=map, render_mode="ansi", semantics=semantics)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings are failures here
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("spec, map", [*COMBOS, ("seq", "supermarket")])
def test_same_seed_and_actions_give_identical_trajectories(spec, map, semantics):
    def rollout():
        env = HLTLMarketEnv(core=core(spec, map, max_steps=60, semantics=semantics))
        env.action_space.seed(3)
        out = [env.reset(seed=11)]
        for _ in range(150):
            step = env.step(env.action_space.sample())
            out.append(step)
            if step[2] or step[3]:
                out.append(env.reset())
        return out

    a, b = rollout(), rollout()
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert_same(list(x), list(y))


def test_make_by_id_and_by_module_prefix_and_make_vec_by_vector_entry_point():
    env = gym.make("hltl_env:HLTLMarket-v0", spec="opp_task2", map="supermarket_regions")
    assert isinstance(env.unwrapped, HLTLMarketEnv) and env.unwrapped.hltl_spec.name == "opp_task2"
    assert env.unwrapped.spec.id == ENV_ID  # gym.make owns env.spec; the H-LTL spec is hltl_spec
    envs = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point",
                        spec="opp_task2", map="supermarket_regions")
    assert isinstance(envs.unwrapped, HLTLMarketVectorEnv) and envs.num_envs == 3
    obs, info = envs.reset(seed=0)
    K = len(envs.unwrapped.node_ids)
    assert obs["observation"].shape == (3, 2 + 4 * K + 1)
    assert info["node_active"].shape == (3, K) and info["node_active"].dtype == np.int8
    assert envs.observation_space.contains(obs)
    envs.close()


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_semantics_reaches_the_monitor_of_every_env(semantics):
    from hltl_env.envs import parallel_env

    kw = {"spec": "opp_task2", "map": "supermarket_regions", "semantics": semantics}
    env = gym.make(ENV_ID, **kw)
    assert env.unwrapped.core.semantics == env.unwrapped.monitor.semantics == semantics
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", **kw)
    assert envs.unwrapped.monitor.semantics == semantics
    assert parallel_env(**kw).monitor.semantics == semantics
    assert HLTLMarketEnv(spec="opp_task2").core.semantics == "activation"  # the default


def test_unknown_semantics_is_a_clear_error_in_every_env():
    from hltl_env.envs import parallel_env

    for make in (lambda: gym.make(ENV_ID, semantics="strict"),
                 lambda: gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                                      semantics="strict"),
                 lambda: parallel_env(semantics="strict")):
        with pytest.raises(HLTLError, match="unknown semantics 'strict' .*activation, event"):
            make()


def test_reset_info_and_step_info_carry_the_per_node_breakdown():
    env = HLTLMarketEnv(core=core("opp_task1"))
    _, info = env.reset(seed=0)
    assert info["node_ids"] == env.hltl_spec.node_ids
    for key in INFO_KEYS:
        assert key in info
    K = len(env.hltl_spec.node_ids)
    for key in NODE_KEYS:
        assert isinstance(info[key], tuple) and len(info[key]) == K, key
    assert info["node_active"] == tuple(int(s == PENDING) for s in info["node_status"])
    assert info["invalid_move"].shape == (3,)
    assert not info["success"] and not info["violation"] and info["events"] == ()
    _, _, _, _, info = env.step(np.zeros(3, dtype=int))
    assert info["step"] == 1 and set(INFO_KEYS) <= set(info)


def test_masked_out_move_keeps_the_robot_in_place_and_is_flagged():
    env = HLTLMarketEnv(core=core("opp_task1"))
    env.reset(seed=0, options={"start": {"r1": "0,0", "r2": "3,2", "r3": "5,5"}})
    w, v, u = env.world, env.world.node("0,0"), env.world.node("3,2")
    bad = int(np.flatnonzero(w.neighbors[v] < 0)[0]) + 1  # a corner lacks two neighbours
    obs, _, _, _, info = env.step(np.array([bad, 1, 0]))
    assert env.positions[0] == v and env.positions[1] == w.neighbors[u, 0]
    assert list(info["invalid_move"]) == [True, False, False]
    assert obs["action_mask"][bad] == 0 and env.action_masks()[bad] == False  # noqa: E712


def test_action_outside_the_space_raises_a_clear_error():
    env = HLTLMarketEnv(core=core("opp_task1"))
    with pytest.raises(HLTLError, match="reset"):
        env.step(np.zeros(3, dtype=int))
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match=r"agent r2: action 9 is not in Discrete\(5\)"):
        env.step(np.array([0, 9, 0]))
    with pytest.raises(InvalidActionError, match="one int per agent"):
        env.step(np.array([0, 1]))


def test_action_masks_is_the_flat_mask_maskable_ppo_expects():
    env = HLTLMarketEnv(core=core("opp_task1"))
    obs, _ = env.reset(seed=1)
    m = env.action_masks()
    assert m.dtype == bool and m.shape == (int(env.action_space.nvec.sum()),)
    assert (m == obs["action_mask"].astype(bool)).all()
    assert (obs["action_mask"].reshape(3, 5)[:, 0] == 1).all()  # stay is always valid
    assert (env.state() == obs["observation"]).all()


def test_episode_is_truncated_at_max_steps():
    env = HLTLMarketEnv(core=core("opp_task1", max_steps=7))
    obs, _ = env.reset(seed=0)
    steps = stay(env, 7)
    assert [s[2] for s in steps] == [False] * 6 + [True]
    assert not any(s[1] for s in steps)
    assert env.state()[-1] == 1.0


def test_region_actions_reach_the_region():
    env = HLTLMarketEnv(spec="opp_task2", action_mode="region")
    env.reset(seed=0)
    furniture = env.world.region_names.index("furniture") + 1
    d = env.world.region_distance(env.positions[0], "furniture")
    for _ in range(d):
        env.step(np.array([furniture]))
    assert "furniture" in env.world.regions_of(env.positions[0])


# -- semantics end to end (specs written here: tests.envs.scripted.INLINE) ----------------------


def node_view(env, info, obs):
    """Per node id: (status, active flag of info, active flag of the observation, progress)."""
    c = env.unwrapped.core
    base, f = c.pos_size, len(NODE_FEATURES)
    o = obs["observation"]
    return {n: (info["node_status"][k], info["node_active"][k], float(o[base + f * k]),
                float(o[base + f * k + 3])) for k, n in enumerate(c.node_ids)}


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_a_sequence_counts_its_second_step_only_after_the_first_under_activation(semantics):
    # t1 = F(t1_1 & F t1_2) & F t1_3: r1 does t1_2's errand (pet, then packing) first
    env = HLTLMarketEnv(core=core("seq", UNLIMITED, semantics=semantics))
    obs, info = env.reset(seed=0)
    view = node_view(env, info, obs)
    if semantics == "activation":
        assert view["t1_2"] == (INACTIVE, 0, 0.0, 0.0) and view["t1_1"][:3] == (PENDING, 1, 1.0)
    else:
        assert all(v[:3] == (PENDING, 1, 1.0) for v in view.values())
    steps = run_phases(env, [{"r1": "pet"}, {"r1": "packing"}])
    if semantics == "event":  # t1_2 done before t1_1: the root can no longer hold
        r, term, _, info = steps[-1]
        assert term and info["violation"] and ("t1_2", "done") in info["events"]
        assert sum(s[0] for s in steps) <= 0.0
        return
    # neither counts nor harms: no event, t1_2 stays inactive (the reward's travel term follows
    # r1's distance to grocery, t1_1's region, which the automata do not see)
    ids = env.hltl_spec.node_ids
    assert not events_by_step(steps)
    assert all(s[3]["node_status"][ids.index("t1_2")] == INACTIVE for s in steps)
    total = sum(s[0] for s in steps)
    steps = run_phases(env, [{"r1": "grocery"}])
    assert events_by_step(steps) == {("t1_1", "done"): len(steps)}
    assert steps[-1][3]["node_active"][ids.index("t1_2")] == 1
    steps += run_phases(env, [{"r1": "pet"}, {"r1": "packing"}, {"r2": "outdoor"}])
    r, term, _, info = steps[-1]
    assert term and info["success"]
    done = {n for (n, what) in events_by_step(steps) if what == "done"}
    assert done == {"t1", "t1_1", "t1_2", "t1_3", "t1_3_1"}
    # progress telescopes to R(s_0) + 1 on success: more than 1, at most 1 per node + 1
    total += sum(s[0] for s in steps)
    assert 1.0 < total <= len(ids) + 1
    k = ids.index("t1_3_2")
    assert info["node_status"][k] == INACTIVE and info["node_progress"][k] == 0.0


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_an_alternative_done_resets_the_other_branch_and_pays_its_progress_back(semantics):
    env = HLTLMarketEnv(core=core("seq", UNLIMITED, semantics=semantics))
    env.reset(seed=0)
    steps = run_phases(env, [{"r2": "health"}])  # half of t1_3_2
    ids = env.hltl_spec.node_ids
    k = ids.index("t1_3_2")
    assert steps[-1][3]["node_progress"][k] == 0.5
    steps += run_phases(env, [{"r2": "outdoor"}])  # t1_3_1, so t1_3, done
    obs, info = env._obs(), steps[-1][3]
    assert {("t1_3_1", "done"), ("t1_3", "done")} <= set(info["events"])
    view = node_view(env, info, obs)
    if semantics == "activation":
        assert view["t1_3_2"] == (INACTIVE, 0, 0.0, 0.0)
        # the detour through health nets 0: the reward is what going to outdoor at once pays
        direct = HLTLMarketEnv(core=core("seq", UNLIMITED, semantics=semantics))
        direct.reset(seed=0)
        straight = run_phases(direct, [{"r2": "outdoor"}])
        assert sum(s[0] for s in steps) == pytest.approx(sum(s[0] for s in straight))
    else:
        assert view["t1_3_2"] == (PENDING, 1, 1.0, 0.5)


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_one_alternative_failing_is_not_the_end_and_both_failing_is(semantics):
    # t1 = F t1_1 | F t1_2 with t1_i = !pet_ri U packing_ri: both active at once as vetoes
    env = HLTLMarketEnv(core=core("veto", UNLIMITED, semantics=semantics))
    env.reset(seed=0)
    steps = run_phases(env, [{"r1": "pet"}])
    assert events_by_step(steps) == {("t1_1", "failed"): len(steps)} and not steps[-1][1]
    steps = run_phases(env, [{"r2": "packing"}])
    r, term, _, info = steps[-1]
    assert term and info["success"] and ("t1_2", "done") in info["events"]
    env.reset(seed=0)
    steps = run_phases(env, [{"r1": "pet"}, {"r2": "pet"}])
    r, term, _, info = steps[-1]
    assert term and info["violation"] and ("t1", "failed") in info["events"]
    assert sum(s[0] for s in steps) <= 0.0  # a failed episode earns at most 0


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_leaving_a_waiting_region_restarts_the_attempt_without_failing(semantics):
    # F(furniture_r1 & (furniture_r1 U furniture_r2)): r1 leaving breaks this attempt only
    spec = {"name": "wait", "map": "supermarket",
            "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}}, "root": "t1",
            "nodes": {"t1": "F(furniture_r1 & (furniture_r1 U furniture_r2))"}}
    env = HLTLMarketEnv(core=MarketCore(spec, map=world(UNLIMITED), semantics=semantics))
    env.reset(seed=3)
    steps = run_phases(env, [{"r1": "furniture"}])
    assert steps[-1][3]["node_state"][0] != 0
    w, v = env.world, env.positions[0]
    out = next(u for u in w.neighbors[v] if u >= 0 and not w.regions_of(u))
    _, r, term, _, info = env.step(np.array([action_to(w, v, out), 0]))
    assert r == 0.0  # waiting and not-yet-started are equally far from acceptance
    assert info["node_state"][0] == 0 and info["node_status"][0] == PENDING and not term
    steps = run_phases(env, [{"r2": "furniture"}, {"r1": "furniture"}])
    assert steps[-1][3]["success"]


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_regions_map_walking_out_of_the_dock_does_not_count_as_returning_to_it(semantics):
    # "F(!dock_r1 & F dock_r1)" must not fire on the way out: every dock node of the region
    # map is joined inside the dock (a corridor node between dock.s and dock.n would be a trap)
    spec = {"name": "back", "map": "supermarket_regions", "agents": {"r1": {"start": "dock"}},
            "root": "t1", "nodes": {"t1": "F t1_1 & F t1_2", "t1_1": "F(!dock_r1 & F dock_r1)",
                                    "t1_2": "F grocery_r1"}}
    env = HLTLMarketEnv(spec=spec, semantics=semantics)
    env.reset(seed=0, options={"start": {"r1": "dock.s"}})
    steps = run_phases(env, [{"r1": "grocery"}])
    assert events_by_step(steps) == {("t1_2", "done"): len(steps)}
    steps = run_phases(env, [{"r1": "dock"}])
    assert steps[-1][3]["success"]


@pytest.mark.parametrize("reward", ["sparse", "potential"])
@pytest.mark.parametrize("semantics", SEMANTICS)
def test_sparse_and_potential_rewards_on_a_scripted_success(reward, semantics):
    env = HLTLMarketEnv(core=core("seq", UNLIMITED, reward=reward, gamma=0.9,
                                  semantics=semantics))
    env.reset(seed=3)
    steps = run_phases(env, [{"r1": "grocery"}, {"r1": "pet"}, {"r1": "packing"},
                             {"r2": "health"}, {"r2": "outdoor"}])
    assert steps[-1][3]["success"]
    rewards = [s[0] for s in steps]
    if reward == "sparse":
        assert rewards[-1] == 1.0 and not any(rewards[:-1])
        return
    # r = gamma * Phi(s') - Phi(s) (+1 at success), Phi = 0 at letter 0 and at termination:
    # the shaping telescopes away at the env's gamma, so success is worth gamma ** (T - 1)
    discounted = sum(0.9 ** t * r for t, r in enumerate(rewards))
    assert discounted == pytest.approx(0.9 ** (len(rewards) - 1), abs=1e-9)
    assert any(r != 0 for r in rewards[:-1])  # it pays on the way


# -- the vector env ----------------------------------------------------------------------------


@pytest.mark.parametrize("spec, map", [*COMBOS, ("seq", "supermarket"),
                                       ("veto", "supermarket_regions")])
@pytest.mark.parametrize("reward", ["progress", "potential"])
@pytest.mark.parametrize("semantics", SEMANTICS)
def test_vector_env_equals_n_single_envs_step_for_step_across_auto_resets(spec, map, reward,
                                                                          semantics):
    c = core(spec, map, max_steps=30, reward=reward, semantics=semantics)
    assert_vector_env_equals_single_envs(c, N=5, steps=120)


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
@pytest.mark.parametrize("reward", ["progress", "potential"])
@pytest.mark.parametrize("semantics", SEMANTICS)
def test_vector_env_equals_single_envs_on_a_spec_of_more_than_63_atoms(reward, semantics):
    # 30 robots, 90 leaves: 78 atoms, a letter of two words in the compiled monitor; half the
    # robots start in the pet section, whose atoms are the second word's
    start = {f"r{i + 1}": "pet" if i % 2 else "grocery" for i in range(30)}
    c = MarketCore(generate(30, 90, seed=0), map=world(UNLIMITED), max_steps=25,
                   reward=reward, semantics=semantics, start=start)
    assert len(c.compiled.atoms) > 63 and c.compiled.atoms[64].startswith("pet_")
    seen = []
    vec = assert_vector_env_equals_single_envs(
        c, N=3, steps=60, each=lambda v: seen.append(v.monitor.atoms[:, 1].copy()))
    assert vec.monitor.atoms.shape == (3, 2)
    letters = {x for xs in seen for x in xs.tolist()}
    if semantics == "activation":
        assert len(letters) > 5  # second-word atoms came and went
    else:  # (out-of-order leaves at letter 0 end most episodes at once: resets read them)
        assert letters - {0}


def assert_vector_env_equals_single_envs(c, N, steps, each=None):
    """N single envs beside one vector env of N, on random actions, across auto-resets;
    ``each(vec)`` after every step."""
    vec = HLTLMarketVectorEnv(num_envs=N, core=c)
    singles = [HLTLMarketEnv(core=c) for _ in range(N)]
    rng = np.random.default_rng(1)
    vo, vi = vec.reset(seed=40)
    assert vec.observation_space.contains(vo)
    out = [singles[i].reset(seed=40 + i) for i in range(N)]
    prev, resets = [False] * N, 0

    def compare(i, o, r, term, trunc, info, vo, vr, vterm, vtrunc, vi):
        assert_same(o, {k: v[i] for k, v in vo.items()}, f"env {i} obs")
        assert r == vr[i]  # bit for bit, every reward mode
        assert (term, trunc) == (vterm[i], vtrunc[i])
        for k in NODE_KEYS:  # the single env's tuples, batched in the vector env's dtypes
            assert isinstance(info[k], tuple), k
            assert_same(np.array(info[k], dtype=vi[k].dtype), vi[k][i], f"env {i} info.{k}")
        rest = INFO_KEYS[len(NODE_KEYS):]
        assert_same({k: info[k] for k in rest}, {k: vi[k][i] for k in rest}, f"env {i} info")
        ev = [(c.node_ids[k], "done" if e == 1 else "failed")
              for k, e in enumerate(vi["node_event"][i]) if e]
        assert sorted(ev) == sorted(info["events"])

    zeros = np.zeros(N)
    for i, (o, info) in enumerate(out):
        info["invalid_move"] = np.zeros(c.num_agents, bool)
        compare(i, o, 0.0, False, False, info, vo, zeros, zeros, zeros, vi)
    for _ in range(steps):
        a = rng.integers(0, c.num_actions, (N, c.num_agents))
        vo, vr, vterm, vtrunc, vi = vec.step(a)
        if each is not None:
            each(vec)
        for i in range(N):
            if prev[i]:  # NextStep auto-reset: this step is the reset
                o, info = singles[i].reset()
                info["invalid_move"] = np.zeros(c.num_agents, bool)
                r, term, trunc = 0.0, False, False
                resets += 1
            else:
                o, r, term, trunc, info = singles[i].step(a[i])
            compare(i, o, r, term, trunc, info, vo, vr, vterm, vtrunc, vi)
            prev[i] = term or trunc
    assert resets >= N  # auto-resets were exercised
    return vec


@pytest.mark.parametrize("map, start", [
    ("supermarket", None),
    ("supermarket_regions", {"r1": "grocery", "r2": "grocery", "r3": "grocery"}),  # 2 cells
    ("supermarket", {"r1": "dock", "r2": "0,0", "r3": "dock"}),  # a fixed node and a region
])
def test_compiled_start_draw_equals_the_single_envs_draw(map, start):
    from hltl_env.envs.kernel import sample_start

    c = MarketCore("opp_task1", map=map, start=start)
    flat, out = c.flat_start_groups(), np.zeros(c.num_agents, dtype=np.int64)
    rng = np.random.default_rng(0)
    for key in rng.integers(0, 2**63, size=50, dtype=np.uint64):
        for episode in (0, 1, 7):
            sample_start(key, episode, out, flat)
            assert out.tolist() == c.sample_one(int(key), episode)


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
def test_vector_env_counts_steps_as_the_single_env_when_letter_zero_ends_the_episode():
    # the root holds in the dock, where the robot starts: the episode ends at the first step
    spec = {"name": "t", "map": "supermarket_regions", "agents": {"r1": {"start": "dock"}},
            "root": "t1", "nodes": {"t1": "F dock_r1"}}
    c = MarketCore(spec)
    vec, one = HLTLMarketVectorEnv(num_envs=1, core=c), HLTLMarketEnv(core=c)
    vec.reset(seed=0)
    _, info = one.reset(seed=0)
    assert info["success"]
    stay = np.zeros((1, 1), dtype=int)
    for phase in ("end", "auto-reset", "end"):
        vo, vr, vterm, _, vi = vec.step(stay)
        if phase == "end":
            o, r, term, _, info = one.step(stay[0])
        else:
            (o, info), r, term = one.reset(), 0.0, False
        assert (vr[0], vterm[0], vi["step"][0]) == (r, term, info["step"]), phase
        assert vo["observation"][0].tolist() == o["observation"].tolist(), phase


def test_vector_env_reset_mask_resets_only_the_masked_envs_and_seeds_lists_work():
    c = core("opp_task1", "supermarket_regions")
    vec = HLTLMarketVectorEnv(num_envs=4, core=c)
    vec.reset(seed=[5, 6, 7, 8])
    one = HLTLMarketEnv(core=c)
    one.reset(seed=7)
    assert list(vec.positions[2]) == one.positions
    for _ in range(3):
        vec.step(np.zeros((4, 3), dtype=int))
    before = vec.positions.copy()
    obs, info = vec.reset(options={"reset_mask": np.array([False, True, False, False])})
    assert (vec.positions[[0, 2, 3]] == before[[0, 2, 3]]).all()
    assert info["step"].tolist() == [3, 0, 3, 3]


def test_vector_env_observations_are_fresh_arrays_and_copy_false_hands_out_a_read_only_view():
    # the env keeps one observation buffer and rewrites only the rows the monitor changed: a
    # kept observation must not change under later steps, nor a caller's write leak into them
    c = core("opp_task1", max_steps=20)
    fresh, shared = (HLTLMarketVectorEnv(num_envs=4, core=c, copy=cp) for cp in (True, False))
    kept = []
    rng = np.random.default_rng(0)
    for step in range(60):
        if step % 25 == 0:
            mask = None if step == 0 else {"reset_mask": np.array([True, False, True, False])}
            (fo, _), (so, _) = fresh.reset(seed=0, options=mask), shared.reset(seed=0,
                                                                                options=mask)
        else:
            a = rng.integers(0, c.num_actions, (4, c.num_agents))
            fo, so = fresh.step(a)[0], shared.step(a)[0]
        assert fo["observation"].flags.writeable and not so["observation"].flags.writeable
        assert_same(fo, so, f"step {step}")
        fo["observation"][:] = -1.0  # the caller's array: the env does not read it back
        kept.append((fo["observation"], so["observation"].copy()))
    assert all((o == -1.0).all() for o, _ in kept)
    assert not all((kept[0][1] == x).all() for _, x in kept[1:])  # the view did move on


def test_vector_env_rejects_actions_outside_the_space():
    vec = HLTLMarketVectorEnv(num_envs=2, core=core("opp_task1"))
    vec.reset(seed=0)
    with pytest.raises(InvalidActionError, match="shape"):
        vec.step(np.zeros((2, 2), dtype=int))
    with pytest.raises(InvalidActionError, match=r"env 1, agent r3: action 7"):
        vec.step(np.array([[0, 0, 0], [0, 0, 7]]))


# -- soak --------------------------------------------------------------------------------------


@pytest.mark.parametrize("spec, map", COMBOS)
def test_random_policy_soak_stays_inside_the_spaces(spec, map):
    """200k random steps in total over the six configurations: 32k vectorised + 1.5k single."""
    c = core(spec, map, max_steps=200)
    vec = HLTLMarketVectorEnv(num_envs=256, core=c)
    obs, _ = vec.reset(seed=hash((spec, map)) % 1000)
    vec.action_space.seed(0)
    space = vec.observation_space
    for _ in range(125):
        obs, r, term, trunc, info = vec.step(vec.action_space.sample())
        assert space.contains(obs) and np.isfinite(r).all()
    env = HLTLMarketEnv(core=c)
    obs, _ = env.reset(seed=1)
    env.action_space.seed(1)
    for _ in range(1500):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        if term or trunc:
            obs, _ = env.reset()
