"""``hltl translate``: the command-line face of the pipeline (the lead's ``cli.py`` wires it in).

    hltl translate "TEXT" | --file F | --outline F  --map M --agents r1,r2 -o SPEC
                   [--model M --base-url URL] [--record C | --replay C] [--rules]

Shows each stage as it runs, prints the tree with its formulas, and writes the spec only when
every verifier passed.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from hltl_env.errors import HLTLError, TranslationError

VerifyPlan = Callable[[Any], Any]


def add_translate_command(subparsers: Any, verify_plan: VerifyPlan | None = None
                          ) -> argparse.ArgumentParser:
    """Add ``translate`` to an argparse subparsers object. ``verify_plan(spec)`` is the semantic
    verifier (a planner call raising ``PlanError``); the handler is ``args.func(args)``."""
    p = subparsers.add_parser(
        "translate", help="instructions -> hierarchical LTL spec (LLM or offline)",
        description="Translate multi-sentence instructions into a hierarchical LTL spec: "
                    "decompose -> structure -> relations -> grounding -> verify.")
    p.add_argument("text", nargs="?", help="the instruction (or use --file / --outline)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--file", "-f", help="read the instruction from a file")
    src.add_argument("--outline", help="start from a numbered task outline (skips decompose; "
                                       "works offline with the rule-based stages)")
    p.add_argument("--map", "-m", help="map name or file (e.g. supermarket)")
    p.add_argument("--agents", "-a",
                   help="robots: 'r1,r2,r3', 'r1@dock,r2@packing' or a count '3' (start: dock)")
    p.add_argument("--propositions", help="YAML/JSON file {name: description} for a mapless spec")
    p.add_argument("-o", "--output", help="spec file to write (default: print the YAML)")
    p.add_argument("--name", help="spec name (default: the output file's stem)")
    p.add_argument("--model", help="model name at the endpoint (env HLTL_MODEL)")
    p.add_argument("--base-url", help="OpenAI-compatible endpoint, e.g. http://localhost:8000/v1 "
                                      "(key from OPENAI_API_KEY)")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per request (120)")
    p.add_argument("--max-retries", type=int, default=3, help="retries on 429/5xx (3)")
    p.add_argument("--attempts", type=int, default=3, help="answers per stage call (3)")
    p.add_argument("--rounds", type=int, default=3, help="verify/repair rounds (3)")
    p.add_argument("--no-structured", action="store_true",
                   help="never send a JSON schema (for servers without structured output)")
    cas = p.add_mutually_exclusive_group()
    cas.add_argument("--record", metavar="CASSETTE", help="record every exchange to a file")
    cas.add_argument("--replay", metavar="CASSETTE",
                     help="answer from a cassette (a file, or a shipped name: opp_task1 ...)")
    p.add_argument("--rules", action="store_true",
                   help="use the rule-based relations and lexical grounding even with an LLM")
    p.add_argument("--no-plan", action="store_true", help="skip the semantic (planner) verifier")
    p.set_defaults(func=run_translate, verify_plan=verify_plan)
    return p


def parse_agents(text: str | None, world: Any = None) -> dict[str, str | None]:
    """``"r1,r2"`` / ``"r1@dock"`` / ``"3"`` -> {agent: start region} (default start: dock)."""
    if not text:
        return {}
    default = "dock" if world is not None and "dock" in world.region_names else None
    if text.strip().isdigit():
        return {f"r{i}": default for i in range(1, int(text) + 1)}
    out: dict[str, str | None] = {}
    for item in text.split(","):
        name, _, start = item.strip().partition("@")
        if name:
            out[name] = start or default
    return out


def _read(path: str, what: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise TranslationError(f"cannot read the {what} {path}: {e.strerror}") from None


def run_translate(args: argparse.Namespace) -> int:
    """The handler: returns the exit code (0 written, 1 translation failed)."""
    from rich.console import Console

    err = Console(stderr=True)
    try:
        return _run(args, err)
    except HLTLError as e:
        err.print(f"[bold red]error:[/] {e}", highlight=False)
        err.print("nothing written.", style="dim")
        return 1


def _run(args: argparse.Namespace, err: Any) -> int:
    import os

    from rich.console import Console

    from hltl_env.nl.cassettes import cassette_args, resolve_cassette
    from hltl_env.nl.client import Cassette, CassetteLLM, OpenAIChat
    from hltl_env.nl.pipeline import translate, write_spec
    from hltl_env.world import load_map

    recorded: dict[str, Any] = {}
    llm = None
    if args.replay:
        path = resolve_cassette(args.replay)
        recorded = cassette_args(path)
        cas = Cassette.load(path)
        if args.model:
            cas.model = args.model
        llm = CassetteLLM(cas, "replay")
    elif args.model or args.base_url or args.record:
        model = args.model or os.environ.get("HLTL_MODEL")
        if not model:
            raise TranslationError("--model is needed to talk to an endpoint (or set HLTL_MODEL)")
        llm = OpenAIChat(model, args.base_url, timeout=args.timeout, max_retries=args.max_retries,
                         structured=False if args.no_structured else None)
        if args.record:
            cas = Cassette(resolve_cassette(args.record, must_exist=False), None, {})
            llm = CassetteLLM(cas, "record", llm, source=f"recorded from {model} at "
                                                        f"{args.base_url or 'api.openai.com'}")

    instruction = args.text or (_read(args.file, "instruction file") if args.file else "")
    outline = _read(args.outline, "outline") if args.outline else None
    if not instruction and outline is None:
        instruction = recorded.get("instruction", "")
    if not instruction and outline is None:
        raise TranslationError("give the instruction as TEXT, --file F or --outline F")
    map_name = args.map or recorded.get("map")
    world = load_map(map_name) if map_name else None
    agents = parse_agents(args.agents, world) if args.agents else dict(recorded.get("agents") or {})
    props = recorded.get("propositions")
    if args.propositions:
        props = yaml.safe_load(_read(args.propositions, "propositions file"))
    name = args.name or recorded.get("name") or (Path(args.output).stem if args.output else None)
    rules = "rules" if (args.rules or llm is None) else "llm"
    verify = None if args.no_plan else args.verify_plan

    def show(ev: Any) -> None:
        mark = "[green]ok[/]" if ev.ok else "[yellow]retry[/]" if ev.stage != "verify" else "[red]fail[/]"
        extra = f" [dim]{ev.message.splitlines()[0][:120]}[/]" if ev.message else ""
        err.print(f"  {ev.stage:<10} {ev.target:<14} attempt {ev.attempt} {mark}{extra}",
                  highlight=False)

    err.print(f"[bold]translate[/] ({'replay ' + str(args.replay) if args.replay else llm.model if llm else 'offline: outline + rules'})")
    tr = translate(instruction, outline=outline, world=world, agents=agents, propositions=props,
                   llm=llm, relations_by=rules, grounding_by=rules, name=name or "translated",
                   verify_plan=verify, max_attempts=args.attempts, max_rounds=args.rounds,
                   on_event=show)
    Console(stderr=True).print(render_translation(tr))
    if args.output:
        path = write_spec(tr, args.output)
        err.print(f"wrote [bold]{path}[/]")
    else:
        sys.stdout.write(yaml.safe_dump(tr.spec.to_dict(), sort_keys=False, width=100))
    return 0


def render_translation(tr: Any) -> Any:
    """A rich tree: each task with its node id, text and formula."""
    from rich.markup import escape
    from rich.tree import Tree

    def label(number: str) -> str:
        t = tr.tree[number]
        return (f"[bold]{t.node}[/] {escape(t.instruction)}\n"
                f"[cyan]{escape(tr.formulas[t.node])}[/]")

    root = Tree(label(tr.tree.root))
    nodes = {tr.tree.root: root}
    for t in tr.tree.preorder()[1:]:
        nodes[t.number] = nodes[tr.tree.parent_of(t.number)].add(label(t.number))
    return root


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (``python -m hltl_env.nl.command``) until the CLI wires it in."""
    parser = argparse.ArgumentParser(prog="hltl")
    sub = parser.add_subparsers(dest="command", required=True)
    add_translate_command(sub)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["add_translate_command", "parse_agents", "render_translation",
           "run_translate"]
