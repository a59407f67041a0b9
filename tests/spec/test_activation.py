"""Activation semantics (docs/semantics.md): hand-worked traces for every row of the design's
table and the dishwasher example, in both semantics; on random hierarchies, ``semantics="event"``
equals the monitor before activation existed, and the activation invariants hold."""

import math
import random
import warnings

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hltl_env.errors import HLTLError, SpecError, SpecWarning
from hltl_env.spec import (
    DONE,
    FAILED,
    INACTIVE,
    PENDING,
    STATUS_NAMES,
    CompiledSpec,
    Monitor,
    load_spec,
)
from tests.spec import reference_event_monitor as reference

ATOMS = ("a", "b", "c", "d", "x")
PROPS = {p: {"description": p} for p in ATOMS}


def spec_of(nodes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpecWarning)  # F(t1_1 & d): requirement 3 warns
        return load_spec({"name": "t", "propositions": PROPS, "root": "t1", "nodes": nodes})


def run(nodes, trace, semantics):
    m = Monitor(spec_of(nodes), semantics=semantics)
    m.reset_label(trace[0])
    rewards = [m.step_label(x) for x in trace[1:]]
    return m, rewards


def status(m):
    return {n: STATUS_NAMES[s] for n, s in zip(m.node_ids, m.status, strict=True)}


SEQ = {"t1": "F(t1_1 & F t1_2)", "t1_1": "F a", "t1_2": "F b"}


# ------------------------------------------------------------------ the rows of the table


def test_sequence_b_before_a_does_not_count_and_does_not_harm():
    m, _ = run(SEQ, [set()], "activation")
    assert status(m) == {"t1": "pending", "t1_1": "pending", "t1_2": "inactive"}
    m, _ = run(SEQ, [set(), {"b"}, {"a"}, {"b"}], "activation")
    assert m.done_step == {"t1_1": 2, "t1_2": 3, "t1": 3} and m.success
    # the child activated after letter 2 reads from letter 3: a and b together finish only a
    m, _ = run(SEQ, [set(), {"a", "b"}], "activation")
    assert status(m) == {"t1": "pending", "t1_1": "done", "t1_2": "pending"}


def test_sequence_under_event_semantics_b_first_fails_the_parent():
    m, _ = run(SEQ, [set()], "event")
    assert status(m) == {"t1": "pending", "t1_1": "pending", "t1_2": "pending"}
    m, _ = run(SEQ, [set(), {"b"}, {"a"}, {"b"}], "event")
    assert m.done_step == {"t1_2": 1} and m.failed_step == {"t1": 1} and m.failed
    m, _ = run(SEQ, [set(), {"a", "b"}], "event")
    assert m.success and m.done_step["t1"] == 1


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_any_order_starts_both_and_finishes_in_either_order(semantics):
    nodes = {"t1": "F t1_1 & F t1_2", "t1_1": "F a", "t1_2": "F b"}
    m, _ = run(nodes, [set()], semantics)
    assert m.active == [1, 1, 1]
    m, _ = run(nodes, [set(), {"b"}, set(), {"a"}], semantics)
    assert m.done_step == {"t1_2": 1, "t1_1": 3, "t1": 3} and m.success


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_until_veto_is_active_at_once_and_fails_the_parent_when_first(semantics):
    nodes = {"t1": "!t1_2 U t1_1", "t1_1": "F a", "t1_2": "F b"}
    m, _ = run(nodes, [set()], semantics)
    assert m.active == [1, 1, 1]
    m, _ = run(nodes, [set(), {"b"}], semantics)
    assert m.failed_step == {"t1": 1} and m.failed
    m, _ = run(nodes, [set(), {"a"}, {"b"}], semantics)
    assert m.success and m.done_step["t1"] == 1
    # once the parent is done the veto stops (activation) or is left pending (event)
    assert status(m)["t1_2"] == ("inactive" if semantics == "activation" else "pending")


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_either_one_and_the_other_stops(semantics):
    nodes = {"t1": "F t1_1 | F t1_2", "t1_1": "F a", "t1_2": "F b"}
    m, _ = run(nodes, [set(), {"a"}], semantics)
    assert m.success and m.done_step == {"t1_1": 1, "t1": 1}
    assert status(m)["t1_2"] == ("inactive" if semantics == "activation" else "pending")


GROUPS = {"t1": "F(t1_1 & F t1_2)", "t1_1": "F t1_1_1 & F t1_1_2",
          "t1_2": "F t1_2_1 & F t1_2_2", "t1_1_1": "F a", "t1_1_2": "F b", "t1_2_1": "F c",
          "t1_2_2": "F d"}


def test_groups_of_leaves_second_group_starts_after_the_first():
    m, _ = run(GROUPS, [set()], "activation")
    assert [n for n, s in status(m).items() if s == "pending"] == ["t1", "t1_1", "t1_1_1",
                                                                   "t1_1_2"]
    m, _ = run(GROUPS, [set(), {"c"}, {"a"}, {"b"}, {"d"}, {"c"}], "activation")
    assert m.done_step == {"t1_1_1": 2, "t1_1_2": 3, "t1_1": 3, "t1_2_2": 4, "t1_2_1": 5,
                           "t1_2": 5, "t1": 5}


