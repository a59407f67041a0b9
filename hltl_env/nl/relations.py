"""Relations among the children of one task, in a small vocabulary, compiled to LTLf.

The relations stage (an LLM, or the rule-based reader below) says, for one parent, how its
children relate; :func:`compile_relations` turns that into the parent's formula over child ids,
deterministically. Child ids are *composite propositions*, true at the one letter at which the
child is done, and the hierarchy runs under the activation semantics (docs/semantics.md): a
child starts when its parent needs it, and what happens for it before does not count and does
not harm. That fixes the idioms: "then" and "after" are chains, in which a later task starts
only once the earlier one is done, and nothing is a veto unless the words say "avoid" or "not
... until".

==============  ==========  =========  =============================================  ===========================
kind            tasks       targets    meaning                                        LTLf
==============  ==========  =========  =============================================  ===========================
``any_order``   a, b, ...   --         each happens, in any order                     ``F a & F b``
``sequence``    a, b, c     --         one after the other, in this order             ``F(a & F(b & F c))``
``precedes``    A           B          each of B starts only after the tasks of A     ``F(a & F b)``; a task that
                                                                                      waits for several, one
                                                                                      chain per predecessor:
                                                                                      ``F(a1 & F b) & F(a2 & F b)``
``avoid_until`` A           B          no task of A before every task of B is done    ``(!a U b)``
                                       (a veto: A finishing first fails the parent)
``until``       a           b          a keeps on until b happens (for events the     ``F a & F b``
                                       waiting belongs in a's own formula)
``either``      a, b, ...   --         at least one of them (the others optional)     ``(F a | F b)``
``exclusive``   a, b, ...   --         exactly one of them ("not both"): the first    ``(!b U (a & !b)) |
                                       done without the others at that letter         (!a U (b & !a))``
``keep_out``    --          B          an atomic condition c ("Robot_1 in packing")   ``(!c U b)``
                                       must not hold before each task of B is done
``never``       A (or --)   --         c must not hold until the parent is done       the parent's formula,
                                       (with A: from the letter after A is done)      guarded (``negation``)
``together``    a, b, ...   --         at the same instant (the activation validator  ``F(a & b)``
                                       rejects it: put the joint condition in a task)
``attempt``     a, b, ...   --         each is at least started: its first step       first leaf's formula
                                       (first leaf in the outline) happens
==============  ==========  =========  =============================================  ===========================

Every child that is not in an ``either``/``exclusive`` must happen; ordering forms a DAG (a cycle
is an error), reduced to its transitive core before it is compiled into chains.

The offline reader of the outline's words is split by family: task numbers and their connectives
here (:func:`read_relations`), negation over places in ``negation``, ordering words without
numbers in ``ordering``, siblings named by their place in ``references``; each marks the words
it read in a ``consume.Ledger``, so that nothing is dropped silently.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from hltl_env.errors import HLTLError
from hltl_env.nl.consume import CUES
from hltl_env.nl.grounding import agent_of, leaf_agents, place_mentions, robots_named
from hltl_env.nl.negation import never, read_constraint
from hltl_env.nl.ordering import sibling_order
from hltl_env.nl.relation_model import (
    ParentRelations,
    Relation,
    RelationError,
    check_relations,
    edges,
    reduced,
    wrap,
)
from hltl_env.nl.tree import TaskTree, node_id, note_pieces, task_refs


def compile_relations(parent: str, children: Sequence[str], relations: Sequence[Relation],
                      first_step: Callable[[str], str] | None = None) -> str:
    """The parent's LTLf formula (Spot syntax, child node ids ``t1_2``) for its relations.

    ``first_step(number)`` gives the formula of a child's first step (needed by ``attempt``).
    """
    check_relations(parent, children, relations)
    index = {c: i for i, c in enumerate(children)}
    terms: list[tuple[int, int, str]] = []          # (first child index, kind rank, text)
    covered: set[str] = set()
    succ = reduced(edges(relations))
    for r in relations:
        if r.kind == "avoid_until":
            for a in r.tasks:
                for b in r.targets:
                    terms.append((min(index[a], index[b]), 1, f"(!{node_id(a)} U {node_id(b)})"))
                    covered.add(b)
        elif r.kind == "keep_out":
            for b in r.targets:
                terms.append((index[b], 1, f"(!({r.condition}) U {node_id(b)})"))
                covered.add(b)
    # Each path of the order, from a task without predecessors to one without successors, is one
    # chain F(a & F(b & F c)). A task with several predecessors closes several chains; their
    # conjunction says it happens after all of them, and (unlike a veto !b U a) lets the task
    # start only once the last of them is done.
    has_pred = {b for bs in succ.values() for b in bs}
    for root in sorted((a for a, bs in succ.items() if bs and a not in has_pred),
                       key=index.__getitem__):
        for path in _paths(root, succ):
            terms.append((index[path[0]], 0, _chain([node_id(p) for p in path])))
            covered.update(path)
    for r in relations:
        ids = [node_id(t) for t in r.tasks]
        if r.kind == "together":
            terms.append((min(index[t] for t in r.tasks), 0, f"F({' & '.join(ids)})"))
            covered.update(r.tasks)
        elif r.kind == "either":
            alts = " | ".join(f"F {i}" for i in ids)
            terms.append((min(index[t] for t in r.tasks), 2, f"({alts})" if len(ids) > 1 else alts))
            covered.update(r.tasks)
        elif r.kind == "exclusive":
            # The first of them is done with none of the others at that letter.
            alts = []
            for i in ids:
                rest = " | ".join(j for j in ids if j != i)
                rest = f"({rest})" if len(ids) > 2 else rest
                alts.append(f"(!{rest} U ({i} & !{rest}))")
            terms.append((min(index[t] for t in r.tasks), 2, f"({' | '.join(alts)})"))
            covered.update(r.tasks)
        elif r.kind == "attempt":
            if first_step is None:
                raise RelationError("'attempt' needs the formulas of the tasks' first steps",
                                    parent=parent)
            for t in r.tasks:
                terms.append((index[t], 3, wrap(first_step(t))))
    for c in children:
        if c not in covered:
            terms.append((index[c], 0, f"F {node_id(c)}"))
    terms.sort(key=lambda x: (x[0], x[1]))
    seen: list[str] = []
    for _, _, text in terms:
        if text not in seen:
            seen.append(text)
    formula = " & ".join(seen) if seen else "true"
    nevers = [r for r in relations if r.kind == "never"]
    if nevers:

        for r in nevers:
            formula = never(formula, r.condition, [node_id(t) for t in r.tasks], parent)
    return formula


def _paths(root: str, succ: dict[str, list[str]]) -> list[list[str]]:
    kids = succ.get(root, [])
    if not kids:
        return [[root]]
    return [[root, *p] for k in kids for p in _paths(k, succ)]


def _chain(ids: list[str]) -> str:
    text = f"F {ids[-1]}"
    for i in reversed(ids[:-1]):
        text = f"F({i} & {text})"
    return text


# --------------------------------------------------------------------------------------------
# The rule-based reader: the paper's one-sentence descriptions and the outline's parentheses.
# --------------------------------------------------------------------------------------------

_REF = r"(?:Task[ _]?)?\d+(?:\.\d+)+"
_LIST = re.compile(rf"{_REF}(?:\s*,\s*(?:and\s+|or\s+)?{_REF})*(?:,?\s+(?:and|or|&)\s+{_REF})?",
                   re.IGNORECASE)
_CONT = r"after which|followed by|then|and then|finally|and finally|after that|subsequently|afterwards"
_SPLIT = re.compile(
    rf"\s*[;.]\s+|,\s*(?=(?:{_CONT})\b)|,?\s+(?=(?:and then|and finally)\b)"
    r"|,\s*(?:and|but|while|whereas|yet)\s+|\s+(?:and|while|but)\s+(?=(?:eventually|always|either)\b)"
    rf"|\s+(?=then\s+(?:{_REF}|\u27e8))",
    re.IGNORECASE)
_PRONOUN = re.compile(r"\b(?:all\s+)?(?:these|those|them|the above|the others|the previous)"
                      r"(?:\s+(?:tasks|ones|steps))?\b|\bthey\b|\bboth\b|\ball of them\b", re.IGNORECASE)
_ANY = re.compile(r"any (?:order|time|sequence)|independent|in parallel|concurrently|"
                  r"no (?:particular|specific) order|regardless of order|eventually|both should",
                  re.IGNORECASE)
_BEFORE = re.compile(r"\b(?:before|precedes?|prior to|ahead of|earlier than)\b", re.IGNORECASE)
_AFTER = re.compile(r"\b(?:after|once|following|later than|not until|only when|as soon as|when|"
                    r"wait(?:s|ing)? for|wait(?:s|ing)? on)\b", re.IGNORECASE)
_WAIT = re.compile(r"\bwait(?:s|ing)?\b", re.IGNORECASE)
_EXCLUSIVE = re.compile(r"\b(?:exactly one|only one|not both|but not both|never both)\b",
                        re.IGNORECASE)
_PARALLEL = re.compile(r"\b(?:at the same time as|simultaneously with|in parallel|concurrently|"
                       r"(?:can|may|could|might)\s+(?:\w+\s+)?(?:happen|be done|run|take place|"
                       r"be performed|be carried out|proceed|go on)\s+(?:simultaneously|"
                       r"at the same time|together))\b", re.IGNORECASE)
_ORDERLESS = re.compile(r"\b(?:in\s+)?(?:any|either|whichever|no particular|no specific|random)"
                        r"\s+(?:order|sequence)\b|\bregardless of (?:the\s+)?order\b|"
                        r"\border (?:does not|doesn't|does not really|is not|isn't) (?:matter|"
                        r"important|relevant)\b|\border is (?:irrelevant|free|up to you)\b",
                        re.IGNORECASE)
_UNTIL = re.compile(r"\buntil\b", re.IGNORECASE)
_NEG = re.compile(r"\b(?:not|never|no)\b|\b[a-z]+n't\b", re.IGNORECASE)
_EITHER = re.compile(r"\beither\b|\bor\b|\balternatively\b|\bat least one\b|\bonly one\b|"
                     r"\bone of\b", re.IGNORECASE)
_FIRST = re.compile(r"\b(?:can|may|could) be (?:executed|performed|done|completed|started) first\b|"
                    r"\bwhichever (?:\w+ )?(?:first|order)\b|\bfirst\b.*\bindependent", re.IGNORECASE)
_TOGETHER = re.compile(r"\btogether\b|\bat the same time\b|\bsimultaneous", re.IGNORECASE)
_ATTEMPT = re.compile(r"\battempt|\bat least (?:start|begin)|\bbe started\b|\btry\b", re.IGNORECASE)
_SEQ = re.compile(rf"^(?:{_CONT})\b", re.IGNORECASE)


@dataclass
class _Clause:
    text: str                  # with lists replaced by markers
    refs: list[list[str]]      # task numbers per marker, in order
    marks: list[int]           # marker positions in text
    originals: list[str]       # the words each marker stands for ("1.1 or 1.2")


def _tokenize(sentence: str, lift: Callable[[str], str]) -> list[_Clause]:
    lists: list[list[str]] = []
    originals: list[str] = []

    def sub(m: re.Match) -> str:
        lists.append([lift(n) for n in task_refs(m.group(0))])
        originals.append(m.group(0))
        # Keep an "or" of the list visible to the clause reader ("1.1 or 1.2 is enough").
        either = "either " if re.search(r"\bor\b", m.group(0), re.IGNORECASE) else ""
        return f"{either}\u27e8{len(lists) - 1}\u27e9"

    marked = _LIST.sub(sub, sentence.replace("\\_", "_"))
    clauses = []
    for piece in _SPLIT.split(marked):
        piece = piece.strip(" ,")
        if not piece:
            continue
        ms = list(re.finditer(r"\u27e8(\d+)\u27e9", piece))
        clauses.append(_Clause(piece, [lists[int(m.group(1))] for m in ms], [m.start() for m in ms],
                               [originals[int(m.group(1))] for m in ms]))
    return clauses


def read_relations(text: str, children: Sequence[str], *, lift: Callable[[str], str] | None = None,
                   subject: str | None = None, scope: Sequence[str] = (),
                   mark: Callable[[str], None] | None = None) -> list[Relation]:
    """Read relations among ``children`` (outline numbers) from one sentence or a few.

    The paper's descriptions (Tables I-IV) and the outline's parentheses are both read: a
    parenthesis after a task reads with that task as ``subject`` ("after 1.1 is finished"); a
    note reads with its ``scope`` standing in for clauses that name no task ("either Robot_2 or
    Robot_3 finishes"). ``lift`` maps a mentioned number to a child (e.g. 1.1.3 -> 1.1);
    references that lift to nothing raise :class:`RelationError`. ``mark(words)`` is told the
    words of every clause that gave a relation (the consumption guarantee).
    """
    kids = list(children)

    def _lift(n: str) -> str:
        got = lift(n) if lift else n
        if got not in kids:
            raise RelationError(f"mentions Task_{n}, which is not among the tasks "
                                f"{', '.join('Task_' + c for c in kids)}")
        return got

    rels: list[Relation] = []
    prev: list[str] = list(scope)
    seen: list[str] = []
    for clause in _tokenize(text, _lift):
        found = _read_clause(clause, prev, subject, list(scope))
        if found is None:
            continue
        new, mentioned, used = found
        rels.extend(new)
        if mark is not None and (new or used):
            mark(" ".join([used, *clause.originals]))
        seen += [t for t in mentioned if t not in seen]
        if mentioned:
            prev = mentioned
    if not rels and len(seen) >= 2 and not _unknown_cue(text):
        rels.append(Relation("any_order", tuple(seen)))  # "Eventually Task_1.1 ... and ..."
        if mark is not None:
            mark(text)
    return _dedupe(rels)


_FIRST_WORD = re.compile(r"\bfirst\b", re.IGNORECASE)


def _flat(lists: list[list[str]]) -> list[str]:
    out: list[str] = []
    for ls in lists:
        for t in ls:
            if t not in out:
                out.append(t)
    return out


def _read_clause(c: _Clause, prev: list[str], subject: str | None,
                 scope: list[str]) -> tuple[list[Relation], list[str], str] | None:
    """(relations, tasks mentioned, the words that decided) of one clause, or ``None``."""
    text = c.text
    lists = [list(x) for x in c.refs]
    marks = list(c.marks)
    this = _THIS.search(text)
    if subject is not None and not _SEQ.match(text) and subject not in _flat(lists):
        # A parenthesis is about its own task: make it the clause's subject ("this" says where).
        at = this.start() if this else -1
        k = sum(1 for p in marks if p < at)
        lists.insert(k, [subject])
        marks.insert(k, at)
    pron = _PRONOUN.search(text)
    said = " ".join([pron.group(0) if pron else "", this.group(0) if this else "",
                     *(m.group(0) for m in _ROBOT_WORD.finditer(text))])

    def left_right(kw: re.Match) -> tuple[list[str], list[str]]:
        left = _flat([ls for ls, p in zip(lists, marks, strict=True) if p < kw.start()])
        right = _flat([ls for ls, p in zip(lists, marks, strict=True) if p > kw.start()])
        if pron and not right and pron.start() > kw.start():
            right = list(prev)
        if pron and not left and pron.start() < kw.start():
            left = list(prev)
        return left, right

    def words(*ms: re.Match | None) -> str:
        return " ".join([said, *(m.group(0) for m in ms if m is not None)])

    everything = _flat(lists)
    if m := _SEQ.match(text):
        # "..., followed by Task_1.3.2" / "after which Task_1.1.3 will eventually happen"
        if prev and everything:
            return ([Relation("precedes", (prev[-1],), tuple(everything))], everything[-1:],
                    words(m))
        return None
    if not everything:
        if scope and (m := _EITHER.search(text)) and not _FIRST.search(text):
            return [Relation("either", tuple(scope))], list(scope), words(*_EITHER.finditer(text))
        if scope and (m := _ATTEMPT.search(text)):
            return [Relation("attempt", tuple(scope))], list(scope), words(m)
        if pron and prev and (m := _ATTEMPT.search(text)):
            return [Relation("attempt", tuple(prev))], list(prev), words(m)
        return None
    if (m := _ATTEMPT.search(text)) and not _BEFORE.search(text):
        return [Relation("attempt", tuple(everything))], everything, words(m)
    if (m := _EXCLUSIVE.search(text)) and len(everything) >= 2 and not _ENOUGH.search(text):
        return ([Relation("exclusive", tuple(everything))], everything,
                words(*_EXCLUSIVE.finditer(text), *_EITHER.finditer(text)))
    if (m := _SEQUENTIAL.search(text)) and len(everything) >= 2:   # "one after the other"
        return [Relation("sequence", tuple(everything))], everything[-1:], words(m)
    if (m := _UNTIL.search(text)) is not None:
        left, right = left_right(m)
        if left and right:
            # "1.2 must not start until 1.1 is done" / "1.2 must wait until 1.1 is complete"
            neg = _NEG.search(text[:m.start()]) or _WAIT.search(text[:m.start()])
            if neg:
                return [Relation("precedes", tuple(right), tuple(left))], left, words(m, neg)
            return [Relation("until", tuple(left), tuple(right))], left + right, words(m)
    if (m := _BEFORE.search(text)) is not None:
        left, right = left_right(m)
        if left and right:
            if neg := _NEG.search(text[:m.start()]):     # "1.2 (must) not (happen) before 1.1"
                return [Relation("precedes", tuple(right), tuple(left))], right + left, words(m, neg)
            return [Relation("precedes", tuple(left), tuple(right))], left + right, words(m)
    if (m := _AFTER.search(text)) is not None:
        left, right = left_right(m)
        if left and right:
            return [Relation("precedes", tuple(right), tuple(left))], right + left, words(m)
    if (m := _PARALLEL.search(text) or _ORDERLESS.search(text)) and len(everything) >= 2:
        return [Relation("any_order", tuple(everything))], everything, words(m)
    if (m := _TOGETHER.search(text)) and len(everything) >= 2:
        return [Relation("together", tuple(everything))], everything, words(m)
    if _EITHER.search(text) and len(everything) >= 2:
        first = _FIRST.search(text)
        kind = "any_order" if first else "either"
        return ([Relation(kind, tuple(everything))], everything,
                words(first, _ENOUGH.search(text), *_EITHER.finditer(text)))
    if m := _FIRST_WORD.search(text):
        named_before = bool(c.marks) and c.marks[0] < m.start()
        if subject is not None and named_before:
            # "(1.1 must be finished first)" on Task_1.2: the named task comes before this one
            others = tuple(t for t in everything if t != subject)
            return [Relation("precedes", others, (subject,))], everything, words(m)
        if len(everything) >= 2:
            return [Relation("sequence", tuple(everything))], everything[-1:], words(m)
        return [], everything[-1:], words(m)
    # A bare list of tasks ("1.1, 1.2, 1.3 can be done") is any order; a clause with words the
    # reader does not know gives no relation, so the consumption check names those words.
    if len(everything) >= 2 and ((m := _ANY.search(text)) or not _unknown_cue(text)):
        return [Relation("any_order", tuple(everything))], everything, words(m)
    return [], everything, ""


_THIS = re.compile(r"\bthis(?: task| one| step)?\b", re.IGNORECASE)
_ROBOT_WORD = re.compile(r"\b(?:robot|agent)[ _]?\d+\b", re.IGNORECASE)
_SEQUENTIAL = re.compile(r"\b(?:one after (?:the )?other|one by one|in sequence|sequentially|"
                         r"consecutively|in (?:this|that|the (?:given|listed|same)) order)\b",
                         re.IGNORECASE)
_ENOUGH = re.compile(r"\b(?:is|are|would be)?\s*(?:enough|sufficient|needed|required|suffices)\b",
                     re.IGNORECASE)


def _unknown_cue(text: str) -> bool:

    return any(p.search(text) for k, p in CUES if k in ("negation", "ordering", "choice", "count"))


def _dedupe(rels: list[Relation]) -> list[Relation]:
    out: list[Relation] = []
    for r in rels:
        if r not in out:
            out.append(r)
    return out


# --------------------------------------------------------------------------------------------
# Offline relations of a parent, from the outline alone.
# --------------------------------------------------------------------------------------------

_THEN_WORDS = re.compile(r",?\s*\b(?:and then|then|and finally|finally|followed by|and subsequently|"
                         r"subsequently|before heading to|before moving on to|after that)\b",
                         re.IGNORECASE)
_REMAIN = re.compile(r"(Robot[ _]?\d+)\s+(?:will|should|must|shall)?\s*(?:remain|stay|wait|keep)"
                     r"\w*\b.*?\buntil\s+(Robot[ _]?\d+)\s+(?:arrives|comes|gets there|joins|"
                     r"shows up|turns up|is there|reaches it)", re.IGNORECASE)


def outline_relations(tree: TaskTree, parent: str, lex=None, ledger=None) -> ParentRelations:
    """The offline relations stage: read a parent's relations from the outline's own words.

    Sources, merged: the parent's parenthesis when it names its children ("1.1, 1.2, 1.3 can
    be done in any order") or says "in any order"; each child's parenthesis and instruction
    when they name siblings ("after 1.1.3 is completed", "as soon as 1.1 is done" -- lifted to
    the sibling that contains 1.1.3); ``Condition:`` notes about the children; the children's
    ordering words ("First, ...", "Finally, ...", "(last)", ``ordering``); a parent whose
    instruction lists its steps with "then"/"finally" (one step per child: a sequence);
    negations over places, with the map's lexicon ``lex`` (``negation``: "never", "stay out
    of X until 1.1"); and "X remains in R until Y arrives" (X's arrival waits in X's leaf; a
    "together" child comes after Y's arrival). A parent with none of these: its children in
    any order. The words read go into ``ledger`` (``consume.Ledger``).
    """

    task = tree[parent]
    kids = list(task.children)

    def lift(n: str) -> str:
        got = tree.lift(n, parent)
        if got is None:
            raise RelationError(f"mentions Task_{n}, which is not under Task_{parent}",
                                parent=parent)
        return got

    def marker(num: str) -> Callable[[str], None]:
        return (lambda text: ledger.mark(num, text)) if ledger is not None else (lambda text: None)

    rels: list[Relation] = []
    read_as_constraint: set[str] = set()
    if lex is not None:
        own = [lift(n) for n in task_refs(task.condition) if tree.lift(n, parent)]
        mine = task.condition and (own or not task_refs(task.condition))
        if mine and (r := _constraint(tree, parent, task.condition, own, lex, marker(parent))):
            rels.append(r)
            read_as_constraint.add(parent)
        for k in kids:
            cond = tree[k].condition
            refs = [r for r in dict.fromkeys(lift(n) for n in task_refs(cond)) if r != k]
            # "(Robot_1 must stay out of X until 1.1 is done)"
            if refs and (r := _constraint(tree, k, cond, refs, lex, marker(k))):
                rels.append(r)
                read_as_constraint.add(k)
    cond = task.condition
    if parent not in read_as_constraint and cond:
        if {tree.lift(n, parent) for n in task_refs(cond)} - {None}:
            rels += read_relations(cond, kids, lift=lift, mark=marker(parent))
        elif not task_refs(cond) and (m := _ORDERLESS.search(cond) or _PARALLEL.search(cond)):
            rels.append(Relation("any_order", tuple(kids)))          # "(in no particular order)"
            marker(parent)(m.group(0))
    def about_siblings(k: str, text: str) -> bool:
        """Names a sibling (a parenthesis about the child's own children is the child's)."""
        return bool({tree.lift(n, parent) for n in task_refs(text)} - {k})

    for k in kids:
        cond, inst = tree[k].condition, tree[k].instruction
        if about_siblings(k, cond) and k not in read_as_constraint:
            rels += read_relations(cond, kids, lift=lift, subject=k, mark=marker(k))
        if about_siblings(k, inst):               # "As soon as 1.1 is done, Robot_2 goes ..."
            rels += read_relations(inst, kids, lift=lift, subject=k, mark=marker(k))
    if parent == tree.root and lex is not None:

        for note in tree.notes:                 # "Condition: no robot may enter the pet area."
            for piece in note_pieces(note):
                if not task_refs(piece) and (r := _constraint(tree, parent, piece, [], lex,
                                                              marker(parent))):
                    rels.append(r)
                    if ledger is not None:
                        ledger.note_read(piece)
    for note in tree.notes_about(parent):
        scope = _flat([[lift(n)] for n in task_refs(note)])
        got = read_relations(note, kids, lift=lift, scope=scope)
        if got and ledger is not None:
            ledger.note_read(note)
        rels += got
    steps = [s for s in _THEN_WORDS.split(task.instruction) if s.strip(" ,.")]
    if len(steps) >= 2 and len(steps) == len(kids):
        rels.append(Relation("sequence", tuple(kids)))

    def first_place(k: str) -> int | None:
        if lex is None or tree[k].children:
            return None

        found = place_mentions(tree[k].instruction, lex)
        return found[0][1] if found else None

    rels += sibling_order(kids, lambda k: tree[k].instruction, lambda k: tree[k].condition,
                          first_place, lambda k, w: marker(k)(w))
    if (m := _REMAIN.search(task.condition)) is not None:
        waiter, comer = _robot(m.group(1)), _robot(m.group(2))
        goes = [k for k in kids if _robots_in(tree[k].instruction) == [waiter]]
        comes = [k for k in kids if _robots_in(tree[k].instruction) == [comer]]
        both = [k for k in kids if _TOGETHER.search(tree[k].instruction)]
        if goes and comes:
            rels.append(Relation("until", (goes[0],), (comes[0],)))
            rels += [Relation("precedes", (comes[0],), (b,)) for b in both]
            marker(parent)(m.group(0))
    if not rels:
        rels.append(Relation("any_order", tuple(kids)))
    rels = _dedupe(rels)
    check_relations(parent, kids, rels)
    return ParentRelations(parent, tuple(rels), describe(rels))


def _constraint(tree: TaskTree, number: str, text: str, refs: list[str], lex,
                mark: Callable[[str], None]) -> Relation | None:
    """A negation over places in task ``number``'s parenthesis (``negation.read_constraint``);
    "they"/nobody means the robots of the task's leaves."""

    def robots(t: str) -> list[str]:
        return [agent_of(n, lex, number) for n in robots_named(t)]

    team: list[str] = []
    for leaf in [t for t in tree.preorder() if t.is_leaf and
                 (t.number == number or t.number.startswith(number + "."))]:
        try:
            team += [a for a in leaf_agents(tree, leaf, lex) if a not in team]
        except HLTLError:
            continue
    if not team:
        team = list(lex.agents)
    return read_constraint(text, places=lambda t: place_mentions(t, lex), robots=robots,
                           default_robots=team, atom=lex.atom, refs=refs, mark=mark)


def _robot(text: str) -> str:
    return re.sub(r"\D", "", text)


def _robots_in(text: str) -> list[str]:
    return [_robot(m) for m in re.findall(r"Robot[ _]?\d+", text, re.IGNORECASE)]


def describe(relations: Sequence[Relation]) -> str:
    """A one-sentence reading of the relations (what the paper's Tables I-IV print)."""
    def names(ts: Sequence[str]) -> str:
        ns = [f"Task_{t}" for t in ts]
        return ns[0] if len(ns) == 1 else ", ".join(ns[:-1]) + " and " + ns[-1]

    parts = []
    for r in relations:
        match r.kind:
            case "any_order":
                parts.append(f"eventually {names(r.tasks)} happen, in any order")
            case "sequence":
                parts.append(", then ".join(f"Task_{t}" for t in r.tasks) + " happen in this order")
            case "precedes":
                parts.append(f"{names(r.targets)} happen only after {names(r.tasks)}")
            case "avoid_until":
                parts.append(f"{names(r.tasks)} must not happen until {names(r.targets)} happen")
            case "until":
                parts.append(f"{names(r.tasks)} keeps on until {names(r.targets)} happens")
            case "either":
                parts.append("either " + " or ".join(f"Task_{t}" for t in r.tasks) + " happens")
            case "exclusive":
                parts.append("exactly one of " + " and ".join(f"Task_{t}" for t in r.tasks)
                             + " happens")
            case "keep_out":
                parts.append(f"not ({r.condition}) until {names(r.targets)} happen")
            case "never":
                after = f" after {names(r.tasks)}" if r.tasks else ""
                parts.append(f"never ({r.condition}){after} until the task is done")
            case "together":
                parts.append(f"{names(r.tasks)} happen at the same time")
            case "attempt":
                parts.append(f"{names(r.tasks)} are each at least started")
    s = "; ".join(parts)
    return (s[:1].upper() + s[1:] + ".") if s else ""
