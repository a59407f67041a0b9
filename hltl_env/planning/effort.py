"""The work a planning call does, and the wall-clock budget as its outer stop only.

The planners' anytime parts (the fast planner's pilot search, its exact search on one-robot
parts, the travel polish, the exact planner's A*) are bounded by counts -- rollouts,
expansions, rounds -- never by the clock, so the same spec, map, seed and options give the same
plan on any machine at any load. The budget in seconds only stops a call that would take too
long; when it cuts one of those parts, ``Effort.cut`` says which one and how far it had got,
and the plan says so (``Plan.stopped``): such a plan may differ on another machine.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class Effort:
    """One planning call's outer stop (``deadline``, ``time.perf_counter()`` seconds, of a
    budget of ``seconds``), what it cut first, and the work counted so far."""

    deadline: float = math.inf
    seconds: float = math.inf
    cut: str | None = None
    work: dict[str, int] = field(default_factory=dict)

    def over(self, where: str | Callable[[], str]) -> bool:
        """Has the budget run out? The first time it has, ``where`` -- what it stops and how
        far that got, e.g. "in the pilot search after 3 of 40 rollouts" -- is kept."""
        if time.perf_counter() <= self.deadline:
            return False
        self.stop(where)
        return True

    def stop(self, where: str | Callable[[], str]) -> None:
        """Record that the budget stopped ``where`` (the caller saw the clock cut it)."""
        if self.cut is None:
            self.cut = where() if callable(where) else where

    def count(self, what: str, n: int = 1) -> None:
        self.work[what] = self.work.get(what, 0) + n

    @property
    def stopped(self) -> str | None:
        """"stopped by the 30 s budget in ..." when the budget cut anything, else None."""
        if self.cut is None:
            return None
        return f"stopped by the {self.seconds:g} s budget {self.cut}"


def effort_of(kw: dict, deadline: float) -> Effort:
    """The ``effort`` a solver was given, or a fresh one stopping at ``deadline``."""
    e = kw.get("effort")
    return e if e is not None else Effort(deadline)
