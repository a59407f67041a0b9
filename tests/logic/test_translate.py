"""LTLf -> minimal DFA: agrees with the reference semantics, minimisation, known sizes, equivalence."""

from __future__ import annotations

import importlib
import itertools

import numpy as np
import pytest
from hypothesis import given, settings

from hltl_env.logic import DFA, equivalent, evaluate, parse, translate
from hltl_env.logic import formula as fm
from hltl_env.logic.families import and_f, nested_f

from .strategies import formulas, trace_lists


@settings(max_examples=2500, deadline=None)
@given(formulas, trace_lists)
def test_dfa_accepts_exactly_the_traces_the_semantics_accepts(f, traces):
    dfa = translate(f)
    for t in traces:
        assert dfa.accepts(t) == evaluate(f, t), (str(f), t)


@settings(max_examples=400, deadline=None)
@given(formulas, trace_lists)
def test_minimisation_preserves_the_language(f, traces):
    raw, dfa = translate(f, minimize=False), translate(f)
    assert dfa.num_states <= raw.num_states
    for t in traces:
        assert dfa.accepts(t) == raw.accepts(t)


@settings(max_examples=300, deadline=None)
@given(formulas)
def test_minimised_dfa_has_no_two_equivalent_states(f):
    dfa = translate(f)
    tab = dfa.table
    # Moore refinement from scratch on the result must separate every state.
    block = dfa.accepting.astype(int).tolist()
    while True:
        sigs: dict = {}
        new = [sigs.setdefault((block[q], *[block[d] for d in tab[q]]), len(sigs))
               for q in range(dfa.num_states)]
        if len(sigs) == len(set(block)):
            break
        block = new
    assert len(set(block)) == dfa.num_states


@settings(max_examples=300, deadline=None)
@given(formulas)
def test_dfa_is_complete_and_states_are_numbered_in_bfs_order(f):
    dfa = translate(f)
    assert dfa.initial == 0
    assert not dfa.accepting[0]  # the empty trace is rejected
    seen, order, frontier = {0}, [0], [0]
    while frontier:
        nxt = []
        for q in frontier:
            for d in sorted(set(dfa.table[q].tolist()), key=lambda d: int(np.argmax(dfa.table[q] == d))):
                if d not in seen:
                    seen.add(d)
                    order.append(d)
                    nxt.append(d)
        frontier = nxt
    assert order == list(range(dfa.num_states))


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 20])
def test_chain_of_n_eventualities_has_n_plus_1_states_and_no_trap(n):
    # One state per prefix p1..pk already seen (k = 0..n-1) plus the accepting sink. There is no
    # trap: F never fails on a finite prefix, so every state can still reach acceptance.
    dfa = translate(nested_f(n))
    assert dfa.num_states == n + 1
    assert np.isfinite(dfa.distance).all()
    assert dfa.distance[0] == 1  # one letter with every p_i true satisfies the whole chain
    assert dfa.accepting.sum() == 1


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_conjunction_of_n_eventualities_has_2_to_the_n_states(n):
    dfa = translate(and_f(n))
    assert dfa.num_states == 2 ** n
    assert len(dfa.edges) == 3 ** n  # subset-to-superset edges


def test_raw_construction_has_an_extra_initial_state_that_minimisation_removes():
    # The raw initial state is the obligation X(F p1 & F p2); the state "nothing seen yet" is
    # X F p1 & X F p2 -- a different BDD with the same language, merged by minimisation.
    assert translate(and_f(2), minimize=False).num_states == 5
    assert translate(and_f(2)).num_states == 4


@pytest.mark.parametrize(("f", "g"), [
    ("!F a", "G !a"),
    ("a U b", "b | (a & X(a U b))"),
    ("a R b", "b & (a | WX(a R b))"),
    ("a W b", "(a U b) | G a"),
    ("a M b", "b U (a & b)"),
    ("!X a", "WX !a"),
    ("F F a", "F a"),
    ("G(a & b)", "G a & G b"),
    ("F(a | b)", "F a | F b"),
    ("F(a U b)", "F b"),
    ("a -> b", "!a | b"),
    ("a xor b", "!(a <-> b)"),
    ("X[!] a", "X a"),
    ("G a", "a & WX G a"),
    ("G F a", "F G a"),  # on finite traces both say "a at the last position"
])
def test_equivalent_agrees_with_known_identities(f, g):
    assert equivalent(f, g)
    assert equivalent(parse(f), parse(g))


