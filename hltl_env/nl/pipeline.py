"""Instructions -> hierarchical LTL spec, stage by stage, verified in a closed loop.

Stages (each returns a typed, validated value; each can run on an LLM or offline):

1. **decompose** -- instruction -> outline text (LLM; offline: the outline is given, or the
   rule-based ``splitter`` writes it from the free text);
2. **structure** -- outline -> :class:`~hltl_env.nl.tree.TaskTree` (deterministic parser);
3. **relations** -- per parent: :class:`~hltl_env.nl.relations.ParentRelations` (LLM, or the
   rule-based reader of the outline's parentheses), compiled to the parent's formula;
4. **grounding** -- per leaf: :class:`~hltl_env.nl.grounding.LeafGrounding` (LLM, or the lexical
   matcher over the map's regions and synonyms);
5. **assemble** -- the spec data; then the **syntax verifier** (``load_spec``: parse, hierarchy,
   known propositions, co-safe) and the **semantic verifier** (an injected
   ``verify_plan(spec)`` that raises when the planner finds no plan).

Offline, every word group of the outline that carries meaning must be consumed by a relation or
a grounding (``consume.Ledger``), or the translation fails naming it: no silent drops.

A stage's bad answer goes back to that stage's LLM conversation with the error, up to
``max_attempts`` times; a verifier's error goes back to the stage that produced the failing node
(a leaf: grounding; a parent: relations), up to ``max_rounds`` rounds. Then
:class:`~hltl_env.errors.TranslationError` lists what went wrong. Nothing is written here:
:func:`write_spec` writes atomically once a translation succeeded.
"""

from __future__ import annotations

import functools
import re
import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import hltl_env.nl.prompts as prompts
from hltl_env.errors import HLTLError, SpecError, TranslationError
from hltl_env.nl.client import LLM, ChatRequest, extract_json
from hltl_env.nl.consume import Ledger
from hltl_env.nl.grounding import (
    GroundingError,
    LeafGrounding,
    Lexicon,
    check_leaf_formula,
    ground_leaf,
    leaf_agents,
    robots_named,
)
from hltl_env.nl.reader import ReadError, Reading, read_text
from hltl_env.nl.reader.discourse import read_discourse
from hltl_env.nl.reader.formulas import reading_formula
from hltl_env.nl.reader.read import SENTENCE_END, read_parts
from hltl_env.nl.reader.words import Vocabulary, names_robots
from hltl_env.nl.references import resolve_place_references
from hltl_env.nl.relation_model import (
    KINDS,
    ParentRelations,
    Relation,
    RelationError,
    check_relations,
)
from hltl_env.nl.relations import compile_relations, describe, outline_relations, read_relations
from hltl_env.nl.splitter import split_text
from hltl_env.nl.tree import (
    MAX_TASK_CHARS,
    TASK_LINE,
    OutlineError,
    Task,
    TaskTree,
    format_outline,
    node_id,
    number_of,
    parse_outline,
    task_refs,
)
from hltl_env.spec import load_spec, save_spec
from hltl_env.spec.monitor import CompiledSpec

T = TypeVar("T")
STAGES = ("decompose", "structure", "relations", "grounding", "assemble", "verify")


@dataclass(frozen=True)
class StageEvent:
    """One step of the run, for progress display and the final report."""

    stage: str
    target: str
    attempt: int
    ok: bool
    message: str = ""


@dataclass
class Translation:
    """Everything the pipeline produced: the spec data and each stage's output."""

    spec_data: dict[str, Any]
    outline: str
    tree: TaskTree
    relations: dict[str, ParentRelations]
    leaves: dict[str, LeafGrounding]
    formulas: dict[str, str]                   # node id -> formula
    spec: Any = None                           # the validated hltl_env.spec.Spec
    log: list[StageEvent] = field(default_factory=list)


def lexicon_for(world: Any = None, agents: Mapping[str, str | None] | None = None,
                propositions: Mapping[str, Any] | None = None) -> Lexicon:
    """The grounding vocabulary: a map's regions (and synonyms) and agents, or declared
    propositions (``{name: description or {description: ...}}``) for a mapless spec."""
    if propositions:
        props = {p: (d.get("description", "") if isinstance(d, Mapping) else str(d or ""))
                 for p, d in propositions.items()}
        return Lexicon({}, dict(agents or {}), props)
    if world is None:
        raise TranslationError("grounding needs a map (--map) or declared propositions")
    return Lexicon.from_world(world, dict(agents or {}))


