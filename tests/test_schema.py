"""File schemas (hltl_env.schema): the strict JSON reader and the cassette format.

Each malformed cassette of the second fuzz round, and hypothesis-generated ones, must end in one
``CassetteError`` naming the file and the key path, never a raw KeyError/TypeError.
"""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hltl_env import schema
from hltl_env.errors import HLTLError
from hltl_env.nl.cassettes import CASSETTE_DIR
from hltl_env.nl.client import Cassette, CassetteError

GOOD = json.loads((CASSETTE_DIR / "opp_task2.json").read_text())


def write(tmp_path, obj=None, raw=None):
    p = tmp_path / "c.json"
    if raw is None:
        raw = json.dumps(obj).encode()
    p.write_bytes(raw)
    return p


def test_every_shipped_cassette_follows_the_schema():
    for p in CASSETTE_DIR.glob("*.json"):
        assert Cassette.load(p).entries


def drop(key):
    return {**GOOD, "exchanges": [{k: v for k, v in e.items() if k != key}
                                  for e in GOOD["exchanges"]]}


@pytest.mark.parametrize("obj, where", [
    ([1, 2, 3], "the top level: must be an object with 'exchanges'.*, got a list"),
    ({**GOOD, "exchanges": {"a": 1}}, "exchanges: must be a list of recorded exchanges.*got an object"),
    (drop("key"), r"exchanges\[0\] \(exchange 0\): missing required key 'key'"),
    (drop("response"), r"exchanges\[0\] \(exchange 0, key [0-9a-f]+\): missing required key 'response'"),
    ({**GOOD, "exchanges": [{**e, "response": None} for e in GOOD["exchanges"]]},
     r"exchanges\[0\]\.response .*must be the model's answer text \(a string\), got null"),
    ({**GOOD, "args": "abc"}, "args: must be the translate arguments.*got a string"),
    ({**GOOD, "args": {**GOOD["args"], "instruction": 5}}, "args.instruction: must be the instruction text \\(a string\\), got an integer"),
    ({**GOOD, "args": {**GOOD["args"], "propositions": [1]}}, "args.propositions: must be an object.*got a list"),
    ({**GOOD, "args": {**GOOD["args"], "agents": {"r1": 3}}}, r"args.agents.r1: must be a start region name \(a string\) or null, got an integer"),
    ({**GOOD, "args": {**GOOD["args"], "colour": 1}}, "args: unknown key 'colour' \\(allowed: name, instruction"),
    ({**GOOD, "exchanges": [{**GOOD["exchanges"][0], "key": "XYZ"}]}, r"exchanges\[0\]\.key"),
    ({**GOOD, "exchanges": [{**GOOD["exchanges"][0], "messages": "hi"}]},
     r"exchanges\[0\]\.messages"),
])
def test_malformed_cassettes_name_file_and_key(tmp_path, obj, where):
    p = write(tmp_path, obj)
    with pytest.raises(CassetteError, match=where) as e:
        Cassette.load(p)
    assert str(e.value).startswith(str(p))


@pytest.mark.parametrize("raw, message", [
    (json.dumps(GOOD).encode().replace(b"Robot_1", b"Robot_\xff", 1),
     r"line 1: not UTF-8 text \(byte 0xff at offset \d+\)"),
    (json.dumps(GOOD)[:-1].encode() + b', "n": ' + b"9" * 5000 + b"}",
     r"line 1, column \d+: not valid JSON: an integer of 5000 digits \(at most 30\)"),
    (b'{"exchanges": [], "n": NaN}', "NaN is not JSON"),
    (b'{"exchanges": [], "n": 1e999}', "too large"),
    (b'{"exchanges": [', "line 1, column 16: not valid JSON"),
    (b"[" * 100_000, "nested too deeply|not valid JSON"),
])
def test_unreadable_cassette_bytes(tmp_path, raw, message):
    with pytest.raises(CassetteError, match=message):
        Cassette.load(write(tmp_path, raw=raw))


JSON = st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False)
                    | st.text(max_size=8),
                    lambda kids: st.lists(kids, max_size=4)
                    | st.dictionaries(st.text(max_size=6), kids, max_size=4), max_leaves=20)
