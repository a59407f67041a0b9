"""Shipped cassettes (``specs/cassettes/*.json``): the paper's tasks, replayable offline.

A cassette remembers the arguments it was recorded with (``args``: instruction, map, agents,
propositions, name), so ``hltl translate --replay opp_task1`` needs nothing else.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hltl_env import data
from hltl_env.errors import TranslationError, did_you_mean
from hltl_env.nl.client import LLM, Cassette

CASSETTE_DIR = data.data_dir("specs") / "cassettes"


def shipped_cassettes() -> list[str]:
    return sorted(p.stem for p in CASSETTE_DIR.glob("*.json"))


def resolve_cassette(name_or_path: str | Path, *, must_exist: bool = True) -> Path:
    """A cassette path as given, or the shipped cassette of that name."""
    p = Path(name_or_path)
    if p.is_file() or not must_exist:
        return p
    q = CASSETTE_DIR / f"{p.name}.json"
    if p.suffix == "" and q.is_file():
        return q
    raise TranslationError(f"no cassette {str(name_or_path)!r} "
                           f"{did_you_mean(str(name_or_path), shipped_cassettes())}")


def replay_args(spec_name: str) -> dict[str, Any]:
    """The translate arguments that reproduce a shipped spec: its instruction, map, agents."""
    from hltl_env.spec import load_spec

    gold = load_spec(spec_name)
    args: dict[str, Any] = {"name": gold.name, "instruction": gold.instruction,
                            "agents": {a: g.start for a, g in gold.agents.items()}}
    if gold.map:
        args["map"] = gold.map
    if gold.propositions:
        args["propositions"] = {p: {"description": q.description}
                                for p, q in gold.propositions.items()}
    return args


def run_replay(llm: LLM, args: dict[str, Any], **kwargs: Any):
    """Translate with the recorded arguments (``kwargs`` go to :func:`translate`)."""
    from hltl_env.nl.pipeline import translate
    from hltl_env.world import load_map

    world = load_map(args["map"]) if args.get("map") else None
    return translate(args.get("instruction", ""), world=world, agents=args.get("agents") or {},
                     propositions=args.get("propositions"), llm=llm,
                     name=args.get("name", "translated"), **kwargs)


def cassette_args(path: str | Path) -> dict[str, Any]:
    return dict(Cassette.load(path).meta.get("args") or {})