def atom_namer(lex: Lexicon) -> Callable[[str, str], str]:
    """(place, robot) -> atom: ``place_robot`` on a map, the declared proposition itself
    without one."""
    return (lambda p, r: p) if lex.propositions else "{}_{}".format


def vocabulary(lex: Lexicon) -> Vocabulary:
    """The reader's vocabulary for a grounding lexicon (map places, or declared propositions
    read as places of their own); one per map and team, built once."""
    if lex.propositions:
        places = tuple((p, (p.replace("_", " "),)) for p in lex.propositions)
    else:
        places = tuple((r, tuple(w)) for r, w in lex.places.items())
    return _vocabulary(places, tuple(lex.agents))


@functools.lru_cache(maxsize=64)
def _vocabulary(places: tuple[tuple[str, tuple[str, ...]], ...], robots: tuple[str, ...]
                ) -> Vocabulary:
    return Vocabulary(dict(places), robots)


def _discourse(text: str, lex: Lexicon) -> tuple[TaskTree, dict, dict] | None:
    """Free text naming robots, read by the grammar into a tree (``reader.discourse``), or
    ``None`` when the reader refuses it (the splitter and outline reader then try)."""
    try:
        d = read_discourse(text, vocabulary(lex), tuple(lex.agents), atom_namer(lex))
    except ReadError:
        return None
    tasks: dict[str, Task] = {}
    relations: dict[str, ParentRelations] = {}
    leaves: dict[str, LeafGrounding] = {}
    for g in d.groups:
        for leaf in g.leaves:
            tasks[leaf.number] = Task(leaf.number, leaf.text)
            leaves[leaf.number] = LeafGrounding(leaf.number, leaf.formula)
    never = [Relation("never", (), (), " | ".join(d.nevers))] if d.nevers else []
    if d.flat:
        g = d.groups[0]
        rels = tuple(g.relations + never)
        tasks["1"] = Task("1", "Carry out the instruction", children=tuple(x.number for x in
                                                                              g.leaves))
        relations["1"] = ParentRelations("1", rels, describe(rels))
    else:
        for g in d.groups:
            tasks[g.number] = Task(g.number, f"Group {g.number}",
                                   children=tuple(x.number for x in g.leaves))
            relations[g.number] = ParentRelations(g.number, tuple(g.relations),
                                                  describe(g.relations))
        rels = tuple(d.root_relations + never)
        tasks["1"] = Task("1", "Carry out the instruction",
                          children=tuple(g.number for g in d.groups))
        relations["1"] = ParentRelations("1", rels, describe(rels))
    return TaskTree(tasks, "1"), relations, leaves


MAX_SENTENCES = 200     # sentences of free text read offline (each becomes a task or more)


def check_text_size(text: str) -> None:
    """Refuse, before any reading, free text too long for the offline readers, whose work grows
    faster than the text (the size limit of an input file does not bound it)."""
    n = len(SENTENCE_END.findall(text)) + 1
    if n > MAX_SENTENCES:
        raise TranslationError(f"the text has about {n} sentences (at most {MAX_SENTENCES} "
                               "offline); split it into several instructions")
    longest = max((len(x) for x in SENTENCE_END.split(text) if x), default=0)
    if longest > MAX_TASK_CHARS:
        raise TranslationError(f"a sentence has {longest} characters (at most "
                               f"{MAX_TASK_CHARS}); split it")


def infer_agents(text: str, world: Any = None) -> dict[str, str | None]:
    """The robots a text names (``Robot_2``, ``r2``, "the second robot"), in number order,
    each starting at the map's dock if it has one; a text naming none is about one robot,
    ``r1`` ("the robot")."""
    start = "dock" if world is not None and "dock" in getattr(world, "region_names", ()) \
        else None
    numbers = sorted({int(n) for n in robots_named(text)}) or [1]
    return {f"r{n}": start for n in numbers}


def is_single_robot_command(text: str) -> bool:
    """Free text about one unnamed robot ("go through the blue room to the green room"): not an
    outline, no robot named. The reader takes it whole."""
    if sum(1 for line in text.splitlines() if TASK_LINE.match(line.strip())) >= 2:
        return False
    return not names_robots(text)


