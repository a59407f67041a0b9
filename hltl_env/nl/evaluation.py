"""Accuracy of the translation against gold specs (``specs/eval/``), stage by stage.

A case is an instruction, an outline (for the offline path) and a gold spec. A produced node is
correct when it sits at the same place of the tree (same id, same children) and its formula is
language-equivalent to the gold one (``hltl_env.logic.equivalent``). Per stage: *structure* =
cases whose tree matches; *relations* = parent nodes correct; *grounding* = leaves correct.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hltl_env import data
from hltl_env.errors import HLTLError

EVAL_DIR = data.data_dir("specs") / "eval"


@dataclass(frozen=True)
class Case:
    name: str
    group: str            # "paper" or "own"
    gold_path: Path
    outline_path: Path


@dataclass
class CaseResult:
    case: Case
    structure_ok: bool = False
    parents: dict[str, bool] = field(default_factory=dict)
    leaves: dict[str, bool] = field(default_factory=dict)
    error: str = ""
    seconds: float = 0.0

    @property
    def nodes(self) -> dict[str, bool]:
        return {**self.parents, **self.leaves}

    @property
    def ok(self) -> bool:
        return self.structure_ok and all(self.nodes.values()) and not self.error


def load_cases(root: Path = EVAL_DIR) -> list[Case]:
    """``paper/<name>.outline`` (gold: the shipped ``specs/<name>.yaml``) and
    ``own/<name>.yaml`` + ``own/<name>.outline``."""
    cases = []
    for o in sorted((root / "paper").glob("*.outline")):
        gold = data.resolve("specs", o.stem)
        if gold is not None:
            cases.append(Case(o.stem, "paper", gold, o))
    for g in sorted((root / "own").glob("*.yaml")):
        cases.append(Case(g.stem, "own", g, g.with_suffix(".outline")))
    return cases


def evaluate_case(case: Case, *, llm_for: Callable[[Case], Any] | None = None,
                  rules: bool = False, verify_plan: Callable[[Any], Any] | None = None
                  ) -> CaseResult:
    """Translate one case (offline from its outline, or from its instruction with
    ``llm_for(case)``) and compare with the gold spec node by node."""
    from hltl_env.logic import equivalent
    from hltl_env.nl.pipeline import translate
    from hltl_env.spec import load_spec
    from hltl_env.world import load_map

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
            tr = translate(gold.instruction, outline=case.outline_path.read_text(), world=world,
                           agents=agents, propositions=props, name=gold.name,
                           verify_plan=verify_plan)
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
    res.structure_ok = dict(spec.children) == dict(gold.children)
    for n in gold.node_ids:
        same_place = n in spec.formulas and spec.children.get(n) == gold.children[n]
        good = same_place and equivalent(spec.formulas[n], gold.formulas[n])
        (res.leaves if not gold.children[n] else res.parents)[n] = good
    res.seconds = time.perf_counter() - t0
    return res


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
        "specs": score([r.ok for r in results]),
    }
