"""The task tree: the paper's HTN-like outline, parsed deterministically.

The decompose stage (an LLM, or a person) writes a numbered outline in the seed paper's format::

    1. Complete market tasks (1.1, 1.2, 1.3 can be done in any order)
      - 1.1. Robot_1 and Robot_3 retrieve furniture (Robot_1 will remain ... until Robot_3 arrives)
        - 1.1.1. Robot_1 goes to the furniture area
      - 1.2. Robot_3 proceeds to the packing area and then to the dock area (after 1.1.3 is completed)
    Condition: For 1.2 and 1.3, ... either Robot_2 or Robot_3 ...

Numbers give the hierarchy (indentation and bullets are ignored, so hand-written outlines are easy);
a parenthesis at the end of a line is that task's constraint (the paper's "sibling_nodes_condition");
``Condition:``/``Note:`` lines are constraints on the siblings they mention. The paper's JSON form
(Figs. 4, 7, 10, 12, 14) is an import/export format of the same tree.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field, replace

from hltl_env.errors import TranslationError

TASK_LINE = re.compile(
    r"^\s*(?:[-*+\u2022]\s*)*(?:\*\*)?(?:task[ _]?)?(\d+(?:\.\d+)*)\.?\)?(?:\*\*)?[:.)]?\s+(\S.*)$",
    re.IGNORECASE,
)
_NOTE_LINE = re.compile(r"^\s*(?:[-*+\u2022]\s*)?(?:\*\*)?(condition|constraint|note)s?(?:\*\*)?\s*:\s*(.+)$",
                        re.IGNORECASE)
_TASK_REF = re.compile(r"(?:task[ _]?)?(\d+(?:\.\d+)+|\b\d+\b)", re.IGNORECASE)


MAX_TASKS = 500          # tasks in one outline
MAX_TASK_CHARS = 2000    # characters of one task line: the readers' work grows faster than it


class OutlineError(TranslationError):
    """An outline that does not describe one well-formed task tree (line numbers are 1-based)."""

    def __init__(self, message: str, *, line: int | None = None):
        super().__init__(f"outline line {line}: {message}" if line else f"outline: {message}")
        self.line = line
        self.reason = message


@dataclass(frozen=True)
class Task:
    """One task of the tree. ``number`` is the outline's "1.1.2"; ``node`` the spec id ``t1_1_2``."""

    number: str
    instruction: str
    condition: str = ""          # the parenthesis after the task: relation to its siblings
    description: str = ""        # the part of the human instruction this task stands for
    children: tuple[str, ...] = ()

    @property
    def node(self) -> str:
        return node_id(self.number)

    @property
    def label(self) -> str:
        """The paper's name, ``Task_1.1.2``."""
        return f"Task_{self.number}"

    @property
    def is_leaf(self) -> bool:
        return not self.children


@dataclass(frozen=True)
class TaskTree:
    """The structure stage's output: tasks by outline number, the root, and free-standing notes."""

    tasks: dict[str, Task]
    root: str = "1"
    notes: tuple[str, ...] = field(default=())  # "Condition: ..." lines, verbatim

    def __getitem__(self, number: str) -> Task:
        return self.tasks[number]

    def preorder(self) -> list[Task]:
        out: list[Task] = []
        stack = [self.root]
        while stack:
            t = self.tasks[stack.pop()]
            out.append(t)
            stack.extend(reversed(t.children))
        return out

    @property
    def parents(self) -> list[Task]:
        return [t for t in self.preorder() if t.children]

    @property
    def leaves(self) -> list[Task]:
        return [t for t in self.preorder() if not t.children]

    def parent_of(self, number: str) -> str | None:
        return number.rsplit(".", 1)[0] if "." in number else None

    def ancestors(self, number: str) -> list[Task]:
        """From the parent up to the root."""
        out = []
        p = self.parent_of(number)
        while p is not None:
            out.append(self.tasks[p])
            p = self.parent_of(p)
        return out

    def lift(self, number: str, parent: str) -> str | None:
        """The child of ``parent`` that is ``number`` or contains it (the paper's outlines say
        "after 1.1.3" of a sibling of 1.1); ``None`` if ``number`` is not under ``parent``."""
        if not number.startswith(parent + "."):
            return None
        child = parent + "." + number[len(parent) + 1:].split(".")[0]
        return child if child in self.tasks else None

    def notes_about(self, parent: str) -> list[str]:
        """Pieces of notes (:func:`note_pieces`) whose task references all lift to children of
        ``parent``, at least two different ones: a piece is about the deepest task it can be."""
        out = []
        for note in self.notes:
            for piece in note_pieces(note):
                refs = {self.lift(n, parent) for n in task_refs(piece)}
                if refs and None not in refs and len(refs) >= 2:
                    out.append(piece)
        return out

    def first_leaf(self, number: str) -> Task:
        t = self.tasks[number]
        while t.children:
            t = self.tasks[t.children[0]]
        return t

    def shape(self) -> dict[str, tuple[str, ...]]:
        """Node id -> child node ids: what two trees must share to be the same tree."""
        return {t.node: tuple(node_id(c) for c in t.children) for t in self.preorder()}