class _Run:
    """One translation: the LLM conversations so far, the log, and the settings."""

    def __init__(self, llm: LLM | None, max_attempts: int, on_event: Callable[[StageEvent], None]
                 | None):
        self.llm = llm
        self.max_attempts = max_attempts
        self.on_event = on_event
        self.log: list[StageEvent] = []
        self.last: dict[tuple[str, str], tuple[ChatRequest, str]] = {}
        self._lock = threading.Lock()

    def event(self, stage: str, target: str, attempt: int, ok: bool, message: str = "") -> None:
        ev = StageEvent(stage, target, attempt, ok, message)
        with self._lock:
            self.log.append(ev)
            if self.on_event is not None:
                self.on_event(ev)

    def once(self, stage: str, target: str, work: Callable[[], T]) -> T:
        """A rule-based stage: one attempt, logged as it ended (a failure is re-raised)."""
        try:
            out = work()
        except TranslationError as e:
            self.event(stage, target, 1, False, str(e))
            raise
        self.event(stage, target, 1, True)
        return out

    def ask(self, request: ChatRequest, read: Callable[[str], T], feedback: str | None = None) -> T:
        """Ask, validate with ``read``, feed errors back; at most ``max_attempts`` answers."""
        assert self.llm is not None
        key = (request.stage, request.target)
        if feedback is not None and key in self.last:
            prev_req, prev_answer = self.last[key]
            request = prompts.with_feedback(prev_req, prev_answer, feedback)
        problem = ""
        for attempt in range(1, self.max_attempts + 1):
            answer = self.llm.complete(request)
            self.last[key] = (request, answer)
            try:
                result = read(answer)
            except (HLTLError, ValueError, KeyError, TypeError) as e:
                problem = str(e) or type(e).__name__
                self.event(request.stage, request.target, attempt, False, problem)
                request = prompts.with_feedback(request, answer, problem)
                continue
            self.event(request.stage, request.target, attempt, True)
            return result
        raise TranslationError(f"{request.stage} of {request.target}: no valid answer in "
                               f"{self.max_attempts} attempts; last problem: {problem}")


# ---------------------------------------------------------------------------------------------
# stages


def structure(outline: str) -> TaskTree:
    """Stage 2: the outline parsed into a task tree (raises OutlineError)."""
    tree = parse_outline(outline)
    for t in tree.tasks.values():
        if not t.instruction.strip():
            raise OutlineError(f"task {t.number} has no text")
    return tree


def _read_relations(tree: TaskTree, parent: str, answer: str) -> ParentRelations:
    data = _json_object(answer)
    children = tree[parent].children
    desc = str(data.get("LTL_description") or data.get("ltl_description") or "").strip()
    raw = data.get("relations")
    if raw is None and not desc:
        raise RelationError("the answer has neither 'relations' nor 'LTL_description'",
                            parent=parent)
    if not isinstance(raw, list | type(None)):
        raise RelationError("'relations' must be a list", parent=parent)
    rels: list[Relation] = []
    for i, r in enumerate(raw or []):
        if not isinstance(r, Mapping) or "kind" not in r or "tasks" not in r:
            raise RelationError(f"relation {i + 1} needs the fields 'kind' and 'tasks' (and "
                                "'targets' for precedes/avoid_until/until)", parent=parent)
        try:
            tasks = tuple(number_of(str(x)) for x in r.get("tasks") or ())
            targets = tuple(number_of(str(x)) for x in r.get("targets") or ())
        except ValueError as e:
            raise RelationError(f"relation {i + 1}: {e}", parent=parent) from None
        rels.append(Relation(str(r["kind"]), tasks, targets, str(r.get("condition") or "")))
    if not rels and desc:
        # No structured list: read the one-sentence description with the rule-based reader.
        read = Ledger()
        rels = read_relations(desc, children, lift=lambda n: tree.lift(n, parent) or n,
                              mark=lambda words: read.mark(parent, words))
        unread = [w for _, w in read.unread(parent, desc)]
        if not rels or unread:               # never guess from words nobody read
            raise RelationError(
                f"could not read {'the words ' + ', '.join(map(repr, unread)) + ' of ' if unread else ''}"
                f"the description {desc!r}; give 'relations' as a list of {{kind, tasks, "
                f"targets}} (kinds: {', '.join(KINDS)})", parent=parent)
    if not rels:
        rels = [Relation("any_order", tuple(children))]
    check_relations(parent, children, rels)
    return ParentRelations(parent, tuple(rels), desc or describe(rels))


def _json_object(answer: str) -> dict:
    try:
        data = extract_json(answer)
    except ValueError as e:
        raise TranslationError(f"the answer is not JSON: {e}") from None
    if not isinstance(data, dict):
        raise TranslationError("the answer must be a JSON object")
    return data


