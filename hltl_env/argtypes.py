"""The one argument-checking layer of the public API and the command line.

Every entry point that takes numbers, seeds, generators, agent ids or indices from a user
(``plan``, ``SpecSampler``, ``Monitor``, the envs, the recorder, the CLI) checks them here, so a
wrong type or range is one :class:`ArgumentError` that names the argument, what was given and
what is allowed -- never a ``TypeError`` from deep inside numpy or a silent wrap-around (a
negative index reading another node, ``nan`` seconds meaning "no time").

``ArgumentError`` is an ``HLTLError`` and also a ``TypeError`` and a ``ValueError``, so code that
caught those before keeps working. The ``type=`` callables for argparse (``int_in``,
``seconds_up_to``, ``SEED``, ``BUDGET``) run the same checks on text.
"""

from __future__ import annotations

import argparse
import math
import numbers
from collections.abc import Callable, Collection, Iterable, Mapping
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError, did_you_mean

MAX_SEED = 2**64 - 1  # numpy's SeedSequence takes any non-negative int; 64 bits is plenty
MAX_BUDGET = 86_400.0  # seconds: one day
#: Longest decimal integer read from a user's text or file: more digits are refused before
#: Python's own 4300-digit guard raises its ValueError (no count, size or id needs more).
MAX_INT_DIGITS = 30


class ArgumentError(HLTLError, TypeError, ValueError):
    """An argument of the wrong type or out of range; names it and says what is allowed."""


def _shown(value: Any, limit: int = 60) -> str:
    r = repr(value)
    return r if len(r) <= limit else r[:limit - 3] + "..."


def _given(value: Any) -> str:
    return f"{type(value).__name__} {_shown(value)}"