def test_groups_of_leaves_under_event_semantics_finish_early():
    m, _ = run(GROUPS, [set(), {"c"}, {"a"}, {"b"}, {"d"}, {"c"}], "event")
    assert m.done_step == {"t1_2_1": 1, "t1_1_1": 2, "t1_1_2": 3, "t1_1": 3, "t1_2_2": 4,
                           "t1_2": 4, "t1": 4}


def test_atom_before_child_starts_the_child_only_after_the_atom():
    nodes = {"t1": "F(x & F t1_1)", "t1_1": "F a"}
    m, _ = run(nodes, [{"a"}, {"a"}, {"x"}, set(), {"a"}], "activation")
    assert m.done_step == {"t1_1": 4, "t1": 4}
    m, _ = run(nodes, [{"a"}], "event")  # done at letter 0, x never held first
    assert m.done_step == {"t1_1": 0} and m.failed_step == {"t1": 0}


def test_child_finished_at_a_place_is_relevant_at_once():
    nodes = {"t1": "F(t1_1 & d)", "t1_1": "F a"}
    m, _ = run(nodes, [set()], "activation")
    assert m.active == [1, 1]
    m, _ = run(nodes, [set(), {"a", "d"}], "activation")
    assert m.success
    m, _ = run(nodes, [set(), {"a"}], "activation")
    assert m.failed and m.failed_step == {"t1": 1}


def test_a_child_that_stops_mattering_is_reset_and_pays_back():
    nodes = {"t1": "(!x U t1_1) | F t1_2", "t1_1": "F(a & X F b)", "t1_2": "F c"}
    m, rewards = run(nodes, [set(), {"a"}, {"x"}, {"b"}, {"c"}], "activation")
    k = m.node_ids.index("t1_1")
    assert rewards[0] == 0.5 and rewards[1] == -0.5 and rewards[2] == 0.0
    assert m.status[k] == INACTIVE and m.state[k] == 0 and m.success


def test_a_reset_subtree_forgets_its_done_nodes():
    nodes = {"t1": "F t1_1 | F t1_2", "t1_1": "F(t1_1_1 & F t1_1_2)", "t1_1_1": "F a",
             "t1_1_2": "F b", "t1_2": "F c"}
    m, _ = run(nodes, [set(), {"a"}, {"c"}], "activation")
    assert m.done_step == {"t1_2": 2, "t1": 2}
    assert status(m) == {"t1": "done", "t1_1": "inactive", "t1_1_1": "inactive",
                         "t1_1_2": "inactive", "t1_2": "done"}


DISHES = [set(), {"saucers_upper"}, {"plates_lower", "mugs_lower"}, {"utensils_lower"},
          {"cups_upper"}, {"saucers_upper"}, {"cups_upper"}]


def test_dishwasher_upper_rack_counts_only_after_the_lower_rack():
    m = Monitor("dishwasher")
    m.reset_label(DISHES[0])
    for label in DISHES[1:]:
        m.step_label(label)
    assert m.success and m.done_step == {"t1_1_1": 2, "t1_1_2": 2, "t1_1_3": 3, "t1_1": 3,
                                         "t1_2_1": 5, "t1_2_2": 6, "t1_2": 6, "t1": 6}


def test_dishwasher_under_event_semantics_counts_the_early_saucers():
    m = Monitor("dishwasher", semantics="event")
    m.reset_label(DISHES[0])
    for label in DISHES[1:5]:
        m.step_label(label)
    assert m.success and m.done_step == {"t1_2_1": 1, "t1_1_1": 2, "t1_1_2": 2, "t1_1_3": 3,
                                         "t1_1": 3, "t1_2_2": 4, "t1_2": 4, "t1": 4}


# ------------------------------------------------------------------ relevance and validation


def test_relevance_per_state_follows_rule_five():
    c = CompiledSpec(spec_of({"t1": "F(t1_1 & F t1_2) & (!t1_3 U t1_1)", "t1_1": "F a",
                              "t1_2": "F b", "t1_3": "F c"}))
    k = c.index["t1"]
    bit = {c.node_ids[ch]: b for b, ch in c.child_bits[k]}
    assert c.relevant[k][0] == bit["t1_1"] | bit["t1_3"]
    after_a = c.dfas[k].step(0, bit["t1_1"])
    assert c.relevant[k][after_a] == bit["t1_2"]
    event = CompiledSpec(c.spec, semantics="event")
    assert set(event.relevant[k]) == {bit["t1_1"] | bit["t1_2"] | bit["t1_3"]}


def test_parent_needing_two_child_events_at_once_is_an_error_under_activation_only():
    nodes = {"t1": "F(t1_1 & t1_2)", "t1_1": "F a", "t1_2": "F b"}
    with pytest.raises(SpecError, match=r"node t1: .*two children are done at the same step.*"
                                        r"put the joint condition into one child"):
        Monitor(spec_of(nodes))
    m, _ = run(nodes, [set(), {"a", "b"}], "event")
    assert m.success


