"""Issue 16 (hardening) in the envs: copies that step as the original, clear errors for every bad
argument, option and action, and PettingZoo's own suites without avoidable warnings.

Targeted regressions first (each failed before the fix), then a hypothesis suite over
constructor kwargs, reset seeds and options and step actions. Sizes are bounded (at most four
sub-envs, eight steps), so every case is quick; nothing asserts time.
"""

from __future__ import annotations

import copy
import math
import pickle
import threading
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test

import hltl_env  # noqa: F401 -- registers HLTLMarket-v0 and the viz render modes
from hltl_env.envs import (
    HLTLMarketEnv,
    HLTLMarketVectorEnv,
    MarketParallelEnv,
    env,
    parallel_env,
    register_renderer,
)
from hltl_env.envs import parallel as parallel_module
from hltl_env.envs import render as render_module
from hltl_env.envs.core import ACTION_MODES, UnknownArgumentError
from hltl_env.errors import HLTLError
from hltl_env.spec import REWARDS
from hltl_env.spec.monitor import SEMANTICS
from tests.envs.scripted import INLINE, core

AGENT_NAME_WARNING = "We recommend agents to be named in the format"
KINDS = ("joint", "vector", "parallel", "aec")


def make(kind: str, **kwargs):
    kwargs.setdefault("core", core("opp_task1", max_steps=40))
    if kind == "joint":
        return HLTLMarketEnv(**kwargs)
    if kind == "vector":
        return HLTLMarketVectorEnv(num_envs=3, **kwargs)
    if kind == "parallel":
        return parallel_env(**kwargs)
    return env(**kwargs)


def rollout(e, kind: str, steps: int, rng: np.random.Generator, seed: int | None = None):
    """What ``e`` returns over ``steps`` steps of ``rng``'s actions (resetting at episode ends,
    with ``seed`` first if given): a list of comparable items."""
    out = []
    if seed is not None:
        out.append(e.reset(seed=seed))
    if kind == "aec":
        for _ in range(steps):
            if not e.agents:
                e.reset()
            agent = e.agent_selection
            obs, r, term, trunc, info = e.last()
            out.append((agent, obs, r, term, trunc, info))
            e.step(None if term or trunc else int(rng.integers(0, 5)))
        return out
    for _ in range(steps):
        if kind == "joint":
            out.append(e.step(rng.integers(0, 5, size=3)))
            if out[-1][2] or out[-1][3]:
                out.append(e.reset())
        elif kind == "vector":
            out.append(e.step(rng.integers(0, 5, size=(3, 3))))
        else:
            if not e.agents:
                out.append(e.reset())
            out.append(e.step({a: int(rng.integers(0, 5)) for a in e.agents}))
    return out


def same(x, y) -> bool:
    """Deep equality of env outputs (dicts, tuples, arrays, floats)."""
    if isinstance(x, dict):
        return isinstance(y, dict) and x.keys() == y.keys() and all(same(x[k], y[k]) for k in x)
    if isinstance(x, list | tuple):
        return len(x) == len(y) and all(same(a, b) for a, b in zip(x, y, strict=True))
    if isinstance(x, np.ndarray):
        return isinstance(y, np.ndarray) and x.dtype == y.dtype and np.array_equal(x, y)
    if isinstance(x, float) and math.isnan(x):
        return isinstance(y, float) and math.isnan(y)
    return x == y


# -- pickling and deep copies ----------------------------------------------------------------

COPIES = {"pickle": lambda e: pickle.loads(pickle.dumps(e)), "deepcopy": copy.deepcopy}


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("kind", KINDS)
def test_a_copy_made_before_reset_steps_exactly_as_the_original(kind, how):
    e = make(kind)
    twin = COPIES[how](e)
    a = rollout(e, kind, 120, np.random.default_rng(1), seed=5)
    b = rollout(twin, kind, 120, np.random.default_rng(1), seed=5)
    assert same(a, b)


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("kind", KINDS)
def test_a_copy_made_mid_episode_steps_exactly_as_the_original(kind, how):
    e = make(kind)
    rollout(e, kind, 25, np.random.default_rng(0), seed=3)  # mid-episode, past a reset
    twin = COPIES[how](e)
    # the rest of the episode, later episodes (start stream, np_random) and a reseed
    a = rollout(e, kind, 120, np.random.default_rng(2))
    a += rollout(e, kind, 10, np.random.default_rng(3), seed=7)
    b = rollout(twin, kind, 120, np.random.default_rng(2))
    b += rollout(twin, kind, 10, np.random.default_rng(3), seed=7)
    assert same(a, b)


