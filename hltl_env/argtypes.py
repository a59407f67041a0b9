"""Argument helpers shared by every sub-command: range-checked ``type=`` callables (a bad
number is a usage error naming what is allowed, never a silent default or a traceback later)
and the ``--semantics`` option."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

MAX_SEED = 2**64 - 1  # numpy's SeedSequence takes any non-negative int; 64 bits is plenty
MAX_BUDGET = 86_400.0  # seconds: one day


def int_in(lo: int, hi: int) -> Callable[[str], int]:
    """An integer in ``[lo, hi]``."""

    def parse(text: str) -> int:
        try:
            v = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{v} is out of range (allowed: {lo} to {hi})")
        return v

    parse.__name__ = "integer"
    return parse


def seconds_up_to(hi: float) -> Callable[[str], float]:
    """A finite number of seconds, more than 0 and at most ``hi``."""

    def parse(text: str) -> float:
        try:
            v = float(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
        if not math.isfinite(v) or not 0 < v <= hi:
            raise argparse.ArgumentTypeError(f"{text} is out of range (allowed: more than 0, "
                                             f"at most {hi:g} seconds)")
        return v

    parse.__name__ = "seconds"
    return parse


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
