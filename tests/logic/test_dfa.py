"""The DFA value: letters, stepping, tables, distances, edges, HOA and DOT export."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings

from hltl_env.errors import HLTLError
from hltl_env.logic import evaluate, parse, translate

from .strategies import formulas


def test_letters_pack_sorted_aps_into_bits_and_ignore_foreign_atoms():
    dfa = translate("F(b & F a) & F c")
    assert dfa.aps == ("a", "b", "c")
    assert dfa.letter({"a"}) == 1 and dfa.letter({"c", "b"}) == 6
    assert dfa.letter({"zzz", "a"}) == 1
    assert dfa.num_letters == 8


def test_table_is_int32_cached_and_agrees_with_step():
    dfa = translate("F(a & F b)")
    tab = dfa.table
    assert tab.dtype == np.int32 and tab.shape == (3, 4)
    assert dfa.table is tab
    assert not tab.flags.writeable
    for q in range(3):
        for letter in range(4):
            assert dfa.step(q, letter) == tab[q, letter]


def test_run_accepts_sets_or_packed_letters():
    dfa = translate("F(a & F b)")
    assert dfa.run([{"a"}, {"b"}]) == dfa.run([1, 2])
    assert dfa.accepts([{"a"}, {"b"}]) and dfa.accepts([1, 2])
    assert not dfa.accepts([])


def test_distance_counts_letters_to_acceptance_and_inf_for_traps():
    dfa = translate("!a U (b & X c)")
    assert dfa.distance[0] == 2
    trap = [q for q in range(dfa.num_states) if dfa.distance[q] == np.inf]
    assert len(trap) == 1 and not dfa.accepting[trap[0]]
    assert (dfa.distance[dfa.accepting] == 0).all()


def test_distances_restricted_to_allowed_letters():
    dfa = translate("F(a & b)")
    both = dfa.letter({"a", "b"})
    allowed = np.ones(dfa.num_letters, dtype=bool)
    assert dfa.distances(allowed)[0] == 1
    allowed[both] = False  # a and b never hold together: the goal is unreachable
    assert dfa.distances(allowed)[0] == np.inf
    assert (dfa.distances() == dfa.distance).all()
    with pytest.raises(HLTLError, match="length 4"):
        dfa.distances(np.ones(3, dtype=bool))


def test_table_refuses_more_than_20_propositions():
    dfa = translate(" | ".join(f"F q{i}" for i in range(21)))
    with pytest.raises(HLTLError, match="21 atomic propositions"):
        _ = dfa.table
    assert dfa.accepts([{"q20"}]) and not dfa.accepts([set()])  # stepping still works


@settings(max_examples=300, deadline=None)
@given(formulas)
def test_edges_are_one_per_pair_and_their_guards_partition_the_letters(f):
    dfa = translate(f)
    pairs = [(s, d) for s, d, _ in dfa.edges]
    assert len(pairs) == len(set(pairs))
    for q in range(dfa.num_states):
        covered = np.zeros(dfa.num_letters, dtype=int)
        for s, d, guard in dfa.edges:
            if s != q:
                continue
            g = parse(guard)
            assert g.is_propositional() and g.aps <= set(dfa.aps)
            for letter in range(dfa.num_letters):
                true_aps = {p for i, p in enumerate(dfa.aps) if letter >> i & 1}
                if evaluate(g, [true_aps]):
                    covered[letter] += 1
                    assert dfa.table[q, letter] == d
        assert (covered == 1).all()


def test_guards_are_simplified_sums_of_products():
    dfa = translate("F(a & F b)")
    assert dfa.edges == [(0, 0, "!a"), (0, 1, "a & !b"), (0, 2, "a & b"),
                         (1, 1, "!b"), (1, 2, "b"), (2, 2, "true")]


def _hoa_fields(text: str) -> tuple[dict[str, str], list[str]]:
    header, body = text.split("--BODY--\n")
    fields = {}
    for line in header.strip().splitlines():
        key, _, value = line.partition(": ")
        fields[key] = value
    assert body.rstrip().endswith("--END--")
    return fields, body.rstrip().splitlines()[:-1]


@pytest.mark.parametrize("text", ["F(a & F b)", "G(a -> X b)", "true", "false", 'F "x y"'])
def test_hoa_output_is_well_formed_v1(text):
    dfa = translate(text)
    fields, body = _hoa_fields(dfa.to_hoa())
    assert fields["HOA"] == "v1"
    assert int(fields["States"]) == dfa.num_states
    assert fields["Start"] == "0"
    ap = fields["AP"].split(" ", 1)
    assert int(ap[0]) == len(dfa.aps)
    assert re.findall(r'"((?:[^"\\]|\\.)*)"', ap[1] if len(ap) > 1 else "") == list(dfa.aps)
    assert fields["acc-name"] == "Buchi" and fields["Acceptance"] == "1 Inf(0)"
    assert "state-acc" in fields["properties"] and "deterministic" in fields["properties"]
    states = [ln for ln in body if ln.startswith("State: ")]
    assert len(states) == dfa.num_states
    marked = [int(ln.split()[1]) for ln in states if ln.endswith("{0}")]
    assert marked == np.flatnonzero(dfa.accepting).tolist()
    edges = [ln for ln in body if ln.startswith("[")]
    assert len(edges) == len(dfa.edges)
    for ln in edges:
        assert re.fullmatch(r"\[[0-9t!&| f]+\] \d+", ln), ln


def test_dot_output_marks_initial_accepting_and_trap_states():
    dot = translate("a U b").to_dot()
    assert dot.startswith('digraph "a U b" {') and dot.rstrip().endswith("}")
    assert "__init -> 0;" in dot
    assert "doublecircle" in dot and "lightgrey" in dot
    assert dot.count("->") == len(translate("a U b").edges) + 1
