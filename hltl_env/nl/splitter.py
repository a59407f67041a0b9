"""Free text -> a numbered outline, by rules: the offline decompose stage.

``hltl translate "TEXT"`` without an endpoint splits the text into sentences and clauses, one
task per clause under one root, and writes how the clauses relate as the outline's own
parentheses, which the same reader as ``--outline`` then reads (``--show-outline`` prints it):

=========================================================  ===================================
words                                                      the clause's task
=========================================================  ===================================
"..., then ...", "and then", "after that", "afterwards",   after the clause before it (at the
"finally", "next"; "When both are done, ..."               start of a sentence: after every
                                                           clause of the sentence before)
"... while ...", "While X, Y", "meanwhile", ", in either    no order against the others
order", a sentence without an ordering word
"A after Robot_1 has been to X" / "A before Robot_1 ..."    A after / before that clause
"Both then go ...", "it then goes ..."                     after every clause of the sentence
                                                           before
"... unless ..."                                           either this or the clause before
"(but) it must never enter X", "avoid X", "do not ..."     not a task: a constraint on the
                                                           whole instruction (the root's)
"it", "he", "she"; a clause without a robot                the robot named last; "they" /
                                                           "both": "both robots"
=========================================================  ===================================

A text that already is a numbered outline is returned as it is.
"""

from __future__ import annotations

import re

from hltl_env.errors import TranslationError
from hltl_env.nl.tree import TASK_LINE

_SENTENCES = re.compile(r"(?<=[.!?;])\s+|\n\s*\n")
_CONNECTOR = re.compile(
    r",?\s+\b(and then|then|after that|afterwards|and afterwards|and after that|and later|"
    r"and finally|finally|and next|next)\b,?\s+"
    r"|,?\s+\b(while|whereas|whilst|meanwhile)\b\s+"
    r"|,?\s+\b(unless|or else|otherwise)\b,?\s+"
    r"|,\s+(but)\s+|,?\s+(and)\s+(?=(?:robot|agent)[ _]?\d)"
    r"|,?\s+(before|after)\s+(?=(?:robot|agent)[ _]?\d)",
    re.IGNORECASE)
_LINKS = ("after", "parallel", "either", "none", "none", "")   # by the connector's group
_OPENING = re.compile(
    r"^\s*(?:(first(?:ly)?|to begin(?: with)?),?"
    r"|(then|next|after that|afterwards|finally|lastly|subsequently|later|"
    r"(?:second|third|fourth|fifth)(?:ly)?|"
    r"(?:when|once|after) (?:both|all|that|this|these|they|those)(?: \w+){0,3} "
    r"(?:done|finished|complete[d]?|over|there)),?"
    r"|(meanwhile|at the same time|in parallel),?)\s+", re.IGNORECASE)
_SUBJECT_ONLY = re.compile(r"(?:both|they|it|he|she|all|(?:robot|agent)[ _]?\d+)", re.IGNORECASE)
_WHILE_FIRST = re.compile(r"^(?:while|whilst)\s+(.+?),\s+(.+)$", re.IGNORECASE)
_SUBJECT_THEN = re.compile(r"^((?:(?:robot|agent)[ _]?\d+|it|he|she|they|both|all)"
                           r"(?:\s+(?:robots?|agents?))?)\s+(?:then|next|afterwards|later)\s+",
                           re.IGNORECASE)
_UNORDERED = re.compile(r",?\s*\b(?:in (?:either|any) order|in parallel|at the same time|"
                        r"concurrently|simultaneously)\s*$", re.IGNORECASE)
_ROBOT = re.compile(r"\b(?:robot|agent)[ _]?\d+\b", re.IGNORECASE)
_TEAM = re.compile(r"\b(?:both|all|each|every|any|either|one of the)\s+(?:the\s+)?robots?\b|"
                   r"\bthe robots\b", re.IGNORECASE)
_PRONOUN = re.compile(r"^(?:it|he|she)\b", re.IGNORECASE)
_GROUP = re.compile(r"^(?:they|both|all)\b(?!\s+(?:the\s+)?(?:robots?|agents?)\b)", re.IGNORECASE)
_CONSTRAINT = re.compile(
    r"^(?:(?:robot|agent)[ _]?\d+|it|he|she|they|the robots|both robots|all robots|no robot)?\s*"
    r"(?:must|should|shall|may|can|will|is|are|is allowed to|are allowed to)?\s*"
    r"(?:never|not|avoid|do not|don't|doesn't|mustn't|shouldn't|cannot|can't|"
    r"stays? (?:out|away|clear)|keeps? (?:out|away|clear))\b", re.IGNORECASE)


