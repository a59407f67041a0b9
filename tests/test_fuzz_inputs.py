"""Issue 16 (hardening) below the envs: every bad spec, map or formula is a clear HLTLError.

Targeted regressions first (each failed before the fix), then hypothesis suites that generate
the same kinds of bad input -- wrong types, aliases, deep nesting, duplicate keys, NUL bytes,
oversized grids, long and deep formulas -- and assert the project's error type (or success, for
valid-but-big input). Input sizes are bounded so every case is quick; nothing asserts time.
"""

from __future__ import annotations

import contextlib
import copy
import importlib
import os
import pickle
import stat
import sys
import warnings

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hltl_env.errors import FormulaError, HLTLError, MapError, ParseError, SpecError
from hltl_env.logic import And, X, atom, evaluate, parse, translate
from hltl_env.logic import formula as fm
from hltl_env.logic import parser as lp
from hltl_env.spec import load_spec
from hltl_env.spec import model as sm
from hltl_env.world import load_map, parse_map, yamlsafe
from hltl_env.world import mapfile as mf

tr = importlib.import_module("hltl_env.logic.translate")  # the package exports the function

BASE = {"root": "t1", "nodes": {"t1": "F a"}, "propositions": {"a": {}}}
FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])


def quiet(fn, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args)


def write(tmp_path, text, name="x.yaml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ---- formulas ---------------------------------------------------------------------------------

def test_negated_next_chain_parses_and_is_built_in_linear_work(monkeypatch):
    made = []
    real = fm._make
    monkeypatch.setattr(fm, "_make", lambda *a: made.append(1) or real(*a))
    f = parse("X !" * 983 + "b1")
    assert f.depth == 985
    assert len(made) < 10 * 983  # the old rewrite rebuilt the chain below every '!' (quadratic)
    assert parse(str(f)) is f


def test_long_conjunction_is_one_and_call(monkeypatch):
    calls = []
    real = fm.And
    monkeypatch.setattr(fm, "And", lambda *a: calls.append(len(a)) or real(*a))
    text = " & ".join(f"c{i}" for i in range(4000))
    f = lp._run(text, False)  # uncached
    assert calls == [4000] and len(f.args) == 4000
    assert f is And(*(atom(f"c{i}") for i in range(4000)))
    g = parse(" | ".join(f"c{i}" for i in range(4000)))
    assert len(g.args) == 4000


@pytest.mark.parametrize("text", ["X " * 331 + "a", "X " * 3000 + "a", "!" * 3001 + "a",
                                  "F G " * 1500 + "a", "(" * 3000 + "a" + ")" * 3000,
                                  "a U (" * 1500 + "b" + ")" * 1500, "WX " * 2000 + "a"])
def test_deep_formulas_print_walk_pickle_and_evaluate(text):
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(1000)
    try:
        f = parse(text)
        s = str(f)
        assert parse(s) is f
        f.to_str(spot_ltlf=True)
        g = f.nnf()
        assert g is g.nnf()
        f.is_cosafe()
        f.is_propositional()
        assert f.size >= f.depth
        assert len(f.subformulas()) >= 1
        f.substitute({"a": "z"})
        assert pickle.loads(pickle.dumps(f)) is f
        evaluate(f, [{"a"}, {"b"}, set()])
    finally:
        sys.setrecursionlimit(limit)


def test_deep_formulas_translate_or_hit_a_named_limit(monkeypatch):
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(1000)
    try:
        assert translate(parse("X " * 400 + "a")).num_states == 403
        assert translate(parse("F G " * 200 + "a")).num_states >= 1
        with pytest.raises(FormulaError, match=str(tr.MAX_OBLIGATIONS)):
            translate(parse("F G " * 400 + "a"))
        monkeypatch.setattr(tr, "MAX_DFA_STATES", 50)
        with pytest.raises(FormulaError, match="more than 50 states"):
            translate(parse("X " * 100 + "b"))
    finally:
        sys.setrecursionlimit(limit)


def test_conjunction_over_thousands_of_atoms_translates():
    dfa = translate(parse(" & ".join(f"c{i}" for i in range(300))))
    assert dfa.num_states == 3
    with pytest.raises(HLTLError, match="at most 20 propositions"):
        dfa.table  # noqa: B018


def test_deep_keys_sort_without_recursion_error():
    a, b = parse("X " * 2500 + "a"), parse("X " * 2500 + "b")
    assert fm._cmp_keys(a._key, b._key) == -1 and fm._cmp_keys(b._key, a._key) == 1
    assert fm._cmp_keys(a._key, a._key) == 0
    assert And(b, a).args == (a, b)
    small = [parse(t) for t in ("a", "!a", "b", "X a", "a U b", "F(a & b)", "G b", "X X a")]
    expected = sorted(small, key=lambda g: g._key)
    import functools
    assert sorted(small, key=functools.cmp_to_key(
        lambda f, g: fm._cmp_keys(f._key, g._key))) == expected


@pytest.mark.parametrize("bad", [["F a"], 5, None, b"F a", {"F a": 1}, 1.5])
def test_parse_of_a_non_string_is_a_parse_error(bad):
    with pytest.raises(ParseError, match="must be a string"):
        parse(bad)


def test_formula_length_limit():
    with pytest.raises(ParseError, match=str(lp.MAX_FORMULA_LENGTH)):
        parse("a" * (lp.MAX_FORMULA_LENGTH + 1))


@pytest.mark.parametrize("call", [lambda: fm.Not(5), lambda: And(atom("a"), "b"),
                                  lambda: X(None), lambda: fm.U(atom("a"), 3),
                                  lambda: atom(["a"]), lambda: translate(5),
                                  lambda: atom("a").substitute({"a": 5})])
def test_constructors_type_check(call):
    with pytest.raises(FormulaError):
        call()


# ---- spec files -------------------------------------------------------------------------------

@pytest.mark.parametrize("change, match", [
    ({"propositions": {"a": {"agents": 5}}}, "'agents' must be"),
    ({"propositions": {"a": {"region": ["dock"]}}}, "'region' must be one region name"),
    ({"propositions": {"a": {"description": ["x"]}}}, "'description' must be a string"),
    ({"name": ["x"]}, "'name' must be a string"),
    ({"root": 5}, "'root' must be a string"),
    ({"map": {"a": 1}}, "'map' must be a string"),
    ({"instruction": 3.5}, "'instruction' must be a string"),
    ({"agents": {"r1": {"start": ["dock"]}}}, "'start' must be a name"),
    ({"roles": {"a": {"type": {"x": 1}}}}, "'type' must be a name"),
])
def test_wrong_typed_spec_fields_are_spec_errors(change, match):
    with pytest.raises(SpecError, match=match):
        quiet(load_spec, {**BASE, **change})


@pytest.mark.parametrize("call", [
    lambda: load_spec(5), lambda: load_spec(None), lambda: load_spec(BASE, world=5),
    lambda: load_spec("a" * 5000), lambda: load_spec("a\x00b"),
    lambda: sm.Agent(start=5), lambda: sm.Proposition(agents=["r1"]),
    lambda: sm.Spec(name=5, root="t1", nodes={"t1": "F a"}),
    lambda: sm.Spec(name="x", root="t1", nodes={"t1": parse("F a")}),
    lambda: quiet(load_spec, BASE).bind(["r1"]),
    lambda: sm.save_spec("not a spec", "/tmp/x.yaml"),
])
def test_loader_and_constructor_arguments_are_type_checked(call):
    with pytest.raises(HLTLError):
        call()


def test_yaml_nested_1000_deep_is_a_clear_error(tmp_path):
    p = write(tmp_path, "root: t1\nnodes:\n  t1: " + "[" * 1000 + "]" * 1000 + "\n")
    with pytest.raises(SpecError, match=f"more than {yamlsafe.MAX_YAML_DEPTH} levels"):
        load_spec(p)


BOMB = ('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
        + "".join(f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]\n"
                  for p, c in zip("abcdefgh", "bcdefghi", strict=True)))


