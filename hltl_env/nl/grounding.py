"""Grounding: each leaf task -> an LTLf formula over the map's atomic propositions.

Offline, :func:`ground_leaf` is a lexical matcher: it finds the robots a leaf names (``Robot_2``,
or the one its ancestors name, or the only agent), the places it names (region names and the
synonyms the map file declares: *medicine* -> ``health``, *docking zone* -> ``dock``; plural and
singular alike), and the words between them (*then*, *or*, *avoiding*, *together*). Idioms, as in
the shipped specs (places are events at the step a robot is there; a leaf starts when its parent
needs it, docs/semantics.md "activation"):

- "Robot_k goes to R"                       ``F R_rk``
- "... R1, then R2"                         ``F(R1_rk & F R2_rk)``
- "... R1 and R2" / "R1 or R2"              ``F R1_rk & F R2_rk`` / ``F R1_rk | F R2_rk``
- "... R avoiding Q" (also "not through Q", "does not visit Q", "keeps away from Q", "must not
  go through Q", "without entering Q", "steering clear of Q", ...)   ``(!Q_rk U R_rk)``
- "... R twice" / "R at least 3 times"      ``F(R_rk & F(!R_rk & F R_rk))``: it leaves in between
- "... R (otherwise Q)"                     ``F R_rk | F Q_rk``
- "both robots / each robot ..."            one formula per robot, conjoined; "any robot /
  one of the robots ..." -- disjoined (the team's robots are the spec's agents)
- back to the region the robot starts in    ``F dock_rk``, like any other place: the leaf is
  sequenced after the tasks it follows, so it starts once the robot has left
- "Robot_i and Robot_j ... together"        ``F(R_ri & R_rj)``
- "Robot_i remains in R until Robot_j arrives" (the leaf's or an ancestor's parenthesis), on the
  leaf where Robot_i goes to R:             ``F(R_ri & !R_rj & (R_ri U (R_ri & R_rj)))``
  (Robot_i is there first, without Robot_j, and stays until both are there)

Specs without a map ground onto their declared propositions (``plates_lower``): a proposition
matches a leaf when every word of its name occurs in the leaf.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from hltl_env.errors import ParseError, TranslationError, did_you_mean
from hltl_env.logic import parse
from hltl_env.nl.consume import PLACE_NOUNS, Ledger
from hltl_env.nl.relation_model import wrap
from hltl_env.nl.tree import Task, TaskTree, task_refs


class GroundingError(TranslationError):
    """A leaf that cannot be grounded (no place named, unknown robot, bad formula)."""

    def __init__(self, message: str, *, task: str | None = None):
        super().__init__(f"Task_{task}: {message}" if task else message)
        self.task = task
        self.reason = message


@dataclass(frozen=True)
class Lexicon:
    """What grounding may refer to: places (with their words), agents (with start regions), and
    declared propositions of a mapless spec."""

    places: Mapping[str, tuple[str, ...]] = field(default_factory=dict)   # region -> phrases
    agents: Mapping[str, str | None] = field(default_factory=dict)        # agent -> start region
    propositions: Mapping[str, str] = field(default_factory=dict)         # name -> description

    @classmethod
    def from_world(cls, world, agents: Mapping[str, str | None]) -> Lexicon:
        """Regions and synonyms of a :class:`~hltl_env.world.WorldMap`."""
        syn = getattr(world, "synonyms", {}) or {}
        places = {r: (r, *syn.get(r, ())) for r in world.region_names}
        return cls(places, dict(agents), {})

    @property
    def atoms(self) -> tuple[str, ...]:
        """Every atomic proposition a formula may use."""
        if self.propositions:
            return tuple(self.propositions)
        return tuple(f"{r}_{a}" for r in self.places for a in self.agents)

    def atom(self, place: str, agent: str | None) -> str:
        return place if agent is None else f"{place}_{agent}"


@dataclass(frozen=True)
class LeafGrounding:
    """The grounding stage's output for one leaf."""

    task: str                 # outline number
    formula: str              # Spot syntax over atomic propositions
    agents: tuple[str, ...] = ()
    places: tuple[str, ...] = ()


def _stem(word: str) -> str:
    w = word.lower()
    if len(w) > 4 and w.endswith("ies"):
        return w[:-3] + "y"
    if len(w) > 3 and w.endswith("s") and not w.endswith("ss"):
        return w[:-1]
    return w


def _words(text: str) -> list[tuple[str, int, int]]:
    return [(_stem(m.group(0)), m.start(), m.end()) for m in re.finditer(r"[A-Za-z]+", text)]