def split_text(text: str) -> str:
    """The outline for ``text`` (see the module docstring); raises ``TranslationError`` when
    there is nothing to do in it."""
    if not text or not text.strip():
        raise TranslationError("nothing to translate: the instruction is empty")
    if sum(1 for line in text.splitlines() if TASK_LINE.match(line.strip())) >= 2:
        return text                               # already an outline
    tasks: list[tuple[str, list[int], list[str]]] = []   # (text, after which tasks, either-with)
    constraints: list[str] = []
    robot = ""
    previous: list[int] = []                      # the task clauses of the sentence before
    for sentence in _SENTENCES.split(" ".join(text.split())):
        sentence = _UNORDERED.sub("", sentence.strip().rstrip(".!?;").strip())
        if m := _WHILE_FIRST.match(sentence):     # "While X, Y" is "X while Y"
            sentence = f"{m.group(1)} while {m.group(2)}"
        current: list[int] = []
        joins = False                             # "Meanwhile, ...": one group with the last
        for link, clause in _clauses(sentence):
            if opening := _OPENING.match(clause):
                clause = clause[opening.end():]
                link = link or ("after-sentence" if opening.group(2) else
                                "none" if opening.group(1) else "parallel")
                joins = joins or (bool(opening.group(3)) and not current)
            elif m := _SUBJECT_THEN.match(clause):   # "Both then go ...", "it then goes ..."
                clause = f"{m.group(1)} {clause[m.end():]}"
                link = link or "after-sentence"
            clause = clause.strip(" ,")
            if not clause:
                continue
            named = found[-1] if (found := _ROBOT.findall(clause)) else ""
            if robot and _PRONOUN.match(clause):
                clause = _PRONOUN.sub(robot, clause, count=1)
            elif _GROUP.match(clause) and len(set(_ROBOT.findall(text))) >= 2:
                clause = _GROUP.sub(lambda g: f"{g.group(0)} robots" if g.group(0).lower() != "they"
                                    else "both robots", clause, count=1)
            elif robot and not named and not _TEAM.search(clause):
                clause = _with_subject(robot, clause)
            robot = named or robot
            if _CONSTRAINT.match(clause):
                constraints.append(clause)
                continue
            if not current and not link and previous:
                joins = True                      # no ordering word: unordered with the last
            after: list[int] = []
            either: list[str] = []
            if link == "after":
                after = current[-1:] or list(previous)
            elif link == "after-sentence":
                after = list(previous)
            elif link == "either" and (current or previous):
                either = [str((current or previous)[-1])]
            elif link == "before-this" and current:       # "A after Robot_1 has been to B"
                tasks[current[-1] - 1][1].append(len(tasks) + 1)
            tasks.append((clause, after, either))
            current.append(len(tasks))
        previous = (previous + current) if joins else (current or previous)
    if not tasks:
        raise TranslationError("the text names no task to do (only constraints: "
                               + "; ".join(constraints) + ")" if constraints else
                               "the text names no task to do")
    root = "Carry out the instruction" + (f" ({'; '.join(constraints)})" if constraints else "")
    lines = [f"1. {root}"]
    for i, (clause, after, either) in enumerate(tasks, 1):
        cond = ""
        if after:
            cond = " (after " + " and ".join(f"1.{j}" for j in after) + ")"
        elif either:
            cond = f" (either this or 1.{either[0]})"
        lines.append(f"  - 1.{i} {clause[:1].upper()}{clause[1:]}{cond}")
    return "\n".join(lines) + "\n"


def _clauses(sentence: str) -> list[tuple[str, str]]:
    """``(link, clause)`` pieces of a sentence; link: after / parallel / either / before-this
    (the clause before comes after this one) / none / "" (the first)."""
    out: list[tuple[str, str]] = []
    pos, link = 0, ""
    for m in _CONNECTOR.finditer(sentence):
        left = sentence[pos:m.start()]
        if (m.group(5) and len(left.split()) < 3) or _SUBJECT_ONLY.fullmatch(left.strip()):
            continue                              # "Robot_1 and Robot_2 both go ...", "Both then"
        if m.group(1) and re.search(r"\s+first$", left, re.IGNORECASE):
            left = re.sub(r"\s+first$", "", left, flags=re.IGNORECASE)  # "A first, then B"
        out.append((link, left))
        group = next(i for i in range(1, 7) if m.group(i))
        link = ("before-this" if m.group(6).lower() == "after" else "after") if group == 6 \
            else _LINKS[group - 1]
        pos = m.end()
    out.append((link, sentence[pos:]))
    return out


def _with_subject(robot: str, clause: str) -> str:
    """"go back to the dock" -> "Robot_2 goes back ..."; "the checkout" -> "Robot_3 goes to the
    checkout"."""
    low = clause.lower()
    if low.startswith("to "):
        return f"{robot} goes {clause}"
    if low.startswith(("the ", "a ", "an ")):
        return f"{robot} goes to {clause}"
    return f"{robot} {clause}"
