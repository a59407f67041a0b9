"""Accuracy of the NL -> H-LTL translation on ``specs/eval/`` (see hltl_env/nl/evaluation.py).

    .venv/bin/python scripts/eval_translation.py                       # offline: outlines + rules
    .venv/bin/python scripts/eval_translation.py --replay-paper        # paper set from cassettes
    .venv/bin/python scripts/eval_translation.py --model M --base-url URL [--record-dir D]
    .venv/bin/python scripts/eval_translation.py --corpus T.tsv --map M.yaml [--show wrong]

Prints one row per case and a per-stage summary per set (paper / own / adversarial / holdout /
freetext);
``--markdown F`` also writes both as a Markdown report. Exit code 1 when a target is missed (100%
of nodes on the paper set, >= 90% of nodes on our own set, >= 95% of specs on the adversarial
set, no silent miss -- a wrong spec written -- on the held-out and free-text sets).

``--corpus`` scores a (text, LTL) table instead (``hltl_env.nl.corpus``): each command
translated offline and judged exactly against its gold formula on the map's physical traces,
as right / silently wrong / refused / crashed, with the milliseconds per command.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from hltl_env.nl.evaluation import EVAL_DIR, GROUPS, evaluate_case, load_cases, summarize

# set -> (score the target is on, at least / at most, percent)
TARGETS = {"paper": ("nodes", ">=", 100.0), "own": ("nodes", ">=", 90.0),
           "adversarial": ("specs", ">=", 95.0), "holdout": ("silent misses", "<=", 0.0),
           "freetext": ("silent misses", "<=", 0.0)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=EVAL_DIR, help="dataset root (specs/eval)")
    ap.add_argument("--set", choices=[*GROUPS, "all"], default="all")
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
    ap.add_argument("--markdown", type=Path, help="also write the per-case results to this file")
    ap.add_argument("--corpus", type=Path, help="score a text<TAB>ltl table (with --map)")
    ap.add_argument("--map", help="the corpus's map (name or file)")
    ap.add_argument("--show", choices=["wrong", "refused", "all"],
                    help="with --corpus: list these rows")
    args = ap.parse_args(argv)
    if args.corpus:
        return score_corpus_file(args.corpus, args.map, args.show, args.markdown)

    from hltl_env.nl.cassettes import resolve_cassette
    from hltl_env.nl.client import Cassette, CassetteLLM, OpenAIChat

    cases = [c for c in load_cases(args.dir) if args.set in ("all", c.group)
             and (not args.case or c.name in args.case)]
    llm_for = None
    mode = ("offline (grammar reader; outline reader and lexical grounding for outlines and "
            "for texts the grammar refuses)")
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
    for col in ("set", "case", "levels", "structure", "relations", "grounding", "nodes", "traces",
                "s", "note"):
        t.add_column(col, justify="right" if col in ("levels", "s") else "left")
    for r in results:
        s = summarize([r])
        depth = max((n.count("_") for n in r.nodes), default=0) + 1
        t.add_row(r.case.group, r.case.name, str(depth), "ok" if r.structure_ok else "[red]no[/]",
                  str(s["relations"]), str(s["grounding"]),
                  str(s["nodes"]) if s["nodes"].pct == 100 else f"[red]{s['nodes']}[/]",
                  "ok" if r.traces_ok else "[red]no[/]", f"{r.seconds:.2f}", _note(r)[:60])
    console.print(t)

    code = 0
    summary = Table(title="Per-stage accuracy (nodes by language equivalence, specs also by root "
                          "done steps on random traces)")
    cols = ("set", "cases", "structure", "relations", "grounding", "nodes", "traces", "specs",
            "silent misses", "target")
    for col in cols:
        summary.add_column(col)
    rows = []
    for group in GROUPS:
        rs = [r for r in results if r.case.group == group]
        if not rs:
            continue
        s = summarize(rs)
        on, way, pct = TARGETS[group]
        met = s[on].pct >= pct if way == ">=" else s[on].pct <= pct
        code |= 0 if met else 1
        row = [group, str(len(rs)), *(str(s[k]) for k in cols[2:-1]),
               f"{on} {way} {pct:.0f}% " + ("met" if met else "missed")]
        rows.append(row)
        summary.add_row(*row)
    console.print(summary)
    if args.markdown:
        _write_markdown(args.markdown, mode, results, rows, cols, argv)
    return code


def score_corpus_file(path: Path, map_name: str | None, show: str | None,
                      markdown: Path | None) -> int:
    """``--corpus``: the verdict counts, a table, optionally the rows of one verdict."""
    import time

    from hltl_env.errors import HLTLError
    from hltl_env.files import write_text_atomic
    from hltl_env.nl.corpus import VERDICTS, read_corpus, score_corpus
    from hltl_env.nl.pipeline import infer_agents, translate
    from hltl_env.world import load_map

    console = Console()
    try:
        world = load_map(map_name or "supermarket")
        rows = read_corpus(path)
    except HLTLError as e:
        console.print(f"[red]error:[/] {e}", highlight=False)
        return 2

    def one(text: str):
        return translate(text, world=world, agents=infer_agents(text, world),
                         name="corpus").spec

    t0 = time.perf_counter()
    from rich.progress import track

    verdicts = score_corpus(track(rows, description=f"scoring {path.name}", console=console,
                                  transient=True), world, one)
    wall = time.perf_counter() - t0
    n = len(verdicts)
    counts = {v: sum(x.verdict == v for x in verdicts) for v in VERDICTS}
    ms = 1000 * sum(x.seconds for x in verdicts) / max(n, 1)
    t = Table(title=f"{path.name} on map {world.name}: {n} commands, offline reader")
    for col in ("verdict", "commands", "share"):
        t.add_column(col, justify="left" if col == "verdict" else "right")
    for v in VERDICTS:
        t.add_row(v, str(counts[v]), f"{100 * counts[v] / max(n, 1):.1f}%")
    console.print(t)
    console.print(f"translation: {ms:.2f} ms per command in-process (mean); "
                  f"{wall:.1f} s wall for the whole table, judging included", highlight=False)
    wanted = {"wrong": ("silently wrong",), "refused": ("refused", "crashed"),
              "all": VERDICTS}.get(show or "", ())
    for x in verdicts:
        if x.verdict in wanted:
            trace = " ".join("{" + ",".join(sorted(a)) + "}" for a in x.trace)
            console.print(f"[bold]{x.verdict}[/] line {x.row.line}: {x.row.text}\n"
                          f"  gold {x.row.ltl}\n  got  {x.produced}"
                          + (f"\n  differs on {trace}" if trace else ""), highlight=False,
                          soft_wrap=True)
    if markdown:
        lines = [f"Corpus `{path.name}`, map `{world.name}`, offline reader: {n} commands.", "",
                 "| verdict | commands | share |", "|---|---:|---:|"]
        lines += [f"| {v} | {counts[v]} | {100 * counts[v] / max(n, 1):.1f}% |" for v in VERDICTS]
        lines += ["", f"{ms:.2f} ms per command (mean, in-process)."]
        write_text_atomic(markdown, "\n".join(lines) + "\n")
    return 0 if counts["crashed"] == 0 else 1


def _note(r) -> str:
    """What went wrong in a case: the error, else the wrong nodes."""
    return r.error or ", ".join(n for n, ok in r.nodes.items() if not ok)


def _write_markdown(path: Path, mode: str, results, rows, cols, argv) -> None:
    cmd = " ".join(["python scripts/eval_translation.py", *(argv if argv is not None
                                                            else sys.argv[1:])])
    lines = [f"Mode: {mode}. Command: `{cmd}`", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    lines += ["", "| set | case | spec | nodes wrong / error |", "|---|---|---|---|"]
    for r in results:
        note = _note(r).replace("|", "\\|")
        verdict = "ok" if r.ok else "WRONG SPEC WRITTEN" if r.written else "failed loudly"
        lines.append(f"| {r.case.group} | {r.case.name} | {verdict} | {note} |")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
