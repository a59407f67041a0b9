"""The shared argument checks (hltl_env.argtypes) and the public entry points that use them.

Every wrong type or range at ``plan``, ``SpecSampler``, ``Monitor``, ``evaluate`` and the
PettingZoo spaces is one ``ArgumentError`` (an HLTLError, also a TypeError and ValueError),
never a raw exception from deep inside or a silent wrap-around; hypothesis feeds odd values.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hltl_env import argtypes
from hltl_env.argtypes import ArgumentError
from hltl_env.errors import HLTLError
from hltl_env.logic import evaluate, parse

ODD = (st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5)
       | st.lists(st.integers(), max_size=3) | st.dictionaries(st.text(max_size=3),
                                                              st.integers(), max_size=2)
       | st.just(float("nan")) | st.just(2**70) | st.just(-1) | st.just(np.int64(3)))
FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def test_argument_error_is_an_hltl_type_and_value_error():
    assert issubclass(ArgumentError, HLTLError)
    assert issubclass(ArgumentError, TypeError) and issubclass(ArgumentError, ValueError)


@FUZZ
@given(ODD, st.integers(-5, 5), st.integers(5, 10))
def test_integer_accepts_only_ints_in_range(value, lo, hi):
    try:
        v = argtypes.integer(value, "n", lo, hi)
    except ArgumentError as e:
        assert str(e).startswith("n")
        ok = isinstance(value, int | np.integer) and not isinstance(value, bool) and \
            lo <= value <= hi
        assert not ok
    else:
        assert type(v) is int and lo <= v <= hi


@FUZZ
@given(ODD)
def test_seconds_are_finite_and_positive(value):
    try:
        v = argtypes.seconds(value, "budget")
    except ArgumentError as e:
        assert "budget" in str(e)
    else:
        assert math.isfinite(v) and 0 < v <= argtypes.MAX_BUDGET


@pytest.mark.parametrize("text", ["\u00b2", "\u0663", "1.5", "", "+-1", "9" * 31, "0x10"])
def test_decimal_refuses_what_int_would_choke_on(text):
    with pytest.raises(ArgumentError):
        argtypes.decimal(text, "--agents")


def test_argparse_types_share_the_checks():
    parse_int = argtypes.int_in(0, 10)
    assert parse_int(" 7 ") == 7
    for bad, message in (("11", r"11 is out of range \(allowed: 0 to 10\)"),
                         ("x", "'x' is not an integer"), ("\u00b2", "is not an integer"),
                         ("9" * 40, "40 digits")):
        with pytest.raises(argparse.ArgumentTypeError, match=message):
            parse_int(bad)
    for bad in ("nan", "inf", "0", "-1", "abc"):
        with pytest.raises(argparse.ArgumentTypeError):
            argtypes.BUDGET(bad)


def test_indices_refuse_negative_wraparound():
    assert argtypes.indices([0, np.int64(4)], "p", 5) == [0, 4]
    for bad in ([-1], [5], ["0"], "01", [0.0], [True]):
        with pytest.raises(ArgumentError):
            argtypes.indices(bad, "p", 5)


# ---- entry points ---------------------------------------------------------------------------

BAD_PLAN_ARGS = [("budget", v) for v in ("5", None, [], float("nan"), float("inf"), 0, -1,
                                          True, 10**6, 2**70)] + \
    [("improve", v) for v in ("2", float("nan"), -0.5, 7)] + \
    [("seed", v) for v in (-1, 2**64, 1.5, "3", True, [1])] + \
    [("starts", v) for v in ([0], "r1", 5, ("dock",))] + \
    [("max_expansions", v) for v in (0, -3, 2.5, "10")]


@pytest.mark.parametrize("kw, value", BAD_PLAN_ARGS)
def test_plan_arguments_are_checked_before_any_work(kw, value):
    from hltl_env.planning import plan

    with pytest.raises(ArgumentError, match=kw):
        plan("opp_task2", **{kw: value})


def test_plan_refuses_nan_budget_and_string_budget():
    from hltl_env.planning import plan

    for bad in (float("nan"), "5", -1, 0, float("inf")):
        with pytest.raises(ArgumentError, match="budget"):
            plan("opp_task1", planner="exact", budget=bad)


@pytest.mark.parametrize("call, message", [
    (lambda S: S(agents={"r1": 5}), r"agents\['r1'\]"),
    (lambda S: S(agents=[1]), "agents"),
    (lambda S: S(agents={"r1": {"colour": "red"}}), "unknown field 'colour'"),
    (lambda S: S().sample(None), "numpy.random.Generator"),
    (lambda S: S().sample(7), "numpy.random.Generator"),
    (lambda S: S().draw(-1), "out of range"),
    (lambda S: S().draw("3"), "must be an integer"),
    (lambda S: S(budget=float("nan")), "budget"),
])
def test_spec_sampler_arguments(call, message):
    from hltl_env.planning import SpecSampler

    with pytest.raises(ArgumentError, match=message):
        call(SpecSampler)


@pytest.mark.parametrize("trace", [[5], "ab", [["a", 1]], None, [{"a": 1}], 5])
def test_evaluate_refuses_traces_that_are_not_sets_of_names(trace):
    with pytest.raises(ArgumentError, match="evaluate"):
        evaluate(parse("F a"), trace)
    assert evaluate(parse("F a"), [set(), ["a"]]) is True


def test_monitor_positions_cannot_wrap_around():
    from hltl_env.spec import Monitor
    from hltl_env.world import load_map

    m = Monitor("opp_task2", load_map("supermarket"))
    for bad in ([-1], [-540], [540], ["0"], [None], [0, 0]):
        with pytest.raises(ArgumentError, match=r"index in 0\.\.539"):
            m.reset(bad)
    m.reset([0])
    with pytest.raises(ArgumentError):
        m.step([-1])


def test_monitor_step_before_reset_is_an_error():
    from hltl_env.spec import Monitor

    with pytest.raises(HLTLError, match="has not been started"):
        Monitor("dishwasher").step_label({"plates_lower"})


@pytest.mark.parametrize("agent", ["r9", 5, None, ("r1",)])
def test_unknown_agents_at_the_pettingzoo_api(agent):
    from hltl_env.envs import env, parallel_env

    p = parallel_env()
    with pytest.raises(ArgumentError, match="agent"):
        p.observation_space(agent)
    with pytest.raises(ArgumentError, match="agent"):
        p.action_space(agent)
    assert p.observation_space("r1") is p.observation_space("r1")
    a = env()
    a.reset(seed=0)
    with pytest.raises(ArgumentError, match="agent"):
        a.observe(agent)