KEYS = st.sampled_from(["exchanges", "args", "model", "about", "key", "response", "stage",
                        "messages", "instruction", "agents", "propositions", "map"])


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_any_json_is_a_cassette_or_a_cassette_error(tmp_path_factory, data):
    """Random edits of a real cassette: replace one value anywhere by random JSON."""
    obj = json.loads(json.dumps(GOOD))
    node, key = obj, None
    for _ in range(data.draw(st.integers(0, 4))):
        if isinstance(node, dict) and node:
            key = data.draw(st.sampled_from(sorted(node)) | KEYS)
        elif isinstance(node, list) and node:
            key = data.draw(st.integers(0, len(node) - 1))
        else:
            break
        if ((isinstance(node, dict) and key in node) or isinstance(node, list)) and \
                isinstance(node[key], dict | list):
            node = node[key]
            continue
        break
    value = data.draw(JSON)
    if isinstance(node, dict):
        node[key if isinstance(key, str) else "x"] = value
    elif isinstance(node, list) and node:
        node[key if isinstance(key, int) else 0] = value
    p = tmp_path_factory.mktemp("c") / "c.json"
    p.write_text(json.dumps(obj))
    try:
        Cassette.load(p)
    except CassetteError as e:
        assert str(e).startswith(str(p)) and "\n" not in str(e)


def test_schema_checker_reports_the_path_and_the_allowed_value():
    with pytest.raises(HLTLError, match=r"f.json: exchanges\[1\]: must be an exchange: an "
                                        "object .*, got an integer 7"):
        schema.check({"exchanges": [GOOD["exchanges"][0], 7]}, "cassette", "f.json")


def test_every_schema_uses_only_supported_keywords():
    def walk(s):
        assert set(s) <= schema.KEYWORDS, set(s) - schema.KEYWORDS
        for sub in s.get("properties", {}).values():
            walk(sub)
        for key in ("items", "additionalProperties", "propertyNames"):
            if isinstance(s.get(key), dict):
                walk(s[key])
        for sub in s.get("anyOf", ()):
            walk(sub)

    names = [p.name.removesuffix(".schema.json") for p in schema.SCHEMA_DIR.glob("*.json")]
    assert {"spec", "cassette"} <= set(names)
    for name in names:
        walk(schema.schema(name))


def test_the_spec_schema_agrees_with_the_loader():
    """Every shipped spec follows it, its limits are the loader's, and whatever the loader
    accepts follows it."""
    from hltl_env import data
    from hltl_env.spec import load_spec
    from hltl_env.spec import model as sm
    from hltl_env.world import yamlsafe

    s = schema.schema("spec")
    assert set(s["properties"]) == set(sm.TOP_KEYS)
    assert s["properties"]["nodes"]["maxProperties"] == sm.MAX_SPEC_NODES
    assert s["properties"]["agents"]["maxProperties"] == sm.MAX_SPEC_AGENTS
    assert s["properties"]["propositions"]["maxProperties"] == sm.MAX_SPEC_PROPOSITIONS
    for name in data.shipped("specs"):
        path = data.resolve("specs", name)
        schema.check(yamlsafe.load(yamlsafe.read_text(path))[1], "spec", path)
        assert load_spec(name).node_ids


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(["name", "map", "agents", "roles", "propositions",
                                        "root", "nodes", "instruction", "colour"]), JSON,
                       max_size=5))
def test_random_spec_edits_are_a_spec_or_a_spec_error(change):
    import warnings

    from hltl_env.errors import SpecError
    from hltl_env.spec import load_spec

    raw = {"root": "t1", "nodes": {"t1": "F a"}, "propositions": {"a": {}}, **change}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            load_spec(raw)
        except SpecError as e:
            assert str(e)
        else:
            assert schema.problem(raw, "spec") is None, raw


def test_shipped_maps_and_accepted_maps_follow_the_map_schema():
    from hltl_env import data
    from hltl_env.world import mapfile, yamlsafe

    s = schema.schema("map")
    assert set(s["properties"]) == set(mapfile.TOP_KEYS)
    assert s["properties"]["regions"]["maxProperties"] == mapfile.MAX_REGIONS
    for name in data.shipped("maps"):
        path = data.resolve("maps", name)
        schema.check(yamlsafe.load(yamlsafe.read_text(path))[1], "map", path)
    for bad in ({"nodes": {"a": [1e39, 0]}}, {"nodes": {"a": [0, 0]}, "capacity": 2**70},
                {"grid": {"width": 3}}, {"nodes": {}, "regions": {"a_b": {}}}):
        assert schema.problem(bad, "map") is not None


def test_a_saved_plan_follows_the_plan_schema(tmp_path):
    from hltl_env.planning import plan

    p = plan("opp_task2", "supermarket_regions", budget=20)
    data = json.loads(p.save(tmp_path / "p.json").read_text())
    schema.check(data, "plan", "p.json")
    schema.check(data["bound_spec"], "spec", "p.json: bound_spec")
