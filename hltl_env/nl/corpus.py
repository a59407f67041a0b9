"""Scoring a translator on a public corpus of (command, LTL) pairs, exactly.

A corpus is a tab-separated table with a header ``text<TAB>ltl``: a command as people typed it and
its gold formula over ``<region>_<agent>`` atoms (CleanUp World of Gopalan et al., drone planning,
...). A produced spec is *right* when, on every **physical** trace, the task is done exactly when
the gold one is: at each step every robot stands on one map node, so the true atoms are the
regions of that node (one region or none on most maps), and after the last step the robots stand
still. Both sides are judged by their first accepting prefix (the gold's ``G !x`` "never x"
means "no x before the goal", as a monitor reads it), and the produced spec is run through the
hierarchy monitor, so trees are judged as the env would judge them.

The check is exhaustive, not sampled: a breadth-first search over pairs (monitor configuration,
gold DFA state) on the map's physical letters finds a disagreeing trace whenever one exists.
"""

from __future__ import annotations

import csv
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hltl_env.errors import HLTLError
from hltl_env.logic import parse, translate
from hltl_env.spec.monitor import Monitor

VERDICTS = ("right", "silently wrong", "refused", "crashed")


class CorpusError(HLTLError):
    """A corpus file that cannot be read as a (text, ltl) table."""


@dataclass(frozen=True)
class Row:
    line: int
    text: str
    ltl: str


@dataclass(frozen=True)
class Verdict:
    row: Row
    verdict: str            # one of VERDICTS
    produced: str = ""      # the produced formulas (or the refusal's first line)
    trace: tuple[frozenset[str], ...] = ()   # a disagreeing trace, for "silently wrong"
    seconds: float = 0.0


def read_corpus(path: str | Path) -> list[Row]:
    """The rows of a ``text<TAB>ltl`` table (a header line first), each gold formula parsed."""
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise CorpusError(f"{p}: cannot read the corpus ({e})") from None
    reader = csv.reader(lines, delimiter="\t", quoting=csv.QUOTE_NONE)
    header = next(reader, None)
    if header is None or [h.strip().lower() for h in header[:2]] != ["text", "ltl"]:
        raise CorpusError(f"{p}:1: the first line must be the header 'text<TAB>ltl'")
    rows = []
    for n, cells in enumerate(reader, 2):
        if not any(c.strip() for c in cells):
            continue
        if len(cells) < 2:
            raise CorpusError(f"{p}:{n}: expected two tab-separated columns (text, ltl)")
        try:
            parse(cells[1])
        except HLTLError as e:
            raise CorpusError(f"{p}:{n}: the gold formula does not parse: "
                              f"{str(e).splitlines()[0]}") from None
        rows.append(Row(n, cells[0].strip(), cells[1].strip()))
    return rows


def physical_letters(world: Any, agents: Sequence[str]) -> list[frozenset[str]]:
    """The letters a team can show: each robot on one node, so its atoms are that node's
    regions. (For several robots, every combination of the robots' region sets.)"""
    per_robot = sorted({frozenset(world.regions_of(v)) for v in range(world.num_nodes)},
                       key=sorted)
    letters: list[frozenset[str]] = [frozenset()]
    for a in agents:
        letters = [acc | {f"{r}_{a}" for r in regions} for acc in letters for regions in per_robot]
    return letters


def disagreement(spec: Any, gold: str, world: Any, letters: Iterable[frozenset[str]],
                 max_configurations: int = 200_000) -> tuple[frozenset[str], ...] | None:
    """A physical trace on which ``spec`` (run through the monitor) and the gold formula differ
    in whether the task is done, or ``None`` when they agree on every trace."""
    dfa = translate(gold)
    monitor = Monitor(spec, world, reward="sparse")
    known = set(monitor.compiled.atoms) | set(monitor.spec.propositions)
    letters = list(letters)
    gold_letter = [dfa.letter(x & set(dfa.aps)) for x in letters]
    accepting = dfa.accepting

    def settle(hs: Any, q: int, done: bool, i: int) -> tuple[bool, bool]:
        """Both verdicts once the robots stand still on letter ``i``."""
        for _ in range(dfa.num_states + len(spec.formulas) * 64):
            if hs.terminated and (done or dfa.distance[q] == float("inf")):
                break
            monitor.hstate = hs
            monitor.step_label(letters[i] & known)
            hs, q = monitor.hstate, dfa.step(q, gold_letter[i])
            done = done or bool(accepting[q])
        return hs.success, done

    start: list[tuple[Any, int, bool, tuple[int, ...]]] = []
    for i, x in enumerate(letters):
        monitor.reset_label(x & known)
        q = dfa.step(0, gold_letter[i])
        start.append((monitor.hstate, q, bool(accepting[q]), (i,)))
    seen = {(hs, q, d) for hs, q, d, _ in start}
    queue = deque(start)
    while queue:
        hs, q, done, path = queue.popleft()
        ours, theirs = settle(hs, q, done, path[-1])
        if ours != theirs:
            return tuple(letters[i] for i in path)
        if hs.terminated and (done or dfa.distance[q] == float("inf")):
            continue
        for i, x in enumerate(letters):
            monitor.hstate = hs
            monitor.step_label(x & known)
            q2 = dfa.step(q, gold_letter[i])
            key = (monitor.hstate, q2, done or bool(accepting[q2]))
            if key not in seen:
                if len(seen) >= max_configurations:
                    raise HLTLError(f"the equivalence check gave up after {max_configurations} "
                                    "configurations")
                seen.add(key)
                queue.append((*key, (*path, i)))
    return None


def score_corpus(rows: Sequence[Row], world: Any, translate_row: Callable[[str], Any],
                 on_row: Callable[[Verdict], None] | None = None) -> list[Verdict]:
    """Translate every row with ``translate_row(text) -> Spec`` and judge it against the gold."""
    out = []
    cache: dict[str, list[frozenset[str]]] = {}
    for row in rows:
        t0 = time.perf_counter()
        try:
            spec = translate_row(row.text)
        except HLTLError as e:
            v = Verdict(row, "refused", str(e).splitlines()[0], (), time.perf_counter() - t0)
        except Exception as e:  # noqa: BLE001 - a crash is a verdict of its own here
            v = Verdict(row, "crashed", f"{type(e).__name__}: {e}", (), time.perf_counter() - t0)
        else:
            dt = time.perf_counter() - t0
            agents = tuple(spec.agents)
            letters = cache.get(",".join(agents))
            if letters is None:
                letters = cache[",".join(agents)] = physical_letters(world, agents)
            produced = "; ".join(f"{n}: {f}" for n, f in spec.formulas.items())
            bad = disagreement(spec, row.ltl, world, letters)
            v = Verdict(row, "right" if bad is None else "silently wrong", produced, bad or (),
                        dt)
        out.append(v)
        if on_row is not None:
            on_row(v)
    return out
