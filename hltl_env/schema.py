"""File schemas: one JSON Schema per file format the project reads, and the checker that applies it.

The schemas live in ``hltl_env/schemas/`` (``spec``, ``map``, ``cassette``, ``plan``), as plain
JSON Schema (draft 2020-12), so editors and other tools can use them and the user docs can
point at them. :func:`check` validates parsed data against one, and its error names the file,
the key path (``exchanges[3].response``) and what is allowed there (the schema's
``description`` of that key, its types, enum or range). It reads the subset of JSON Schema the
schemas use: ``type``, ``properties``, ``required``, ``additionalProperties``, ``items``,
``enum``, ``pattern``, ``propertyNames``, ``anyOf``, ``minimum``/``maximum``,
``minLength``/``maxLength``, ``minItems``/``maxItems``, ``maxProperties``; an unknown keyword
is a bug in the schema and raises at once.

:func:`load_json` is the strict JSON reader for user files: UTF-8 (the byte offset of a bad
byte in the error), at most ``MAX_JSON_BYTES``, integers of at most
``argtypes.MAX_INT_DIGITS`` digits and no ``NaN``/``Infinity`` -- refused at parse, before
Python's own 4300-digit guard raises a bare ``ValueError``.

A bottom-layer module (it imports only ``errors`` and ``argtypes``), so every layer may use it.
"""

from __future__ import annotations

import functools
import json
import math
import re
from pathlib import Path
from typing import Any

from hltl_env.argtypes import MAX_INT_DIGITS
from hltl_env.errors import HLTLError

SCHEMA_DIR = Path(__file__).parent / "schemas"
#: Largest JSON file read (a cassette of a long translation is a few hundred kB).
MAX_JSON_BYTES = 64 * 1024 * 1024
KEYWORDS = {"$schema", "$id", "title", "description", "type", "properties", "required",
            "additionalProperties", "items", "enum", "pattern", "propertyNames", "anyOf",
            "minimum", "maximum", "minLength", "maxLength", "minItems", "maxItems",
            "maxProperties", "examples", "default"}
_TYPES = {"object": dict, "array": list, "string": str, "boolean": bool, "null": type(None)}


class SchemaError(HLTLError):
    """Data that does not follow its file format (the message names file, key and what is
    allowed). A loader may pass its own error type instead (``CassetteError``, ...)."""


@functools.cache
def schema(name: str) -> dict:
    """The JSON Schema of file format ``name`` (``"spec"``, ``"map"``, ``"cassette"``,
    ``"plan"``)."""
    with open(SCHEMA_DIR / f"{name}.schema.json", encoding="utf-8") as fh:
        return json.load(fh)