def node_id(number: str) -> str:
    """Outline number -> spec node id: ``"1.1.2"`` -> ``"t1_1_2"``."""
    return "t" + number.replace(".", "_")


def number_of(node_or_label: str) -> str:
    """Spec node id or paper label -> outline number: ``t1_1_2`` / ``Task_1.1.2`` -> ``1.1.2``."""
    s = node_or_label.strip()
    m = re.fullmatch(r"(?:task[ _]?|t)?(\d+(?:[._]\d+)*)", s, re.IGNORECASE)
    if not m:
        raise ValueError(f"not a task id: {node_or_label!r}")
    return m.group(1).replace("_", ".")


def task_refs(text: str) -> list[str]:
    """Task numbers mentioned in a text (``1.1``, ``Task_1.2.3``); a bare ``1`` only as ``Task_1``."""
    out = []
    for m in _TASK_REF.finditer(text):
        num = m.group(1)
        if "." not in num and not m.group(0).lower().startswith("task"):
            continue
        out.append(num)
    # "1.2.1 to 1.2.3" ranges add nothing new once lifted, so no range expansion is needed.
    return out


def note_pieces(note: str) -> list[str]:
    """A note split where it turns to other tasks ("1.1.2 after 1.1.1, and 1.2.2 after 1.2.1"):
    at ``;``, between sentences, and at ", and" before a task number. A piece that names no task
    stays with the piece before it, whose tasks it is about ("Both must attempt the task.")."""
    out: list[str] = []
    for part in re.split(r"\s*;\s*|(?<=[.!?])\s+|,\s+and\s+(?=(?:task[ _]?)?\d+\.\d)", note):
        if out and not task_refs(part):
            out[-1] += " " + part
        elif part.strip():
            out.append(part)
    return out


def _split_condition(text: str) -> tuple[str, str]:
    """``"Do X (after 1.1 is finished)"`` -> ``("Do X", "after 1.1 is finished")``."""
    text = text.strip().rstrip(".").strip()
    if not text.endswith(")"):
        return text, ""
    depth = 0
    for i in range(len(text) - 1, -1, -1):
        if text[i] == ")":
            depth += 1
        elif text[i] == "(":
            depth -= 1
            if depth == 0:
                head, cond = text[:i].strip(), text[i + 1:-1].strip()
                return (head, cond) if head else (text, "")
    return text, ""


def parse_outline(text: str) -> TaskTree:
    """Parse the numbered outline into a :class:`TaskTree`; raise :class:`OutlineError` on a
    duplicate number, a task whose parent is missing, or not exactly one root."""
    rows: list[tuple[int, str, str, str]] = []
    notes: list[str] = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.replace("\\_", "_").strip()
        if len(line) > MAX_TASK_CHARS:
            raise OutlineError(f"the line has {len(line)} characters (at most {MAX_TASK_CHARS}); "
                               "split the task", line=lineno)
        if not line or line.startswith("```"):
            continue
        if m := _NOTE_LINE.match(line):
            notes.append(m.group(2).strip())
            continue
        m = TASK_LINE.match(line)
        if not m:
            continue                      # commentary around the outline ("This HTN provides ...")
        head, cond = _split_condition(m.group(2))
        rows.append((lineno, m.group(1), head, cond))
    for lineno, num, _, _ in rows:
        if any(len(part) > 6 for part in num.split(".")):
            raise OutlineError(f"task number {num[:20]}{'...' if len(num) > 20 else ''} has a "
                               "part of more than 6 digits", line=lineno)
    if len(rows) > MAX_TASKS:
        raise OutlineError(f"{len(rows)} tasks (at most {MAX_TASKS}); split the instruction")
    if not rows:
        raise OutlineError("no numbered tasks found (expected lines like '1. Load dishwasher', "
                           "'1.1 Load the lower rack (after 1.2 is finished)')")
    seen: dict[str, int] = {}
    for lineno, num, _, _ in rows:
        if num in seen:
            raise OutlineError(f"task {num} appears twice (first on line {seen[num]})", line=lineno)
        seen[num] = lineno
    roots = [num for _, num, _, _ in rows if "." not in num]
    if len(roots) != 1:
        raise OutlineError(f"expected exactly one top-level task, found {len(roots)}: "
                           f"{', '.join(roots) or 'none'} (wrap them in one task '1')")
    children: dict[str, list[str]] = {num: [] for _, num, _, _ in rows}
    for lineno, num, _, _ in rows:
        if "." in num:
            parent = num.rsplit(".", 1)[0]
            if parent not in children:
                raise OutlineError(f"task {num} has no parent task {parent}", line=lineno)
            children[parent].append(num)
    tasks = {num: Task(num, head, cond, "", tuple(children[num])) for _, num, head, cond in rows}
    return TaskTree(tasks, roots[0], tuple(notes))


