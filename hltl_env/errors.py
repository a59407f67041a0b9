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


class FormulaError(HLTLError, ValueError):
    """A formula built wrongly in Python (a constructor given a non-formula) or over a limit."""


class SpecError(HLTLError):
    """An invalid hierarchical spec.

    ``line`` is the line in ``file`` where the offending entry starts; ``column`` is the 1-based
    column inside the node's formula. The message reads ``file:line: node t1_2, column 14: ...``.
    """

    def __init__(self, message: str, *, file: str | None = None, node: str | None = None,
                 line: int | None = None, column: int | None = None):
        where = f"{file}:{line}" if file and line else (file or "")
        place = ", ".join(([f"node {node}"] if node else [])
                          + ([f"column {column}"] if column else []))
        prefix = ": ".join(p for p in (where, place) if p)
        super().__init__(f"{prefix}: {message}" if prefix else message)
        self.file, self.node, self.line, self.column = file, node, line, column
        self.reason = message
        self.errors: list[SpecError] = [self]

    @classmethod
    def combine(cls, errors: list[SpecError], total: int | None = None) -> SpecError:
        """One error for all of ``errors``, one per line as a compiler lists them, then their
        count (``total``: how many there were, when only the first ones were kept). Its fields
        (``file``, ``node``, ``line``, ``column``, ``reason``) are the first one's."""
        total = total or len(errors)
        if len(errors) == 1 and total == 1:
            return errors[0]
        first = errors[0]
        shown = "" if total == len(errors) else f", the first {len(errors)} shown"
        out = cls(first.reason, file=first.file, node=first.node, line=first.line,
                  column=first.column)
        out.args = ("\n".join(str(e) for e in errors) + f"\n({total} errors{shown})",)
        out.errors = list(errors)
        return out


class SpecWarning(UserWarning):
    """A spec that is valid but likely not what its author meant (H-LTL requirement 3)."""


class MapError(HLTLError):
    """An invalid map file or an unknown node/region name."""


class PlanError(HLTLError):
    """No plan exists (or none was found within the budget); names the node that cannot be met."""

    def __init__(self, message: str, *, node: str | None = None):
        super().__init__(message)
        self.node = node


class TranslationError(HLTLError):
    """The LLM pipeline could not produce a valid spec within its attempts."""


class OutputError(HLTLError):
    """An output file or directory that cannot be written (names the path and the reason)."""


class MissingExtraError(HLTLError, ImportError):
    """An optional dependency that is not installed; names the extra that brings it in.

    Also an ``ImportError``, so code that falls back when a library is missing still does."""

    def __init__(self, package: str, extra: str):
        super().__init__(f"{package} is not installed; it comes with the {extra!r} extra: "
                         f"pip install 'hltl_env[{extra}]'", name=package)
        self.package, self.extra = package, extra


#: the optional libraries, by top-level module: (the PyPI package, the extra that brings it)
EXTRAS = {
    "rerun": ("rerun-sdk", "viz"), "matplotlib": ("matplotlib", "viz"),
    "openai": ("openai", "nl"),
    "stable_baselines3": ("stable-baselines3", "rl"), "sb3_contrib": ("sb3-contrib", "rl"),
    "supersuit": ("supersuit", "rl"), "torch": ("torch", "rl"), "ray": ("ray[rllib]", "rllib"),
}


def missing_extra(error: ImportError) -> MissingExtraError | None:
    """The ``MissingExtraError`` for an ``ImportError`` of an optional library, else None."""
    if isinstance(error, MissingExtraError):
        return error
    top = (error.name or "").split(".")[0]
    if top not in EXTRAS:
        return None
    package, extra = EXTRAS[top]
    return MissingExtraError(package, extra)


def did_you_mean(name: str, known: Iterable[str], limit: int = 12) -> str:
    """``"(did you mean 'x'? known: a, b, ...)"`` -- the hint every unknown-name error carries."""
    known = sorted(set(known))
    close = difflib.get_close_matches(name, known, n=1)
    shown = ", ".join(known[:limit]) + (", ..." if len(known) > limit else "")
    hint = f"did you mean '{close[0]}'? " if close else ""
    return f"({hint}known: {shown or 'none'})"
