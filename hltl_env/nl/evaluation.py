"""Accuracy of the translation against gold specs (``specs/eval/``), stage by stage.

A case is an instruction, an outline or a free text (for the offline path) and a gold spec. The
judge is strict twice over:

- *per node*: a produced node is correct when it sits at the same place of the tree (same id,
  same children) and its formula is language-equivalent to the gold one
  (``hltl_env.logic.equivalent``);
- *per spec*: the root's done step (and failed step) agrees with the gold's on random region
  traces run through the hierarchy monitor (activation semantics, docs/semantics.md), so two
  trees that read alike node by node but behave differently as a whole are told apart.

Per stage: *structure* = cases whose tree matches; *relations* = parent nodes correct;
*grounding* = leaves correct; *specs* = cases with every node correct and the traces agreeing.
"""

from __future__ import annotations

import random
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hltl_env import data
from hltl_env.errors import HLTLError
from hltl_env.logic import equivalent
from hltl_env.nl.pipeline import translate
from hltl_env.spec import load_spec
from hltl_env.spec.monitor import Monitor
from hltl_env.world import load_map

EVAL_DIR = data.data_dir("specs") / "eval"
GROUPS = ("paper", "own", "adversarial", "holdout", "freetext")


@dataclass(frozen=True)
class Case:
    name: str
    group: str            # one of GROUPS
    gold_path: Path
    outline_path: Path | None   # None: a free-text case, translated from the gold's instruction


@dataclass
class CaseResult:
    case: Case
    structure_ok: bool = False
    parents: dict[str, bool] = field(default_factory=dict)
    leaves: dict[str, bool] = field(default_factory=dict)
    traces_ok: bool = False
    written: bool = False         # the translation produced a spec (a miss then is a silent one)
    error: str = ""
    seconds: float = 0.0

    @property
    def nodes(self) -> dict[str, bool]:
        return {**self.parents, **self.leaves}

    @property
    def ok(self) -> bool:
        return (self.structure_ok and all(self.nodes.values()) and self.traces_ok
                and not self.error)


def load_cases(root: Path = EVAL_DIR) -> list[Case]:
    """``paper/<name>.outline`` (gold: the shipped ``specs/<name>.yaml``); ``own/``,
    ``adversarial/`` and ``holdout/``: ``<name>.yaml`` beside ``<name>.outline`` (or none: free
    text)."""
    cases = []
    for o in sorted((root / "paper").glob("*.outline")):
        gold = data.resolve("specs", o.stem)
        if gold is not None:
            cases.append(Case(o.stem, "paper", gold, o))
    for group in GROUPS[1:]:
        for g in sorted((root / group).glob("*.yaml")):
            outline = g.with_suffix(".outline")
            cases.append(Case(g.stem, group, g, outline if outline.is_file() else None))
    return cases


def evaluate_case(case: Case, *, llm_for: Callable[[Case], Any] | None = None,
                  rules: bool = False, verify_plan: Callable[[Any], Any] | None = None
                  ) -> CaseResult:
    """Translate one case (offline from its outline or free text, or from its instruction with
    ``llm_for(case)``) and compare with the gold spec node by node and on traces."""
    gold = load_spec(case.gold_path)
    res = CaseResult(case)
    world = load_map(gold.map) if gold.map else None
    props = {p: q.description for p, q in gold.propositions.items()} or None
    agents = {a: g.start for a, g in gold.agents.items()}
    t0 = time.perf_counter()
    for n in gold.node_ids:
        (res.leaves if not gold.children[n] else res.parents)[n] = False
    try:
        if llm_for is None:
            outline = case.outline_path.read_text() if case.outline_path else None
            tr = translate(gold.instruction, outline=outline, world=world, agents=agents,
                           propositions=props, name=gold.name, verify_plan=verify_plan)
        else:
            by = "rules" if rules else "llm"
            tr = translate(gold.instruction, world=world, agents=agents, propositions=props,
                           llm=llm_for(case), name=gold.name, relations_by=by, grounding_by=by,
                           verify_plan=verify_plan)
    except HLTLError as e:
        res.error = str(e).splitlines()[0]
        res.seconds = time.perf_counter() - t0
        return res
    spec = tr.spec
    res.written = True
    res.structure_ok = dict(spec.children) == dict(gold.children)
    for n in gold.node_ids:
        same_place = n in spec.formulas and spec.children.get(n) == gold.children[n]
        good = same_place and equivalent(spec.formulas[n], gold.formulas[n])
        (res.leaves if not gold.children[n] else res.parents)[n] = good
    disagreement = trace_disagreement(spec, gold, world, seed=zlib.crc32(case.name.encode()))
    res.traces_ok = disagreement is None
    if disagreement and all(res.nodes.values()):
        res.error = disagreement
    res.seconds = time.perf_counter() - t0
    return res