def test_alias_bomb_in_a_spec_is_refused(tmp_path):
    with pytest.raises(SpecError, match="aliases"):
        load_spec(write(tmp_path, "root: t1\n" + BOMB.replace("a: &a", "name: &a")
                        + "nodes: {t1: *i}\n"))


def test_alias_bomb_in_a_map_a_spec_names_is_refused(tmp_path):
    m = write(tmp_path, BOMB + "nodes: {x: [0, 0]}\nregions: {dock: {nodes: [x]}}\n", "m.yaml")
    with pytest.raises(MapError, match="aliases"):
        load_map(m)
    with pytest.raises(SpecError, match="aliases"):
        load_spec({"map": str(m), "root": "t1", "nodes": {"t1": "F dock_r1"},
                   "agents": {"r1": {}}})


def test_duplicate_keys_are_refused_with_file_and_line(tmp_path):
    p = write(tmp_path, "root: t1\nnodes:\n  t1: F a\nnodes:\n  t1: F b\n")
    with pytest.raises(SpecError, match=r"x\.yaml:4: .*duplicate key 'nodes'.*line 2"):
        load_spec(p)
    q = write(tmp_path, "root: t1\nnodes:\n  t1: F a\n  t1: F b\n", "y.yaml")
    with pytest.raises(SpecError, match=r"y\.yaml:4: .*duplicate key 't1'"):
        load_spec(q)


