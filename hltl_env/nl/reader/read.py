"""Reading one sentence: tokens -> Earley parse -> every reading -> one meaning, or a refusal.

The guarantee: every word is a place, a robot, a word of the grammar or a known filler (else the
reader refuses naming it); the grammar must consume every token (else it refuses showing where
it stopped and what it expected); and every parse of the sentence must mean the same (else it
refuses showing two readings). Nothing is guessed.
"""

from __future__ import annotations

import functools
import itertools
import re
from collections.abc import Callable, Iterator
from pathlib import Path

from lark import Lark, Tree
from lark import Token as LarkToken
from lark.exceptions import UnexpectedInput
from lark.lexer import Lexer

from hltl_env.logic import Formula, equivalent
from hltl_env.nl.reader.compose import Composer, Node, Part, ReadError, Reading, Step
from hltl_env.nl.reader.formulas import reading_formula
from hltl_env.nl.reader.words import Token, Vocabulary, tokenize

MAX_WORDS = 120          # one sentence; longer ones are refused before parsing (Earley is cubic)
MAX_READINGS = 24        # parse alternatives composed before the reader gives up

_NAMES = {
    "PLACE": "a place", "GO": "a verb of motion (go, move ...)", "ENTER": "enter / reach",
    "PASS": "pass / cross", "TO": "to / into", "VIA": "through / via", "THEN": "then",
    "ROBOT": "a robot", "NOT": "not", "AVOID": "avoid", "OR": "or", "AND": "and",
}


_VERBS = frozenset({"GO", "ENTER", "PASS", "NOT", "AVOID", "STOP", "MEET", "WITHOUT"})


class _Tokens(Lexer):
    """Hands lark the already-classified tokens; ``start_pos`` is the token's index."""

    def __init__(self, conf: object):
        pass

    def lex(self, data: list[LarkToken]) -> Iterator[LarkToken]:  # type: ignore[override]
        yield from data


@functools.cache
def _parser() -> Lark:
    grammar = (Path(__file__).with_name("grammar.lark")).read_text(encoding="utf-8")
    return Lark(grammar, parser="earley", lexer=_Tokens, ambiguity="explicit")


def _alternatives(t: Node | LarkToken, budget: list[int]) -> Iterator[Node | LarkToken]:
    """The trees without ``_ambig`` nodes that ``t`` stands for (at most ``MAX_READINGS``)."""
    if isinstance(t, LarkToken):
        yield t
        return
    if t.data == "_ambig":
        for c in t.children:
            yield from _alternatives(c, budget)
        return
    kids = [list(itertools.islice(_alternatives(c, budget), MAX_READINGS)) for c in t.children]
    for combo in itertools.product(*kids):
        budget[0] -= 1
        if budget[0] < 0:
            raise ReadError(f"the sentence has more than {MAX_READINGS} readings; split it "
                            "into shorter sentences")
        yield Tree(t.data, list(combo), t.meta if t._meta is not None else None)


def classify(text: str, vocab: Vocabulary, objects: bool = False) -> list[Token]:
    """The sentence's meaningful tokens; raises ``ReadError`` naming any unknown word (with
    ``objects``, unknown words are left for the grammar, which reads them only as the thing a
    robot fetches or carries: "picks up a lamp in the furniture section")."""
    tokens = tokenize(text, vocab)
    unknown = [t for t in tokens if t.kind == "UNKNOWN"]
    if unknown and not objects:
        names = ", ".join(f"{t.text!r} (column {t.start + 1})" for t in unknown[:5])
        raise ReadError(f"unknown word{'s' if len(unknown) > 1 else ''} {names}: not a place "
                        f"of the map, a robot, or a word the reader knows",
                        (unknown[0].start, unknown[0].end))
    words = [t for t in tokens if t.kind != "FILLER"]
    for i, t in enumerate(words[:-1]):      # "to get to": an infinitive, "in order to"
        if t.kind == "TO" and t.value == "to" and words[i + 1].kind in _VERBS:
            words[i] = Token("PURPOSE", "to", t.start, t.end, t.text)
    while words and words[-1].kind == "COMMA":
        words.pop()
    if len(words) > 1 and words[1].kind == "COMMA" and words[0].kind in ("FIRST", "THEN"):
        del words[1]                       # "First, ...", "Then, ..."
    if len(words) > MAX_WORDS:
        raise ReadError(f"the sentence has {len(words)} words that carry meaning (at most "
                        f"{MAX_WORDS}); split it into sentences")
    return words


@functools.lru_cache(maxsize=8192)
def _parses(kinds: tuple[str, ...]) -> tuple[Node, ...] | UnexpectedInput:
    """Every parse of a sequence of word classes. The parse depends on the classes only (the
    words are looked up by position when composing), so commands that differ only in their
    places share one Earley run: a corpus of 3,000 commands parses a few hundred sequences."""
    tokens = [LarkToken(k, k, start_pos=i) for i, k in enumerate(kinds)]
    try:
        tree = _parser().parse(tokens)  # type: ignore[arg-type,unused-ignore]  # tokens, not text
    except UnexpectedInput as e:
        return e
    return tuple(a for a in _alternatives(tree, [MAX_READINGS * 8]) if isinstance(a, Tree))


