"""Ordering words without task numbers: "First, ...", "Then ...", "After that, ...", "Finally,
...", "(first)", "(last)" -- the order of a task among its siblings, as outsiders write it.

==================================================  ==========================================
words (a task's opening words, or its parenthesis)  relation
==================================================  ==========================================
"First", "To begin with", "(first)"                  precedes: this task -> every other sibling
"Then", "Next", "After that", "Afterwards",          precedes: the sibling just above -> this
"Subsequently", "Later", "Second(ly)", "Third(ly)";
"Robot_1 then goes ..."
"Finally", "Lastly", "At the end", "(last)"          precedes: every other sibling -> this task
==================================================  ==========================================

A leaf's "first"/"then" count as sibling words only before its first place ("Robot_1 then goes
to the checkout"); after a place they join places inside the leaf ("grocery, then health").
"at the end" / "as the last step" count anywhere, "afterwards" at the end of the task.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence

from hltl_env.nl.relation_model import Relation, RelationError

_FIRST = (r"first(?:ly|\s+of\s+all)?(?!\s+(?:robot|agent)\b)|to (?:begin|start)(?: with)?|start by|"
          r"begin by")
_NEXT = (r"then|next|after that|after this|afterwards?|subsequently|later(?: on)?|and then|"
         r"(?:second|third|fourth|fifth)(?:ly)?(?!\s+(?:robot|agent)\b)")
_LAST = r"finally|lastly|last(?: of all)?|at the (?:very )?end|in the end|to finish"
_OPENING = re.compile(rf"^\s*(?:({_FIRST})|({_NEXT})|({_LAST}))\b[,:]?", re.IGNORECASE)
_ALONE = re.compile(rf"^\s*(?:do (?:this|it) |goes? |comes? |happens? |as the )?(?:({_FIRST})|"
                    rf"({_LAST}))(?: step| one| task)?\s*$", re.IGNORECASE)
_MIDDLE = re.compile(rf"\b(?:({_FIRST})|({_NEXT}))\b", re.IGNORECASE)
_TRAILING = re.compile(r"\b(?:afterwards?|after that|later(?: on)?|next)\s*$", re.IGNORECASE)
_AT_END = re.compile(r"\b(?:at the (?:very )?end|in the end|last of all|as the (?:very )?last "
                     r"(?:step|task|thing|stop))\b", re.IGNORECASE)


def sibling_order(kids: Sequence[str], instruction: Callable[[str], str],
                  condition: Callable[[str], str], first_place: Callable[[str], int | None],
                  mark: Callable[[str, str], None]) -> list[Relation]:
    """Relations among ``kids`` from their ordering words. ``first_place(k)`` is where a leaf's
    first place starts in its instruction (``None``: not a leaf, or no place)."""
    rels: list[Relation] = []
    for i, k in enumerate(kids):
        others = tuple(c for c in kids if c != k)
        where = None
        text = instruction(k)
        if m := _OPENING.match(text):
            where = "first" if m.group(1) else "next" if m.group(2) else "last"
        elif m := _ALONE.match(condition(k)):
            where = "first" if m.group(1) else "last"
        elif (cut := first_place(k)) is not None and (m := _MIDDLE.search(text[:cut])):
            where = "first" if m.group(1) else "next"     # "Robot_1 then goes to ..."
        elif m := _AT_END.search(text):
            where = "last"
        elif m := _TRAILING.search(text):                 # "... goes back to the dock afterwards"
            where = "next"
        if where is None:
            continue
        mark(k, m.group(0))
        if where == "first":
            rels.append(Relation("precedes", (k,), others))
        elif where == "last":
            rels.append(Relation("precedes", others, (k,)))
        elif i == 0:
            raise RelationError(f"Task_{k} says '{m.group(0).strip()}' but is the first of its "
                                "siblings: after which task? (name it: 'after 1.1')")
        else:
            rels.append(Relation("precedes", (kids[i - 1],), (k,)))
    return rels
