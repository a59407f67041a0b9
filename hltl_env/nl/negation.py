"""Negation over a task: "never", "stay out of X until 1.1", "after 1.1 never X", "never at the
same time" -- read from a parenthesis, compiled by guarding the task's formula.

A leaf's own "avoid" ("goes to R, not through Q") is grounding's (``!Q U R``). What is read
here are constraints on a *parent*: its own parenthesis ("(Robot_1 must never enter the pet
section)"), or a child's parenthesis that waits for a sibling ("(Robot_1 must stay out of the
packing area until 1.1 is done)"). Nodes are co-safe, so "never" lasts until the task is done:

==============================================  =============================================
words                                           relation (``c``: the places' atoms)
==============================================  =============================================
"R must never enter X" / "avoid X" / "no X"     ``never``: ``c`` false at every letter until
                                                the parent is done (:func:`guard`)
"after 1.1, R never returns to X"               ``never`` after 1.1: from the letter after
                                                1.1 is done (``F(t1_1 & X guard(rest))``)
"they must never be at X at the same time"      ``c`` = ``X_r1 & X_r2`` (else ``X_r1 | X_r2``)
"R must stay out of X until 1.1 is done"        ``keep_out``: ``(!c U t1_1)``
"R must not leave X"                            ``never`` with ``c`` = ``!X_r``
==============================================  =============================================
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence

from hltl_env.logic import Formula, parse
from hltl_env.logic.formula import WX, And, F, G, M, Not, Or, R, U, W, X
from hltl_env.nl.relation_model import Relation, RelationError
from hltl_env.nl.tree import task_refs

# an operator's constructor, to rebuild a formula with new arguments
_REBUILD = {"&": And, "|": Or, "!": Not, "X": X, "WX": WX, "F": F, "G": G, "U": U, "R": R,
            "W": W, "M": M}

NEGATION = re.compile(r"\b(?:never|not|no|avoid\w*|away from|clear of|out of|without|forbidden|"
                      r"prohibited)\b|\b[a-z]+n't\b", re.IGNORECASE)
_SAME_TIME = re.compile(r"\b(?:at the same time|simultaneously|together|at once)\b", re.IGNORECASE)
_UNTIL = re.compile(r"\b(?:until|till|before)\b", re.IGNORECASE)
_AFTER = re.compile(r"\b(?:after|once|when|as soon as)\b", re.IGNORECASE)
_LEAVE = re.compile(r"\b(?:leav(?:e|es|ing)|exits?|exiting|depart(?:s|ing)? from|go(?:es)? out of|"
                    r"move(?:s)? (?:away )?from)\b", re.IGNORECASE)
_THEY = re.compile(r"\b(?:they|them|the robots|both(?: robots)?|all(?: the)? robots|no robot|"
                   r"any robot|the two(?: robots)?)\b", re.IGNORECASE)


def guard(f: Formula, bad: Formula) -> Formula:
    """``f`` with ``bad`` false at every letter until ``f`` is satisfied (``f`` co-safe, in the
    compiler's forms: atoms, ``&``, ``|``, ``F``, ``U``, ``X``)."""
    ok = Not(bad)
    match f.op:
        case "&":
            return And(*(guard(a, bad) for a in f.args))
        case "|":
            return Or(*(guard(a, bad) for a in f.args))
        case "F":
            return U(ok, guard(f.args[0], bad))
        case "U":
            return U(And(f.args[0], ok), guard(f.args[1], bad))
        case "X":
            return And(ok, X(guard(f.args[0], bad)))
        case _ if f.op not in ("G", "R", "W", "M", "WX"):
            return And(f, ok)
    raise RelationError(f"cannot add 'never' to {f} (only F, U, X, & and | are guarded)")


def _guard_after(f: Formula, event: str, bad: Formula) -> tuple[Formula, bool]:
    """Guard what comes after ``event`` in ``F(event & rest)``: ``F(event & X guard(rest))``."""
    if f.op == "&" and any(a.op == "ap" and a.name == event for a in f.args):
        rest = [a for a in f.args if not (a.op == "ap" and a.name == event)]
        return And(*(a for a in f.args if a not in rest), X(guard(And(*rest), bad))), True
    if not f.args:
        return f, False
    done = False
    args = []
    for a in f.args:
        g, hit = _guard_after(a, event, bad)
        args.append(g)
        done |= hit
    if not done:
        return f, False
    return _REBUILD[f.op](*args), True


def never(formula: str, condition: str, after: Sequence[str], parent: str) -> str:
    """The parent's ``formula`` with ``condition`` forbidden until it is done (after each task
    of ``after`` is done, when given)."""
    f, bad = parse(formula), parse(condition)
    if not after:
        return str(guard(f, bad))
    for event in after:
        f, hit = _guard_after(f, event, bad)
        if not hit:
            raise RelationError(f"'never ({condition}) after {event}': nothing is ordered after "
                                f"{event}, so there is no 'after' to forbid it in; say what "
                                "comes after it", parent=parent)
    return str(f)


def read_constraint(text: str, *, places: Callable[[str], list[tuple[str, int, int]]],
                    robots: Callable[[str], list[str]], default_robots: Sequence[str],
                    atom: Callable[[str, str | None], str], refs: Sequence[str],
                    mark: Callable[[str], None]) -> Relation | None:
    """A ``never``/``keep_out`` relation from a parenthesis with a negation and a place, or
    ``None`` when the text is not one. ``refs``: the sibling tasks it names (lifted), in order;
    ``robots(text)`` the agents it names; ``default_robots`` whom "they" (or nobody) means."""
    neg = NEGATION.search(text)
    mentions = places(text)
    if neg is None or not mentions:
        return None
    who = robots(text)
    for m in re.finditer(r"\b(?:robot|agent)[ _]?\d+\b", text, re.IGNORECASE):
        mark(m.group(0))
    if not who:
        who = list(default_robots)
        if m := _THEY.search(text):
            mark(m.group(0))
    if not who:
        return None
    mark(neg.group(0))
    for _, s, e in mentions:
        mark(text[s:e])
        if noun := re.match(r"\s*(section|area|aisle|zone|department|bay)\b", text[e:], re.I):
            mark(noun.group(0))
    same = _SAME_TIME.search(text) if len(who) > 1 else None
    if same:
        mark(same.group(0))
    regions = list(dict.fromkeys(p for p, _, _ in mentions))
    if leave := _LEAVE.search(text[neg.start():mentions[0][1]]):
        # "must not leave the dock": being anywhere else is what is forbidden
        mark(leave.group(0))
        parts = [" | ".join(f"!{atom(p, a)}" for a in who) for p in regions]
        condition = " | ".join(f"({p})" if len(parts) > 1 else p for p in parts)
        return Relation("never", (), (), condition) if not refs else None
    parts = [" & ".join(atom(p, a) for a in who) if same else
             " | ".join(atom(p, a) for a in who) for p in regions]
    condition = " | ".join(f"({p})" if len(who) > 1 and len(parts) > 1 else p for p in parts)
    if not refs:
        return Relation("never", (), (), condition)
    until, after = _UNTIL.search(text), _AFTER.search(text)

    mark(" ".join(task_refs(text)))
    if until and until.start() > neg.start():
        mark(until.group(0))
        return Relation("keep_out", (), tuple(refs), condition)
    if after and after.start() < neg.start():
        mark(after.group(0))
        return Relation("never", tuple(refs), (), condition)
    return None