def read_sentence(text: str, vocab: Vocabulary, robots: tuple[str, ...] = ()) -> Reading:
    """The one meaning of ``text`` (robots default to ``robots``); raises ``ReadError``."""
    tokens = classify(text, vocab)
    if not tokens:
        raise ReadError(f"nothing to do in {text.strip()!r}")
    parses = _parses(tuple(t.kind for t in tokens))
    if isinstance(parses, UnexpectedInput):
        raise _parse_error(text, tokens, parses)
    readings: dict[tuple[object, ...], Reading] = {}
    errors: list[ReadError] = []
    for alt in parses:
        try:
            r = Composer(tokens, robots).sentence(alt)
        except ReadError as e:
            errors.append(e)
            continue
        readings.setdefault(r.key(), r)
    if not readings:
        raise errors[0]
    return _one_meaning(text, list(readings.values()), robots)


def read_parts(text: str, vocab: Vocabulary, robots: tuple[str, ...],
               team: tuple[str, ...], recent: tuple[str, ...] = ()) -> list[tuple[str, Part]]:
    """The clauses of one sentence with their connectives (see ``Composer.parts``); every
    parse must give the same clauses, else the sentence is refused."""
    tokens = classify(text, vocab, objects=True)
    if not tokens:
        raise ReadError(f"nothing to do in {text.strip()!r}")
    parses = _parses(tuple(t.kind for t in tokens))
    if isinstance(parses, UnexpectedInput):
        unknown = [t for t in tokens if t.kind == "UNKNOWN"]
        if unknown:
            classify(text, vocab)            # names the unknown words
        raise _parse_error(text, tokens, parses)
    found: dict[tuple[object, ...], list[tuple[str, Part]]] = {}
    errors: list[ReadError] = []
    for alt in parses:
        try:
            composer = Composer(tokens, robots, team, text)
            composer.recent = recent
            parts = composer.parts(alt)
        except ReadError as e:
            errors.append(e)
            continue
        key = tuple((link, tuple(p.steps), tuple(map(str, p.avoid)), p.robots)
                    for link, p in parts)
        found.setdefault(key, parts)
    if not found:
        raise errors[0]
    if len(found) > 1:
        a, b = list(found.values())[:2]
        show = [" / ".join(f"{link}: {p.text}" for link, p in x) for x in (a, b)]
        raise ReadError(f"{text.strip()!r} has two readings: {show[0]}  or  {show[1]}; "
                        "rephrase it")
    return next(iter(found.values()))


def _one_meaning(text: str, readings: list[Reading], robots: tuple[str, ...]) -> Reading:
    if len(readings) == 1:
        return readings[0]
    atom_of = "{}_{}".format
    formulas: list[tuple[Formula, Reading]] = []
    for r in readings:
        try:
            f = reading_formula(r, atom_of)
        except ReadError:
            continue
        if not any(equivalent(f, g) for g, _ in formulas):
            formulas.append((f, r))
    if len(formulas) > 1:
        raise ReadError(f"{text.strip()!r} has two readings of different meaning: "
                        f"{formulas[0][0]}  or  {formulas[1][0]}; rephrase it")
    return formulas[0][1] if formulas else readings[0]


SENTENCE_END = re.compile(r"(?<=[.!?;])\s+|[.!?;]+\s*$|\n\s*\n")


def read_text(text: str, vocab: Vocabulary, robots: tuple[str, ...] | None = None,
              atom_of: Callable[[str, str], str] = "{}_{}".format) -> Formula:
    """Instruction text (one or more sentences, each after the one before) -> one formula over
    the atoms ``atom_of(place, robot)`` (default ``<place>_<robot>``). Robots default to the
    vocabulary's (one robot: ``r1``)."""
    team = tuple(robots if robots is not None else vocab.robots) or ("r1",)
    sentences = [x.strip() for x in SENTENCE_END.split(text) if x and x.strip(" .!?;\n")]
    if not sentences:
        raise ReadError("nothing to translate: the instruction is empty")
    steps: list[Step] = []
    avoid: list[tuple[str, tuple[str, ...]]] = []
    for sentence in sentences:
        r = read_sentence(sentence, vocab, team[:1])
        steps += [s for s in r.steps if not (steps and steps[-1] == s and s.repeat == 1)]
        avoid += r.avoid
    return reading_formula(Reading(tuple(steps), tuple(dict.fromkeys(avoid))), atom_of)


def read_command(text: str, vocab: Vocabulary, robots: tuple[str, ...] | None = None) -> Formula:
    """One instruction sentence -> its formula (see :func:`read_text`)."""
    return read_text(text, vocab, robots)


def _parse_error(text: str, tokens: list[Token], e: UnexpectedInput) -> ReadError:
    pos = getattr(e, "pos_in_stream", None)
    tok = getattr(e, "token", None)
    index = tok.start_pos if isinstance(tok, LarkToken) and tok.start_pos is not None else pos
    expected = sorted(getattr(e, "expected", None) or getattr(e, "allowed", None) or ())
    shown = ", ".join(_NAMES.get(x, x.lower()) for x in expected[:6])
    if isinstance(index, int) and 0 <= index < len(tokens):
        t = tokens[index]
        return ReadError(f"cannot read {t.text!r} at column {t.start + 1} of {text.strip()!r}"
                         + (f" (expected {shown})" if shown else ""), (t.start, t.end))
    return ReadError(f"{text.strip()!r} ends before it says what to do"
                     + (f" (expected {shown})" if shown else ""))