def test_a_copy_keeps_the_monitor_caches_and_shares_nothing_mutable_with_the_original():
    e = HLTLMarketEnv(core=core("opp_task1", max_steps=40))
    e.reset(seed=0)
    e.step([1, 1, 1])
    twin = pickle.loads(pickle.dumps(e))
    ep = twin._episode
    assert ep._template is ep.monitor.hstate.cache is not None  # the per-state cache survived
    twin.step([2, 2, 2])
    assert e.positions != twin.positions or e._episode.t != twin._episode.t
    assert e._episode.t == 1 and twin._episode.t == 2


def test_vector_env_copy_runs_the_compiled_kernels():
    e = HLTLMarketVectorEnv(num_envs=4, core=core("opp_task1", max_steps=10))
    e.reset(seed=0)
    twin = copy.deepcopy(e)
    assert twin.positions is not e.positions and twin.monitor is not e.monitor
    acts = np.random.default_rng(0).integers(0, 5, size=(40, 4, 3))
    for a in acts:  # across next-step auto-resets (max_steps=10)
        assert same(e.step(a), twin.step(a))


class Unpicklable:
    """A renderer holding what cannot be pickled (as Rerun's recording stream does)."""

    made = 0

    def __init__(self, env):
        Unpicklable.made += 1
        self.lock = threading.Lock()

    def render(self, frame):
        return frame.t


@pytest.mark.parametrize("kind", KINDS)
def test_an_env_whose_registered_renderer_cannot_be_pickled_copies_with_a_fresh_one(
        kind, monkeypatch):
    monkeypatch.setattr(render_module, "_FACTORIES", {})
    monkeypatch.setattr(render_module, "RENDER_MODES", list(render_module.RENDER_MODES))
    register_renderer("locked", Unpicklable)
    e = make(kind, render_mode="locked")
    e.reset(seed=0)
    before = Unpicklable.made
    for how in COPIES.values():
        twin = how(e)
        inner = twin.unwrapped if kind == "aec" else twin
        assert isinstance(inner._renderer, Unpicklable) and inner._renderer is not \
            (e.unwrapped if kind == "aec" else e)._renderer
        twin.render()
    assert Unpicklable.made == before + 2


# -- errors before reset, in reset and in step -----------------------------------------------


@pytest.mark.parametrize("kind", ("joint", "parallel", "aec"))
def test_state_and_views_before_reset_are_clear_errors(kind):
    e = make(kind, render_mode="ansi")
    with pytest.raises(HLTLError, match=r"call reset\(\) before state\(\)"):
        e.state()
    with pytest.raises(HLTLError, match=r"call reset\(\) before (frame\(\) or )?render\(\)"):
        e.render()
    with pytest.raises(HLTLError, match="call reset"):
        e.unwrapped.positions  # noqa: B018
    if kind == "aec":
        for call in (lambda: e.step(0), lambda: e.observe("r1"), e.agent_iter):
            with pytest.raises(HLTLError, match=r"call reset\(\) before"):
                call()
        with pytest.raises(HLTLError, match="call reset"):
            e.agents  # noqa: B018
        assert not hasattr(e, "agent_selection")  # still an AttributeError too
    e.reset(seed=0)
    assert e.state().shape == (e.unwrapped.core.obs_size,)


