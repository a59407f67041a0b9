"""YAML for user files (maps, specs): bounded size and depth, no aliases, no duplicate keys.

PyYAML's ``safe_load`` is safe against code execution but not against the rest of bad input: a
1000-deep document overflows the composer's recursion, an alias bomb ("billion laughs") is a
small file that expands exponentially once walked, a repeated key silently replaces the
first, and an integer of 5000 digits meets Python's int-conversion limit as a bare
``ValueError``. :class:`StrictLoader` refuses all four with a ``yaml.MarkedYAMLError`` that
carries the line and column, which the map and spec loaders turn into their own errors.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError

from hltl_env.argtypes import MAX_INT_DIGITS

#: Deepest nesting of mappings and lists in a map or spec file (real files use fewer than 6).
MAX_YAML_DEPTH = 64
#: Largest map or spec file read, in bytes.
MAX_FILE_BYTES = 2 * 1024 * 1024


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses aliases, duplicate keys and nesting beyond the limit."""

    def __init__(self, stream: Any):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()  # type: ignore[no-untyped-call]
            raise ComposerError(None, None, f"YAML aliases (*{event.anchor}) are not allowed: "
                                "write the value out", event.start_mark)
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise ComposerError(None, None, f"nested more than {MAX_YAML_DEPTH} levels deep "
                                    "(the limit)", self.peek_event().start_mark)  # type: ignore[no-untyped-call]
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_yaml_int(self, node: Any) -> Any:
        digits = sum(ch.isdigit() for ch in str(node.value))
        if digits > MAX_INT_DIGITS:
            raise ConstructorError(None, None, f"an integer of {digits} digits (at most "
                                   f"{MAX_INT_DIGITS})", node.start_mark)
        return super().construct_yaml_int(node)

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
            first: dict[Any, int] = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    seen = key in first
                except TypeError:
                    raise ConstructorError("while constructing a mapping", node.start_mark,
                                           "found an unhashable key (a key must be a plain "
                                           "name)", key_node.start_mark) from None
                if seen:
                    raise ConstructorError(None, None, f"duplicate key {key!r} (first given at "
                                           f"line {first[key]})", key_node.start_mark)
                first[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


StrictLoader.add_constructor("tag:yaml.org,2002:int", StrictLoader.construct_yaml_int)


def load(text: str) -> tuple[yaml.Node | None, Any]:
    """The node tree (for line numbers) and the plain data of a YAML document.

    Raises ``yaml.YAMLError`` (usually a ``MarkedYAMLError`` with ``problem_mark``).
    """
    loader = StrictLoader(text)
    try:
        node = loader.get_single_node()
        data = None if node is None else loader.construct_document(node)
    finally:
        loader.dispose()
    return node, data


def read_text(path: Path) -> str:
    """The file's text (UTF-8), refusing files over ``MAX_FILE_BYTES``.

    Raises ``OSError``, ``UnicodeDecodeError`` or ``ValueError`` (too large) for the caller to
    wrap in its own error type.
    """
    with open(path, "rb") as fh:
        raw = fh.read(MAX_FILE_BYTES + 1)
    if len(raw) > MAX_FILE_BYTES:
        raise ValueError(f"file is larger than {MAX_FILE_BYTES} bytes (the limit)")
    return raw.decode("utf-8")


def problem(e: yaml.YAMLError) -> tuple[str, int | None, int | None]:
    """``(problem text, line, column)`` of a YAML error (1-based; None when unknown)."""
    mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
    text = getattr(e, "problem", None) or getattr(e, "context", None)
    if isinstance(e, yaml.reader.ReaderError):
        text = (f"unacceptable character #x{e.character:04x} at position {e.position}: "
                "control characters (such as NUL) are not allowed"
                if isinstance(e.character, int) else str(e))
    if mark is None:
        return text or str(e), None, None
    return text or "invalid YAML", mark.line + 1, mark.column + 1
