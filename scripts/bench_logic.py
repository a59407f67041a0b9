"""Benchmark the LTLf core: translation time of scalable families and of the shipped specs' nodes,
and stepping a compiled DFA table against baselines measured in the same run.

Targets (printed as PASS/FAIL): the n = 20 chain translates in < 0.1 s; all nodes of the three
OPP specs together translate in < 50 ms (parse + translate, caches cleared first).

Run: ``.venv/bin/python scripts/bench_logic.py [--quick]``.
"""

from __future__ import annotations

import argparse
import gc
import random
import time
from collections.abc import Callable
from pathlib import Path

import yaml
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from hltl_env.logic import parse, translate
from hltl_env.logic.families import and_f, nested_f
from hltl_env.logic.translate import BACKEND, new_bdd

ROOT = Path(__file__).resolve().parent.parent
CHAIN_TARGET_S = 0.1
SPECS_TARGET_S = 0.050


def timed(fn: Callable[[], object], repeat: int = 1) -> tuple[float, object]:
    """Best wall time of ``repeat`` runs (seconds) and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        gc.collect()
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def fresh_translate(text: str) -> object:
    translate.cache_clear()
    return translate(text)


def family_table(title: str, make: Callable[[int], str], ns: range, repeat: int) -> tuple[Table, dict]:
    table = Table(title=title)
    for col in ("n", "states", "edges", "time [ms]"):
        table.add_column(col, justify="right")
    times = {}
    for n in ns:
        text = make(n)
        t, dfa = timed(lambda text=text: fresh_translate(text), repeat)
        times[n] = t
        table.add_row(str(n), str(dfa.num_states), str(len(dfa.edges)), f"{t * 1e3:.2f}")
    return table, times


def spec_nodes() -> dict[str, dict[str, str]]:
    """Node id -> formula text of every shipped ``specs/opp_task*.yaml``."""
    out = {}
    for path in sorted((ROOT / "specs").glob("opp_task*.yaml")):
        data = yaml.safe_load(path.read_text()) or {}
        nodes = {}
        for node, value in (data.get("nodes") or {}).items():
            if isinstance(value, dict):
                value = value.get("formula") or value.get("ltl")
            if isinstance(value, str):
                nodes[str(node)] = value
        out[path.stem] = nodes
    return out


def bench_specs(specs: dict[str, dict[str, str]], repeat: int) -> tuple[Table, float]:
    table = Table(title="shipped spec nodes (parse + translate, caches cleared)")
    for col in ("spec", "nodes", "max states", "max APs", "time [ms]"):
        table.add_column(col, justify="right")
    total = 0.0
    for name, nodes in specs.items():
        texts = list(nodes.values())

        def run(texts: list[str] = texts) -> list:
            translate.cache_clear()
            return [translate(parse(t)) for t in texts]

        t, dfas = timed(run, repeat)
        total += t
        table.add_row(name, str(len(texts)), str(max(d.num_states for d in dfas)),
                      str(max(len(d.aps) for d in dfas)), f"{t * 1e3:.2f}")
    table.add_row("all", str(sum(len(n) for n in specs.values())), "", "", f"{total * 1e3:.2f}")
    return table, total


def step_rows(steps: int = 200_000) -> list[tuple[str, float]]:
    """Per-step cost [us] of a table lookup vs baselines, on the 6-proposition spec node.

    The lead may extend this (e.g. with the hierarchy monitor's step) by appending rows.
    """
    text = "F(t1_1_5 & F t1_1_6) & (!t1_1_5 U t1_1_1) & (!t1_1_5 U t1_1_2)"
    dfa = translate(text)
    rng = random.Random(0)
    letters = [rng.randrange(dfa.num_letters) for _ in range(steps)]
    tab = dfa.table
    tab_list = tab.tolist()

    def numpy_lookup() -> int:
        q = 0
        for letter in letters:
            q = tab[q, letter]
        return int(q)

    def list_lookup() -> int:
        q = 0
        for letter in letters:
            q = tab_list[q][letter]
        return q

    dict_table = {(q, a): int(tab[q, a]) for q in range(dfa.num_states) for a in range(dfa.num_letters)}

    def dict_lookup() -> int:
        q = 0
        for letter in letters:
            q = dict_table[q, letter]
        return q

    # Baseline: evaluate the edge guards with BDDs at run time (what the table avoids).
    bdd = new_bdd()
    names = [f"p{i}" for i in range(len(dfa.aps))]
    bdd.declare(*names)
    guards: list[list[tuple[int, object]]] = [[] for _ in range(dfa.num_states)]
    for q in range(dfa.num_states):
        for d, cubes in dfa.edge_cubes(q):
            g = bdd.false
            for care, value in cubes:
                t = bdd.true
                for i, nm in enumerate(names):
                    if care >> i & 1:
                        t = t & (bdd.var(nm) if value >> i & 1 else ~bdd.var(nm))
                g = g | t
            guards[q].append((d, g))
    few = letters[: steps // 50]

    def bdd_guards() -> int:
        q = 0
        for letter in few:
            vals = {nm: bool(letter >> i & 1) for i, nm in enumerate(names)}
            for d, g in guards[q]:
                if bdd.let(vals, g) == bdd.true:
                    q = d
                    break
        return q

    rows = []
    for label, fn, n in (("dfa.table[q, letter] (numpy)", numpy_lookup, steps),
                         ("table.tolist()[q][letter]", list_lookup, steps),
                         ("dict[(q, letter)] baseline", dict_lookup, steps),
                         (f"BDD guard evaluation baseline ({BACKEND})", bdd_guards, len(few))):
        t, _ = timed(fn, 3)
        rows.append((label, t / n * 1e6))
    return rows


MONITOR_TARGET_US = 10.0


def scripted_opp_task1(world) -> list[list[int]]:
    """A successful opp_task1 episode on ``world``: shortest paths, r1 waits for r3 in furniture."""
    plan = {"r1": ["furniture", "outdoor", "pet", "packing", "corridor", "dock"],
            "r2": ["health", "grocery", "packing", "corridor", "dock"],
            "r3": ["furniture", "packing", "corridor", "dock"]}
    rid = world.region_index
    pos = [int(n) for n in world.start_nodes("dock", 3, 0)]
    goal = {a: 0 for a in plan}
    trace = [list(pos)]
    while any(goal[a] < len(plan[a]) for a in plan):
        for i, a in enumerate(plan):
            if goal[a] == len(plan[a]):
                continue
            target = plan[a][goal[a]]
            if target == "corridor":  # step out of the region before coming back
                if world.regions_of(pos[i]):
                    pos[i] = int(next(n for n in world.neighbors[pos[i]]
                                      if n >= 0 and not world.regions_of(int(n))))
                goal[a] += 1
                continue
            action = int(world.toward_region[rid[target], pos[i]])
            if action:
                pos[i] = int(world.neighbors[pos[i], action - 1])
            elif target != "furniture" or all(
                    world.region_mask[rid["furniture"], pos[j]] for j in (0, 2)):
                goal[a] += 1
        trace.append(list(pos))
    return trace


def monitor_step_rows(steps: int = 20000) -> tuple[list[tuple[str, float]], float]:
    """The hierarchy monitor on opp_task1 / supermarket grid: microseconds per ``Monitor.step``.

    Two traces: a random walk of the three robots (mostly corridor letters), and a scripted
    successful episode (robots walk shortest paths region to region, r1 waits for r3 in furniture),
    replayed back to back -- the letters a planner or a good policy produces. Beside them,
    the naive baseline: every node stepped through ``dfa.step`` on a freshly packed letter.
    Returns the rows and the busy-trace time (the one the target is checked on).
    """
    import numpy as np

    from hltl_env.spec import Monitor, load_spec
    from hltl_env.world import load_map

    world = load_map("supermarket")
    spec = load_spec("opp_task1", world)
    rng = np.random.default_rng(0)
    pos = [int(world.regions["dock"][i]) for i in range(3)]
    walk = []
    for _ in range(steps):
        pos = [int(world.neighbors[p, k - 1]) if (k := rng.integers(0, world.degree[p] + 1))
               else p for p in pos]
        walk.append(pos)
    episode = scripted_opp_task1(world)
    busy = (episode * (steps // len(episode) + 1))[:steps]
    def timed(trace) -> float:
        m = Monitor(spec, world)
        m.reset(trace[0])
        t0 = time.perf_counter()
        for p in trace:
            if m.terminated:
                m.reset(trace[0])
            m.step(p)
        return (time.perf_counter() - t0) / len(trace) * 1e6

    dfas = {n: translate(spec.formulas[n]) for n in spec.node_ids}
    region_of = {int(c): r for r in world.region_names for c in world.regions[r]}

    def naive(trace) -> float:
        """Bottom-up over the nodes, each stepped through ``dfa.step`` on a packed letter."""
        order = spec.bottom_up
        t0 = time.perf_counter()
        for t, p in enumerate(trace[: steps // 10]):
            if t % len(episode) == 0:
                states, done = {n: 0 for n in order}, set()
            true = {f"{region_of[c]}_{a}" for c, a in zip(p, ("r1", "r2", "r3"), strict=True)
                    if c in region_of}
            fired = set()
            for n in order:
                if n in done:
                    continue
                d = dfas[n]
                states[n] = d.step(states[n], d.letter(true | fired))
                if d.accepting[states[n]]:
                    done.add(n)
                    fired.add(n)
        return (time.perf_counter() - t0) / (steps // 10) * 1e6

    busy_us = timed(busy)
    rows = [("Monitor.step opp_task1, random walk", timed(walk)),
            ("Monitor.step opp_task1, scripted episode", busy_us),
            ("baseline: naive per-node dfa.step, scripted", naive(busy))]
    return rows, busy_us


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions, smaller families")
    args = ap.parse_args()
    repeat = 1 if args.quick else 3
    console = Console()
    console.print(f"BDD backend: [bold]{BACKEND}[/bold]")
    fresh_translate("F a")  # warm up lark and the BDD library

    specs = spec_nodes()
    spec_result = None
    if specs:
        spec_table, total = bench_specs(specs, 5 * repeat)
        console.print(spec_table)
        spec_result = (f"all nodes of {len(specs)} OPP specs < 50 ms", total < SPECS_TARGET_S,
                        f"{total * 1e3:.1f} ms")
    else:
        console.print("[yellow]no specs/opp_task*.yaml found; spec row skipped[/yellow]")

    chain_table, chain_t = family_table("chain F(p1 & F(p2 & ... F pn)): n+1 states", nested_f,
                                        range(1, 21), repeat)
    console.print(chain_table)
    # 2**n states and 3**n edges: every DFA backend pays for that; n = 10 already has 59049 edges.
    conj_max = 8 if args.quick else 10
    conj_table, _ = family_table(f"conjunction F p1 & ... & F pn: 2^n states (stops at n = "
                                 f"{conj_max}: 3^n edges)", and_f, range(1, conj_max + 1), 1)
    console.print(conj_table)

    results = [("n = 20 chain translates < 0.1 s", chain_t[20] < CHAIN_TARGET_S,
                f"{chain_t[20] * 1e3:.1f} ms")]
    if spec_result:
        results.append(spec_result)
    step = Table(title="stepping one DFA (6 propositions), per step")
    step.add_column("method")
    step.add_column("time [us]", justify="right")
    step.add_column("vs numpy table", justify="right")
    mrows, busy_us = monitor_step_rows()
    rows = step_rows() + mrows
    results.append((f"monitor step opp_task1 < {MONITOR_TARGET_US:.0f} us (scripted episode)",
                    busy_us < MONITOR_TARGET_US, f"{busy_us:.2f} us"))
    base = rows[0][1]
    for label, us in rows:
        step.add_row(escape(label), f"{us:.3f}", f"{us / base:.2f}x")
    console.print(step)

    verdict = Table(title="targets")
    for col in ("target", "result", "measured"):
        verdict.add_column(col)
    for label, ok, measured in results:
        verdict.add_row(label, "[green]PASS[/green]" if ok else "[red]FAIL[/red]", measured)
    console.print(verdict)
    return 0 if all(ok for _, ok, _ in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