def test_vector_env_views_before_reset_are_clear_errors():
    e = make("vector")
    with pytest.raises(HLTLError, match=r"call reset\(\) before action_masks\(\)"):
        e.action_masks()
    with pytest.raises(HLTLError, match=r"call reset\(\) before frame\(\)"):
        e.frame()
    e.reset(seed=0)
    with pytest.raises(HLTLError, match="i must be an int from 0 to 2"):
        e.frame(3)
    with pytest.raises(HLTLError, match=r"call reset\(\) before action_masks\(\)"):
        make("joint").action_masks()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("options, message", [
    ({"start": "dock"}, r"start must be None or a dict from agent name .*got str 'dock'"),
    ({"start": 5}, "start must be None or a dict .*got int 5"),
    ({"start": {5: "dock"}}, r"start: unknown agent int 5 \(known: r1, r2, r3\)"),
    (5, r"reset options must be None or a dict with the keys start.*got int 5"),
    ("start", "reset options must be None or a dict"),
    ([("start", {})], "reset options must be None or a dict"),
])
def test_bad_reset_options_are_clear_errors(kind, options, message):
    e = make(kind)
    with pytest.raises(HLTLError, match=message):
        e.reset(seed=0, options=options)
    e.reset(seed=0, options={"start": {"r1": "packing"}, "ignored": 1})  # other keys: ignored


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [-1, 1.5, "7", True])
def test_bad_seeds_are_clear_errors(kind, seed):
    with pytest.raises(HLTLError, match="seed must be None"):
        make(kind).reset(seed=seed)


def test_vector_env_seed_lists_and_reset_masks_are_checked():
    e = make("vector")
    with pytest.raises(HLTLError, match="seed must be None, an int >= 0 or a list of 3"):
        e.reset(seed="abc")
    with pytest.raises(HLTLError, match="seed must be None or an int >= 0, got int -2"):
        e.reset(seed=[1, -2, 3])
    with pytest.raises(HLTLError, match="2 seeds for 3 envs"):
        e.reset(seed=[1, 2])
    with pytest.raises(HLTLError, match=r"reset_mask must be a bool array of shape \(3,\)"):
        e.reset(options={"reset_mask": [1, 0, 1]})
    e.reset(seed=[1, None, np.int64(3)], options={"reset_mask": np.array([True, False, True])})


@pytest.mark.parametrize("actions", [[0, 0, 0], (0, 0, 0), None, "r1", np.zeros(3, int)])
def test_parallel_step_takes_only_a_dict(actions):
    e = make("parallel")
    e.reset(seed=0)
    with pytest.raises(HLTLError, match=r"step\(\) takes a dict \{agent: action\} over r1, r2"):
        e.step(actions)
    e.step({"r1": 1})  # nothing was half-applied: the env steps on


# -- constructor arguments -------------------------------------------------------------------

BAD_KWARGS = [
    ({"gamma": math.nan}, r"gamma must be a number in \(0, 1\], got float nan"),
    ({"gamma": math.inf}, r"gamma must be a number in \(0, 1\]"),
    ({"gamma": 0}, r"gamma must be a number in \(0, 1\], got int 0"),
    ({"gamma": 1.01}, r"gamma must be a number in \(0, 1\]"),
    ({"gamma": -0.5}, r"gamma must be a number in \(0, 1\]"),
    ({"gamma": "0.9"}, r"gamma must be a number in \(0, 1\], got str '0.9'"),
    ({"gamma": True}, r"gamma must be a number"),
    ({"max_steps": 0}, "max_steps must be an int from 1 to 1000000000, got int 0"),
    ({"max_steps": -3}, "max_steps must be an int from 1"),
    ({"max_steps": 2.5}, "max_steps must be an int from 1 .*got float 2.5"),
    ({"max_steps": "9"}, "max_steps must be an int from 1"),
    ({"max_steps": True}, "max_steps must be an int from 1"),
    ({"max_steps": 10**12}, "max_steps must be an int from 1 to 1000000000"),
    ({"spec": 5}, "needs a spec name, a path, a mapping or a Spec, not int 5"),
    ({"spec": None}, "needs spec="),
    ({"map": 5}, "needs a map name or a path"),
    ({"reward": 5}, r"unknown reward int 5 \(allowed: progress, potential, sparse\)"),
    ({"reward": ["progress"]}, "unknown reward list"),
    ({"action_mode": None}, r"unknown action_mode NoneType None \(allowed: neighbor, region, option\)"),
    ({"semantics": 5}, r"unknown semantics int 5 \(allowed: activation, event\)"),
    ({"start": "dock"}, "start must be None or a dict"),
    ({"start": {"r1": [1]}}, "start of agent r1"),
    ({"render_mode": 5}, "render_mode must be None or a string"),
    ({"render_mode": ["ansi"]}, "render_mode must be None or a string"),
    ({"render_mode": "movie"}, "unknown render_mode 'movie'"),
    ({"renderer": 5}, r"renderer int 5 has no render\(frame\) method"),
    ({"core": 5}, "core must be a MarketCore"),
]