def test_nul_byte_and_oversized_spec_files(tmp_path):
    with pytest.raises(SpecError, match="NUL"):
        load_spec(write(tmp_path, "root: t1\nnodes: {t1: F\x00 a}\n"))
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (yamlsafe.MAX_FILE_BYTES + 10))
    with pytest.raises(SpecError, match="larger than"):
        load_spec(big)


def test_unreachable_chain_of_3000_nodes_is_linear():
    n = 3000
    nodes = {"t1": "F a"} | {f"n{i}": f"F n{i + 1}" for i in range(n)} | {f"n{n}": "F a"}
    with pytest.raises(SpecError, match="node n0 is not reachable from the root t1"):
        load_spec({**BASE, "nodes": nodes})
    cyc = {"t1": "F a", **{f"n{i}": f"F n{(i + 1) % n}" for i in range(n)}}
    with pytest.raises(SpecError, match=r"cycle: n0 -> n1 -> n2 -> .* -> n2999 -> n0'?\Z"):
        load_spec({**BASE, "nodes": cyc})


def test_a_1000_deep_tree_loads():
    nodes = {f"n{i}": f"F n{i + 1}" for i in range(1000)} | {"n1000": "F a"}
    spec = load_spec({**BASE, "root": "n0", "nodes": nodes})
    assert spec.depth == 1001


def test_spec_node_count_limit():
    nodes = {f"n{i}": "F a" for i in range(sm.MAX_SPEC_NODES + 1)}
    with pytest.raises(SpecError, match=f"at most {sm.MAX_SPEC_NODES}"):
        load_spec({**BASE, "nodes": nodes})


def test_save_spec_uses_the_umask(tmp_path):
    spec = quiet(load_spec, BASE)
    old = os.umask(0o022)
    try:
        p = sm.save_spec(spec, tmp_path / "s.yaml")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o644
    assert quiet(load_spec, p).nodes == spec.nodes


# ---- maps -------------------------------------------------------------------------------------

@pytest.mark.parametrize("text, match", [
    ("nodes: {a: [0, 0], b: [1, 0]}\nedges: [[[a], b]]\n", "node names"),
    ("nodes: {a: [0, 0], b: [1, 0]}\nedges: [[a, {x: 1}]]\n", "node names"),
    ("nodes: {a: [0, 0]}\nregions: {r: {nodes: [[a]]}}\n", "node names"),
    ("nodes: {a: [.inf, 4]}\n", "finite"),
    ("nodes: {a: [.nan, 4]}\n", "finite"),
    ("nodes: {a\x00: [0, 0]}\n", "NUL"),
    ("grid: {width: 300, height: 300}\n", f"more than {mf.MAX_MAP_NODES}"),
    ("grid: {width: 1000000000, height: 1}\n", f"more than {mf.MAX_GRID_CELLS}"),
    ("nodes: {a: [0, 0], b: [1, 0]}\nedges: [[a, b, {length: 1000000000}]]\n", "nodes, more"),
    ("grid: {width: 1, height: 1}\nregions: {" + ", ".join(f"r{i}: {{nodes: ['0,0']}}" for i in
                                                         range(mf.MAX_REGIONS + 1)) + "}\n",
     "regions, more than"),
    ("grid: {width: 500, height: 500, obstacles: ["
     + ", ".join(["[0, 499, 0, 499]"] * 20) + "]}\n", "more than 250000 cells|cells in total"),
    ("nodes: " + "[" * 200 + "]" * 200 + "\n", "levels deep"),
])
def test_bad_maps_are_map_errors(tmp_path, text, match):
    with pytest.raises(MapError, match=match):
        load_map(write(tmp_path, text))