def _read_grounding(tree: TaskTree, leaves: Sequence[str], lex: Lexicon, answer: str
                    ) -> dict[str, LeafGrounding]:
    data = _json_object(answer)
    items = data.get("leaves")
    if not isinstance(items, list):
        raise GroundingError("the answer needs a list 'leaves' of {task_id, formula}")
    want = set(leaves)
    out: dict[str, LeafGrounding] = {}
    composite = [t.node for t in tree.tasks.values()]
    for i, item in enumerate(items):
        if not isinstance(item, Mapping) or "task_id" not in item or "formula" not in item:
            raise GroundingError(f"leaf {i + 1} needs the fields 'task_id' and 'formula'")
        try:
            num = number_of(str(item["task_id"]))
        except ValueError as e:
            raise GroundingError(str(e)) from None
        if num not in want:
            raise GroundingError(f"Task_{num} is not one of the tasks to write "
                                 f"({', '.join('Task_' + n for n in leaves)})")
        if num in out:
            raise GroundingError(f"Task_{num} appears twice")
        formula = check_leaf_formula(num, str(item["formula"]), lex, composite)
        out[num] = LeafGrounding(num, formula)
    missing = [n for n in leaves if n not in out]
    if missing:
        raise GroundingError("missing formulas for " + ", ".join("Task_" + n for n in missing))
    return out


def decompose(run: _Run, instruction: str, lex: Lexicon | None) -> tuple[str, TaskTree]:
    """Stage 1 (+2): ask for the outline; a malformed outline goes back as feedback."""
    holder: dict[str, str] = {}

    def read(answer: str) -> TaskTree:
        holder["outline"] = answer
        return structure(answer)

    tree = run.ask(prompts.decompose_request(instruction, lex), read)
    return holder["outline"], tree


def relate(run: _Run, tree: TaskTree, parent: str, use_llm: bool,
           feedback: str | None = None, lex: Lexicon | None = None,
           ledger: Ledger | None = None) -> ParentRelations:
    """Stage 3 for one parent."""
    if not use_llm:
        return run.once("relations", f"Task_{parent}",
                        lambda: outline_relations(tree, parent, lex, ledger))
    return run.ask(prompts.relations_request(tree, parent),
                   lambda a: _read_relations(tree, parent, a), feedback)


def ground(run: _Run, tree: TaskTree, leaves: Sequence[str], lex: Lexicon, use_llm: bool,
           feedback: str | None = None, ledger: Ledger | None = None
           ) -> dict[str, LeafGrounding]:
    """Stage 4 for the leaves of one parent."""
    if not use_llm:
        return {n: run.once("grounding", f"Task_{n}",
                            lambda n=n: _read_leaf(tree, n, lex, ledger)) for n in leaves}
    req = prompts.grounding_request(tree, leaves, lex)
    return run.ask(req, lambda a: _read_grounding(tree, leaves, lex, a), feedback)


_WAITS = re.compile(r"\b(?:until|till|wait\w*|remain\w*|stay\w*|from)\b", re.IGNORECASE)


def _read_leaf(tree: TaskTree, number: str, lex: Lexicon, ledger: Ledger | None
               ) -> LeafGrounding:
    """An outline leaf read by the grammar when it reads it whole, else by the lexical
    matcher. Leaves whose meaning depends on a parenthesis (their own or an ancestor's: "Robot_1
    will remain ... until Robot_3 arrives") or that say where a robot comes from stay with the
    lexical matcher, which reads those idioms."""
    task = tree[number]
    own = task.condition if not task_refs(task.condition) else ""   # not about siblings
    context = [task.instruction, task.condition, *(a.condition for a in tree.ancestors(number))]
    if not lex.propositions and not own and not any(_WAITS.search(c) for c in context):
        try:
            robots = tuple(leaf_agents(tree, task, lex))
            parts = read_parts(task.instruction, vocabulary(lex), robots[:1] or ("r1",),
                               tuple(lex.agents), robots if len(robots) > 1 else ())
            steps = [s for _, p in parts for s in p.steps]
            avoid = tuple((place, p.robots) for _, p in parts for a in p.avoid
                          for place in a.places)
            if steps and all(link in ("first", "then") for link, _ in parts):
                formula = str(reading_formula(Reading(tuple(steps), avoid), "{}_{}".format))
                if ledger is not None:
                    ledger.mark(number, task.instruction)
                return LeafGrounding(number, formula, robots)
        except (ReadError, GroundingError):
            pass
    return ground_leaf(tree, number, lex, ledger)