@pytest.mark.parametrize("cls", [HLTLMarketEnv, MarketParallelEnv, HLTLMarketVectorEnv])
@pytest.mark.parametrize("kwargs, message", BAD_KWARGS)
def test_bad_constructor_arguments_are_clear_errors(cls, kwargs, message):
    with pytest.raises(HLTLError, match=message):
        cls(**{"spec": "opp_task2", **kwargs})


@pytest.mark.parametrize("cls", [HLTLMarketEnv, MarketParallelEnv, HLTLMarketVectorEnv])
def test_an_unknown_keyword_is_a_clear_error_with_a_suggestion(cls):
    with pytest.raises(UnknownArgumentError, match="unknown argument 'max_step' "
                                                   r"\(did you mean 'max_steps'\?"):
        cls(max_step=5)
    assert issubclass(UnknownArgumentError, TypeError)  # still what Python would raise


@pytest.mark.parametrize("kwargs, message", [
    ({"num_envs": 0}, "num_envs must be an int from 1 to 1048576, got int 0"),
    ({"num_envs": 2**21}, "num_envs must be an int from 1 to 1048576"),
    ({"num_envs": "4"}, "num_envs must be an int"),
    ({"copy": "no"}, "copy must be a bool, got str 'no'"),
    ({"max_episode_steps": 0}, "max_steps must be an int from 1"),
])
def test_bad_vector_env_arguments_are_clear_errors(kwargs, message):
    with pytest.raises(HLTLError, match=message):
        HLTLMarketVectorEnv(**{"spec": "opp_task2", **kwargs})


def test_gamma_one_is_allowed():
    e = HLTLMarketEnv(spec="opp_task1", reward="potential", gamma=1)
    assert e.core.gamma == 1.0
    e.reset(seed=0)
    assert math.isfinite(e.step([1, 0, 0])[1])


def test_max_cycles_is_a_constructor_argument_of_both_pettingzoo_forms():
    assert parallel_env(max_cycles=7).core.max_steps == 7
    assert env(max_cycles=7).unwrapped.core.max_steps == 7
    shared = core("opp_task2")
    e = parallel_env(core=shared, max_cycles=3)
    assert e.core.max_steps == 3 and shared.max_steps == 500  # the shared core untouched
    assert parallel_env(max_steps=9, max_cycles=9).max_cycles == 9
    with pytest.raises(HLTLError, match="max_cycles=4 and max_steps=9 disagree"):
        parallel_env(max_steps=9, max_cycles=4)
    with pytest.raises(HLTLError, match="max_cycles must be an int from 1"):
        parallel_env(max_cycles=0)


# -- PettingZoo's suites ---------------------------------------------------------------------


def test_passes_pettingzoo_max_cycles_test():
    max_cycles_test(parallel_module)


def test_passes_pettingzoo_render_test_for_every_declared_mode(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # the rerun mode writes recordings/ here
    modes = parallel_module.MarketParallelEnv.metadata["render_modes"]
    assert {"ansi", "human"} <= set(modes)
    render_test(env)
    assert "opp_task1 on supermarket" in capsys.readouterr().out  # "human" printed its frames


def test_human_mode_prints_at_reset_and_step_and_render_returns_none(capsys):
    for e in (HLTLMarketEnv(spec="opp_task1", render_mode="human"),
              parallel_env(render_mode="human")):
        e.reset(seed=0)
        assert capsys.readouterr().out.count("step 0/500") == 1
        e.step([1, 0, 0] if isinstance(e, HLTLMarketEnv) else {"r1": 1})
        assert capsys.readouterr().out.count("step 1/500") == 1
        assert e.render() is None
        assert "step 1/500" in capsys.readouterr().out


def test_pettingzoo_api_tests_warn_only_about_the_agent_names():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parallel_api_test(parallel_env(core=core("opp_task1")), num_cycles=60)
        api_test(env(core=core("opp_task1")), num_cycles=30)
    others = [str(w.message) for w in caught if AGENT_NAME_WARNING not in str(w.message)]
    assert others == []
    assert any(AGENT_NAME_WARNING in str(w.message) for w in caught)  # r1, r2, r3 (kept)


# -- fuzzing ---------------------------------------------------------------------------------

FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
junk = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(), st.text(max_size=4),
                 st.lists(st.integers(0, 3), max_size=3))
