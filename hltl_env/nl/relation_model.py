"""The relations stage's data: relation kinds, :class:`Relation`, their checks and ordering graph.

Kept apart from the readers (``relations``, ``negation``, ``ordering``) so that each reader
imports the types without importing the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hltl_env.errors import TranslationError

KINDS = ("any_order", "sequence", "precedes", "avoid_until", "until", "either", "exclusive",
         "together", "attempt", "keep_out", "never")
NEEDS_TARGETS = {"precedes", "avoid_until", "until"}
ON_ATOMS = {"keep_out", "never"}          # carry an atomic ``condition``


class RelationError(TranslationError):
    """Relations that do not fit the children of their parent (unknown id, cycle, ...)."""

    def __init__(self, message: str, *, parent: str | None = None):
        super().__init__(f"relations of Task_{parent}: {message}" if parent else message)
        self.parent = parent
        self.reason = message


@dataclass(frozen=True)
class Relation:
    """One relation; ``tasks``/``targets`` are outline numbers (``"1.2"``) of sibling tasks."""

    kind: str
    tasks: tuple[str, ...]
    targets: tuple[str, ...] = ()
    condition: str = ""        # keep_out / never: an atomic formula ("pet_r1")

    def __str__(self) -> str:
        ts = ", ".join(f"Task_{t}" for t in self.tasks)
        cond = f"[{self.condition}] " if self.condition else ""
        return f"{self.kind}({cond}{ts}" + (f" -> {', '.join(f'Task_{t}' for t in self.targets)})"
                                            if self.targets else ")")

    def to_json(self) -> dict:
        d = {"kind": self.kind, "tasks": [f"Task_{t}" for t in self.tasks],
             "targets": [f"Task_{t}" for t in self.targets]}
        if self.condition:
            d["condition"] = self.condition
        return d


@dataclass(frozen=True)
class ParentRelations:
    """The relations stage's output for one parent: the paper's one-sentence description and
    the relations it stands for."""

    parent: str
    relations: tuple[Relation, ...]
    description: str = ""


def check_relations(parent: str, children: Sequence[str], relations: Sequence[Relation]) -> None:
    """Raise :class:`RelationError` for unknown kinds or ids, missing targets, or cyclic order."""
    kids = set(children)
    for r in relations:
        if r.kind not in KINDS:
            raise RelationError(f"unknown relation kind '{r.kind}' (allowed: {', '.join(KINDS)})",
                                parent=parent)
        for t in r.tasks + r.targets:
            if t not in kids:
                raise RelationError(f"Task_{t} is not a child of Task_{parent} (children: "
                                    f"{', '.join('Task_' + c for c in children)})", parent=parent)
        if r.kind in NEEDS_TARGETS and not (r.tasks and r.targets):
            raise RelationError(f"'{r.kind}' needs both 'tasks' and 'targets'", parent=parent)
        if r.kind in ON_ATOMS:
            if not r.condition:
                raise RelationError(f"'{r.kind}' needs a 'condition' over atomic propositions",
                                    parent=parent)
            if r.kind == "keep_out" and not r.targets:
                raise RelationError("'keep_out' needs 'targets': the tasks it waits for",
                                    parent=parent)
            continue
        if not r.tasks:
            raise RelationError(f"'{r.kind}' lists no tasks", parent=parent)
        if r.kind in NEEDS_TARGETS and set(r.tasks) & set(r.targets):
            raise RelationError(f"'{r.kind}' relates a task to itself", parent=parent)
    succ = edges(relations)
    if cycle := find_cycle(children, succ):
        raise RelationError("ordering has a cycle: " + " -> ".join(f"Task_{c}" for c in cycle),
                            parent=parent)
    optional = {t for r in relations if r.kind in ("either", "exclusive") for t in r.tasks}
    ordered = {t for a, bs in succ.items() for t in (a, *bs)}
    if optional & ordered:
        raise RelationError("a task of 'either'/'exclusive' cannot also be ordered against its "
                            "siblings: "
                            + ", ".join(f"Task_{t}" for t in sorted(optional & ordered)),
                            parent=parent)


def edges(relations: Sequence[Relation]) -> dict[str, list[str]]:
    succ: dict[str, list[str]] = {}
    for r in relations:
        pairs: list[tuple[str, str]] = []
        if r.kind == "sequence":
            pairs = list(zip(r.tasks, r.tasks[1:], strict=False))
        elif r.kind == "precedes":
            pairs = [(a, b) for a in r.tasks for b in r.targets]
        for a, b in pairs:
            if b not in succ.setdefault(a, []):
                succ[a].append(b)
    return succ


def reduced(succ: dict[str, list[str]]) -> dict[str, list[str]]:
    """The order without edges implied by longer paths ("first" + "then" + "last" on three
    tasks is one chain, not a chain and a shortcut)."""
    def reach(a: str, skip: str) -> set[str]:
        seen, stack = set(), [b for b in succ.get(a, []) if b != skip]
        while stack:
            n = stack.pop()
            if n not in seen:
                seen.add(n)
                stack.extend(succ.get(n, []))
        return seen

    return {a: [b for b in bs if b not in reach(a, b)] for a, bs in succ.items()}


def find_cycle(nodes: Sequence[str], succ: dict[str, list[str]]) -> list[str] | None:
    color: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        color[n] = 1
        stack.append(n)
        for m in succ.get(n, ()):
            if color.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if color.get(m) is None and (c := visit(m)):
                return c
        color[n] = 2
        stack.pop()
        return None

    for n in list(nodes) + list(succ):
        if color.get(n) is None and (c := visit(n)):
            return c
    return None


def wrap(formula: str) -> str:
    """Parenthesise a formula that has a binary operator at its top level."""
    f, depth = formula.strip(), 0
    for i, ch in enumerate(f):
        depth += (ch == "(") - (ch == ")")
        if depth == 0 and (ch in "&|" or f[i:i + 2] == "->" or f[i:i + 3] in (" U ", " R ", " W ", " M ")):
            return f"({f})"
    return f