def random_traces(gold: Any, world: Any, *, count: int = 200, length: int = 40,
                  seed: int = 0) -> list[list[set[str]]]:
    """Random letters over the gold spec's world: every robot in one region at a time (or in
    none, in a corridor), hopping among the regions the gold spec names more often than among
    the others, staying put half the time (so that "stay until" can hold). Mapless specs: random
    sets of the declared propositions."""
    rng = random.Random(seed)
    if world is None:
        props = sorted(gold.propositions)
        return [[{p for p in props if rng.random() < 0.3} for _ in range(length)]
                for _ in range(count)]
    regions = list(world.region_names)
    named = sorted({a.rsplit("_", 1)[0] for a in gold.atomic_propositions} & set(regions))
    pool = named * 3 + regions + [None]
    traces = []
    for _ in range(count):
        where = {a: g.start for a, g in gold.agents.items()}
        trace = []
        for t in range(length):
            if t:
                for a in where:
                    if rng.random() < 0.5:
                        where[a] = rng.choice(pool)
            trace.append({f"{r}_{a}" for a, r in where.items() if r is not None})
        traces.append(trace)
    return traces


def trace_disagreement(spec: Any, gold: Any, world: Any = None, *, count: int = 200,
                       length: int = 40, seed: int = 0) -> str | None:
    """``None`` when the root's done and failed steps agree with the gold's on every random
    trace; else what the first disagreeing trace showed."""
    b = Monitor(gold, reward="sparse")
    try:
        a = Monitor(spec, reward="sparse")
    except HLTLError as e:
        return f"the monitor rejects the spec: {str(e).splitlines()[0]}"
    for k, trace in enumerate(random_traces(gold, world, count=count, length=length, seed=seed)):
        got, want = _outcome(a, trace), _outcome(b, trace)
        if got != want:
            return (f"trace {k}: root done/failed at step {got}, gold at {want}")
    return None


def _outcome(m: Any, trace: list[set[str]]) -> tuple[int | None, int | None]:
    known = set(m.compiled.atoms) | set(m.spec.propositions)
    m.reset_label(trace[0] & known)
    for letter in trace[1:]:
        if m.terminated:
            break
        m.step_label(letter & known)
    root = m.spec.root
    return m.done_step.get(root), m.failed_step.get(root)


@dataclass(frozen=True)
class Score:
    correct: int
    total: int

    @property
    def pct(self) -> float:
        return 100.0 * self.correct / self.total if self.total else 100.0

    def __str__(self) -> str:
        return f"{self.correct}/{self.total} ({self.pct:.0f}%)"


def summarize(results: list[CaseResult]) -> dict[str, Score]:
    """Per-stage scores of a set of results."""
    def score(values: list[bool]) -> Score:
        return Score(sum(values), len(values))

    return {
        "structure": score([r.structure_ok for r in results]),
        "relations": score([v for r in results for v in r.parents.values()]),
        "grounding": score([v for r in results for v in r.leaves.values()]),
        "nodes": score([v for r in results for v in r.nodes.values()]),
        "traces": score([r.traces_ok for r in results]),
        "specs": score([r.ok for r in results]),
        "silent misses": score([r.written and not r.ok for r in results]),
    }
