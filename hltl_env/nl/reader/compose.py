"""Semantic composition: a parse tree of ``grammar.lark`` -> what the sentence asks, bottom-up.

Each grammar rule has one meaning here:

- a *target* is a set of places with a mode: one place, a choice ("X or Y": any one of them),
  or a conjunction ("X and Y": all of them, in any order);
- a *leg* gives a target a role: goal ("to X", "until X"), waypoint ("through X", "via X",
  "pass X": visited before the clause's goals), a start ("from X": where the robot is, not a
  task), a later goal ("before X"), or a place to avoid ("through the room that is not X");
- a *part* is one clause: its steps in order (waypoints, then goals), the places it avoids, its
  robots (the subject, else the robot named last), "first", a count;
- a negated clause turns its waypoints into places to avoid ("don't go through X towards Y":
  avoid X, still go to Y); without waypoints, its goals ("do not enter X");
- connectives order the parts: *seq* (then, and, to get to, until ...) puts the next part after,
  *rev* (after, once, by (first) ...ing) before the part it follows, *par* (while) beside it:
  a "while" part may only avoid, since two simultaneous routes are not one plan.

The result is a :class:`Reading`: the steps of the whole sentence in order and the places to
avoid until the last step is done, per robot, which :mod:`.formulas` turns into LTLf.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from lark import Token as LarkToken
from lark import Tree

from hltl_env.errors import TranslationError
from hltl_env.nl.reader.words import Token

Node = Tree[Any]  # a parse tree node of grammar.lark


class ReadError(TranslationError):
    """A sentence the reader cannot turn into one meaning; ``span`` is the character range."""

    def __init__(self, message: str, span: tuple[int, int] | None = None):
        super().__init__(message)
        self.span = span


@dataclass(frozen=True)
class Target:
    places: tuple[str, ...]
    mode: str = "one"            # "one": any of the places; "all": every place, any order

    def __str__(self) -> str:
        return (" and " if self.mode == "all" else " or ").join(self.places)


@dataclass(frozen=True)
class Step:
    """Visit ``target`` (by ``robots``: every one of them, or ``any`` one of them)."""

    target: Target
    robots: tuple[str, ...] = ()
    any_robot: bool = False
    together: bool = False       # all the robots at the same time (one joint letter)
    repeat: int = 1              # visit, leave, visit again ...
    wait_for: tuple[str, ...] = ()   # stay at the place until these robots are there too
    carried: bool = False        # the thing carried ("takes the medicine to ..."): a place to
                                 # visit unless the robot has been there already


@dataclass
class Part:
    steps: list[Step] = field(default_factory=list)
    avoid: list[Target] = field(default_factory=list)
    robots: tuple[str, ...] = ()
    any_robot: bool = False
    first: bool = False
    count: int = 1
    together: bool = False
    via_only: bool = False       # only waypoints: "(but only) via X" belongs before a goal
    carry: Target | None = None  # what a carrying verb takes along
    condition: bool = False      # "when Robot_1 arrives": a condition, not a task
    joiners: tuple[str, ...] = ()  # robots met: "Robot_1 meets Robot_3 at X"
    has_subject: bool = False    # a clause of its own ("it must never ..."), not a participle
    text: str = ""               # the clause's words
    any_order: bool = False      # ", in either order" closes the sentence


@dataclass(frozen=True)
class Reading:
    """One sentence's meaning: steps in order, and places to avoid until the last is done."""

    steps: tuple[Step, ...]
    avoid: tuple[tuple[str, tuple[str, ...]], ...] = ()   # (place, robots)

    def key(self) -> tuple[object, ...]:
        return (self.steps, tuple(sorted(set(self.avoid))))