@pytest.mark.parametrize(("f", "g"), [
    ("X a", "WX a"),          # differ on one-letter traces
    ("F(a & X true)", "F a"),  # Spot's infinite-word rewrite, not valid on finite traces
    ("F a", "G a"),
    ("a U b", "a W b"),
    ("G a", "true"),
    ("X true", "true"),
])
def test_equivalent_tells_finite_trace_differences(f, g):
    assert not equivalent(f, g)


def test_spec_style_formulas_translate_to_small_dfas():
    sizes = {
        "F(t1_1 & F(t1_2 & F t1_3))": 4,
        "F t1_1 & (F t1_2 | F t1_3) & F outdoor_r2": 8,
        "F(furniture_r1 & (furniture_r1 U furniture_r3))": 3,
        "F(!dock_r3 & F dock_r3)": 3,
        "F(t1_1_5 & F t1_1_6) & (!t1_1_5 U t1_1_1) & (!t1_1_5 U t1_1_2)": 7,
    }
    for text, n in sizes.items():
        assert translate(text).num_states == n, text


def test_translate_is_cached_and_accepts_text():
    assert translate("F(a & F b)") is translate(parse("F(a & F b)"))
    assert isinstance(translate("true"), DFA)


def test_wide_alphabets_translate_symbolically():
    # A 4-step chain with G over 16 negated propositions: 20 APs, no letter enumeration needed.
    text = f"{nested_f(4)} & G({' & '.join(f'!q{i}' for i in range(16))})"
    dfa = translate(text)
    assert len(dfa.aps) == 20
    assert dfa.num_states == 6  # chain states + trap
    assert dfa.accepts([{"p1", "p2", "p3", "p4"}])
    assert not dfa.accepts([{"p1", "p2", "p3", "p4", "q7"}])


def test_constant_formulas():
    t, f = translate("true"), translate("false")
    assert t.num_states == 2 and t.accepts([set()]) and not t.accepts([])
    assert f.num_states == 1 and not f.accepting.any()


def test_all_short_traces_agree_on_a_formula_with_every_operator():
    f = parse("((a U b) R (c W !a)) M (X b xor WX(c -> a)) | G(a <-> F c)")
    dfa = translate(f)
    letters = [frozenset(s) for r in range(4) for s in itertools.combinations("abc", r)]
    for n in range(5):
        for t in itertools.product(letters, repeat=n):
            assert dfa.accepts(t) == evaluate(f, t)


def test_xor_of_a_formula_with_itself_simplifies_before_translation():
    f = parse("F(a & X b)")
    assert fm.Xor(f, f) is fm.FALSE


@settings(max_examples=200, deadline=None)
@given(formulas)
def test_all_three_minimisers_find_the_same_partition_size(f):
    # Small tables use plain-Python Moore, larger ones hashed numpy rows, wide alphabets BDD
    # guards; they must agree (forced here on the same raw automaton).
    tr = importlib.import_module("hltl_env.logic.translate")  # the package exports the function

    bld = tr._Builder(f)
    acc, succ = bld.explore()
    tab = tr._fill_table(succ, bld.k)
    sizes = {
        "rows": tr._moore_rows(acc, tab.tolist()).max(),
        "hashed": tr._moore_table(np.asarray(acc), np.repeat(tab, 70, axis=1)).max(),
        "exact": tr._moore_exact_table(np.asarray(acc), tab).max(),
        "symbolic": tr._moore_symbolic(bld, acc, succ).max(),
    }
    assert len(set(sizes.values())) == 1, sizes
    assert sizes["rows"] + 1 == translate(f).num_states
