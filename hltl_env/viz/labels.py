"""Short words for a spec's nodes, for the viewer: ``t1_3_2`` -> ``r1 to pet``.

A spec names its nodes by id and says what each does in its formula; the instruction is one
paragraph for the whole tree. The recordings label every node (graph view, progress legend)
with its formula read as words: an atom ``<region>_<robot>`` is "robot at region", ``F``
of one place is "robot to region", ``F(a & F b)`` is "a, then b", ``!a U b`` is "no a before
b", ``a U b`` "a until b", ``G`` "always", ``&`` / ``|`` "and" / "or"; a child node reads as
its own words. A declared proposition reads as its description when it has one. Labels are
cut to ``width`` characters (with an ellipsis); the id stays in front of them.
"""

from __future__ import annotations

from typing import Any

from hltl_env.logic.formula import And, Not

LABEL_WIDTH = 44  # characters of words after the id: about one line in a graph node


def node_labels(spec: Any, width: int = LABEL_WIDTH) -> dict[str, str]:
    """Per node id: ``"<id>: <words>"`` (``words`` cut to ``width`` characters)."""
    words = node_words(spec)
    return {n: f"{n}: {_cut(words[n], width)}" for n in spec.node_ids}


def node_words(spec: Any) -> dict[str, str]:
    """Per node id: its formula in words, children first (a parent reads its children's
    words; a child's words longer than ``LABEL_WIDTH`` are replaced by its id there)."""
    out: dict[str, str] = {}
    for n in spec.bottom_up:  # deepest first: a parent reads its children's words
        out[n] = _Words(spec, out).say(spec.formulas[n])
    return out


def _cut(text: str, width: int) -> str:
    return text if len(text) <= width else text[:max(width - 1, 1)].rstrip(" ,") + "…"


class _Words:
    """One formula read as words: ``say``. ``done`` holds the words of the nodes below."""

    def __init__(self, spec: Any, done: dict[str, str]):
        self.spec, self.done = spec, done

    def atom(self, ap: str) -> str:
        if ap in self.spec.nodes:
            w = self.done.get(ap, ap)
            return w if len(w) <= LABEL_WIDTH else ap
        prop = self.spec.propositions.get(ap)
        if prop is not None:
            if prop.description:
                return prop.description
            if prop.region:
                who = "+".join(prop.agents) if prop.agents else "a robot"
                return f"{who} at {prop.region}"
            return ap
        region, _, agent = ap.rpartition("_")
        return f"{agent} at {region}" if region and agent else ap

    def place(self, f: Any) -> tuple[str, str] | None:
        """(robots, region) when ``f`` is one map atom or a conjunction of map atoms at one
        region (``furniture_r1 & furniture_r3``): ``("r1+r3", "furniture")``."""
        robots, regions = [], set()
        for g in f.args if f.op == "&" else (f,):
            if g.op != "ap" or g.name in self.spec.nodes or g.name in self.spec.propositions:
                return None
            region, _, agent = g.name.rpartition("_")
            if not region:
                return None
            robots.append(agent)
            regions.add(region)
        return ("+".join(robots), regions.pop()) if len(regions) == 1 else None

    def say(self, f: Any) -> str:
        op, a, say = f.op, f.args, self.say
        if op == "ap":
            return self.atom(f.name)
        if op in ("true", "false"):
            return op
        if op == "!":
            if a[0].op == "ap":
                w = self.atom(a[0].name)
                return w.replace(" at ", " not at ", 1) if " at " in w else f"not {w}"
            return f"not ({say(a[0])})"
        if op == "F":
            w = self.event(a[0])
            return w if w is not None else f"eventually {say(a[0])}"
        if op == "G":
            return f"never {say(a[0].args[0])}" if a[0].op == "!" else f"always {say(a[0])}"
        if op in ("X", "WX"):
            return f"next {say(a[0])}"
        if op == "U":
            wait = self.wait(f)
            if wait is not None:
                return wait[0]
            if a[0].op == "!":
                return f"no {say(a[0].args[0])} before {say(a[1])}"
            return f"{say(a[0])} until {say(a[1])}"
        if op in ("&", "|"):
            return (" and " if op == "&" else " or ").join(_shorten([say(x) for x in a]))
        if op == "->":
            return f"if {say(a[0])} then {say(a[1])}"
        return str(f)  # R, W, M, <->, xor: the formula itself

    def event(self, g: Any) -> str | None:
        """``F g`` in words without "eventually" where that reads naturally: a place
        ("r1 to pet"), a child, or a sequence ``a & F b`` ("a, then b"); else None."""
        steps = self.chain(g)
        return None if steps is None else ", then ".join(_shorten(steps))

    def chain(self, g: Any) -> list[str] | None:
        """The steps of ``F g``: ``F(a & F(b & F c))`` -> [a, b, c] (one step when ``g``
        is a place or a proposition); None when ``g`` is no such thing."""
        place = self.place(g)
        if place is not None:
            return [f"{place[0]} to {place[1]}"]
        if g.op == "ap":
            return [self.atom(g.name)]
        if g.op != "&":
            return None
        later = [x for x in g.args if x.op == "F"]
        now = [x for x in g.args if x.op != "F"]
        if not now:
            return None
        if len(later) == 1:
            rest = self.chain(later[0].args[0])
            if rest is not None:
                return [self.state(now), *rest]
        return [self.state(now)] + ([" and ".join(self.say(x) for x in later)] if later else [])

    def state(self, parts: list[Any]) -> str:
        """A conjunction reached at one step, in words: the waiting idiom "r1 waits at
        furniture for r3" takes the atoms it implies with it; map atoms at one region
        read as "r1+r3 to furniture"."""
        parts, words = list(parts), []
        for x in list(parts):
            wait = self.wait(x) if x.op == "U" else None
            if wait is not None:
                words.append(wait[0])
                parts = [y for y in parts if y is not x and y not in wait[1]]
        if parts:
            place = self.place(And(*parts)) if len(parts) > 1 else None
            words.insert(0, f"{place[0]} to {place[1]}" if place else
                         " and ".join(_shorten([self.event(y) or self.say(y) for y in parts])))
        return " and ".join(words)

    def wait(self, f: Any) -> tuple[str, tuple[Any, ...]] | None:
        """``a U (a & b)`` with map atoms at one region: ("r1 waits at furniture for r3",
        the atoms it implies: ``a`` and ``!b``)."""
        left, right = f.args
        if left.op != "ap" or right.op != "&" or left not in right.args:
            return None
        others = [x for x in right.args if x is not left]
        if len(others) != 1 or others[0].op != "ap":
            return None
        here, there = self.place(left), self.place(others[0])
        if here is None or there is None or here[1] != there[1]:
            return None
        return (f"{here[0]} waits at {here[1]} for {there[0]}", (left, Not(others[0])))


def _shorten(steps: list[str]) -> list[str]:
    """"r1 to outdoor", "r1 to pet" -> "r1 to outdoor", "pet": one robot's run of places
    (joined by "then", "and" or "or") names the robot once."""
    out, who = [], None
    for w in steps:
        head, sep, rest = w.partition(" to ")
        simple = bool(sep) and " " not in head and not any(c in rest for c in (",", " and ",
                                                                            " or ", " "))
        if simple and head == who:
            out.append(rest)
        else:
            out.append(w)
            who = head if simple else None
    return out
