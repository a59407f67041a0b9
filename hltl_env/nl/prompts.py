"""The prompts of the three LLM stages, in the structure of the seed paper's Appendix A.

decompose (Fig. 3): an in-context example, pronouns expanded, constraints in parentheses after the
task they constrain. relations (Fig. 5): reason about safe/co-safe first, then one sentence that
uses task ids, then the relations in the vocabulary of :mod:`hltl_env.nl.relations`. grounding
(the paper did this by hand): each leaf as a formula over the listed atomic propositions.
Every request is deterministic text, so cassettes can key on it.
"""

from __future__ import annotations

from collections.abc import Sequence

from hltl_env.nl.client import ChatRequest
from hltl_env.nl.grounding import Lexicon
from hltl_env.nl.relation_model import KINDS
from hltl_env.nl.tree import Task, TaskTree

SYSTEM = ("You turn a person's multi-sentence instructions for robots into a hierarchical task "
          "specification. Follow the requested format exactly.")

DECOMPOSE = """\
Rewrite the task description below as a hierarchical task network (HTN): a numbered outline in \
which every task is split into the sub-tasks that achieve it. Replace every pronoun (it, they, \
them, this, the robot) by the robot, place or object it stands for.

Rules:
1. Number tasks 1, 1.1, 1.1.1, ...; there is exactly one top task, 1. Indent sub-tasks.
2. A task at the bottom level is a single action or event of the robots: one robot (or a few \
robots together) going to one place, or a short list of places for one robot. Name the robot \
(Robot_1, Robot_2, ...) in the bottom task or in the task above it.
3. A task above the bottom summarises what its sub-tasks achieve; its wording only needs to be \
roughly right.
4. Put every logical or temporal constraint between sibling tasks in parentheses at the end of \
the task it constrains, naming the siblings by number: "(after 1.1 is finished)", "(1.1, 1.2 and \
1.3 can be done in any order)", "(either this or 1.3)". A constraint about several siblings at \
once may also go on a line "Condition: ..." after the outline.
5. Write nothing but the outline (and Condition lines).

Example description: "Two robots help in a warehouse. Robot_1 first picks up parcels at the \
loading bay, then brings them to the sorting room. Robot_2 waits at the charger until Robot_1 \
reaches the sorting room, and then both of them sort the parcels there together. Meanwhile \
someone has to check the fridge: either robot may do it."

Example outline:
1. Handle the parcels and check the fridge (1.1 and 1.2 can be done in any order)
  - 1.1. Move and sort the parcels
    - 1.1.1. Robot_1 goes to the loading bay
    - 1.1.2. Robot_1 goes to the sorting room (after 1.1.1 is finished)
    - 1.1.3. Robot_2 goes to the charger (Robot_2 will remain at the charger until Robot_1 \
arrives at the sorting room)
    - 1.1.4. Robot_1 and Robot_2 sort the parcels in the sorting room together (after 1.1.2 \
and 1.1.3 are finished)
  - 1.2. Check the fridge
    - 1.2.1. Robot_1 goes to the fridge
    - 1.2.2. Robot_2 goes to the fridge
Condition: for 1.2.1 and 1.2.2, either Robot_1 or Robot_2 checking the fridge is enough.

{context}New description: "{instruction}"
"""

RELATIONS = """\
Below is one task of a hierarchical task network and its sub-tasks, with the constraints \
written in parentheses.

{subtree}
First collect the constraints that relate the sub-tasks {ids} to one another (the parentheses \
and Condition lines), then decide for each whether it is a co-safe property (something good \
must eventually happen) or a safe property (something bad must not happen before something \
else). Then describe the sub-tasks and their relations in ONE sentence, the way one explains a \
linear temporal logic formula, calling the sub-tasks by their ids ({ids}) and not looking inside \
them. Example: "Eventually Task_1.1 happens, and after that eventually Task_1.2 happens."

Finally list the relations, each drawn from this vocabulary (tasks are sub-task ids):
- any_order(tasks): each of them happens, in any order
- sequence(tasks): they happen one after the other, in the listed order
- precedes(tasks -> targets): each target starts only after all the listed tasks are done \
(what happens for it earlier does not count)
- avoid_until(tasks -> targets): none of the tasks may happen before all targets have happened \
(a veto: one of the tasks happening first fails the parent)
- until(tasks -> targets): the task keeps going until the target happens
- either(tasks): at least one of them must happen; the others are optional
- exclusive(tasks): exactly one of them happens ("not both")
- together(tasks): they complete at the same moment
- attempt(tasks): each of them must at least be started, even if it need not be finished
- keep_out(condition -> targets): the condition (over atomic propositions such as pet_r1) must \
not hold before every target is done ("Robot_1 stays out of the pet area until Task_1.1 is done")
- never(condition; tasks): the condition must not hold until this task is done; with tasks: \
only after those tasks are done ("after Task_1.1, Robot_1 never returns to grocery")
Every sub-task that is not in an "either" or "exclusive" must happen. Do not order a sub-task of \
an "either". "condition" is "" for every kind but keep_out and never.

Answer with JSON only: {{"reasoning": "...", "LTL_description": "...", "relations": \
[{{"kind": "...", "tasks": ["Task_1.1"], "targets": [], "condition": ""}}]}}
"""

