"""A wall-clock budget that long work checks inside its loops, across layers.

``plan(spec, budget=2)`` spends its time in layers that know nothing of planning: validating
the spec, translating every node to a DFA, compiling the monitor. Passing a deadline down every
signature would thread one argument through all of them; instead the caller opens a budget
and the loops below call :func:`check`, which costs two clock reads when a budget is open and
almost nothing otherwise::

    with budget.until(2.0, "plan() budget of 2 s"):
        ...                     # anything below may raise OutOfTime
    budget.check("translating node t7")

A budget runs out when both its wall-clock seconds and this process's own CPU seconds have
passed it: on a quiet machine that is the wall clock; on one shared with other jobs the work is
not cut short by their load (a plan that needs 1 s of work still gets it within a 2 s budget
while the machine runs ten other jobs), and its own work still ends at the budget.

The budget is per thread and per asyncio task (a ``contextvars.ContextVar``); budgets nest, the
earliest one wins. A bottom-layer module (it imports only ``hltl_env.errors``).
"""

from __future__ import annotations

import contextlib
import contextvars
import time
from collections.abc import Iterator

from hltl_env.errors import HLTLError

_current: contextvars.ContextVar[tuple[float, float, str] | None] = contextvars.ContextVar(
    "hltl_budget", default=None)


class OutOfTime(HLTLError):
    """The open budget ran out; the message says which budget and what was being done."""


@contextlib.contextmanager
def until(seconds: float, what: str) -> Iterator[None]:
    """Open a budget of ``seconds`` from now (wall clock and this process's CPU time)."""
    wall, cpu = time.perf_counter() + seconds, time.process_time() + seconds
    outer = _current.get()
    if outer is not None and outer[0] <= wall:
        yield
        return
    token = _current.set((wall, cpu, what))
    try:
        yield
    finally:
        _current.reset(token)


def check(doing: str | None = None) -> None:
    """Raise ``OutOfTime`` if the open budget (if any) has run out."""
    cur = _current.get()
    if cur is not None and time.perf_counter() > cur[0] and time.process_time() > cur[1]:
        raise OutOfTime(f"the {cur[2]} ran out" + (f" while {doing}" if doing else ""))


def left() -> float | None:
    """Wall-clock seconds left in the open budget (None: no budget)."""
    cur = _current.get()
    return None if cur is None else cur[0] - time.perf_counter()