def integer(value: Any, name: str, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an ``int`` (Python or numpy integers; not bools, floats or strings) in
    ``[lo, hi]``."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ArgumentError(f"{name} must be an integer, got {_given(value)}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ArgumentError(f"{name}: {_shown(v)} is out of range (allowed: {_range(lo, hi)})")
    return v


def _range(lo: float | None, hi: float | None) -> str:
    if lo is not None and hi is not None:
        return f"{lo:g} to {hi:g}" if isinstance(lo, float) else f"{lo} to {hi}"
    return f"at least {lo}" if lo is not None else f"at most {hi}"


def number(value: Any, name: str, lo: float | None = None, hi: float | None = None, *,
           above: bool = False) -> float:
    """``value`` as a finite ``float`` in ``[lo, hi]`` (``above=True``: more than ``lo``).
    ``nan`` and infinities are refused: they compare false with every bound."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ArgumentError(f"{name} must be a number, got {_given(value)}")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    low_ok = lo is None or (v > lo if above else v >= lo)
    if not math.isfinite(v) or not low_ok or (hi is not None and v > hi):
        allowed = (f"more than {lo:g}" + (f", at most {hi:g}" if hi is not None else "")
                   if above and lo is not None else _range(lo, hi))
        raise ArgumentError(f"{name}: {_shown(value)} is out of range (allowed: a finite "
                            f"number, {allowed})")
    return v


def seconds(value: Any, name: str, hi: float = MAX_BUDGET) -> float:
    """A finite number of seconds, more than 0 and at most ``hi``."""
    return number(value, f"{name} (seconds)", 0.0, hi, above=True)


def seed(value: Any, name: str = "seed") -> int | None:
    """``None`` or an integer seed in ``0 .. MAX_SEED``."""
    return None if value is None else integer(value, name, 0, MAX_SEED)


def generator(value: Any, name: str = "rng") -> np.random.Generator:
    """A ``numpy.random.Generator`` (``np.random.default_rng(seed)`` makes one)."""
    if not isinstance(value, np.random.Generator):
        raise ArgumentError(f"{name} must be a numpy.random.Generator (np.random.default_rng"
                            f"(seed)), got {_given(value)}")
    return value


def text(value: Any, name: str) -> str:
    """A string."""
    if not isinstance(value, str):
        raise ArgumentError(f"{name} must be a string, got {_given(value)}")
    return value


def one_of(value: Any, name: str, known: Collection[str], what: str = "") -> str:
    """``value`` if it is one of ``known`` (e.g. an agent id); else the error lists them."""
    if not isinstance(value, str):
        raise ArgumentError(f"{name} must be {what or 'a name'} (a string), got {_given(value)}")
    if value not in known:
        raise ArgumentError(f"{name}: unknown {what or 'name'} {value!r} "
                            f"{did_you_mean(value, known)}")
    return value


def mapping(value: Any, name: str, keys: Collection[str] | None = None,
            what: str = "key") -> Mapping:
    """A mapping (``None`` is not one); with ``keys``, each key must be one of them."""
    if not isinstance(value, Mapping):
        raise ArgumentError(f"{name} must be a mapping, got {_given(value)}")
    if keys is not None:
        for k in value:
            one_of(k, f"{name}", keys, what)
    return value


def indices(values: Any, name: str, n: int, count: int | None = None) -> list[int]:
    """A sequence of integers in ``0 .. n-1`` (no negative wrap-around), of length ``count``."""
    if isinstance(values, str | bytes | Mapping) or not isinstance(values, Iterable):
        raise ArgumentError(f"{name} must be a sequence of integers, got {_given(values)}")
    out = [integer(v, f"{name}[{i}]", 0, n - 1) for i, v in enumerate(values)]
    if count is not None and len(out) != count:
        raise ArgumentError(f"{name} has {len(out)} entries, expected {count}")
    return out


def decimal(text_: str, name: str, max_digits: int = MAX_INT_DIGITS) -> int:
    """A decimal integer read from text (ASCII digits only: ``'²'.isdigit()`` is True in
    Python, ``int('²')`` fails), refusing more than ``max_digits`` digits."""
    t = text_.strip()
    digits = t.lstrip("+-")
    if not digits or not (digits.isascii() and digits.isdigit()) or len(t) - len(digits) > 1:
        raise ArgumentError(f"{name}: {_shown(text_)} is not an integer")
    if len(digits) > max_digits:
        raise ArgumentError(f"{name}: an integer of {len(digits)} digits (at most "
                            f"{max_digits})")
    return int(t)


# ---- argparse ``type=`` callables on the same checks -------------------------------------------

def _argparse(check: Callable[[str], Any], what: str) -> Callable[[str], Any]:
    def parse(text_: str) -> Any:
        try:
            return check(text_)
        except ArgumentError as e:
            raise argparse.ArgumentTypeError(str(e).split(": ", 1)[-1]) from None

    parse.__name__ = what
    return parse


def int_in(lo: int, hi: int) -> Callable[[str], int]:
    """An integer in ``[lo, hi]``."""
    return _argparse(lambda t: integer(decimal(t, "value"), "value", lo, hi), "integer")


def seconds_up_to(hi: float) -> Callable[[str], float]:
    """A finite number of seconds, more than 0 and at most ``hi``."""

    def check(t: str) -> float:
        try:
            v = float(t.strip())
        except ValueError:
            raise ArgumentError(f"value: {t!r} is not a number of seconds") from None
        return seconds(v, "value", hi)

    return _argparse(check, "seconds")


def add_semantics(p: argparse.ArgumentParser, what: str) -> None:
    """``--semantics {activation,event}`` (docs/semantics.md), ``what`` saying what for."""
    p.add_argument("--semantics", default="activation", choices=("activation", "event"),
                   help=f"hierarchy semantics {what}: activation (default: a child node starts "
                        "when its parent needs it, so 'a, then b' counts b only after a is "
                        "done) or event (every node runs from step 0; 'then' orders "
                        "completions only, the Hierarchical-LTL-STAP reading); see "
                        "docs/semantics.md")


SEED = int_in(0, MAX_SEED)
BUDGET = seconds_up_to(MAX_BUDGET)
