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
    ([1, 2, 3], "the top level: got a list"),
    ({**GOOD, "exchanges": {"a": 1}}, "exchanges: got an object"),
    (drop("key"), r"exchanges\[0\]\.key \(exchange 0\): missing"),
    (drop("response"), r"exchanges\[0\]\.response \(exchange 0, key [0-9a-f]+\): missing"),
    ({**GOOD, "exchanges": [{**e, "response": None} for e in GOOD["exchanges"]]},
     r"exchanges\[0\]\.response .*got null \(allowed: the model's answer text"),
    ({**GOOD, "args": "abc"}, "args: got a string"),
    ({**GOOD, "args": {**GOOD["args"], "instruction": 5}}, "args.instruction: got an integer"),
    ({**GOOD, "args": {**GOOD["args"], "propositions": [1]}}, "args.propositions: got a list"),
    ({**GOOD, "args": {**GOOD["args"], "agents": {"r1": 3}}}, r"args.agents.r1: got an integer"),
    ({**GOOD, "args": {**GOOD["args"], "colour": 1}}, "args.colour: unknown key"),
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
    with pytest.raises(HLTLError, match=r"f.json: exchanges\[1\]: got an integer 7 \(allowed: "
                                        "an exchange"):
        schema.check({"exchanges": [GOOD["exchanges"][0], 7]}, "cassette", "f.json")


def test_every_schema_uses_only_supported_keywords():
    def walk(s):
        if isinstance(s, dict):
            if "type" in s or "properties" in s or "anyOf" in s:
                assert set(s) <= schema.KEYWORDS, set(s) - schema.KEYWORDS
            for v in s.values():
                walk(v)
        elif isinstance(s, list):
            for v in s:
                walk(v)

    for p in schema.SCHEMA_DIR.glob("*.schema.json"):
        walk(schema.schema(p.name.removesuffix(".schema.json")))