@pytest.mark.parametrize("arg", [5, None, ["supermarket"], "a" * 5000, "sup\x00ermarket"])
def test_load_map_argument_checks(arg):
    with pytest.raises(MapError):
        load_map(arg)


def test_worldmap_pickles_and_deep_copies():
    w = load_map("supermarket")
    w2 = pickle.loads(pickle.dumps(w))
    assert w2.node_names == w.node_names and (w2.dist == w.dist).all()
    assert w2.regions_of("2,0") == w.regions_of("2,0")
    assert not w2.dist.flags.writeable and not w2.regions["dock"].flags.writeable
    with pytest.raises(TypeError):
        w2.regions["x"] = 1  # still a read-only view
    assert copy.deepcopy(w) is w and copy.copy(w) is w


def test_largest_allowed_corridor_map_builds():
    n = mf.MAX_MAP_NODES
    w = parse_map({"nodes": {"a": [0, 0], "b": [1, 0]}, "edges": [["a", "b", {"length": n - 1}]],
                   "regions": {"ra": {"nodes": ["a"]}, "rb": {"nodes": ["b"]}}})
    assert len(w.node_names) == n


# ---- hypothesis: bad input of every kind ------------------------------------------------------

junk = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), st.floats(),
              st.text(max_size=20), st.sampled_from(["F a", "t1", "dock", "\x00", "a" * 300])),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=5), inner, max_size=4)),
    max_leaves=10)

fields = st.sampled_from(["name", "root", "map", "instruction", "nodes", "agents", "roles",
                          "propositions", "description"])
subfields = st.sampled_from([("propositions", "a", "region"), ("propositions", "a", "agents"),
                             ("propositions", "a", "description"), ("agents", "r1", "start"),
                             ("agents", "r1", "type"), ("roles", "x", "type"),
                             ("nodes", "t1", None)])


@FUZZ
@given(st.one_of(st.tuples(fields, junk), st.tuples(subfields, junk)))
def test_fuzz_wrong_types_in_spec_dicts(change):
    where, value = change
    spec = copy.deepcopy(BASE)
    if isinstance(where, str):
        spec[where] = value
    else:
        top, key, sub = where
        table = spec.setdefault(top, {})
        if sub is None:
            table[key] = value
        else:
            table.setdefault(key, {})[sub] = value
    with contextlib.suppress(HLTLError):
        quiet(load_spec, spec)


@FUZZ
@given(kind=st.sampled_from(["deep", "alias", "dup", "nul", "control", "text", "merge"]),
       n=st.integers(1, 400), text=st.text(max_size=60))
def test_fuzz_hostile_yaml_spec_and_map_files(tmp_path_factory, kind, n, text):
    body = {
        "deep": "root: t1\nnodes:\n  t1: " + "[" * n + "]" * n + "\n",
        "alias": "name: &a " + text.replace("\n", " ")[:10].join('""') + "\nroot: *a\n"
                 "nodes: {t1: F a}\n",
        "dup": "root: t1\nnodes: {t1: F a}\n" * (1 + n % 3),
        "nul": "root: t1\nnodes: {t1: F a" + "\x00" * (n % 3 + 1) + "}\n",
        "control": "root: t1\n" + chr(1 + n % 8) + "nodes: {t1: F a}\n",
        "text": text,
        "merge": "base: &b {t1: F a}\nnodes:\n  <<: *b\nroot: t1\n",
    }[kind]
    d = tmp_path_factory.mktemp("y")
    p = d / "s.yaml"
    p.write_text(body, encoding="utf-8")
    try:
        quiet(load_spec, p)
    except HLTLError:
        pass
    else:
        assert kind == "text" or (kind == "dup" and n % 3 == 0), kind  # the rest must fail
    with contextlib.suppress(HLTLError):
        load_map(p)


