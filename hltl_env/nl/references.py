"""A sibling named by its place instead of its number: "(only after the electronics section is
done)" reads as "(only after 1.1 is done)" when 1.1 is the one sibling leaf that goes there.

Outsiders refer to tasks by what they are about. Rewriting such a reference into the task
number before the relations and grounding stages run keeps one reading of "after" (between
siblings) instead of two (between siblings, or between places inside a leaf). A reference
that fits no sibling, or several, is left alone -- the consumption check then names it.
"""

from __future__ import annotations

import re
from dataclasses import replace

from hltl_env.nl.grounding import place_mentions
from hltl_env.nl.tree import TaskTree

_BY_PLACE = re.compile(
    r"\b(?:after|before|once|when|until|as soon as|following|prior to)\s+"
    r"(?P<what>(?:the\s+)?(?:[a-z]+\s+){0,3}?[a-z]+)\s+(?:(?:task|visit|trip|stop)\s+)?"
    r"(?:is|has been|are|have been|was)\s+(?:done|finished|complete[d]?|over|visited)\b",
    re.IGNORECASE)


def resolve_place_references(tree: TaskTree, lex) -> TaskTree:
    """The tree with place-named sibling references replaced by task numbers."""

    def places(text: str) -> set[str]:
        return {p for p, _, _ in place_mentions(text, lex)}

    tasks = dict(tree.tasks)
    for t in tree.preorder():
        parent = tree.parent_of(t.number)
        if parent is None:
            continue
        siblings = [s for s in tree[parent].children if s != t.number]

        def number_for(m: re.Match, siblings=siblings) -> str:
            named = places(m.group("what"))
            hits = [s for s in siblings if tree[s].is_leaf and named
                    and places(tree[s].instruction) == named]
            if len(hits) != 1:
                return m.group(0)
            a, b = m.span("what")
            return m.group(0)[:a - m.start()] + hits[0] + m.group(0)[b - m.start():]

        tasks[t.number] = replace(t, instruction=_BY_PLACE.sub(number_for, t.instruction),
                                  condition=_BY_PLACE.sub(number_for, t.condition))
    return TaskTree(tasks, tree.root, tree.notes)
