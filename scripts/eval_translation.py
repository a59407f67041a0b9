"""Accuracy of the NL -> H-LTL translation on ``specs/eval/`` (see hltl_env/nl/evaluation.py).

    .venv/bin/python scripts/eval_translation.py                       # offline: outlines + rules
    .venv/bin/python scripts/eval_translation.py --replay-paper        # paper set from cassettes
    .venv/bin/python scripts/eval_translation.py --model M --base-url URL [--record-dir D]

Prints one row per case and a per-stage summary per set (paper / own). Exit code 1 when a target
is missed (100% of nodes on the paper set, >= 90% on our own set).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from hltl_env.nl.evaluation import EVAL_DIR, evaluate_case, load_cases, summarize

TARGETS = {"paper": 100.0, "own": 90.0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=EVAL_DIR, help="dataset root (specs/eval)")
    ap.add_argument("--set", choices=["paper", "own", "all"], default="all")
    ap.add_argument("--case", action="append", help="only these cases (repeatable)")
    ap.add_argument("--model", help="evaluate an LLM: model name at the endpoint")
    ap.add_argument("--base-url", help="OpenAI-compatible endpoint (key: OPENAI_API_KEY)")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--record-dir", type=Path, help="record a cassette per case into this folder")
    ap.add_argument("--replay-dir", type=Path, help="replay a cassette per case from this folder")
    ap.add_argument("--replay-paper", action="store_true",
                    help="paper set from the shipped cassettes (GPT-4's answers)")
    ap.add_argument("--rules", action="store_true",
                    help="with an LLM: LLM decompose, rule-based relations and grounding")
    args = ap.parse_args(argv)

    from hltl_env.nl.cassettes import resolve_cassette
    from hltl_env.nl.client import Cassette, CassetteLLM, OpenAIChat

    cases = [c for c in load_cases(args.dir) if args.set in ("all", c.group)
             and (not args.case or c.name in args.case)]
    llm_for = None
    mode = "offline (outline + rule-based relations + lexical grounding)"
    if args.model or args.replay_dir or args.replay_paper:
        chat = OpenAIChat(args.model, args.base_url, timeout=args.timeout) if args.model else None

        def llm_for(case):
            if args.replay_paper and case.group == "paper":
                return CassetteLLM(Cassette.load(resolve_cassette(case.name)), "replay")
            if args.replay_dir:
                return CassetteLLM(Cassette.load(args.replay_dir / f"{case.name}.json"), "replay")
            if chat is None:
                raise SystemExit(f"{case.name}: no --model to ask")
            if args.record_dir:
                return CassetteLLM(Cassette(args.record_dir / f"{case.name}.json"), "record", chat,
                                   source=f"recorded from {args.model}")
            return chat

        if args.replay_paper and not args.model:
            cases = [c for c in cases if c.group == "paper"]
        mode = (f"LLM {args.model or 'cassettes'}" + (" + rules" if args.rules else ""))

    console = Console()
    results = []
    with console.status("translating ...") as status:
        for c in cases:
            status.update(f"translating {c.name} ...")
            results.append(evaluate_case(c, llm_for=llm_for, rules=args.rules))

    t = Table(title=f"Translation accuracy per case -- {mode}")
    for col in ("set", "case", "levels", "structure", "relations", "grounding", "nodes", "s",
                "note"):
        t.add_column(col, justify="right" if col in ("levels", "s") else "left")
    for r in results:
        s = summarize([r])
        depth = max((n.count("_") for n in r.nodes), default=0) + 1
        t.add_row(r.case.group, r.case.name, str(depth), "ok" if r.structure_ok else "[red]no[/]",
                  str(s["relations"]), str(s["grounding"]),
                  str(s["nodes"]) if s["nodes"].pct == 100 else f"[red]{s['nodes']}[/]",
                  f"{r.seconds:.2f}", r.error[:60] or ", ".join(n for n, ok in r.nodes.items()
                                                               if not ok))
    console.print(t)

    code = 0
    summary = Table(title="Per-stage accuracy (nodes compared by language equivalence)")
    for col in ("set", "cases", "structure", "relations", "grounding", "nodes", "specs",
                "target"):
        summary.add_column(col)
    for group in ("paper", "own"):
        rs = [r for r in results if r.case.group == group]
        if not rs:
            continue
        s = summarize(rs)
        met = s["nodes"].pct >= TARGETS[group]
        code |= 0 if met else 1
        summary.add_row(group, str(len(rs)), str(s["structure"]), str(s["relations"]),
                        str(s["grounding"]), str(s["nodes"]), str(s["specs"]),
                        f"{TARGETS[group]:.0f}% " + ("[green]met[/]" if met else "[red]missed[/]"))
    console.print(summary)
    return code


if __name__ == "__main__":
    sys.exit(main())
