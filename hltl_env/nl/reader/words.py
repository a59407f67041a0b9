"""Normalisation: text -> a list of word-class tokens, every word accounted for.

The table below is data, one entry per phrase of English: a word class (a terminal of the
grammar in ``grammar.lark``) or ``FILLER`` (read, means nothing here: articles, politeness,
size and shape adjectives, nouns for "room"). Places come from the map only (its region names
and synonyms, see :class:`Vocabulary`); robots from ``Robot_2`` / ``r2`` / "the second robot".
A word that is none of these is kept as ``UNKNOWN``, so the reader can refuse naming it.

Typos are fixed by edit distance against this vocabulary (one edit for words of four letters or
more, two for nine or more; the nearest entry must be unique), so "rom", "yelow", "thru" and
"throught" read as intended while an unknown word is never guessed into a place.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

# ---- the word classes -------------------------------------------------------------------------
# Each class is a terminal of the grammar; phrases are matched longest first.
WORD_CLASSES: dict[str, tuple[str, ...]] = {
    # motion without a place of its own: the place comes with a path word ("go to X")
    "GO": ("go", "goes", "going", "went", "gone", "move", "moves", "moving", "moved", "travel",
           "travels", "travelling", "traveling", "proceed", "proceeds", "proceeding", "head",
           "heads", "heading", "walk", "walks", "walking", "drive", "drives", "driving",
           "navigate", "navigates", "navigating", "continue", "continues", "continuing",
           "progress", "run", "runs", "come", "comes", "make your way",
           "make its way", "makes its way", "keep going", "keep moving", "return", "returns", "returning", "come back", "go back", "goes back",
           "head back", "move on", "carry on", "drive on", "exit", "exits", "exiting", "leave",
           "leaves", "leaving", "go in", "come in", "get in", "fly", "flies", "flying", "flew",
           "hover", "hovers", "hovering", "ride", "rides", "riding", "roll", "rolls", "climb",
           "climbs", "descend", "descends", "ascend", "ascends", "go up", "go down",
           "move up", "move down"),
    # motion whose object is the goal: "enter X", "reach X"
    "ENTER": ("enter", "enters", "entering", "reach", "reaches", "reaching", "visit", "visits",
              "visiting", "collect", "collects", "collecting", "pick up", "picks up",
              "picking up", "fetch", "fetches", "fetching", "grab", "grabs", "retrieve",
              "retrieves", "gather", "gathers", "buy", "buys", "load", "loads", "get to",
              "stock up on", "shop for", "shops for", "picked up", "collected", "fetched",
              "visited", "reached", "entered", "grabbed", "retrieved", "been to", "been in",
              "been at", "get", "gets", "getting", "check", "checks", "checking", "inspect",
              "inspects", "find", "access", "gain access to", "end at", "end up at",
              "end up in", "end in", "ends at", "ends in", "end", "ends up in", "ends up at",
              "ending up in", "ending up at", "end up inside", "arrive at", "arrive in",
              "arrives at", "arrives in", "arriving at", "get into", "stop at", "stop in",
              "go into", "land in", "finish at", "finish in", "land at", "land on", "lands at",
              "lands on", "lands in", "touch down at", "touch down in"),
    # motion whose object is a waypoint: "cross X", "take X to Y"
    "PASS": ("pass", "passes", "passing", "cross", "crosses", "crossing", "use", "uses",
             "using", "take", "takes", "taking", "took", "stepping on", "step on", "traverse",
             "traverses", "traversing", "go across", "pass by", "follow", "follows",
             "following", "bring", "brings", "bringing", "carry", "carries", "carrying",
             "deliver", "delivers", "delivering", "transport", "transports", "drop off",
             "drops off"),
    "TO": ("to", "into", "in to", "towards", "toward", "onto", "on to", "inside", "in", "at",
           "up to", "all the way to", "out into", "out to", "over to", "down to"),
    "LEADS": ("lead to", "leads to", "leading to", "which leads to", "which will lead to",
              "that leads to", "that will lead to", "will lead to", "which takes you to",
              "that takes you to", "which goes to", "that goes to", "and on to", "and on into",
              "will lead you to", "lead you to", "leads you to", "will take you to",
              "takes you to", "which will take you to"),
    "VIA": ("through", "thru", "throught", "thorough", "via", "by way of", "past", "across",
            "over", "by", "by means of"),
    "FROM": ("from", "out of", "starting from", "starting in", "starting at"),
    "OR": ("or", "or else", "otherwise", "alternatively"),
    "AND": ("and", "as well as", "plus", "and also"),
    "ANYORDER": ("in either order", "in any order", "in no particular order", "in whatever order",
                 "in any sequence", "in either sequence", "the order does not matter",
                 "in whichever order"),
    "EITHER": ("either", "one of", "any one of", "whichever of"),
    "BOTH": ("both",),
    "THEN": ("then", "and then", "after that", "afterwards", "afterward", "next", "finally",
             "later", "followed by", "and finally", "and next", "subsequently", "lastly",
             "and after that", "after which", "thereafter", "and afterwards", "second",
             "secondly", "third", "thirdly"),
    "FIRST": ("first", "firstly", "initially", "to begin with", "at first", "start by",
              "beginning with", "first of all"),
    "BEFORE": ("before", "prior to", "ahead of", "earlier than"),
    "AFTER": ("after", "once", "as soon as", "when", "upon", "whenever"),
    "PURPOSE": ("in order to", "so as to", "in an attempt to", "so that you", "so you can",
                "so it can", "and so", "to be able to"),
    "BUT": ("but", "however", "though", "although", "yet"),
    "UNTIL": ("until", "till", "untill", "until you reach", "until you get to"),
    "WHILE": ("while", "whilst", "as", "meanwhile", "at the same time as", "in going",
              "on going", "in moving", "when going", "when moving"),
    "ONWAY": ("on your way", "on the way", "on its way", "en route", "along the way",
              "on the way to", "on your way to", "on its way to", "on the path to", "on way", "on way to"),
    "NOT": ("not", "never", "do not", "does not", "don t", "dont", "doesn t", "doesnt",
            "cannot", "can t", "cant", "must not", "mustn t", "should not", "shouldn t",
            "no", "don", "do t", "nor", "not be", "isn t", "isnt", "is not", "aren t",
            "are not", "arent", "wasn t", "won t", "will not", "may not"),
    "WITHOUT": ("without", "w o", "with no", "but not", "avoiding any", "and not"),
    "AVOID": ("avoid", "avoids", "avoiding", "avoided", "skip", "skips", "skipping", "bypass",
              "bypasses", "bypassing", "stay out of", "stays out of", "staying out of",
              "keep out of", "keeps out of", "keep away from", "keeps away from",
              "keeping away from", "stay away from", "stays away from", "steer clear of",
              "steers clear of", "steering clear of", "stay clear of", "keep clear of",
              "shun", "exclude", "excluding", "ignore", "ignoring", "miss", "missing"),
    "EXCEPT": ("except", "except for", "other than", "apart from", "besides", "non",
               "opposite of", "the opposite of", "instead of", "rather than"),
    "REL": ("that", "which", "who", "where"),
    "COP": ("is", "are", "be", "was", "were", "being", "has been"),
    "STOP": ("stop", "stops", "stay", "stays", "wait", "waits", "remain", "remains", "halt",
             "rest", "park"),
    "RPRON": ("they", "he", "she", "both of them", "the two robots", "the two", "the robots",
              "all of them", "each of them", "the robot", "robot"),
    "PRON": ("it", "there", "that room", "this room", "that place", "there too", "them too"),
    "COUNT": ("twice", "two times", "2 times", "thrice", "three times", "3 times",
              "again", "once more", "one more time", "a second time"),
    "MEET": ("meet", "meets", "meeting", "together", "at the same time", "simultaneously",
             "jointly", "gather", "gathers", "join", "joins", "arrives", "arrive", "comes",
             "shows up", "turns up", "gets there", "is there"),
    "COMMA": (",",),
    "ANY": ("any", "all", "each", "every", "whichever", "some", "another", "other"),
}

# Read, but carrying no meaning for the task. (Room nouns and adjectives matter to people, not
# to the formula: "the large blue rectangular room" is the region blue.)
FILLERS: tuple[str, ...] = (
    "the", "a", "an", "please", "kindly", "you", "your", "yourself", "robot", "robots", "we",
    "i", "now", "must", "should", "need", "needs", "have", "has", "had", "will", "would",
    "can", "could", "shall", "may", "might", "want", "wants", "like", "able", "let", "lets",
    "s", "make sure", "make sure to", "be sure to", "sure", "try to", "try",
    "room", "rooms", "area", "areas", "box", "boxes", "square", "squares", "rectangle",
    "rectangles", "rectangular", "rectanglular", "space", "spaces", "place", "places",
    "region", "regions", "zone", "zones", "spot", "section", "part", "side", "one", "ones",
    "colour", "color", "coloured", "colored", "path", "paths", "route", "way", "floor",
    "door", "doorway", "entrance", "middle", "center", "centre", "corner", "inside of",
    "large", "small", "big", "little", "huge", "tiny", "long", "short", "wide", "narrow",
    "shortest", "quickest", "fastest", "direct", "directly", "straight", "straight away",
    "right away", "immediately", "quickly", "carefully", "only", "just", "simply",
    "totally", "completely", "entirely", "always", "right", "just go", "of", "its",
    "itself", "his", "her", "their", "this", "that one", "do", "does", "is to", "are to",
    "up", "so", "okay", "ok", "go ahead and", "eventually", "at", "all the way",
    "then continue", "its own", "own", "current", "same", "keep", "t", "has to", "have to",
    "also", "too", "as well", "by itself", "alone", "on its own", "itself", "then too",
    "back", "two", "three", "four", "five",
    "needs to", "need to", "is to", "are to", "is going to", "are going to", "wants to",
    "is supposed to", "is required to", "will have to", "it has to", "got to", "ought to",
    "from your room", "from here", "from where you are", "from this room", "from its room",
    "where you are", "being sure", "be sure", "make sure that", "ensure", "ensure that",
    "being sure to", "making sure to", "taking care to", "take care to",
)

PLACE_NOUNS = frozenset({"room", "rooms", "area", "areas", "box", "boxes", "square", "rectangle",
                         "space", "spaces", "place", "region", "zone", "spot", "section", "one"})

ORDINALS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5}
_ROBOT = re.compile(r"^(?:robot|agent|r)[ _-]?(\d+)$")
_WORD = re.compile(r"[a-z0-9]+(?:_[a-z0-9]+)*|,")


@dataclass(frozen=True)
class Token:
    """One unit of the normalised text: its class, what it stands for, and where it was."""

    kind: str                 # a grammar terminal, FILLER or UNKNOWN
    value: str                # the region, the robot id, or the phrase as normalised
    start: int                # character span in the original text
    end: int
    text: str                 # the words as written

    def __str__(self) -> str:
        return self.value if self.kind in ("PLACE", "ROBOT") else self.text


@dataclass(frozen=True)
class Vocabulary:
    """What the words of one map and team may mean: phrase -> (kind, value)."""

    places: Mapping[str, tuple[str, ...]]             # region -> its phrases (name, synonyms)
    robots: tuple[str, ...] = ()                      # agent ids, e.g. ("r1", "r2")
    extra: Mapping[str, tuple[str, str]] = field(default_factory=dict)

    @cached_property
    def phrases(self) -> dict[tuple[str, ...], tuple[str, str]]:
        table: dict[tuple[str, ...], tuple[str, str]] = {}
        for f in FILLERS:
            table[tuple(f.split())] = ("FILLER", f)
        for kind, words in WORD_CLASSES.items():
            for w in words:
                table[tuple(w.split())] = (kind, w)
        for region, names in self.places.items():
            for name in names:
                words = tuple(_WORD.findall(name.lower().replace("_", " ")))
                if words:
                    table[words] = ("PLACE", region)
                    if len(words[-1]) > 3 and not words[-1].endswith("s"):
                        table[(*words[:-1], words[-1] + "s")] = ("PLACE", region)
        for phrase, entry in self.extra.items():
            table[tuple(phrase.split())] = entry
        return table

    @cached_property
    def longest(self) -> int:
        return max(len(p) for p in self.phrases)

    @cached_property
    def known_words(self) -> frozenset[str]:
        """Every word of every phrase: these are never "corrected" into something else."""
        return frozenset(w for p in self.phrases for w in p)

    @cached_property
    def place_words(self) -> frozenset[str]:
        return frozenset(w for p, (k, _) in self.phrases.items() if k == "PLACE" for w in p)


def _split_words(text: str) -> list[tuple[str, int, int]]:
    low = text.lower()
    return [(m.group(0), m.start(), m.end()) for m in _WORD.finditer(low)]


def edit_distance(a: str, b: str, limit: int = 2) -> int:
    """Damerau-Levenshtein distance (adjacent swaps count one), stopping above ``limit``."""
    if abs(len(a) - len(b)) > limit:
        return limit + 1
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i] + [0] * len(b)
        for j, cb in enumerate(b, 1):
            cur[j] = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb))
            if i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                cur[j] = min(cur[j], prev2[j - 2] + 1)
        if min(cur) > limit:
            return limit + 1
        prev2, prev = prev, cur
    return prev[-1]


def correct(word: str, vocab: Vocabulary) -> str | None:
    """The one vocabulary word ``word`` is a typo of, or ``None``."""
    if len(word) < 3 or word.isdigit():
        return None
    limit = 2 if len(word) >= 9 else 1
    best: list[str] = []
    best_d = limit + 1
    for cand in vocab.known_words:
        if len(cand) < 4 and len(word) < 4:
            continue                      # "bed" is not "red": short words are not guessed
        d = edit_distance(word, cand, limit)
        if d < best_d:
            best, best_d = [cand], d
        elif d == best_d:
            best.append(cand)
    if len(best) > 1:      # a tie: typos rarely change the first letter, or the length
        best = [c for c in best if c[0] == word[0]] or best
    if len(best) > 1:
        best = [c for c in best if len(c) == len(word)] or best
    if best_d > limit or len(best) != 1:
        return None
    return best[0]


def tokenize(text: str, vocab: Vocabulary) -> list[Token]:
    """Words -> tokens, longest phrase first; robots by pattern; typos fixed; the rest UNKNOWN."""
    words = _split_words(text)
    fixed = []
    for w, s, e in words:
        if w in vocab.known_words or _ROBOT.match(w) or w in ORDINALS:
            fixed.append((w, s, e))
        else:
            fixed.append((correct(w, vocab) or w, s, e))
    out: list[Token] = []
    i = 0
    phrases = vocab.phrases
    while i < len(fixed):
        w, s, e = fixed[i]
        if m := _ROBOT.match(w):
            out.append(Token("ROBOT", f"r{int(m.group(1))}", s, e, text[s:e]))
            i += 1
            continue
        for n in range(min(vocab.longest, len(fixed) - i), 0, -1):
            key = tuple(x[0] for x in fixed[i:i + n])
            if key in phrases:
                kind, value = phrases[key]
                end = fixed[i + n - 1][2]
                out.append(Token(kind, value, s, end, text[s:end]))
                i += n
                break
        else:
            out.append(Token("UNKNOWN", w, s, e, text[s:e]))
            i += 1
    return out


_ROBOT_IN_TEXT = re.compile(r"\b(?:robot|agent)[ _-]?\d+\b|\br\d+\b|\b(?:first|second|third|"
                            r"fourth|fifth|other|each|both|either|all|two|three) (?:robot|agent)s?"
                            r"\b|\brobots\b|\bagents\b", re.IGNORECASE)


def names_robots(text: str) -> bool:
    """Whether the text speaks of particular robots (``Robot_2``, "the second robot", "both
    robots"), as opposed to one unnamed robot ("the robot", "you")."""
    return bool(_ROBOT_IN_TEXT.search(text))


def robot_words(tokens: Iterable[Token]) -> list[str]:
    """Robot ids named in order of first mention."""
    out: list[str] = []
    for t in tokens:
        if t.kind == "ROBOT" and t.value not in out:
            out.append(t.value)
    return out
