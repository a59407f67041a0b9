"""A wall-clock budget that long work checks inside its loops, across layers.

``plan(spec, budget=2)`` spends its time in layers that know nothing of planning: validating
the spec, translating every node to a DFA, compiling the monitor. Passing a deadline down every
signature would thread one argument through all of them; instead the caller opens a budget
and the loops below call :func:`check`, which costs one clock read when a budget is open and
almost nothing otherwise::

    with budget.until(time.perf_counter() + 2.0, "plan() budget of 2 s"):
        ...                     # anything below may raise OutOfTime
    budget.check("translating node t7")

The budget is per thread and per asyncio task (a ``contextvars.ContextVar``); budgets nest, the
earliest deadline wins. A bottom-layer module (it imports only ``hltl_env.errors``).
"""

from __future__ import annotations

import contextlib
import contextvars
import time
from collections.abc import Iterator

from hltl_env.errors import HLTLError

_current: contextvars.ContextVar[tuple[float, str] | None] = contextvars.ContextVar(
    "hltl_budget", default=None)


class OutOfTime(HLTLError):
    """The open budget ran out; the message says which budget and what was being done."""


@contextlib.contextmanager
def until(deadline: float, what: str) -> Iterator[None]:
    """Open a budget ending at ``deadline`` (``time.perf_counter()`` seconds)."""
    outer = _current.get()
    if outer is not None and outer[0] <= deadline:
        yield
        return
    token = _current.set((deadline, what))
    try:
        yield
    finally:
        _current.reset(token)


def check(doing: str | None = None) -> None:
    """Raise ``OutOfTime`` if the open budget (if any) has run out."""
    cur = _current.get()
    if cur is not None and time.perf_counter() > cur[0]:
        raise OutOfTime(f"the {cur[1]} ran out" + (f" while {doing}" if doing else ""))


def left() -> float | None:
    """Seconds left in the open budget (None: no budget)."""
    cur = _current.get()
    return None if cur is None else cur[0] - time.perf_counter()