_ROBOT = re.compile(r"\b(?:robot|agent)[ _]?(\d+)\b|\br(\d+)\b", re.IGNORECASE)
_ORDINAL = {"first": "1", "second": "2", "third": "3", "fourth": "4", "fifth": "5"}
_ORD_ROBOT = re.compile(r"\b(first|second|third|fourth|fifth) robot\b", re.IGNORECASE)
_THEN = re.compile(r"\b(?:then|before|followed by|after that|afterwards|subsequently|finally|"
                   r"and later|next|on (?:its|the|their|his|her) way (?:to|towards))\b",
                   re.IGNORECASE)
_FROM = re.compile(r"\bfrom\s+(?:the\s+)?$", re.IGNORECASE)      # "from the dock to ..."
_TO = re.compile(r"\b(?:to|into|towards)\b", re.IGNORECASE)
_LEAVE_VIA = re.compile(r"\b(?:leav(?:e|es|ing)|exit(?:s|ing)?)\s+(?:through|via|by|at)\b",
                        re.IGNORECASE)
_AFTER = re.compile(r"\bafter\b", re.IGNORECASE)
_OR = re.compile(r"\b(?:or|either|otherwise|or else|else|alternatively)\b", re.IGNORECASE)
# Any negation or avoidance in the words before a place makes that place one to keep out of.
_AVOID = re.compile(r"\b(?:avoid\w*|without|never|not|no|away from|clear of|out of|skip\w*|"
                    r"bypass\w*|except)\b|\b[a-z]+n't\b",
                    re.IGNORECASE)
_TEAM = re.compile(r"\b(?:(both|all|each|every|the)\s+(?:of\s+)?(?:the\s+)?(?:two\s+|three\s+)?"
                   r"(?:robots?|agents?)|(any|either|one of the)\s+(?:two\s+|three\s+)?"
                   r"(?:robots?|agents?))\b", re.IGNORECASE)
_NUMBER = {"two": 2, "three": 3, "four": 4, "five": 5, "twice": 2, "thrice": 3}
_COUNT = re.compile(r"\b(?:at least\s+)?(?:(twice|thrice)|(\d+|two|three|four|five)\s+times)\b",
                    re.IGNORECASE)
_ONCE = re.compile(r"\b(?:only |just )?once\s*$", re.IGNORECASE)
_PLACE_NOUN = re.compile(rf"^\s*(?:{PLACE_NOUNS})\b", re.IGNORECASE)
_TOGETHER = re.compile(r"\b(?:together|jointly|at the same time|simultaneously|meet\w*)\b",
                       re.IGNORECASE)
ARRIVES = r"(?:arrives|comes|gets there|joins|shows up|turns up|is there|reaches it)"
_REMAIN = re.compile(r"(?:robot|agent)[ _]?(\d+)\b[^()]*?\b(?:remain|stay|wait|keep)\w*\b[^()]*?"
                     rf"\buntil\s+(?:robot|agent)[ _]?(\d+)\s+{ARRIVES}", re.IGNORECASE)


def robots_named(text: str) -> list[str]:
    """Robot numbers a text names, in order: ``Robot_2``, ``robot 2``, ``r2``, "the second robot"."""
    out: list[str] = []
    for m in _ROBOT.finditer(text):
        n = m.group(1) or m.group(2)
        if n not in out:
            out.append(n)
    for m in _ORD_ROBOT.finditer(text):
        n = _ORDINAL[m.group(1).lower()]
        if n not in out:
            out.append(n)
    return out


def agent_of(number: str, lex: Lexicon, task: str) -> str:
    for a in lex.agents:
        if re.sub(r"\D", "", a) == number:
            return a
    raise GroundingError(f"Robot_{number} is not one of the agents "
                         f"{did_you_mean('r' + number, lex.agents)}", task=task)


def team(text: str) -> str | None:
    """``"each"`` for "both/all/each/every robot(s)", ``"any"`` for "any/either robot", "one of
    the robots"; ``None`` when the text names no team."""
    m = _TEAM.search(text)
    if m is None:
        return None
    return "each" if m.group(1) else "any"