def test_unknown_semantics_is_a_clear_error():
    with pytest.raises(HLTLError, match=r"unknown semantics 'strict' \(allowed: activation, event"):
        Monitor(spec_of(SEQ), semantics="strict")


# ------------------------------------------------------------------ random hierarchies

PARENTS = ("F({0} & F {1})", "F {0} & F {1}", "!{1} U {0}", "F {0} | F {1}",
           "F({0} & F({1} & F {2}))", "F(x & F {0})", "F({0} & d) & F {1}",
           "F {0} & F({1} | c)", "F({0} & F {1}) | F {2}", "(!x U {0}) | F {1}", "F {0}")
LEAVES = ("F a", "F b", "F(a & F b)", "!b U a", "F(c & X d)", "F a & F c", "!c U (a & d)",
          "F(x & F a)", "a U b", "F(d & X F b)", "F(b & F(c & F a))")


def random_nodes(seed):
    rng = random.Random(seed)
    nodes = {}

    def grow(name, depth):
        if depth >= 3 or rng.random() < 0.3 * depth:
            nodes[name] = rng.choice(LEAVES)
            return
        pattern = rng.choice(PARENTS)
        arity = 1 + max(int(ch) for ch in pattern if ch.isdigit())
        kids = [f"{name}_{i + 1}" for i in range(arity)]
        nodes[name] = pattern.format(*kids)
        for kid in kids:
            grow(kid, depth + 1)

    grow("t1", 0)
    return nodes


def random_trace(seed, length):
    rng = random.Random(seed)
    return [{a for a in ATOMS if rng.random() < 0.3} for _ in range(length)]


def view(m):
    return (m.state, m.status, m.distance, m.progress, m.events, m.done_step, m.failed_step,
            m.terminated, m.success, m.failed)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["progress", "potential", "sparse"]))
def test_event_semantics_equals_the_monitor_before_activation(seed, reward):
    spec = spec_of(random_nodes(seed))
    new = Monitor(spec, reward=reward, gamma=0.9, semantics="event")
    old = reference.Monitor(spec, reward=reward, gamma=0.9)
    for t in range(4):
        trace = random_trace(seed + t, 14)
        new.reset_label(trace[0])
        old.reset_label(trace[0])
        assert view(new) == view(old)
        for label in trace[1:]:
            r, r_old = new.step_label(label), old.step_label(label)
            if reward == "sparse":  # the shaped rewards changed in issue 13 (remaining fractions)
                assert r == r_old
            assert view(new) == view(old)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_activation_invariants_on_random_hierarchies(seed):
    spec = spec_of(random_nodes(seed))
    m = Monitor(spec)
    c = m.compiled
    kids = {k: [ch for _, ch in c.child_bits[k]] for k in range(c.num_nodes)}
    for t in range(4):
        trace = random_trace(seed + 7 * t, 16)
        m.reset_label(trace[0])
        for label in [None, *trace[1:]]:
            before_status, before_rho = m.status, m.remaining
            r = 0.0 if label is None else m.step_label(label)
            st_, q, d, rd = m.status, m.state, m.distance, m.reset_distance
            assert st_[c.root] != INACTIVE
            rho = m.remaining
            for k in range(c.num_nodes):
                if label is not None and before_status[k] == INACTIVE:
                    assert st_[k] in (INACTIVE, PENDING), "done or failed before it was active"
                if st_[k] == INACTIVE:
                    assert q[k] == 0 and d[k] == rd[k] and m.progress[k] == 0.0
                    assert all(st_[x] == INACTIVE for x in c.subtree[k]), "reset subtree"
                    assert m.spec.node_ids[k] not in m.done_step
                if st_[k] == PENDING and kids[k]:  # rule 6: pending children = relevant ones
                    for b, ch in c.child_bits[k]:
                        if st_[ch] in (PENDING, INACTIVE):
                            assert (st_[ch] == PENDING) == bool(c.relevant[k][q[k]] & b)
                elif kids[k]:
                    assert all(st_[ch] != PENDING for ch in kids[k])
                assert 0.0 <= rho[k] <= 1.0
                if st_[k] == INACTIVE and (c.parent[k] < 0 or st_[c.parent[k]] == PENDING):
                    assert rho[k] == 1.0  # not started (under a frozen node: settled by it)
            if label is not None:
                # the progress reward is the drop of the remaining fractions (issue 13)
                terminal = (1.0 if m.success else -1.0) if m.terminated else 0.0
                drops = sum(before_rho) - sum(rho)
                assert math.isclose(r, drops + terminal, abs_tol=1e-9)
            if m.terminated:  # the whole tree is settled: nothing remains, or everything
                assert set(rho) == {0.0 if m.success else 1.0}
                break
        assert all(s in (PENDING, DONE, FAILED, INACTIVE) for s in m.status)
