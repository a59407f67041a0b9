"""Free text about several robots -> a task tree, sibling relations and leaf formulas.

Each sentence is one of:

- a **framing** statement, which shapes the tree and is never a task: "The job has two phases"
  (the sentences that follow, or "In the first phase, ..." prefixes, become groups done one after
  the other), "Robot_1 has two options" (groups of which one is enough), "These can happen in
  either order" / "It does not matter which ..." (no order: the default between sentences);
- a **constraint**: a clause that only avoids places ("Robot_2 must never enter the pet shop"):
  forbidden over the whole task (the parent's ``never`` relation);
- a **task** sentence: each clause with a place to go to is a leaf; clauses are ordered by their
  connectives (then, after, before, once ...; "and" between clauses of one robot is "and then",
  between different robots "and meanwhile"), and a sentence that opens with "Then" / "After
  that" / "Finally" / "When both are done" comes after the sentence before it.

The output feeds the same compiler as an outline (``relations.compile_relations``), so the
idioms of the spec are the outline reader's.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from hltl_env.nl.reader.compose import Part, ReadError, Reading, Target
from hltl_env.nl.reader.formulas import reading_formula
from hltl_env.nl.reader.read import SENTENCE_END, read_parts
from hltl_env.nl.reader.words import Vocabulary
from hltl_env.nl.relation_model import Relation

_NUMBER = r"(?:two|three|four|five|2|3|4|5)"
_GROUPS = (r"(?:phases|stages|parts|steps|rounds|legs|trips|jobs|errands|orders|halves|"
           r"deliveries|things|tasks)")
_ORDINAL = r"(?:first|second|third|fourth|last|final|next|other|1st|2nd|3rd)"
# framing statements: (pattern, kind); matched on the lower-cased sentence
FRAMES: tuple[tuple[str, str], ...] = (
    (rf"\b{_NUMBER}\s+(?:\w+\s+)?{_GROUPS}\b|\bits own (?:errand|job|task|order)\b", "groups"),
    (rf"\b{_NUMBER}\s+(?:options|alternatives|choices|ways)\b", "options"),
    (rf"\b{_NUMBER}\s+(?:stops|places|visits|destinations|things to do)\b", "count"),
    (rf"\b(?:several|{_NUMBER}|all|the) robots (?:work|are asked|are tasked|are needed|help|"
     r"share|take part)\b", "team"),
    (r"\b(?:start|starts|begin|begins) (?:at|in|from)\b|\bis not needed\b|\bstays? idle\b",
     "start"),
    (r"\b(?:can|may|could) (?:happen|be done|be carried out|be completed|take place|go) in "
     r"(?:either|any) order\b|\bthe order (?:does not|doesn't|don't) matter\b|"
     r"\b(?:does not|doesn't) matter (?:in )?which order\b|\b(?:are|is) independent\b",
     "any_order"),
    (r"\b(?:either|any|each) (?:option|alternative|way|one of them|of them|one)\b.*\b(?:"
     r"completes|finishes|is enough|will do|suffices|works|is fine|is ok|is okay)\b|"
     r"\bdoes not matter which\b|\bdoesn't matter which\b", "either_done"),
)
_COUNT = {"two": 2, "three": 3, "four": 4, "five": 5, "2": 2, "3": 3, "4": 4, "5": 5}
BEFORE_PREVIOUS = re.compile(r"^(?:before that|before this|beforehand|earlier),?\s+",
                             re.IGNORECASE)
LEAD_CONDITION = re.compile(r"^(?:when|once|after|as soon as)\b", re.IGNORECASE)
PHASE_PREFIX = re.compile(
    rf"^(?:(?:in|during|for|on) (?:the |its |each )?{_ORDINAL} \w+|(?:in|during|for|on) "
    rf"(?:phase|stage|part|step|round|leg|trip|job|errand) (?:one|two|three|1|2|3)),?\s+",
    re.IGNORECASE)
OPTION_PREFIX = re.compile(r"^(?:(?:the )?(?:first|second|third|other) (?:option|alternative|"
                           r"way)(?: is)?(?: that)?|option (?:one|two|three|1|2|3)|or(?: else)?|"
                           r"alternatively|otherwise),?\s+", re.IGNORECASE)
AFTER_BEFORE = re.compile(
    r"^(?:then|next|after that|afterwards|afterward|finally|later|subsequently|lastly|"
    r"(?:once|when|after|as soon as) (?:both|all|that|this|these|they|those|everything|"
    r"everyone|the \w+)"
    r"(?: \w+){0,4} (?:done|finished|complete|completed|over|there|ready|back)),?\s+",
    re.IGNORECASE)


@dataclass
class Leaf:
    number: str
    text: str
    formula: str


@dataclass
class Group:
    number: str
    leaves: list[Leaf] = field(default_factory=list)
    relations: list[Relation] = field(default_factory=list)


@dataclass
class Discourse:
    """The reader's tree: the root's children (groups or leaves) and every parent's
    relations; ``nevers`` are conditions forbidden over the whole task."""

    groups: list[Group]
    root_relations: list[Relation]
    flat: bool                               # the root's children are leaves
    nevers: list[str] = field(default_factory=list)
    frames: list[str] = field(default_factory=list)


def _in_execution_order(g: Group) -> Group:
    """Leaves renumbered in the order they are done (a stable topological order of the
    relations), as outlines number them: "B. Before that, A." makes A the first task."""
    index = {leaf.number: i for i, leaf in enumerate(g.leaves)}
    preds: dict[str, set[str]] = {n: set() for n in index}
    for r in g.relations:
        for b in r.targets:
            preds[b].update(r.tasks)
    order: list[str] = []
    while len(order) < len(index):
        ready = [n for n in index if n not in order and preds[n] <= set(order)]
        if not ready:
            return g                         # a cycle: the compiler will say so
        order.append(min(ready, key=index.__getitem__))
    new = {old: f"{g.number}.{i}" for i, old in enumerate(order, 1)}
    leaves = [replace(g.leaves[index[old]], number=new[old]) for old in order]
    rels = [replace(r, tasks=tuple(new[t] for t in r.tasks),
                    targets=tuple(new[t] for t in r.targets)) for r in g.relations]
    return Group(g.number, leaves, rels)


def _split_any_order(tasks: list[tuple[str, Part]]) -> list[tuple[str, Part]]:
    """"goes to X and Y (in either order)": one leaf per place, beside each other."""
    out: list[tuple[str, Part]] = []
    for link, p in tasks:
        if len(p.steps) == 1 and p.steps[0].target.mode == "all" and not p.avoid:
            s = p.steps[0]
            for i, place in enumerate(s.target.places):
                q = replace(p, steps=[replace(s, target=Target((place,)))],
                            text=f"{p.text} ({place})")
                out.append((link if i == 0 else "par", q))
        else:
            out.append((link, p))
    return out


def _frame(sentence: str) -> str | None:
    low = sentence.lower()
    for pattern, kind in FRAMES:
        if re.search(pattern, low):
            return kind
    return None


def read_discourse(text: str, vocab: Vocabulary, team: tuple[str, ...],
                   atom_of: Callable[[str, str], str] = "{}_{}".format) -> Discourse:
    """Read the text (see the module docstring); raises ``ReadError`` naming the sentence."""
    sentences = [s.strip() for s in SENTENCE_END.split(text) if s and s.strip(" .!?;\n")]
    if not sentences:
        raise ReadError("nothing to translate: the instruction is empty")
    frames: list[str] = []
    blocks: list[list[tuple[str, list[tuple[str, Part]]]]] = [[]]    # groups of sentences
    grouping = None
    nevers: list[str] = []
    visited: dict[str, set[str]] = {}
    robots = team[:1]
    recent: tuple[str, ...] = ()
    announced = 0
    for sentence in sentences:
        kind = _frame(sentence)
        if kind == "any_order" and (re.search(r"\b(?:in|within|inside) each\b", sentence.lower())
                                    or not re.search(_GROUPS[3:-1], sentence.lower())):
            # "in each round ... either order", "these can happen in any order": about the
            # clauses, which are unordered already; only "the jobs are independent" orders groups
            kind = "any_order_within"
        if kind is not None:
            frames.append(kind)
            if kind == "groups" and re.search(r"\b(?:either|any) order\b|\bindependent",
                                              sentence.lower()):
                frames.append("any_order")   # "Two errands must be done, in either order."
            if kind in ("groups", "options"):
                grouping = kind
                n = re.search(_NUMBER, sentence.lower())
                announced = _COUNT.get(n.group(0), 2) if n else 2
            continue
        body = sentence
        new_group = False
        m = PHASE_PREFIX.match(body) or (OPTION_PREFIX.match(body) if grouping == "options"
                                          else None)
        if m:
            body, new_group = body[m.end():], True
        elif grouping == "options" and blocks[-1]:
            new_group = True                 # "It can ...". "Or it can ...": one option each
        after_previous = bool(LEAD_CONDITION.match(body))
        before_previous = False
        if m := BEFORE_PREVIOUS.match(body):
            body, before_previous = body[m.end():], True
        if m := AFTER_BEFORE.match(body):
            body, after_previous = body[m.end():], True
        if (grouping == "groups" and after_previous and not new_group and blocks[-1]
                and len(blocks) < announced):
            new_group = True                 # "... two stages. <stage 1>. Once both are done, ..."
        try:
            parts = read_parts(body, vocab, robots, team, recent)
        except ReadError as e:
            raise ReadError(f"sentence {sentence!r}: {e}") from None
        if parts and parts[0][0] == "opening":   # "Then ...", "Second, ..."
            after_previous = True
        if parts and parts[-1][1].robots:
            robots = parts[-1][1].robots
        recent = tuple(dict.fromkeys(r for _, p in parts for r in p.robots))
        tasks = [(link, p) for link, p in parts if p.steps]
        for i, (_, p) in enumerate(parts):
            if p.steps:
                continue
            # a clause that only avoids belongs to the task clause it modifies ("goes to X
            # without passing through Y"); a sentence of such clauses constrains everything
            near = [q for _, q in parts[:i][::-1] if q.steps] + [q for _, q in parts[i:] if q.steps]
            if near and not p.has_subject:
                near[0].avoid += p.avoid
            else:
                nevers += [atom_of(place, r) for a in p.avoid for place in a.places
                           for r in p.robots]
        for _, p in tasks:                   # a thing carried from where the robot has been
            p.steps = [x for x in p.steps if not (x.carried and all(
                place in visited.get(r, set()) for place in x.target.places for r in x.robots))]
            for x in p.steps:
                for r in x.robots:
                    visited.setdefault(r, set()).update(x.target.places)
        tasks = [(link, p) for link, p in tasks if p.steps]
        if not tasks:
            continue
        if new_group and blocks[-1]:
            blocks.append([])
        blocks[-1].append(("after" if after_previous else "before" if before_previous else "",
                           tasks))
    if grouping == "groups" and len(blocks) == 1 and len(blocks[0]) == announced > 1:
        blocks = [[sentence] for sentence in blocks[0]]   # "Each robot has its own errand. A. B."
    groups: list[Group] = []
    multi = grouping is not None and len(blocks) > 1
    for gi, block in enumerate(blocks, 1):
        g = Group(f"1.{gi}" if multi else "1")
        previous: list[str] = []
        everything: list[str] = []
        for order, tasks in block:
            current: list[str] = []
            last_robots: tuple[str, ...] | None = None
            for link, p in _split_any_order(tasks):
                number = f"{g.number}.{len(g.leaves) + 1}"
                formula = str(reading_formula(Reading(tuple(p.steps), tuple(
                    (place, p.robots) for a in p.avoid for place in a.places)), atom_of))
                g.leaves.append(Leaf(number, p.text, formula))
                ordered = link in ("then", "rev") or (link == "seq" and p.robots == last_robots)
                ordered = ordered and bool(current)
                if current and link == "rev":
                    g.relations.append(Relation("precedes", (number,), (current[-1],)))
                elif current and ordered:
                    g.relations.append(Relation("precedes", (current[-1],), (number,)))
                elif order == "after" and previous:
                    g.relations.append(Relation("precedes", tuple(everything), (number,)))
                elif order == "before" and previous:
                    g.relations.append(Relation("precedes", (number,), tuple(previous)))
                current.append(number)
                last_robots = p.robots
            previous = current
            everything += current
        groups.append(_in_execution_order(g))
    if not any(g.leaves for g in groups):
        raise ReadError("the instruction names no place to go to")
    root: list[Relation] = []
    if multi:
        kids = tuple(g.number for g in groups)
        if grouping == "options":
            root.append(Relation("either", kids))
        elif "any_order" not in frames:
            root += [Relation("precedes", (a,), (b,)) for a, b in zip(kids, kids[1:], strict=False)]
    return Discourse(groups, root, not multi, list(dict.fromkeys(nevers)), frames)