def leaf_agents(tree: TaskTree, task: Task, lex: Lexicon) -> list[str]:
    """The agents a leaf is about: named in it, the whole team ("both robots"), else by its
    nearest ancestor naming exactly one, else the only agent."""
    if not lex.agents:
        return []
    if team(task.instruction) and not robots_named(task.instruction):
        return list(lex.agents)
    nums = robots_named(task.instruction)
    if not nums:
        for anc in tree.ancestors(task.number):
            named = robots_named(anc.instruction)
            if len(named) == 1:
                nums = named
                break
    if not nums:
        if len(lex.agents) == 1:
            return list(lex.agents)
        raise GroundingError(f"'{task.instruction}' names no robot, and there are "
                             f"{len(lex.agents)} ({', '.join(lex.agents)}): name one (Robot_1), "
                             "or say 'both robots' / 'any robot'", task=task.number)
    return [agent_of(n, lex, task.number) for n in nums]


def place_mentions(text: str, lex: Lexicon) -> list[tuple[str, int, int]]:
    """(place, start, end) in text order, longest phrase first, no overlaps."""
    words = _words(text)
    stems = [w for w, _, _ in words]
    phrases = []
    if lex.propositions:
        for p in lex.propositions:
            phrases.append((p, [_stem(x) for x in p.split("_") if x]))
    else:
        for place, names in lex.places.items():
            for n in names:
                phrases.append((place, [_stem(x) for x in re.findall(r"[A-Za-z]+", n)]))
    found: list[tuple[str, int, int]] = []
    taken: set[int] = set()
    if lex.propositions:
        # A declared proposition matches when all of its name's words occur (in any order).
        best: dict[str, tuple[int, int, int]] = {}
        for p, toks in phrases:
            idx = [stems.index(t) for t in toks if t in stems]
            if toks and len(idx) == len(toks):
                best[p] = (len(toks), min(idx), max(idx))
        top = max((v[0] for v in best.values()), default=0)
        for p, (n, i, j) in best.items():
            if n == top:
                found.append((p, words[i][1], words[j][2]))
        return sorted(found, key=lambda x: x[1])
    for place, toks in sorted(phrases, key=lambda x: -len(x[1])):
        n = len(toks)
        for i in range(len(stems) - n + 1):
            if stems[i:i + n] == toks and not taken & set(range(i, i + n)):
                taken |= set(range(i, i + n))
                found.append((place, words[i][1], words[i + n - 1][2]))
    return sorted(found, key=lambda x: x[1])


