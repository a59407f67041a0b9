"""What kind of task a spec node is, read from its formula's shape.

A policy that must work on specs it never saw needs node features that mean the same in every
spec. The DFA state says where a node is, but not what the node *is*; the idioms the specs use
(docs/semantics.md, ``specs/opp_task1.yaml``) do: "a, then b" is ``F(a & F b)``, "in any
order" ``F a & F b``, and so on. ``node_kind`` recognises them over ``hltl_env.logic`` ASTs
and says ``"other"`` when no pattern fits (the DFA-state features still describe the node).

Composites (whose propositions include children) and leaves (atoms only) have their own kinds:

| kind              | shape (``p``, ``q``: propositions)             | reading                       |
|-------------------|-------------------------------------------------|-------------------------------|
| ``sequence``      | ``F(p1 & F(p2 & ... F pn))``, n >= 2             | in this order                 |
| ``any_order``     | ``F p1 & F p2 & ...``                           | all, any order                |
| ``either``        | ``F p1 or F p2 or ...``, also conjoined with ``F r``s | one of them (and the rs) |
| ``avoid_until``   | ``!q U p``, or a conjunction of them            | p, and q not before           |
| ``visit``         | ``F p``                                         | one robot to one region       |
| ``joint_visit``   | ``F(p1 & p2 & ...)``                            | robots there at the same time |
| ``several_visits``| ``F p1 & F p2 & ...`` or a sequence of atoms    | several places                |
| ``wait_for``      | ``F(x & !y & (x U (x & y)))`` (and variants)    | x waits until y joins         |
"""

from __future__ import annotations

from hltl_env.logic import Formula

COMPOSITE_KINDS = ("sequence", "any_order", "either", "avoid_until", "other")
LEAF_KINDS = ("visit", "joint_visit", "several_visits", "wait_for", "other")


def _is_ap(f: Formula) -> bool:
    return f.op == "ap"


def _eventually_ap(f: Formula) -> bool:
    return f.op == "F" and _is_ap(f.args[0])


def is_sequence(f: Formula) -> bool:
    """``F(p1 & F(p2 & ... F pn))`` with n >= 2 propositions."""
    n = 0
    while f.op == "F":
        inner = f.args[0]
        if _is_ap(inner):
            return n >= 1
        if inner.op != "&" or len(inner.args) != 2:
            return False
        aps = [a for a in inner.args if _is_ap(a)]
        rest = [a for a in inner.args if not _is_ap(a)]
        if len(aps) != 1 or len(rest) != 1:
            return False
        f, n = rest[0], n + 1
    return False


def _all_eventually(f: Formula, op: str) -> bool:
    return f.op == op and len(f.args) >= 2 and all(_eventually_ap(a) for a in f.args)


def _is_wait_for(f: Formula) -> bool:
    """``F(... & (x U (x & y)) ...)``: x holds until x and y hold together."""
    if f.op != "F":
        return False
    inner = f.args[0]
    parts = inner.args if inner.op == "&" else (inner,)
    for u in parts:
        if u.op == "U" and _is_ap(u.args[0]):
            x, right = u.args
            if right.op == "&" and x in right.args and \
                    any(_is_ap(a) and a is not x for a in right.args):
                return True
    return False


def _avoid(f: Formula) -> bool:
    return f.op == "U" and _is_ap(f.args[1]) and f.args[0].op == "!" \
        and _is_ap(f.args[0].args[0])


def composite_kind(f: Formula) -> str:
    """The kind (``COMPOSITE_KINDS``) of a node that talks about its children."""
    if is_sequence(f):
        return "sequence"
    if _all_eventually(f, "&"):
        return "any_order"
    if _all_eventually(f, "|"):
        return "either"
    if _avoid(f) or (f.op == "&" and all(_avoid(a) for a in f.args)):
        return "avoid_until"
    if f.op == "&" and all(_eventually_ap(a) or _all_eventually(a, "|") for a in f.args) \
            and any(a.op == "|" for a in f.args):
        return "either"
    return "other"


def leaf_kind(f: Formula) -> str:
    """The kind (``LEAF_KINDS``) of a node over atomic propositions only."""
    if _eventually_ap(f):
        return "visit"
    if f.op == "F" and f.args[0].op == "&" and all(_is_ap(a) for a in f.args[0].args):
        return "joint_visit"
    if _all_eventually(f, "&") or is_sequence(f):
        return "several_visits"
    if _is_wait_for(f):
        return "wait_for"
    return "other"


def node_kind(f: Formula, leaf: bool) -> str:
    """``leaf_kind`` or ``composite_kind`` of ``f``, as the node is a leaf or not."""
    return leaf_kind(f) if leaf else composite_kind(f)