class Composer:
    """Composes one parse tree; ``tokens`` map terminal positions back to the words."""

    def __init__(self, tokens: list[Token], robots: tuple[str, ...], team: tuple[str, ...] = (),
                 text: str = ""):
        self.tokens = tokens
        self.text = text
        self.default_robots = robots
        self.team = team or robots
        self._robots = robots
        self.recent: tuple[str, ...] = ()        # robots named in the sentence before
        self.last_place: tuple[str, ...] = ()
        self.last_goal: tuple[str, ...] = ()

    # -- places ------------------------------------------------------------------------------
    def target(self, t: Node | LarkToken) -> Target:
        if isinstance(t, LarkToken):
            raise ReadError(f"expected a place at {t.value!r}")
        kind = t.data
        if kind == "place":
            place = self.tokens[_pos(t.children[0])].value
            self.last_place = (place,)
            return Target((place,))
        if kind == "pronoun":
            tok = self.tokens[_pos(t.children[0])]
            if not (self.last_goal or self.last_place):
                raise ReadError(f"{tok.text!r} refers to no place named before it",
                                (tok.start, tok.end))
            return Target(self.last_goal or self.last_place)
        if kind == "place_any":
            return self.target(_trees(t)[0])
        subs = [self.target(c) for c in _trees(t)]
        places = tuple(dict.fromkeys(p for s in subs for p in s.places))
        if any(s.mode == "all" and len(s.places) > 1 for s in subs):
            raise ReadError("'and' inside 'or' is not read")
        if kind == "choice":
            return Target(places, "one")
        if kind == "conj":
            return Target(places, "all")
        raise ReadError(f"unexpected {kind}")

    def goal(self, t: Node) -> Target:
        g = self.target(t)
        self.last_goal = g.places
        return g

    def negtarget(self, t: Node) -> Target:
        return self.target(_trees(t)[-1])

    # -- clauses -----------------------------------------------------------------------------
    def legs(self, t: Node | None, part: Part, goals: list[Target], vias: list[Target],
             later: list[Target]) -> None:
        if t is None:
            return
        for leg in _trees(t):
            kind = leg.data
            sub = _trees(leg)
            if kind == "avoid_leg":
                part.avoid.append(self.negtarget(sub[0]))
            elif kind == "to_leg":
                goals.append(self.goal(sub[0]))
            elif kind == "via_leg":
                tgt = self.target(sub[0])
                if tgt.mode == "all" and len(tgt.places) > 1:
                    raise ReadError(f"'through {tgt}' is ambiguous: through both, or through "
                                    "either of them? (say 'through X or Y', or 'through X and "
                                    "then Y')")
                vias.append(tgt)
            elif kind in ("before_leg", "after_leg"):
                if sub[0].data == "pronoun":     # "before it visits ...": a clause follows
                    raise ReadError("'before it' / 'after it' start a clause, not a place")
                # "go to X before Y": Y later; "go to X after Y": Y first
                (later if kind == "before_leg" else vias).append(self.target(sub[0]))
            elif kind == "from_leg":
                self.target(sub[0])          # where it starts: not a task
            else:
                raise ReadError(f"unexpected {kind}")

    def go(self, t: Node, part: Part) -> tuple[list[Target], list[Target], list[Target]]:
        goals: list[Target] = []
        vias: list[Target] = []
        later: list[Target] = []
        trees = [c for c in _trees(t) if c.data != "verb"]
        if t.data == "go_enter":
            goals.append(self.goal(trees[0]))
            trees = trees[1:]
        elif t.data == "go_there":               # "get there", "go there"
            pron = next(c for c in t.children if isinstance(c, LarkToken) and c.type == "PRON")
            goals.append(self.target(Tree("pronoun", [pron])))
        elif t.data == "go_enter_not":
            part.avoid.append(self.negtarget(trees[0]))
            trees = trees[1:]
        elif t.data == "go_pass":
            tgt = self.target(trees[0])
            if trees[0].data == "pronoun":
                raise ReadError("a carried thing ('it', 'them') is not a place to pass")
            verb = next((c for c in t.children if isinstance(c, LarkToken) and c.type == "PASS"),
                        None)
            word = self.tokens[_pos(verb)].value if verb is not None else ""
            if word in CARRY_VERBS:
                part.carry = tgt
            vias.append(tgt)
            trees = trees[1:]
        for c in trees:
            self.legs(c, part, goals, vias, later)
        return goals, vias, later

    def body(self, t: Node, part: Part) -> None:
        kind = t.data
        if kind == "legs":                       # "..., then to Y"
            t = Tree("go_legs", [t])
            kind = t.data
        elif kind in _TARGETS:                   # "..., then Y"
            if kind == "pronoun":
                raise ReadError("'then it' starts a clause: 'it' is its subject, not a place")
            part.steps.append(Step(self.target(t)))
            return
        if kind == "go_object":                  # "picks up a lamp in the furniture section"
            t = Tree("go_legs", [c for c in t.children if not isinstance(c, LarkToken)])
            kind = t.data
        if kind in ("go_legs", "go_enter", "go_pass", "go_enter_not", "go_there"):
            goals, vias, later = self.go(t, part)
            part.via_only = bool(vias) and not goals and not later and not part.steps
            carry = getattr(part, "carry", None)
            part.steps += [Step(x, carried=x is carry) for x in (*vias, *goals, *later)]
        elif kind in ("neg_go", "neg_legs"):
            inner = _trees(t)[0]
            goals, vias, later = self.go(inner if kind == "neg_go" else Tree("go_legs", [inner]),
                                         part)
            if vias:
                part.avoid += vias
                part.steps += [Step(x) for x in (*goals, *later)]
            else:
                part.avoid += goals + later
        elif kind == "neg_place":
            part.avoid.append(self.target(_trees(t)[0]))
        elif kind == "avoid_place":
            kids = _trees(t)
            part.avoid.append(self.target(kids[0]))
            g: list[Target] = []
            v: list[Target] = []
            lt: list[Target] = []
            if len(kids) > 1:
                self.legs(kids[1], part, g, v, lt)
            part.steps += [Step(x) for x in (*v, *g, *lt)]
        elif kind == "stop":
            sub = _trees(t)
            if sub:
                part.steps.append(Step(self.target(sub[0])))
        elif kind == "wait_for":
            sub = _trees(t)
            others, _ = self.robots(sub[1])
            part.steps.append(Step(self.target(sub[0]), wait_for=others))
        elif kind == "stop_after":
            self.body(_trees(t)[0], part)
        elif kind == "meet":
            sub = _trees(t)
            part.together = True
            if sub and sub[0].data == "robots":  # "Robot_1 meets Robot_3 at X"
                part.joiners, _ = self.robots(sub[0])
                sub = sub[1:]
            if sub:
                part.steps.append(Step(self.target(sub[0])))
            else:
                part.condition = True            # "Robot_1 arrives": only as "when ..."
        else:
            raise ReadError(f"unexpected {kind}")

    def part(self, t: Node) -> Part:
        part = Part()
        for c in t.children:
            if isinstance(c, LarkToken):
                if c.type == "FIRST":
                    part.first = True
                continue
            if c.data == "subject":
                part.robots, part.any_robot = self.robots(c)
                part.has_subject = True
            elif c.data == "together":
                part.together = True
            elif c.data == "count":
                word = self.tokens[_pos(c.children[0])].value
                part.count = 3 if word in ("thrice", "three times", "3 times") else 2
            else:
                self.body(c, part)
        return part

    def _place(self, p: Part, how: str, order: list[Part], beside: list[Part]) -> None:
        """Put part ``p`` into the sentence's order, as connective ``how`` says."""
        if not order:
            order.append(p)
            return
        prev = order[-1]
        if how == "par" and not prev.steps:
            how = "seq"                          # "avoid X while going to Y"
        if how in ("seq", "par") and p.via_only and prev.steps and not prev.via_only:
            how = "rev"                          # "go to Y (but only) via X", "..., while via X"
        elif how == "par" and prev.via_only and p.steps:
            how = "seq"                          # "go through X while moving to Y"
        if how in ("seq", "then"):
            order.append(p)
        elif how == "rev":
            order.insert(len(order) - 1, p)
        elif p.steps:
            raise ReadError("a 'while' clause names places to visit at the same time as "
                            "another: say which comes first")
        else:
            beside.append(p)

    def robots(self, t: Node) -> tuple[tuple[str, ...], bool]:
        """A subject's robots, and whether any one of them is enough ("either")."""
        toks = [x for x in t.scan_values(lambda v: isinstance(v, LarkToken))]
        names = tuple(dict.fromkeys(self.tokens[_pos(x)].value for x in toks
                                    if x.type == "ROBOT"))
        kinds = {x.type for x in toks}
        either = bool(kinds & {"EITHER", "OR"})
        if names:
            return names, either
        if kinds & {"BOTH", "EITHER", "ANY"}:
            one = any(x.type == "ANY" and self.tokens[_pos(x)].value in ONE_OF for x in toks)
            return self.team, either or one
        if "RPRON" in kinds and self.tokens[toks[0].start_pos].value in PLURAL:
            group = tuple(dict.fromkeys((*self.recent, *self._robots)))
            return (group if len(group) > 1 else self.team), False
        return self._robots, False               # "it", "he": the robot named last

    # -- the sentence ------------------------------------------------------------------------
    def parts(self, t: Node) -> list[tuple[str, Part]]:
        """The clauses in the order written, each with the connective before it ("first" for
        the first; "lead" clauses come after the clause they open), robots resolved."""
        items = list(t.children[0].children if t.data == "start" else t.children)
        any_order = any(isinstance(c, LarkToken) and c.type == "ANYORDER" for c in items)
        out: list[tuple[str, Part]] = []
        pending = "first"
        lead: tuple[str, Part] | None = None
        self._robots = self.default_robots
        for c in items:
            if isinstance(c, LarkToken):
                continue
            if c.data in ("seq", "rev", "par", "then"):
                pending = c.data if out else ("opening" if c.data == "then" else "first")
                continue
            if c.data.startswith("lead_"):
                lead = (c.data, self.part(_trees(c)[0]))
                lead[1].text = self.words(_trees(c)[0])
                continue
            p = self.part(c)
            p.text = self.words(c)
            if p.condition:
                raise ReadError(f"{p.text!r} is a condition, not a task: say 'when ...'")
            self._resolve(p)
            out.append((pending, p))
            pending = "seq"
            if lead is not None:
                kind, q = lead
                lead = None
                self._resolve(q)
                if not q.condition:              # "When Robot_1 gets there, ..." orders nothing
                    out.append(({"lead_after": "then", "lead_par": "par",
                                 "lead_before": "rev"}[kind], q))
        if any_order:
            out = [("par" if link in ("seq", "then") else link, p) for link, p in out]
        for (_, a), (_, b) in zip(out, out[1:], strict=False):
            if a.any_robot and len(a.robots) > 1 and b.robots == a.robots and not b.any_robot:
                raise ReadError(f"'{a.text}' is for either robot, and so is '{b.text}': say it "
                                "for each robot (one of the robots does both steps)")
        merged: list[tuple[str, Part]] = []
        for link, p in out:
            # "goes to X and stays there until Y arrives": one waiting step at X
            if (merged and p.steps and p.steps[0].wait_for and merged[-1][1].steps
                    and merged[-1][1].steps[-1].target == p.steps[0].target
                    and merged[-1][1].robots == p.robots):
                prev = merged[-1][1]
                prev.steps[-1] = replace(p.steps[0])
                prev.text = f"{prev.text} {p.text}"
                continue
            merged.append((link, p))
        for _, p in merged:
            p.steps = [replace(s, robots=p.robots, any_robot=p.any_robot,
                               together=p.together or s.together) for s in p.steps]
            if p.count > 1 and p.steps:
                p.steps[-1] = replace(p.steps[-1], repeat=p.count)
        return merged

    def words(self, t: Node) -> str:
        idx = [x.start_pos for x in t.scan_values(lambda v: isinstance(v, LarkToken))]
        if not idx:
            return ""
        first, last = self.tokens[min(idx)], self.tokens[max(idx)]
        if self.text:
            return self.text[first.start:last.end]
        return " ".join(self.tokens[i].text for i in range(min(idx), max(idx) + 1))

    def _resolve(self, p: Part) -> None:
        if p.robots:
            self._robots = p.robots
        else:
            p.robots = self._robots
        if p.joiners:
            p.robots = tuple(dict.fromkeys((*p.robots, *p.joiners)))

    def sentence(self, t: Node) -> Reading:
        """The clauses of :meth:`parts` merged into one reading for one robot's command."""
        order: list[Part] = []
        beside: list[Part] = []
        for link, p in self.parts(t):
            self._place(p, "seq" if link in ("first", "opening") else link, order, beside)
        firsts = [p for p in order if p.first]
        order = firsts + [p for p in order if not p.first]
        avoid = [(place, p.robots) for p in [*order, *beside] for a in p.avoid
                 for place in a.places]
        steps: list[Step] = []
        for p in order:
            if p.count > 1 and not p.steps:
                raise ReadError("a count ('twice') needs a place to visit")
            for s in p.steps:
                if steps and steps[-1] == s and s.repeat == 1:
                    continue                 # "enter it", "go to X ... and stop in X"
                steps.append(s)
        return Reading(tuple(steps), tuple(dict.fromkeys(avoid)))


_TARGETS = frozenset({"place", "pronoun", "choice", "conj", "place_any"})
ONE_OF = frozenset({"any", "whichever", "some", "another"})
PLURAL = frozenset({"they", "both of them", "the two robots", "the two", "the robots",
                    "all of them", "each of them"})
CARRY_VERBS = frozenset({"take", "takes", "taking", "took", "bring", "brings", "bringing",
                         "carry", "carries", "carrying", "deliver", "delivers", "delivering",
                         "transport", "transports", "drop off", "drops off"})


def _pos(x: object) -> int:
    """The token index of a terminal (the lexer sets ``start_pos`` to it)."""
    assert isinstance(x, LarkToken) and x.start_pos is not None
    return x.start_pos


def _trees(t: Node) -> list[Node]:
    return [c for c in t.children if isinstance(c, Tree)]
