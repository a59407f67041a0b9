"""``hltl translate``: the command-line face of the pipeline (the lead's ``cli.py`` wires it in).

    hltl translate "TEXT" | --file F | --outline F  --map M --agents r1,r2 -o SPEC
                   [--model M --base-url URL] [--record C | --replay C] [--rules] [--show-outline]

Without an endpoint, free text goes through the rule-based splitter (``hltl_env.nl.splitter``)
into a numbered outline and then through the same offline reader as ``--outline``; with one, the
LLM decomposes it. Offline, a word the reader does not understand stops the translation and is
named ("could not read '(last)' in task 1.3"): nothing is dropped silently.

Shows each stage as it runs, prints the tree with its formulas, and writes the spec only when
every verifier passed: atomically (``hltl_env.files``: temporary file + rename, the user's
umask), after checking before any LLM call that ``-o`` can be written. Input files are read up
to ``MAX_INPUT_BYTES``; a propositions file is YAML without aliases; numbers are range-checked
by argparse.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from hltl_env.argtypes import int_in, seconds_up_to
from hltl_env.errors import HLTLError, TranslationError
from hltl_env.world import yamlsafe

VerifyPlan = Callable[[Any], Any]

MAX_INPUT_BYTES = 1 << 20  # an instruction, outline or propositions file: 1 MiB
MAX_AGENTS = 100  # --agents N
MAX_RETRIES = 20
MAX_ROUNDS = 50
MAX_TIMEOUT = 3600.0


def add_translate_command(subparsers: Any, verify_plan: VerifyPlan | None = None
                          ) -> argparse.ArgumentParser:
    """Add ``translate`` to an argparse subparsers object. ``verify_plan(spec)`` is the semantic
    verifier (a planner call raising ``PlanError``); the handler is ``args.func(args)``."""
    p = subparsers.add_parser(
        "translate", help="instructions -> hierarchical LTL spec (LLM or offline)",
        description="Translate multi-sentence instructions into a hierarchical LTL spec: "
                    "decompose -> structure -> relations -> grounding -> verify.",
        epilog="examples:\n"
               "  hltl translate --replay opp_task2 --map supermarket --agents r1 "
               "-o out/task2.yaml   # offline\n"
               "  hltl translate -f instruction.txt --map supermarket --agents r1,r2,r3 "
               "--base-url http://localhost:8000/v1 --model qwen -o specs/mine.yaml\n"
               "  hltl translate --outline outline.txt --map supermarket --agents 2 --rules\n"
               "  hltl translate \"Robot_1 goes to the pharmacy, then to the checkout.\" "
               "--map supermarket --agents r1 --show-outline   # offline splitter",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("text", nargs="?", help="the instruction (or use --file / --outline)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--file", "-f", help="read the instruction from a file")
    src.add_argument("--outline", help="start from a numbered task outline (skips decompose; "
                                       "works offline with the rule-based stages)")
    p.add_argument("--map", "-m", help="map name or file (default: the shipped supermarket, "
                                       "unless --propositions or a cassette says otherwise)")
    p.add_argument("--agents", "-a",
                   help="robots: 'r1,r2,r3', 'r1@dock,r2@packing' or a count '3' (start: dock; "
                        "default: the robots the text names, or r1 for 'the robot')")
    p.add_argument("--propositions", help="YAML/JSON file {name: description} for a mapless spec")
    p.add_argument("-o", "--output", help="spec file to write (default: print the YAML)")
    p.add_argument("--name", help="spec name (default: the output file's stem)")
    p.add_argument("--model", help="model name at the endpoint (env HLTL_MODEL)")
    p.add_argument("--base-url", help="OpenAI-compatible endpoint, e.g. http://localhost:8000/v1 "
                                      "(key from OPENAI_API_KEY)")
    p.add_argument("--timeout", type=seconds_up_to(MAX_TIMEOUT), default=120.0,
                   help="deadline in seconds of one LLM call, its retries included (120)")
    p.add_argument("--max-retries", type=int_in(0, MAX_RETRIES), default=3,
                   help=f"retries on 429/5xx/dropped connections within the deadline, 0 to "
                        f"{MAX_RETRIES} (3)")
    p.add_argument("--attempts", type=int_in(1, MAX_RETRIES), default=3,
                   help=f"answers per stage call, 1 to {MAX_RETRIES} (3)")
    p.add_argument("--rounds", type=int_in(1, MAX_ROUNDS), default=3,
                   help=f"verify/repair rounds, 1 to {MAX_ROUNDS} (3)")
    p.add_argument("--no-structured", action="store_true",
                   help="never send a JSON schema (for servers without structured output)")
    cas = p.add_mutually_exclusive_group()
    cas.add_argument("--record", metavar="CASSETTE", help="record every exchange to a file")
    cas.add_argument("--replay", metavar="CASSETTE",
                     help="answer from a cassette (a file, or a shipped name: opp_task1 ...)")
    p.add_argument("--rules", action="store_true",
                   help="use the rule-based relations and lexical grounding even with an LLM")
    p.add_argument("--no-plan", action="store_true", help="skip the semantic (planner) verifier")
    p.add_argument("--show-outline", action="store_true",
                   help="print the numbered outline the reader worked from (the splitter's or "
                        "the LLM's)")
    p.set_defaults(func=run_translate, verify_plan=verify_plan)
    return p


def parse_agents(text: str | None, world: Any = None) -> dict[str, str | None]:
    """``"r1,r2"`` / ``"r1@dock"`` / ``"3"`` -> {agent: start region} (default start: dock)."""
    if not text:
        return {}
    default = "dock" if world is not None and "dock" in world.region_names else None
    if text.strip().isascii() and text.strip().isdigit():      # '²'.isdigit() is True
        n = int(text.strip()) if len(text.strip()) < 8 else MAX_AGENTS + 1
        if not 1 <= n <= MAX_AGENTS:
            raise TranslationError(f"--agents {text.strip()}: a count of robots must be 1 to "
                                   f"{MAX_AGENTS}")
        return {f"r{i}": default for i in range(1, n + 1)}
    out: dict[str, str | None] = {}
    for item in text.split(","):
        name, _, start = item.strip().partition("@")
        if name and not re.fullmatch(r"[a-z][a-z0-9_]*", name):
            raise TranslationError(f"--agents: {name[:20]!r} is not a robot name (names like "
                                   "r1, r2; or a count such as 3)")
        if name in out:
            raise TranslationError(f"--agents: robot {name!r} is named twice")
        if name:
            out[name] = start or default
    if not out:
        raise TranslationError(f"--agents {text!r}: no robot names (give 'r1,r2', "
                               "'r1@dock' or a count)")
    if len(out) > MAX_AGENTS:
        raise TranslationError(f"--agents: {len(out)} robots, at most {MAX_AGENTS}")
    return out


def _read(path: str, what: str) -> str:
    """A user's input file as text: at most ``MAX_INPUT_BYTES``, UTF-8."""
    try:
        with Path(path).open("rb") as fh:
            data = fh.read(MAX_INPUT_BYTES + 1)
    except OSError as e:
        raise TranslationError(f"cannot read the {what} {path}: {e.strerror}") from None
    if len(data) > MAX_INPUT_BYTES:
        raise TranslationError(f"the {what} {path} is larger than {MAX_INPUT_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise TranslationError(f"the {what} {path} is not UTF-8 text (byte {e.start})") from None


def _propositions(path: str) -> dict[str, Any]:
    """The ``--propositions`` file: a mapping of names to descriptions."""
    text = _read(path, "propositions file")
    try:
        _, data = yamlsafe.load(text)        # no aliases, duplicate keys or huge integers
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e)
        raise TranslationError(f"{path}{where}: not valid YAML/JSON: {problem}") from None
    except RecursionError:
        raise TranslationError(f"{path}: nested too deeply") from None
    if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
        raise TranslationError(f"{path}: a propositions file must map names to descriptions "
                               "({name: description})")
    return data