def key_path(path: tuple[str | int, ...]) -> str:
    """``("exchanges", 3, "key")`` -> ``"exchanges[3].key"``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "the top level"


def _is(value: Any, kind: str) -> bool:
    if kind == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "number":
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, _TYPES[kind])


def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            type(None): "null", int: "an integer", float: "a number"}.get(
        type(value), type(value).__name__)


def _short(value: Any, limit: int = 50) -> str:
    r = json.dumps(value, ensure_ascii=False, default=str) if not isinstance(value, str) \
        else repr(value)
    return r if len(r) <= limit else r[:limit - 3] + "..."


def _allowed(s: dict) -> str:
    """What a schema allows, in words: its description, else its types/enum."""
    if "description" in s:
        return s["description"]
    if "enum" in s:
        return "one of " + ", ".join(_short(v) for v in s["enum"])
    if "anyOf" in s:
        return " or ".join(_allowed(a) for a in s["anyOf"])
    t = s.get("type")
    return " or ".join(t) if isinstance(t, list) else (t or "anything")


def _got(value: Any) -> str:
    return "got null" if value is None else f"got {_kind(value)} {_short(value)}"


class _Fail(Exception):
    def __init__(self, path: tuple, message: str):
        super().__init__(message)
        self.path, self.message = path, message


def _walk(value: Any, s: dict, path: tuple) -> None:
    unknown = set(s) - KEYWORDS
    if unknown:
        raise AssertionError(f"schema keyword(s) {sorted(unknown)} are not supported")
    if "anyOf" in s:
        fails = []
        for alt in s["anyOf"]:
            try:
                _walk(value, alt, path)
                break
            except _Fail as f:
                fails.append(f)
        else:
            deepest = max(fails, key=lambda f: len(f.path))
            if len(deepest.path) > len(path):  # it matched one alternative's type: say why
                raise deepest
            raise _Fail(path, f"must be {_allowed(s)}, {_got(value)}")
    types = s.get("type")
    if types is not None:
        kinds = types if isinstance(types, list) else [types]
        if not any(_is(value, k) for k in kinds):
            raise _Fail(path, f"must be {_allowed(s)}, {_got(value)}")
    if "enum" in s and value not in s["enum"]:
        raise _Fail(path, f"must be {_allowed(s)}, got {_short(value)}")
    if isinstance(value, str):
        if "pattern" in s and not re.fullmatch(s["pattern"], value):
            raise _Fail(path, f"must be {_allowed(s)} (matching {s['pattern']}), got "
                              f"{_short(value)}")
        if len(value) < s.get("minLength", 0):
            raise _Fail(path, f"must be {_allowed(s)}, got {_short(value)}")
        if "maxLength" in s and len(value) > s["maxLength"]:
            raise _Fail(path, f"is a string of {len(value)} characters (at most "
                              f"{s['maxLength']})")
    if _is(value, "number"):
        if "minimum" in s and value < s["minimum"]:
            raise _Fail(path, f"must be {_allowed(s)}, at least {s['minimum']}; got {value}")
        if "maximum" in s and value > s["maximum"]:
            raise _Fail(path, f"must be {_allowed(s)}, at most {s['maximum']}; got "
                              f"{_short(value)}")
    if isinstance(value, list):
        if len(value) < s.get("minItems", 0):
            raise _Fail(path, f"has {len(value)} items (at least {s['minItems']}: "
                              f"{_allowed(s)})")
        if "maxItems" in s and len(value) > s["maxItems"]:
            raise _Fail(path, f"has {len(value)} items (at most {s['maxItems']})")
        if "items" in s:
            for i, v in enumerate(value):
                _walk(v, s["items"], (*path, i))
    if isinstance(value, dict):
        if "maxProperties" in s and len(value) > s["maxProperties"]:
            raise _Fail(path, f"has {len(value)} entries (at most {s['maxProperties']})")
        props = s.get("properties", {})
        for k in s.get("required", ()):
            if k not in value:
                what = props.get(k, {}).get("description")
                raise _Fail(path, f"missing required key {k!r}" + (f" ({what})" if what else ""))
        extra = s.get("additionalProperties", True)
        names = s.get("propertyNames")
        for k, v in value.items():
            if not isinstance(k, str):
                raise _Fail(path, f"key {_short(k)} is not a string (keys are names)")
            if names is not None:
                try:
                    _walk(k, names, (*path, k))
                except _Fail:
                    raise _Fail((*path, k), f"the name {k!r} is not allowed (must be "
                                            f"{_allowed(names)})") from None
            if k in props:
                _walk(v, props[k], (*path, k))
            elif extra is False:
                raise _Fail(path, f"unknown key {k!r} (allowed: {', '.join(props) or 'none'})")
            elif isinstance(extra, dict):
                _walk(v, extra, (*path, k))


def problem(data: Any, name: str) -> tuple[tuple[str | int, ...], str] | None:
    """The first place where ``data`` breaks schema ``name``: ``(key path, message)`` with the
    message ``"<key path>: <what is wrong and what is allowed>"``; None if it follows it.
    For loaders that add their own detail (a line number) to the error."""
    try:
        _walk(data, schema(name), ())
    except _Fail as f:
        return f.path, f"{key_path(f.path)}: {f.message}"
    return None


def check(data: Any, name: str, file: str | Path | None = None, *,
          error: type[HLTLError] = SchemaError, where: Any = None) -> Any:
    """``data`` if it follows schema ``name``; else ``error`` naming ``file``, the key path and
    what is allowed. ``where(path) -> str`` may add detail to the place (a line, an id)."""
    bad = problem(data, name)
    if bad is not None:
        path, message = bad
        place = key_path(path)
        extra = (where(path) or "") if where is not None else ""
        prefix = f"{file}: " if file else ""
        raise error(f"{prefix}{place}{extra}{message[len(place):]}")
    return data


def _parse_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise ValueError(f"an integer of {digits} digits (at most {MAX_INT_DIGITS})")
    return int(text)


def _parse_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise ValueError(f"the number {text[:30]} is too large (a finite number is allowed)")
    return v


def _parse_constant(text: str) -> Any:
    raise ValueError(f"{text} is not JSON (numbers must be finite)")


def load_json(raw: bytes, file: str | Path, error: type[HLTLError] = SchemaError) -> Any:
    """Parse a user's JSON file strictly (see the module docstring); errors are ``error``
    naming the file, and the line and column where known."""
    if len(raw) > MAX_JSON_BYTES:
        raise error(f"{file}: larger than {MAX_JSON_BYTES} bytes (the limit)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[:e.start].count(b"\n") + 1
        raise error(f"{file}: line {line}: not UTF-8 text (byte 0x{raw[e.start]:02x} at "
                    f"offset {e.start})") from None
    decoder = json.JSONDecoder(parse_int=_parse_int, parse_float=_parse_float,
                               parse_constant=_parse_constant)
    try:
        return decoder.decode(text.lstrip("\ufeff"))
    except json.JSONDecodeError as e:
        raise error(f"{file}: line {e.lineno}, column {e.colno}: not valid JSON: {e.msg}") \
            from None
    except ValueError as e:  # from the hooks above: point at the first long number
        m = re.search(rf"\d{{{MAX_INT_DIGITS + 1},}}|NaN|-?Infinity", text)
        where = ""
        if m is not None:
            line = text.count("\n", 0, m.start()) + 1
            where = f" line {line}, column {m.start() - text.rfind(chr(10), 0, m.start())}:"
        raise error(f"{file}:{where} not valid JSON: {e}") from None
    except RecursionError:
        raise error(f"{file}: nested too deeply") from None