def format_outline(tree: TaskTree) -> str:
    """The tree as an outline that :func:`parse_outline` reads back to the same tree."""
    lines = []
    for t in tree.preorder():
        depth = t.number.count(".")
        cond = f" ({t.condition})" if t.condition else ""
        lines.append(f"{'  ' * depth}{'- ' if depth else ''}{t.number}. {t.instruction}{cond}")
    lines += [f"Condition: {n}" for n in tree.notes]
    return "\n".join(lines) + "\n"


def tree_to_json(tree: TaskTree) -> dict:
    """The paper's JSON form (Fig. 4): ``{"Task_1.1": {"task_id", "task_instruction", ...}}``."""
    out = {}
    for t in tree.preorder():
        out[t.label] = {
            "task_id": t.label,
            "task_instruction": t.instruction,
            "task_related_description": t.description,
            "sibling_nodes_condition": t.condition,
            "subtasks_of_this_node": [tree.tasks[c].label for c in t.children],
        }
    if tree.notes:
        out["notes"] = list(tree.notes)
    return out


def tree_from_json(data: dict | str) -> TaskTree:
    """Read the paper's JSON form (either spelling of the subtasks key) into a :class:`TaskTree`."""
    if isinstance(data, str):
        try:
            data = json.loads(data)
        except json.JSONDecodeError as e:
            raise OutlineError(f"task JSON is not valid JSON: {e}") from None
    if not isinstance(data, dict):
        raise OutlineError("task JSON must be an object of tasks keyed by task id")
    notes = tuple(data.get("notes", ()))
    tasks: dict[str, Task] = {}
    for key, entry in data.items():
        if key == "notes":
            continue
        if not isinstance(entry, dict):
            raise OutlineError(f"{key}: expected an object with task_id, task_instruction, ...")
        try:
            num = number_of(entry.get("task_id", key))
        except ValueError as e:
            raise OutlineError(str(e)) from None
        subs = next((entry[k] for k in ("subtasks_of_this_node", "sub-tasks_of_this_node",
                                        "sub_tasks_of_this_node") if k in entry), [])
        try:
            kids = tuple(number_of(s) for s in subs)
        except ValueError as e:
            raise OutlineError(f"{key}: {e}") from None
        cond = str(entry.get("sibling_nodes_condition", "") or "")
        if cond.strip().lower() in {"none", "root task", "first task"}:
            cond = ""
        tasks[num] = Task(num, str(entry.get("task_instruction", "")), cond,
                          str(entry.get("task_related_description", "")), kids)
    for num, t in tasks.items():
        for c in t.children:
            if c not in tasks:
                raise OutlineError(f"Task_{num} lists unknown subtask Task_{c}")
            if c.rsplit(".", 1)[0] != num:
                raise OutlineError(f"Task_{num} lists Task_{c}, whose number says another parent")
    roots = [n for n in tasks if "." not in n]
    if len(roots) != 1:
        raise OutlineError(f"expected exactly one top-level task, found {roots}")
    # Children the JSON forgot to list (the paper's own answers omit parts "for brevity").
    for num in sorted(tasks, key=lambda n: [int(x) for x in n.split(".")]):
        parent = num.rsplit(".", 1)[0] if "." in num else None
        if parent and num not in tasks[parent].children:
            if parent not in tasks:
                raise OutlineError(f"Task_{num} has no parent Task_{parent}")
            tasks[parent] = replace(tasks[parent], children=tasks[parent].children + (num,))
    return TaskTree(tasks, roots[0], notes)