map_values = st.one_of(junk, st.lists(st.integers(-5, 600), min_size=4, max_size=4),
                       st.lists(st.floats(), min_size=2, max_size=2))


@FUZZ
@given(st.sampled_from(["grid", "graph"]), st.lists(st.tuples(
    st.sampled_from(["width", "height", "obstacles", "obstacle", "node", "pos", "edge",
                     "length", "region", "cells", "synonyms", "name", "description"]),
    map_values), max_size=3))
def test_fuzz_bad_maps(form, changes):
    if form == "grid":
        m = {"grid": {"width": 6, "height": 4, "obstacles": [[1, 1, 1, 2]]},
             "regions": {"dock": {"cells": [[0, 0, 0, 1]], "synonyms": ["depot"]}}}
    else:
        m = {"nodes": {"a": [0, 0], "b": [1, 1]}, "edges": [["a", "b", {"length": 3}]],
             "regions": {"dock": {"nodes": ["a"]}}}
    for what, v in changes:
        if what in ("width", "height", "obstacles") and form == "grid":
            m["grid"][what] = v
        elif what == "obstacle" and form == "grid":
            m["grid"]["obstacles"].append(v)
        elif what == "node" and form == "graph":
            m["nodes"][v if isinstance(v, str) else "c"] = [0, 0]
            m["edges"].append([v, "a"] if not isinstance(v, str) else ["a", v])
        elif what == "pos" and form == "graph":
            m["nodes"]["a"] = v
        elif what == "edge" and form == "graph":
            m["edges"].append(v)
        elif what == "length" and form == "graph":
            m["edges"][0] = ["a", "b", {"length": v}]
        elif what == "region":
            m["regions"]["dock"] = v
        elif what in ("cells", "synonyms"):
            m["regions"].setdefault("dock", {})
            if isinstance(m["regions"]["dock"], dict):
                m["regions"]["dock"][what] = v
        else:
            m[what] = v
    with contextlib.suppress(MapError):
        parse_map(m)


formula_text = st.recursive(
    st.sampled_from(["a", "b", "true", "0", '"x y"', "F1", "Ua", '""', "(", ")", "!", "&"]),
    lambda inner: st.one_of(
        st.tuples(st.sampled_from(["!", "X ", "WX ", "F ", "G ", "X[!] ", "N "]), inner).map(
            "".join),
        st.tuples(inner, st.sampled_from([" & ", " | ", " -> ", " <-> ", " xor ", " U ", " R ",
                                          " W ", " M ", " ", "&&"]), inner).map("".join),
        inner.map(lambda s: f"({s})")),
    max_leaves=40)


@FUZZ
@given(st.one_of(formula_text, st.text(max_size=40)))
def test_fuzz_formula_text_is_a_formula_or_a_parse_error(text):
    try:
        f = parse(text)
    except ParseError:
        return
    assert parse(str(f)) is f
    assert parse(f.to_str(spot_ltlf=False)) is f
    f.nnf()
    f.is_cosafe()
    evaluate(f, [{"a"}, {"b"}])
    with contextlib.suppress(FormulaError):
        translate(f)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.sampled_from(["!", "X ", "WX ", "F ", "G ", "X !", "!X ", "("]),
                min_size=300, max_size=1500), st.sampled_from(["a", "b", "a U b", "a & b"]))
def test_fuzz_deep_valid_formulas_succeed(prefix, leaf):
    text = "".join(prefix) + "(" + leaf + ")" + ")" * prefix.count("(")
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(1000)
    try:
        f = parse(text)
        assert parse(str(f)) is f
        assert pickle.loads(pickle.dumps(f)) is f
        f.nnf()
        f.is_cosafe()
        evaluate(f, [{"a"}, {"a", "b"}, set()])
    finally:
        sys.setrecursionlimit(limit)


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 600), st.sampled_from([" & ", " | ", " xor ", " U ", " -> "]))
def test_fuzz_long_flat_formulas_succeed(n, op):
    f = parse(op.join(f"c{i % 50}" for i in range(n)))
    assert parse(str(f)) is f


