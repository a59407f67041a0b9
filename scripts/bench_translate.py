"""Offline translation speed: the grammar reader against the phrase-rule path, in one run.

    .venv/bin/python scripts/bench_translate.py [--corpus T.tsv --map M.yaml] [--repeats 3]

Translates every command of a corpus (default: the project's one-robot commands below) through
``hltl_env.nl.translate`` twice per repeat: cold (the parse cache empty) and warm (every
sentence shape parsed before). The baseline is the phrase-rule path of the same pipeline
(``split_text`` outline + lexical grounding) on the same commands. Prints CPU and wall
milliseconds per command; CPU time is the number to compare on a shared machine.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from hltl_env.errors import HLTLError
from hltl_env.nl.pipeline import infer_agents, translate
from hltl_env.nl.reader.read import _parses
from hltl_env.nl.splitter import split_text
from hltl_env.world import load_map

COMMANDS = [
    "go to the pharmacy", "go through the pet shop to the checkout",
    "go to the garden centre via the furniture area", "head to the dock avoiding the pet shop",
    "walk through the grocery or the pharmacy to the checkout",
    "visit the electronics area, then the furniture area and finally the dock",
    "go to the checkout without passing through the grocery section",
    "move to the furniture area but do not enter the pet shop",
    "first go to the pharmacy and then to the packing station",
    "go to the grocery section twice", "to reach the checkout go through the pharmacy",
    "take the medicine to the checkout",
]


def run(texts: list[str], world, rules: bool) -> tuple[float, float, int]:
    c0, t0, ok = time.process_time(), time.perf_counter(), 0
    for text in texts:
        try:
            if rules:
                translate(text, outline=split_text(text), world=world,
                          agents=infer_agents(text, world))
            else:
                translate(text, world=world, agents=infer_agents(text, world))
            ok += 1
        except HLTLError:
            pass
    n = max(len(texts), 1)
    return 1000 * (time.process_time() - c0) / n, 1000 * (time.perf_counter() - t0) / n, ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", type=Path, help="a text<TAB>ltl table (default: built-in)")
    ap.add_argument("--map", default="supermarket")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    world = load_map(args.map)
    if args.corpus:
        from hltl_env.nl.corpus import read_corpus

        texts = [r.text for r in read_corpus(args.corpus)]
    else:
        texts = COMMANDS
    t = Table(title=f"offline translation, {len(texts)} commands, map {world.name} "
                    f"(ms per command, best of {args.repeats})")
    for col in ("path", "CPU ms", "wall ms", "translated"):
        t.add_column(col, justify="left" if col == "path" else "right")
    best: dict[str, tuple[float, float, int]] = {}
    for _ in range(args.repeats):
        _parses.cache_clear()
        for label, rules in (("grammar reader, cold parse cache", False),
                             ("grammar reader, warm", False),
                             ("baseline: splitter + phrase rules", True)):
            r = run(texts, world, rules)
            if label not in best or r[0] < best[label][0]:
                best[label] = r
    for label, (cpu, wall, ok) in best.items():
        t.add_row(label, f"{cpu:.2f}", f"{wall:.2f}", f"{ok}/{len(texts)}")
    Console().print(t)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