def ground_leaf(tree: TaskTree, number: str, lex: Lexicon, ledger: Ledger | None = None
                ) -> LeafGrounding:
    """The offline grounding of one leaf (see the module docstring for the idioms). The words
    it reads go into ``ledger`` (the consumption guarantee, ``hltl_env.nl.consume``)."""

    task = tree[number]
    # A parenthesis that names tasks is a relation to the siblings, read by the relations stage.
    own = task.condition if task.condition and not task_refs(task.condition) else ""
    text = task.instruction + (f" ({own})" if own else "")

    def mark(words: str) -> None:
        if ledger is not None:
            ledger.mark(number, words)

    agents = leaf_agents(tree, task, lex)
    mode = team(task.instruction) if len(agents) > 1 else None
    if (waits := _REMAIN.search(text)) is None:
        _check_one_subject(task)
    elif len(agents) == 2:               # "Robot_1 waits ... until Robot_2 comes": one task,
        agents = [agent_of(waits.group(1), lex, number)]   # the other one only arrives
    named = list(_ROBOT.finditer(task.instruction))
    if len(named) >= 2 and _OR.search(task.instruction, named[0].end(), named[-1].start()):
        mode = "any"                                        # "either Robot_1 or Robot_2 ..."
        mark(" ".join(x.group(0) for x in _OR.finditer(task.instruction, 0, named[-1].start())))
    if m := _TEAM.search(task.instruction):
        mark(m.group(0))
    for m in _ROBOT.finditer(text):
        mark(m.group(0))
    for m in _ORD_ROBOT.finditer(text):
        mark(m.group(0))
    mentions = place_mentions(text, lex)
    if not mentions:
        known = sorted(lex.propositions) if lex.propositions else sorted(
            {w for names in lex.places.values() for w in names})
        raise GroundingError(f"'{task.instruction}' names no place of the map "
                             f"{did_you_mean(_guess_place(task.instruction), known, limit=30)}",
                             task=number)
    seq: list[tuple[str, bool]] = []      # (place, avoided)
    ops: list[str] = []                   # between consecutive targets: then/and/or
    prev_end = 0
    came_from = False                     # the last place followed "from": "from A to B"
    for m in _LEAVE_VIA.finditer(text):   # "leaves through the loading bay": a place to reach
        mark(m.group(0))
    for place, s, e in mentions:
        mark(text[s:e])
        if noun := _PLACE_NOUN.match(text[e:]):
            mark(noun.group(0))
        gap = text[prev_end:s]
        if came_from and (to := _TO.search(gap)):
            gap = gap[:to.start()] + " then " + gap[to.end():]
            mark(to.group(0))
        came_from = bool(_FROM.search(gap))
        if came_from:
            mark("from")
        avoided = bool(_AVOID.search(gap)) or (bool(seq) and seq[-1][1] and not re.search(
            r"\b(?:to|into|at|reach\w*|visit\w*|go\w*)\b", gap, re.IGNORECASE))
        # Between two places every connective is read; before the first only a negation is.
        for pattern in (_AVOID, _THEN, _AFTER, _OR, _WHILE) if seq else (_AVOID,) * avoided:
            for m in pattern.finditer(gap):
                mark(m.group(0))
        if seq and not avoided:
            last = next((i for i in range(len(seq) - 1, -1, -1) if not seq[i][1]), None)
            if last is not None:
                op = ("then" if _THEN.search(gap) or _AND_VERB.search(gap) else
                      "after" if _AFTER.search(gap) else "or" if _OR.search(gap) else "and")
                ops.append(op)
        if (place, avoided) not in seq:
            seq.append((place, avoided))
        prev_end = e
    targets = [p for p, av in seq if not av]
    avoid = [p for p, av in seq if av]
    if not targets:
        raise GroundingError(f"'{task.instruction}' only says where not to go", task=number)
    # "B after A" reads as A then B.
    if "after" in ops and len(targets) == 2:
        targets, ops = targets[::-1], ["then"]
    ops = ["then" if o == "after" else o for o in ops][: max(len(targets) - 1, 0)]
    while len(ops) < len(targets) - 1:
        ops.append("and")
    times = 1
    if m := _ONCE.search(text):                       # "goes to the grocery section once"
        mark(m.group(0))
    if m := _COUNT.search(text):
        if len(targets) != 1 or avoid:
            raise GroundingError(f"'{m.group(0)}' in '{task.instruction}': a count applies to "
                                 "one place only; split the task", task=number)
        if bound := re.search(r"\b(?:at most|no more than|up to|exactly|only)\s*$",
                              text[:m.start()], re.IGNORECASE):
            raise GroundingError(f"'{bound.group(0).strip()} {m.group(0)}' in "
                                 f"'{task.instruction}' is not co-safe (no finite run shows "
                                 "that it does not happen again); say 'at least'", task=number)
        word = (m.group(1) or m.group(2)).lower()
        times = _NUMBER.get(word) or int(word)
        if not 1 <= times <= 20:
            raise GroundingError(f"'{m.group(0)}': a count must be 1 to 20", task=number)
        mark(m.group(0))
    together = bool(_TOGETHER.search(task.instruction)) and len(agents) >= 2
    if together:
        for m in _TOGETHER.finditer(task.instruction):
            mark(m.group(0))

    remain = _remain_for(tree, task, agents, targets, lex)
    if remain is not None:
        waiter, comer, place = remain
        a, b = lex.atom(place, waiter), lex.atom(place, comer)
        formula = f"F({a} & !{b} & ({a} U ({a} & {b})))"
        if m := _REMAIN.search(text):
            mark(m.group(0))
    elif together:
        formula = " & ".join(f"F({' & '.join(lex.atom(p, a) for a in agents)})" for p in targets)
    else:
        per_agent = [_compose(targets, ops, avoid, a, lex, times) for a in (agents or [None])]
        join = " | " if mode == "any" else " & "
        formula = join.join(_paren(f) for f in per_agent) if len(per_agent) > 1 else per_agent[0]
    return LeafGrounding(number, formula, tuple(agents), tuple(dict.fromkeys(targets + avoid)))


# "... from the electronics section and drops it at the checkout": a second action, in order
_AND_VERB = re.compile(r"\band\s+(?!(?:the|a|an|to|at|in|into|also|both|then|its|their)\b)"
                       r"[a-z]+s\b(?=\s+(?:it|them|these|those|the|a|an|to|at|in|into|back|"
                       r"off|over|by)\b)", re.IGNORECASE)
_WHILE = re.compile(r"\b(?:while|whilst|on the way|along the way)\b", re.IGNORECASE)


