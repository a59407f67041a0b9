"""A :class:`~.compose.Reading` -> one LTLf formula, in the idioms of the shipped specs.

- steps in order are a chain of eventualities: ``F(a & F(b & F c))`` ("a, then b, then c");
- a step of several places in any order ("X and Y") is every order of them, or, when nothing
  follows, ``F x & F y``;
- a choice ("X or Y") is one letter ``F(x | y)``;
- "twice" visits, leaves, visits again: ``F(x & F(!x & F x))``;
- places to avoid hold until the last step: every ``F p`` becomes ``!q U p`` ("never q" read
  as a task: done as soon as the goal is reached without q before it; as in the shipped specs);
- several robots in one step each visit (any order); "together" is one joint letter
  ``F(x_r1 & x_r2)``; "either robot" is a choice of robots.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from itertools import permutations

from hltl_env.logic import And, F, Formula, Not, Or, U, atom
from hltl_env.nl.reader.compose import ReadError, Reading, Step

MAX_ANY_ORDER = 4      # "a, b, c and d in any order" is 24 chains; more is refused


def step_events(step: Step, atom_of: Callable[[str, str], str]) -> list[Formula]:
    """The letters a step needs, to happen in any order (usually one)."""
    robots = step.robots
    if not robots:
        raise ReadError("a step without a robot")
    if step.wait_for:
        # "r waits at X until s arrives": r is there first, without s, and stays until both are
        if len(step.target.places) != 1 or len(robots) != 1:
            raise ReadError("'waits until ... arrives' needs one robot at one place")
        x = step.target.places[0]
        me, others = atom(atom_of(x, robots[0])), [atom(atom_of(x, o)) for o in step.wait_for]
        return [And(me, *(Not(o) for o in others), U(me, And(me, *others)))]
    places = step.target.places
    one_of = step.target.mode == "one"
    def here(place_set: Sequence[str], r: str) -> Formula:
        return Or(*(atom(atom_of(p, r)) for p in place_set))
    if step.any_robot:
        groups = [places] if one_of else [(p,) for p in places]
        return [Or(*(here(g, r) for r in robots)) for g in groups]
    if step.together:
        groups = [places] if one_of else [(p,) for p in places]
        return [And(*(here(g, r) for r in robots)) for g in groups]
    groups = [places] if one_of else [(p,) for p in places]
    return [here(g, r) for g in groups for r in robots]


def reading_formula(reading: Reading, atom_of: Callable[[str, str], str]) -> Formula:
    """The formula of a whole reading (see the module docstring)."""
    if not reading.steps:
        raise ReadError("the instruction names no place to go to (only places to avoid)"
                        if reading.avoid else "the instruction names no place to go to")
    guard = And(*(Not(atom(atom_of(p, r))) for p, robots in reading.avoid for r in robots)) \
        if reading.avoid else None
    visited = {atom_of(p, r) for s in reading.steps for r in s.robots for p in s.target.places}
    avoided = {atom_of(p, r) for p, robots in reading.avoid for r in robots}
    if clash := sorted(visited & avoided):
        raise ReadError(f"{', '.join(clash)}: both a place to go to and one to avoid")

    def reach(x: Formula) -> Formula:
        return F(x) if guard is None else U(guard, x)

    chain: list[list[Formula]] = []
    for s in reading.steps:
        events = step_events(s, atom_of)
        if s.repeat > 1:
            if len(events) != 1:
                raise ReadError("a count ('twice') on several places at once is not read")
            e = events[0]
            for k in range(s.repeat):
                chain += [[Not(e)], [e]] if k else [[e]]
        else:
            chain.append(events)

    def build(i: int) -> Formula | None:
        if i == len(chain):
            return None
        rest = build(i + 1)
        events = chain[i]
        if len(events) == 1:
            return reach(events[0] if rest is None else And(events[0], rest))
        if len(events) > MAX_ANY_ORDER:
            raise ReadError(f"{len(events)} visits in any order are too many to expand "
                            f"(at most {MAX_ANY_ORDER}); split the instruction")
        if rest is None:
            return And(*(reach(e) for e in events))
        return Or(*(_ordered(list(p), rest, reach) for p in permutations(events)))

    out = build(0)
    assert out is not None
    return out


def _ordered(events: list[Formula], rest: Formula, reach: Callable[[Formula], Formula]
             ) -> Formula:
    f = rest
    for e in reversed(events):
        f = reach(And(e, f))
    return f