start_values = st.one_of(st.sampled_from(["dock", "packing", "3,2", "0,0", "nope", "r1"]),
                         st.integers(-2, 600), junk)
starts = st.one_of(st.none(), junk, st.dictionaries(
    st.one_of(st.sampled_from(["r1", "r2", "r3", "r9"]), st.integers(0, 3)), start_values,
    max_size=3))
VALID = {
    "spec": st.sampled_from(["opp_task1", "opp_task2", INLINE["seq"]]),
    "map": st.sampled_from([None, "supermarket", "supermarket_regions"]),
    "reward": st.sampled_from(REWARDS),
    "gamma": st.floats(0.01, 1),
    "max_steps": st.integers(1, 12),
    "action_mode": st.sampled_from(ACTION_MODES),
    "start": st.one_of(st.none(), st.dictionaries(st.sampled_from(["r1", "r2"]),
                                                  st.sampled_from(["dock", "packing", "3,2"]),
                                                  max_size=2)),
    "semantics": st.sampled_from(SEMANTICS),
    "render_mode": st.sampled_from([None, "ansi"]),
}
ANY = {
    "spec": st.one_of(st.sampled_from(["opp_task1", "nosuch"]), junk),
    "map": st.one_of(st.sampled_from([None, "supermarket", "mall"]), junk),
    "reward": st.one_of(st.sampled_from(REWARDS), junk),
    "gamma": st.one_of(st.floats(-1, 2), st.sampled_from([0.9, 1, math.nan, math.inf]), junk),
    "max_steps": st.one_of(st.integers(-2, 12), st.integers(10**8, 10**10), junk),
    "action_mode": st.one_of(st.sampled_from(ACTION_MODES), junk),
    "start": starts,
    "semantics": st.one_of(st.sampled_from(SEMANTICS), junk),
    "render_mode": st.one_of(st.sampled_from([None, "ansi", "movie"]), junk),
    "renderer": junk,
    "max_step": st.integers(1, 3),  # a typo of max_steps
}


@st.composite
def one_bad(draw):
    """Valid kwargs but for one argument, which may be anything."""
    kwargs = draw(st.fixed_dictionaries({}, optional=VALID))
    key = draw(st.sampled_from(sorted(ANY)))
    kwargs[key] = draw(ANY[key])
    return kwargs


kwargs_strategy = st.one_of(st.fixed_dictionaries({}, optional=VALID), one_bad(),
                            st.fixed_dictionaries({}, optional=ANY))
seeds = st.one_of(st.none(), st.integers(0, 2**40), st.integers(0, 9), st.integers(-2, 2**40),
                  junk)
options = st.one_of(st.none(), st.none(), junk,
                    st.fixed_dictionaries({}, optional={"start": VALID["start"]}),
                    st.fixed_dictionaries({}, optional={
                        "start": starts, "reset_mask": st.lists(st.booleans(), max_size=4),
                        "other": junk}))


def attempt(fn, *args, **kwargs):
    """``(True, result)``, or ``(False, None)`` for the project's error; anything else fails."""
    try:
        return True, fn(*args, **kwargs)
    except HLTLError:
        return False, None


@FUZZ
@given(kind=st.sampled_from(("joint", "parallel", "vector")), kwargs=kwargs_strategy,
       num_envs=st.integers(1, 4), seed=seeds, opts=options, data=st.data())