def _check_one_subject(task: Task) -> None:
    """Several robots in one leaf must be one subject ("Robot_1 and Robot_2 lift ...", "either
    Robot_1 or Robot_2 ..."), not several clauses ("Robot_3 goes ... after Robot_1 has been
    ..."), which are several tasks."""
    named = list(_ROBOT.finditer(task.instruction))
    for a, b in zip(named, named[1:], strict=False):
        between = task.instruction[a.end():b.start()]
        if not re.fullmatch(r"[\s,]*(?:(?:and|or|as well as|together with|with|plus)\s*)?"
                            r"(?:(?:either|both)\s*)?", between, re.IGNORECASE):
            raise GroundingError(f"'{task.instruction}' has {b.group(0)} doing something else "
                                 f"than {a.group(0)}: one task per robot's action (split it, "
                                 "and relate the parts by their numbers)", task=task.number)


def _compose(targets: list[str], ops: list[str], avoid: list[str], agent: str | None,
             lex: Lexicon, times: int = 1) -> str:
    # Split into alternatives (or), conjuncts (and), chains (then).
    alts: list[list[list[str]]] = [[[targets[0]]]]
    for op, t in zip(ops, targets[1:], strict=True):
        if op == "or":
            alts.append([[t]])
        elif op == "and":
            alts[-1].append([t])
        else:
            alts[-1][-1].append(t)

    def event(p: str) -> str:
        return lex.atom(p, agent)

    def chain(ps: list[str]) -> str:
        if times > 1:                      # one place, visited again after leaving it
            text = f"F {event(ps[0])}"
            for _ in range(times - 1):
                text = f"F({event(ps[0])} & F(!{event(ps[0])} & {text}))"
            return text
        text = f"F {event(ps[-1])}"
        for p in reversed(ps[:-1]):
            text = f"F({event(p)} & {text})"
        return text

    if avoid:
        bad = " & ".join(f"!{event(q)}" for q in avoid)
        bad = f"({bad})" if len(avoid) > 1 else bad
        parts = [f"({bad} U {event(p)})" for p in targets]
        return " & ".join(parts)
    disj = []
    for conj in alts:
        cs = [chain(c) for c in conj]
        disj.append(" & ".join(cs) if len(disj) == 0 and len(alts) == 1 else
                    (f"({' & '.join(cs)})" if len(cs) > 1 else cs[0]))
    return " | ".join(disj)


def _paren(f: str) -> str:

    return wrap(f)


def _remain_for(tree: TaskTree, task: Task, agents: list[str], targets: list[str],
                lex: Lexicon) -> tuple[str, str, str] | None:
    """``(waiter, comer, place)`` when a "Robot_i remains in R until Robot_j arrives" constraint
    (the leaf's own, or an ancestor's) applies to this leaf: Robot_i going to R."""
    if len(agents) != 1 or len(targets) != 1:
        return None
    for t in [task, *tree.ancestors(task.number)]:
        for text in (t.condition, t.instruction):
            m = _REMAIN.search(text or "")
            if m and re.sub(r"\D", "", agents[0]) == m.group(1):
                return agents[0], agent_of(m.group(2), lex, task.number), targets[0]
    return None


def _guess_place(text: str) -> str:
    m = re.search(rf"\b([a-z]+)\s+(?:{PLACE_NOUNS})\b", text, re.IGNORECASE)
    if m and m.group(1).lower() not in _STOP:
        return m.group(1)
    words = [w for w in re.findall(r"[a-z]+", text.lower()) if w not in _STOP]
    return words[-1] if words else text


_STOP = {"the", "a", "an", "to", "go", "goes", "robot", "area", "zone", "section", "visit",
         "visits", "collect", "move", "then", "and", "at", "in", "into", "of", "items", "item"}


def check_leaf_formula(number: str, formula: str, lex: Lexicon, composite: Sequence[str] = ()
                       ) -> str:
    """Validate an LLM's leaf formula: parses, only known atomic propositions, co-safe.

    Returns the formula text; raises :class:`GroundingError` with a compiler-like message.
    """

    try:
        f = parse(formula)
    except ParseError as e:
        col = f", column {e.column}" if e.column else ""
        raise GroundingError(f"formula {formula!r} does not parse{col}: {e}", task=number) from None
    known = set(lex.atoms)
    for ap in sorted(f.aps):
        if ap in composite:
            raise GroundingError(f"a leaf may not mention task {ap}; use atomic propositions",
                                 task=number)
        if ap not in known:
            raise GroundingError(f"unknown proposition '{ap}' {did_you_mean(ap, known, limit=40)}",
                                 task=number)
    if not f.is_cosafe():
        raise GroundingError(f"formula {formula!r} is not co-safe (a finite prefix must satisfy "
                             "it: use F, U, X, &, | and negated atoms; no G, R, W)", task=number)
    return formula