GROUNDING = """\
Write each bottom-level task below as a co-safe linear temporal logic formula (Spot syntax: \
F, U, X, &, |, !, parentheses) over these atomic propositions only:
{atoms}
{meaning}
Idioms:
- "Robot_k goes to R": F R_rk
- "R1, then R2": F(R1_rk & F R2_rk); "R1 and R2 in any order": F R1_rk & F R2_rk; "R1 or R2": \
F R1_rk | F R2_rk
- "go to R avoiding Q" / "not through Q" / "does not visit Q": (!Q_rk U R_rk)
- "visit R twice": F(R_rk & F(!R_rk & F R_rk)) (it leaves in between)
- "both robots go to R": F R_r1 & F R_r2; "any robot goes to R": F R_r1 | F R_r2
- going back to the place the robot starts in (S): F S_rk, like any place (a task starts only \
when the tasks before it are done, so the robot has left S by then)
- "Robot_i and Robot_j do X in R together": F(R_ri & R_rj)
- "Robot_i goes to R and remains there until Robot_j arrives": \
F(R_ri & !R_rj & (R_ri U (R_ri & R_rj))) (Robot_i is there first and stays until both are there)
Never use G, R or W, and never mention task ids.

The task network (for context; the constraints in parentheses apply to the tasks under them):
{tree}
Tasks to write: {ids}

Answer with JSON only: {{"reasoning": "...", "leaves": [{{"task_id": "Task_1.1.1", \
"formula": "F ..."}}]}}
"""

RELATIONS_SCHEMA = {
    "type": "object",
    "properties": {
        "reasoning": {"type": "string"},
        "LTL_description": {"type": "string"},
        "relations": {"type": "array", "items": {
            "type": "object",
            "properties": {"kind": {"type": "string", "enum": list(KINDS)},
                           "tasks": {"type": "array", "items": {"type": "string"}},
                           "targets": {"type": "array", "items": {"type": "string"}},
                           "condition": {"type": "string"}},
            "required": ["kind", "tasks", "targets", "condition"],
            "additionalProperties": False}},
    },
    "required": ["reasoning", "LTL_description", "relations"],
    "additionalProperties": False,
}

GROUNDING_SCHEMA = {
    "type": "object",
    "properties": {
        "reasoning": {"type": "string"},
        "leaves": {"type": "array", "items": {
            "type": "object",
            "properties": {"task_id": {"type": "string"}, "formula": {"type": "string"}},
            "required": ["task_id", "formula"], "additionalProperties": False}},
    },
    "required": ["reasoning", "leaves"],
    "additionalProperties": False,
}

FEEDBACK = ("Your answer has a problem:\n{error}\nCorrect it and answer again, in full and in "
            "the same format.")


def _line(t: Task, depth: int) -> str:
    cond = f" ({t.condition})" if t.condition else ""
    return f"{'  ' * depth}- {t.label}: {t.instruction}{cond}"


def render_tree(tree: TaskTree, root: str | None = None, depth: int | None = None) -> str:
    """The (sub)tree as indented lines with task ids, plus the notes that mention it."""
    root = root or tree.root
    base = root.count(".")
    lines = []
    for t in tree.preorder():
        if t.number != root and not t.number.startswith(root + "."):
            continue
        d = t.number.count(".") - base
        if depth is None or d <= depth:
            lines.append(_line(t, d))
    notes = tree.notes if root == tree.root else tree.notes_about(root)
    lines += [f"Condition: {n}" for n in notes]
    return "\n".join(lines) + "\n"


def decompose_request(instruction: str, lex: Lexicon | None = None) -> ChatRequest:
    context = ""
    if lex is not None and lex.places and not lex.propositions:
        robots = ", ".join(f"Robot_{a.lstrip('r')}" for a in lex.agents) or "none named"
        context = (f"Places of this map: {', '.join(lex.places)}. Robots: {robots}.\n\n")
    text = DECOMPOSE.format(context=context, instruction=" ".join(instruction.split()))
    return ChatRequest("decompose", "Task_1", ({"role": "system", "content": SYSTEM},
                                               {"role": "user", "content": text}))


def relations_request(tree: TaskTree, parent: str) -> ChatRequest:
    t = tree[parent]
    ids = ", ".join(tree[c].label for c in t.children)
    text = RELATIONS.format(subtree=render_tree(tree, parent, depth=1), ids=ids)
    return ChatRequest("relations", t.label, ({"role": "system", "content": SYSTEM},
                                              {"role": "user", "content": text}),
                       RELATIONS_SCHEMA, "relations")


def grounding_request(tree: TaskTree, leaves: Sequence[str], lex: Lexicon) -> ChatRequest:
    atoms = ", ".join(lex.atoms)
    if lex.propositions:
        meaning = "\n".join(f"- {p}: {d}" for p, d in lex.propositions.items() if d) + "\n"
    else:
        places = "; ".join(f"{r} ({', '.join(w[1:])})" if len(w) > 1 else r
                           for r, w in lex.places.items())
        starts = ", ".join(f"Robot_{a.lstrip('r')} = {a}, starts in {s}" if s else
                           f"Robot_{a.lstrip('r')} = {a}" for a, s in lex.agents.items())
        meaning = (f"R_rk is true while robot rk is in region R. Regions (other words for them): "
                   f"{places}. Robots: {starts}.\n")
    ids = ", ".join(tree[n].label for n in leaves)
    text = GROUNDING.format(atoms=atoms, meaning=meaning, tree=render_tree(tree), ids=ids)
    target = tree[tree.parent_of(leaves[0]) or leaves[0]].label
    return ChatRequest("grounding", target, ({"role": "system", "content": SYSTEM},
                                             {"role": "user", "content": text}),
                       GROUNDING_SCHEMA, "grounding")


def with_feedback(request: ChatRequest, answer: str, error: str) -> ChatRequest:
    """The same request continued: the model's answer, then what was wrong with it."""
    msgs = request.messages + ({"role": "assistant", "content": answer},
                               {"role": "user", "content": FEEDBACK.format(error=error)})
    return ChatRequest(request.stage, request.target, msgs, request.schema, request.schema_name)
