"""The project's exception types: every error a user can cause is an ``HLTLError``.

Messages read like a compiler's: where (file, node, line, column), what was wrong, what is allowed.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class HLTLError(Exception):
    """Base class of every error a user of hltl_env can cause."""


class ParseError(HLTLError):
    """An LTL formula that does not parse. ``line``/``column`` are 1-based."""

    def __init__(self, message: str, *, text: str = "", line: int = 0, column: int = 0):
        super().__init__(message)
        self.text, self.line, self.column = text, line, column


class SpecError(HLTLError):
    """An invalid hierarchical spec; the message names the file, the node and the position."""

    def __init__(self, message: str, *, file: str | None = None, node: str | None = None,
                 line: int | None = None, column: int | None = None):
        place = [f"node {node}"] if node else []
        if column is not None:
            place.append(f"line {line}, column {column}" if line and line > 1 else f"column {column}")
        prefix = ": ".join(p for p in (file, ", ".join(place)) if p)
        super().__init__(f"{prefix}: {message}" if prefix else message)
        self.file, self.node, self.line, self.column = file, node, line, column
        self.reason = message


class MapError(HLTLError):
    """An invalid map file or an unknown node/region name."""


class PlanError(HLTLError):
    """No plan exists (or none was found within the budget); names the node that cannot be met."""

    def __init__(self, message: str, *, node: str | None = None):
        super().__init__(message)
        self.node = node


class TranslationError(HLTLError):
    """The LLM pipeline could not produce a valid spec within its attempts."""


def did_you_mean(name: str, known: Iterable[str], limit: int = 12) -> str:
    """``"(did you mean 'x'? known: a, b, ...)"`` -- the hint every unknown-name error carries."""
    known = sorted(set(known))
    close = difflib.get_close_matches(name, known, n=1)
    shown = ", ".join(known[:limit]) + (", ..." if len(known) > limit else "")
    hint = f"did you mean '{close[0]}'? " if close else ""
    return f"({hint}known: {shown or 'none'})"