def _spec_text(spec: Any) -> str:
    return yaml.safe_dump(spec.to_dict(), sort_keys=False, allow_unicode=True, width=100)


def run_translate(args: argparse.Namespace) -> int:
    """The handler: returns the exit code (0 written, 1 translation failed)."""
    from rich.console import Console

    err = Console(stderr=True)
    try:
        return _run(args, err)
    except HLTLError as e:
        from rich.markup import escape

        err.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True)
        kept = getattr(args, "record", None)
        if kept and Path(kept).is_file():
            err.print(f"no spec written; the exchanges so far are in the cassette {kept}",
                      style="dim", highlight=False)
        else:
            err.print("nothing written.", style="dim")
        return 1


def _run(args: argparse.Namespace, err: Any) -> int:
    import os

    from rich.console import Console

    from hltl_env.files import check_writable, write_text_atomic
    from hltl_env.nl.cassettes import cassette_args, resolve_cassette
    from hltl_env.nl.client import Cassette, CassetteLLM, OpenAIChat
    from hltl_env.nl.pipeline import infer_agents, is_single_robot_command, translate
    from hltl_env.world import load_map

    if args.output:
        check_writable(args.output)  # before any LLM call
    if args.record:
        check_writable(args.record)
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
    props = recorded.get("propositions")
    if args.propositions:
        props = _propositions(args.propositions)
    map_name = args.map or recorded.get("map") or (None if props else "supermarket")
    world = load_map(map_name) if map_name else None
    agents = parse_agents(args.agents, world) if args.agents else dict(recorded.get("agents") or {})
    if not agents:
        agents = infer_agents(instruction or outline or "", world)
    name = args.name or recorded.get("name") or (Path(args.output).stem if args.output else None)
    rules = "rules" if (args.rules or llm is None) else "llm"
    verify = None if args.no_plan else args.verify_plan

    def show(ev: Any) -> None:
        again = llm is not None and ev.stage != "verify"    # offline stages are not retried
        mark = "[green]ok[/]" if ev.ok else "[yellow]retry[/]" if again else "[red]fail[/]"
        extra = f" [dim]{ev.message.splitlines()[0][:120]}[/]" if ev.message else ""
        err.print(f"  {ev.stage:<10} {ev.target:<14} attempt {ev.attempt} {mark}{extra}",
                  highlight=False)

    offline = ("offline: outline + rules" if outline is not None else
               "offline: grammar reader" if is_single_robot_command(instruction) else
               "offline: grammar reader, else splitter + rules")
    err.print(f"[bold]translate[/] ({'replay ' + str(args.replay) if args.replay else llm.model if llm else offline})")
    tr = translate(instruction, outline=outline, world=world, agents=agents, propositions=props,
                   llm=llm, relations_by=rules, grounding_by=rules, name=name or "translated",
                   verify_plan=verify, max_attempts=args.attempts, max_rounds=args.rounds,
                   on_event=show)
    if args.show_outline:
        from rich.markup import escape

        err.print("[bold]outline[/]\n" + escape(tr.outline.rstrip("\n")), highlight=False)
    Console(stderr=True).print(render_translation(tr))
    if args.output:
        path = write_text_atomic(args.output, _spec_text(tr.spec))
        err.print(f"wrote [bold]{path}[/]")
    else:
        sys.stdout.write(_spec_text(tr.spec))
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