def assemble(tree: TaskTree, relations: Mapping[str, ParentRelations],
             leaves: Mapping[str, LeafGrounding]) -> dict[str, str]:
    """Stage 5: node id -> formula, parents compiled from their relations."""
    formulas: dict[str, str] = {}
    for t in tree.preorder():
        if t.is_leaf:
            formulas[t.node] = leaves[t.number].formula
        else:
            formulas[t.node] = compile_relations(
                t.number, t.children, relations[t.number].relations,
                first_step=lambda n: leaves[tree.first_leaf(n).number].formula)
    return formulas


def _leaf_groups(tree: TaskTree) -> dict[str, list[str]]:
    groups: dict[str, list[str]] = {}
    for leaf in tree.leaves:
        groups.setdefault(tree.parent_of(leaf.number) or leaf.number, []).append(leaf.number)
    return groups


def translate(instruction: str = "", *, outline: str | None = None, world: Any = None,
              agents: Mapping[str, str | None] | None = None,
              propositions: Mapping[str, Any] | None = None, llm: LLM | None = None,
              relations_by: str | None = None, grounding_by: str | None = None,
              name: str = "translated", verify_plan: Callable[[Any], Any] | None = None,
              max_attempts: int = 3, max_rounds: int = 3, workers: int = 8,
              on_event: Callable[[StageEvent], None] | None = None) -> Translation:
    """Run the pipeline; return the :class:`Translation` or raise ``TranslationError``.

    ``outline`` skips decompose; without it and without ``llm`` the rule-based splitter writes
    the outline from the instruction (``Translation.outline`` shows it). ``relations_by``
    / ``grounding_by`` are ``"llm"`` or ``"rules"`` (default: ``"llm"`` when an ``llm`` is given).
    ``world`` is a ``WorldMap`` (its ``name`` goes into the spec's ``map``); mapless specs pass
    ``propositions`` instead. ``verify_plan(spec)`` is the semantic verifier (e.g. a planner
    call); it raises an ``HLTLError`` (``PlanError(node=...)`` names the node) when there is no
    plan.
    """
    run = _Run(llm, max_attempts, on_event)
    use_rel = (relations_by or ("llm" if llm else "rules")) == "llm"
    use_gnd = (grounding_by or ("llm" if llm else "rules")) == "llm"
    if (use_rel or use_gnd) and llm is None:
        raise TranslationError("no LLM given: use the rule-based stages (the default offline), "
                               "or give --model/--base-url, or --replay a cassette")
    lex = lexicon_for(world, agents, propositions)

    if outline is None and llm is None:
        check_text_size(instruction)
    single = outline is None and llm is None and is_single_robot_command(instruction)
    disc = None
    if single:
        # One robot, no outline: the grammar reads the whole text into one node (a refusal
        # names the word or the two readings; nothing falls back to guessing).
        if not lex.agents:
            lex = lexicon_for(world, {"r1": None}, propositions)
            agents = dict(lex.agents)
        outline = "1. " + " ".join(instruction.split()).replace("(", "[").replace(")", "]")
        formula = run.once("grounding", "reader", lambda: str(read_text(
            instruction, vocabulary(lex), tuple(lex.agents)[:1], atom_namer(lex))))
    elif outline is None and llm is None:
        disc = _discourse(instruction, lex)
        if disc is not None:
            tree, disc_relations, disc_leaves = disc
            outline = format_outline(tree)
            run.event("decompose", "reader", 1, True)
        else:
            outline = run.once("decompose", "splitter", lambda: split_text(instruction))
    if disc is not None:
        pass
    elif outline is None:
        if not instruction.strip():
            raise TranslationError("nothing to translate: the instruction is empty")
        outline, tree = decompose(run, instruction, lex)
    else:
        tree = run.once("structure", "outline", lambda: structure(outline))

    ledger = Ledger() if not (use_rel or use_gnd or single or disc) else None
    if ledger is not None:
        tree = resolve_place_references(tree, lex)
    groups = _leaf_groups(tree)
    relations: dict[str, ParentRelations] = {}
    leaves: dict[str, LeafGrounding] = {}
    if single:
        leaves[tree.root] = LeafGrounding(tree.root, formula, tuple(lex.agents)[:1])
    if disc is not None:
        relations.update(disc_relations)
        leaves.update(disc_leaves)
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        rel_f = {p.number: pool.submit(relate, run, tree, p.number, use_rel, None, lex, ledger)
                 for p in tree.parents if p.number not in relations}
        gnd_f = {g: pool.submit(ground, run, tree, ls, lex, use_gnd, None, ledger)
                 for g, ls in groups.items() if not (single or disc)}
        for p, f in rel_f.items():
            relations[p] = f.result()
        for f in gnd_f.values():
            leaves.update(f.result())
    if ledger is not None:
        try:
            ledger.check(tree, _understood(tree, relations, leaves), _place_names(lex))
        except TranslationError as e:
            run.event("relations", "consumption", 1, False, str(e))
            raise

    problems: list[str] = []
    for rnd in range(1, max_rounds + 1):
        formulas = assemble(tree, relations, leaves)
        data = spec_data(name, instruction, tree, formulas, world, agents, propositions)
        try:
            spec = load_spec(data, world=world)
            _check_activation(spec, world)
            if verify_plan is not None:
                verify_plan(spec)
        except HLTLError as e:
            kind = "syntax" if isinstance(e, SpecError) else "semantic"
            node = getattr(e, "node", None)
            msg = str(e)
            problems.append(f"round {rnd} ({kind}): {msg}")
            run.event("verify", node or "spec", rnd, False, msg)
            number = _number_or_none(node)
            if number is None or number not in tree.tasks:
                number = tree.root
            task = tree[number]
            llm_stage = use_gnd if task.is_leaf else use_rel
            if rnd == max_rounds or not llm_stage:
                break
            feedback = (f"The assembled specification was rejected by the {kind} verifier "
                        f"at node {task.node} ({task.label}): {msg}")
            if task.is_leaf:
                g = tree.parent_of(number) or number
                leaves.update(ground(run, tree, groups[g], lex, True, feedback))
            else:
                relations[number] = relate(run, tree, number, True, feedback)
            continue
        run.event("verify", "spec", rnd, True)
        return Translation(data, outline, tree, relations, leaves, formulas, spec, run.log)
    raise TranslationError("the translation did not verify:\n  " + "\n  ".join(problems)
                           + ("\n(the offline stages cannot repair this; edit the outline)"
                              if not (use_rel or use_gnd) else ""))