def test_fuzzed_construction_reset_and_steps_give_a_valid_result_or_an_hltl_error(
        kind, kwargs, num_envs, seed, opts, data):
    if kind == "joint":
        ok, e = attempt(HLTLMarketEnv, **kwargs)
    elif kind == "parallel":
        ok, e = attempt(parallel_env, **kwargs)
    else:
        ok, e = attempt(HLTLMarketVectorEnv, num_envs=num_envs, **kwargs)
    event(f"{kind} built" if ok else "construction refused")
    if not ok:
        return
    ok, out = attempt(e.reset, seed=seed, options=opts)
    event("reset accepted" if ok else "reset refused")
    if not ok:
        ok, out = attempt(e.reset, seed=0)
        assert ok  # a refused reset leaves the env usable
    c = e.core
    n, A = c.num_actions, c.num_agents
    valid = st.lists(st.integers(0, n - 1), min_size=A, max_size=A)
    if kind == "parallel":
        names = e.possible_agents
        actions = st.one_of(
            valid.map(lambda acts: dict(zip(names, acts, strict=True))),
            st.dictionaries(st.sampled_from([*names, "r9"]),
                            st.one_of(st.integers(-1, n), junk), max_size=A + 1),
            junk, valid)
    elif kind == "joint":
        actions = st.one_of(valid, valid.map(np.array), st.lists(st.integers(-1, n),
                                                                  min_size=A, max_size=A),
                            st.lists(st.integers(0, n - 1), max_size=A + 1), junk,
                            st.dictionaries(st.sampled_from(e.agent_ids), st.integers(0, 2)))
    else:
        actions = st.one_of(
            st.lists(valid, min_size=e.num_envs, max_size=e.num_envs).map(np.array),
            st.lists(st.lists(st.integers(-1, n), min_size=A, max_size=A),
                     min_size=e.num_envs, max_size=e.num_envs).map(np.array),
            valid.map(np.array), junk)
    obs = out[0]
    for _ in range(data.draw(st.integers(0, 8))):
        if kind == "parallel":
            for a, o in obs.items():
                assert e.observation_space(a).contains(o) and np.isfinite(o["observation"]).all()
            if not e.agents:
                obs, _ = e.reset()
        else:
            assert e.observation_space.contains(obs)
            assert np.isfinite(obs["observation"]).all()
        ok, out = attempt(e.step, data.draw(actions))
        event("a step accepted" if ok else "a step refused")
        if ok:
            obs, rewards = out[0], out[1]
            values = list(rewards.values()) if isinstance(rewards, dict) else [rewards]
            assert np.isfinite(np.asarray(values, dtype=float)).all()
    if kind == "joint" and e.render_mode == "ansi":
        assert isinstance(e.render(), str)
    e.close()


def test_aec_form_refuses_a_bad_action_at_once_and_keeps_nothing_of_it():
    e = env(core=core("opp_task1", max_steps=2))
    e.reset(seed=0)
    with pytest.raises(HLTLError, match=r"agent r1: action 9 is not in Discrete\(5\)"):
        e.step(9)
    assert e.agent_selection == "r1"
    for _ in range(6):  # two full cycles: every agent is truncated
        e.step(1)
    assert e.truncations["r1"]
    with pytest.raises(HLTLError, match="agent r1 has finished: its only action is None"):
        e.step(0)
    e.step(None)


@pytest.mark.parametrize("cls", [HLTLMarketEnv, MarketParallelEnv, HLTLMarketVectorEnv])
def test_arguments_a_given_core_already_fixes_are_refused_not_ignored(cls):
    with pytest.raises(HLTLError, match=r"core= already fixes .*also got gamma=nan"):
        cls(core=core("opp_task1"), gamma=math.nan)
    with pytest.raises(HLTLError, match="also got reward='sparse'"):
        cls(core=core("opp_task1"), reward="sparse", render_mode="ansi")
    cls(core=core("opp_task1"), spec="opp_task1", max_steps=500, render_mode="ansi")


def test_the_first_reset_resets_every_sub_env_whatever_the_mask():
    import gymnasium as gym

    masked = gym.make_vec("HLTLMarket-v0", num_envs=2, vectorization_mode="vector_entry_point",
                          spec="opp_task1")
    full = gym.make_vec("HLTLMarket-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        spec="opp_task1")
    o1, _ = masked.reset(seed=4, options={"reset_mask": np.array([True, False])})
    o2, _ = full.reset(seed=4)
    assert masked.unwrapped.positions.tolist() == full.unwrapped.positions.tolist()
    np.testing.assert_array_equal(o1["observation"], o2["observation"])


def test_a_vector_env_too_big_for_memory_is_refused_with_the_estimate(monkeypatch):
    from hltl_env.envs import market

    monkeypatch.setattr(market, "_memory_available", lambda: 100 << 20)
    with pytest.raises(HLTLError, match=r"num_envs=100000 with observation_mode='flat' needs "
                                        r"about \d+\.\d+ GiB .* more than the 0\.10 GiB"):
        market.HLTLMarketVectorEnv(num_envs=100_000, spec="opp_task1")
    market.HLTLMarketVectorEnv(num_envs=8, spec="opp_task1")
