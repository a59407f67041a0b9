"""The consumption guarantee: every word group of an outline that carries meaning is read.

A word group carries meaning when it is a constraint in parentheses, an ordering word, a
negation, a choice, a count, a place or a robot. Each offline reader (relations, constraints,
sibling order, grounding) marks in a :class:`Ledger` the words it turned into a relation or a
formula; :meth:`Ledger.check` then fails, naming the task and the words, on any group nobody
read -- so an outline the reader does not understand stops the translation instead of losing
a "not" or a "(last)" on the way to a wrong spec.

What is checked: a leaf's instruction and parenthesis; a parent's parenthesis and the ordering
word its instruction starts with (the rest of a parent's instruction summarises its children);
every ``Condition:`` note.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Iterable

from hltl_env.errors import TranslationError, did_you_mean
from hltl_env.nl.tree import note_pieces

PLACE_NOUNS = (r"section|area|aisle|zone|department|bay|counter|station|corner|room|shop|"
               r"store|shelf|shelves|hall|floor|wing|dock|desk")
#: (kind, pattern): the word groups that carry meaning, the most telling first.
CUES: tuple[tuple[str, re.Pattern], ...] = tuple((k, re.compile(p, re.IGNORECASE)) for k, p in (
    ("place", rf"\b(?!(?:the|a|an|to|of|in|at|and|or|its|their|this|that)\b)[a-z]+\s+"
              rf"(?:{PLACE_NOUNS})\b"),
    ("place", r"\b(?:to|and|or|then|at|into|from|visits?|reach(?:es)?|via|through|past|enters?)\s+"
              r"the\s+[a-z]+\b"),
    ("robot", r"\b(?:robot|agent)[ _]?\d+\b|\b(?:both|all|each|every|any|either|one of the)"
              r"\s+(?:the\s+)?(?:robots?|agents?)\b"),
    ("negation", r"\b(?:not|never|no|nor|without|avoid\w*|away from|clear of|out of|skip\w*|"
                 r"bypass\w*|except|leav(?:e|es|ing)|exits?)\b|\b[a-z]+n't\b"),
    ("ordering", r"\b(?:first(?:ly)?|then|next|after(?:wards?)?|finally|lastly|last|before|"
                 r"(?:second|third|fourth|fifth)(?:ly)?(?!\s+(?:robot|agent)\b)|on (?:its|the) way to|"
                 r"prior|once|following|later|until|till|wait(?:s|ing)?|when|as soon as|"
                 r"subsequently|meanwhile|while|simultaneous(?:ly)?|concurrent(?:ly)?|"
                 r"parallel|same time|(?:any|either|whichever|no particular|random|this|that|reverse) order|"
                 r"independent(?:ly)?|together|meet\w*)\b"),
    ("choice", r"\b(?:or|either|otherwise|else|exactly|unless|alternatively|instead|only one)\b"),
    ("count", r"\b(?:twice|thrice|times)\b"),
    ("condition", r"\b(?:if|provided|in case|whenever|as long as|unless)\b"),
    ("duration", r"\b(?:always|forever|at all times|all the time|the whole time|for good|"
                 r"stays? there|remains? there|keeps? (?:on|going)|at most|no more than|"
                 r"exactly (?:once|twice|\w+ times))\b"),
))
_GLUE = {"the", "a", "an", "to", "and", "or", "then", "at", "into", "from", "visit", "visits", "reach",
         "reaches", "via", "through", "past", "enter", "enters"}
_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?(?:\.\d+)*", re.IGNORECASE)


def words(text: str) -> set[str]:
    """Lowercase tokens (``don't``, ``1.2.1`` stay one token)."""
    return {w.lower() for w in _WORD.findall(text)}


class Ledger:
    """Words each task's readers consumed, by outline number (thread-safe: stages run in
    parallel)."""

    def __init__(self) -> None:
        self.used: dict[str, set[str]] = {}
        self.notes_read: set[str] = set()
        self._lock = threading.Lock()

    def mark(self, task: str, text: str) -> None:
        with self._lock:
            self.used.setdefault(task, set()).update(words(text))

    def note_read(self, note: str) -> None:
        with self._lock:
            self.notes_read.add(note)

    def unread(self, task: str, text: str) -> list[tuple[str, str]]:
        """``(kind, words)`` of the groups in ``text`` that task ``task`` did not consume."""
        used = self.used.get(task, set())
        out, spans = [], []
        for kind, pattern in CUES:         # places and robots first: the most telling
            for m in pattern.finditer(text):
                group = words(m.group(0))
                if kind == "place":
                    group -= _GLUE
                if any(m.start() < e and s < m.end() for s, e in spans):
                    continue
                if group and not group <= used:
                    out.append((kind, m.group(0).strip()))
                    spans.append(m.span())
        return out

    def check(self, tree, understood: dict[str, str] | None = None,
              places: Iterable[str] = ()) -> None:
        """Raise :class:`TranslationError` naming the first task with words nobody read.

        ``understood`` (task -> text) says what was read instead; ``places`` the place names
        known, for the hint on an unknown place.
        """

        for t in tree.preorder():
            texts = []
            if t.is_leaf:
                texts.append(t.instruction)
            elif m := _LEADING.match(t.instruction):
                texts.append(m.group(0))
            if t.condition:
                texts.append(f"({t.condition})")
                if not self.used.get(t.number, set()) & words(t.condition):
                    _fail(t.number, f"({t.condition})", "a constraint", understood)
            for text in texts:
                for kind, group in self.unread(t.number, text):
                    hint = ""
                    if kind == "place":
                        hint = (" -- no region of the map is called that "
                                + did_you_mean(group.split()[0], places, limit=40))
                    _fail(t.number, group, f"a {kind} word" if kind != "place" else "a place",
                          understood, hint)

        for note in tree.notes:
            for piece in note_pieces(note):
                if piece not in self.notes_read:
                    raise TranslationError(f"could not read the note '{piece}' (it names no "
                                           "relation the reader knows among two or more sibling "
                                           "tasks)")


_LEADING = re.compile(r"^\s*(?:first(?:ly)?|then|next|after that|afterwards?|finally|lastly|"
                      r"subsequently|later|at the end|in the end|to begin(?: with)?|and then)\b",
                      re.IGNORECASE)


def _fail(task: str, group: str, kind: str, understood: dict[str, str] | None,
          hint: str = "") -> None:
    got = (understood or {}).get(task)
    instead = f"; understood instead: {got}" if got else ""
    raise TranslationError(f"could not read '{group}' in task {task} ({kind} no reader "
                           f"consumed){hint}{instead}")