def _check_activation(spec: Any, world: Any) -> None:
    """The activation validator of the monitor (a parent needing two children done at the same
    letter is an error), so a spec the env would reject is never written."""
    if not spec.roles:
        CompiledSpec(spec, None)


def _understood(tree: TaskTree, relations: Mapping[str, ParentRelations],
                leaves: Mapping[str, LeafGrounding]) -> dict[str, str]:
    """Per task, what the offline stages made of it (for the consumption error)."""
    out = {}
    for t in tree.preorder():
        parent = tree.parent_of(t.number)
        rel = relations[parent].description if parent in relations else ""
        own = leaves[t.number].formula if t.number in leaves else relations[t.number].description
        out[t.number] = f"{t.node} = {own}" + (f"; Task_{parent}: {rel}" if rel else "")
    return out


def _place_names(lex: Lexicon) -> list[str]:
    if lex.propositions:
        return sorted(lex.propositions)
    return sorted({w for names in lex.places.values() for w in names})


def _number_or_none(node: str | None) -> str | None:
    if not node:
        return None
    try:
        return number_of(node)
    except ValueError:
        return None


def spec_data(name: str, instruction: str, tree: TaskTree, formulas: Mapping[str, str],
              world: Any = None, agents: Mapping[str, str | None] | None = None,
              propositions: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The spec in the file format of ``specs/*.yaml``."""
    d: dict[str, Any] = {"name": name}
    if instruction:
        d["instruction"] = " ".join(instruction.split())
    if world is not None and not propositions:
        d["map"] = world.name
    if agents:
        d["agents"] = {a: ({"start": s} if s else {}) for a, s in agents.items()}
    if propositions:
        d["propositions"] = {p: (dict(v) if isinstance(v, Mapping) else {"description": str(v)})
                             for p, v in propositions.items()}
    d["root"] = node_id(tree.root)
    d["nodes"] = {t.node: formulas[t.node] for t in tree.preorder()}
    return d


def write_spec(translation: Translation, path: str | Path) -> Path:
    """Write the verified spec atomically (called only after :func:`translate` succeeded)."""
    return save_spec(translation.spec, path)