@settings(max_examples=40, deadline=None)
@given(st.one_of(st.text(max_size=300), st.binary(max_size=50).map(repr)),
       st.sampled_from(["spec", "map"]))
def test_fuzz_names_and_paths(name, kind):
    with pytest.raises(HLTLError):
        if kind == "spec":
            load_spec("zz_no_such_" + name)
        else:
            load_map("zz_no_such_" + name)


def test_yaml_helpers_keep_plain_files_working():
    node, data = yamlsafe.load("a: &x 1\nb: [1, 2]\n")  # an anchor alone is fine
    assert data == {"a": 1, "b": [1, 2]} and isinstance(node, yaml.MappingNode)


# ---- round 2: big integers, coordinates, capacities, name clashes, BDD size ----------------------

@pytest.mark.parametrize("text", ["map: supermarket\nagents: {r1: {}}\nroot: t1\nnodes: {t1: "
                                  + "9" * 5000 + "}\n",
                                  "root: t1\nnodes: {t1: F a}\npropositions: {a: {region: "
                                  + "1" * 40 + "}}\n"])
def test_huge_integers_in_a_spec_are_refused_at_parse(tmp_path, text):
    with pytest.raises(SpecError, match=r"line \d+, column \d+\): an integer of \d+ digits"):
        load_spec(write(tmp_path, text))


@pytest.mark.parametrize("body, message", [
    ("nodes: {a: [" + "9" * 5000 + ", 0], b: [1, 0]}", "an integer of 5000 digits"),
    ("nodes: {a: [1.0e+39, 0], b: [0, 0]}", "at most 1e\\+09 in size"),
    ("nodes: {a: [0, 0], b: [1, 0]}\ncapacity: 1180591620717411303424", "capacity must be <="),
    ("nodes: {a: [0, 0], b: [1, 0]}\ncapacity: {a: 99999999999}", "capacity must be <="),
])
def test_map_numbers_out_of_range_are_map_errors(tmp_path, body, message):
    text = body + "\nedges: [[a, b]]\nregions: {dock: {nodes: [a]}}\n"
    with pytest.raises(MapError, match=message):
        load_map(write(tmp_path, text))


@given(st.integers(min_value=-(10**60), max_value=10**60))
@FUZZ
def test_any_integer_in_yaml_loads_or_is_refused_by_its_digits(tmp_path_factory, n):
    try:
        _, data = yamlsafe.load(f"a: {n}\n")
    except yaml.YAMLError as e:
        assert len(str(abs(n))) > yamlsafe.MAX_INT_DIGITS and "digits" in yamlsafe.problem(e)[0]
    else:
        assert data == {"a": n}


def test_names_of_map_atoms_cannot_be_nodes_or_declared_propositions():
    base = {"map": "supermarket", "agents": {"r1": {"start": "dock"}}, "root": "t1"}
    with pytest.raises(SpecError, match="node id dock_r1 is the name of a map proposition"):
        load_spec({**base, "nodes": {"t1": "F dock_r1", "dock_r1": "F pet_r1"}})
    with pytest.raises(SpecError, match="proposition dock_r1 has the name of a map proposition"):
        load_spec({**base, "nodes": {"t1": "F dock_r1"},
                   "propositions": {"dock_r1": {"region": "pet", "agents": "r1"}}})
    load_spec({**base, "nodes": {"t1": "F dock_r2"}} | {"agents": {"r2": {"start": "dock"}}})


def test_a_conjunction_of_many_independent_eventualities_stops_at_the_bdd_limit(monkeypatch):
    from hltl_env.logic.families import and_f

    calls = []
    real = tr._Builder.bounded
    monkeypatch.setattr(tr._Builder, "bounded", lambda self, u: calls.append(1) or real(self, u))
    with pytest.raises(FormulaError, match=f"more than {tr.MAX_BDD_NODES} BDD nodes"):
        translate(parse(and_f(24)))
    assert len(calls) < 30  # stopped inside the expansion of the conjunction, not after it
    assert translate(parse(and_f(6))).num_states == 64
