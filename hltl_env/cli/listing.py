"""``hltl list``: what ships -- specs, maps, env ids, pretrained models."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.table import Table

from hltl_env import data
from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter

MODELS_DIR = Path(__file__).resolve().parent.parent / "data" / "models"


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "list", help="list the shipped specs, maps, env ids and pretrained models",
        description="List what the package ships: specs (name, map, robots, nodes), maps "
                    "(nodes, regions), the registered env ids (what each fixes) and the "
                    "pretrained models.",
        epilog="examples:\n  hltl list\n  hltl list | grep Regions",
        formatter_class=HelpFormatter)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hltl_env.envs import ENV_ID, SAMPLED_IDS, TASK_IDS
    from hltl_env.spec import load_spec
    from hltl_env.world import load_map

    specs = Table(title="specs (spec=NAME, hltl plan NAME)", title_justify="left")
    for col in ("name", "map", "robots", "nodes", "levels"):
        specs.add_column(col)
    for name in data.shipped("specs"):
        s = load_spec(name)
        specs.add_row(name, s.map or "-", " ".join(s.agent_ids) or "-", str(len(s.node_ids)),
                      str(s.depth))
    maps = Table(title="maps (map=NAME)", title_justify="left")
    for col in ("name", "nodes", "capacity", "regions"):
        maps.add_column(col)
    for name in data.shipped("maps"):
        w = load_map(name)
        maps.add_row(name, str(w.num_nodes), "1 per node" if w.capacity.any() else "-",
                     " ".join(w.region_names))
    ids = Table(title="env ids (gym.make(ID), gym.make_vec(ID, num_envs=N, "
                      "vectorization_mode='vector_entry_point'))", title_justify="left")
    ids.add_column("id", no_wrap=True)
    for col in ("spec", "map"):
        ids.add_column(col)
    ids.add_row(ENV_ID, "spec= (required)", "the spec's, or map=")
    for env_id, kw in TASK_IDS.items():
        ids.add_row(env_id, kw["spec"], kw["map"])
    for env_id, kw in SAMPLED_IDS.items():
        ids.add_row(env_id, f"sampled at every reset, level {kw['level']}", kw["map"])
    models = Table(title="pretrained models (hltl_env/data/models)", title_justify="left")
    models.add_column("file")
    models.add_column("MB", justify="right")
    files = sorted(p for p in MODELS_DIR.glob("*") if p.is_file()) if MODELS_DIR.is_dir() else []
    for p in files:
        models.add_row(p.name, f"{p.stat().st_size / 1e6:.1f}")
    for t in (specs, maps, ids):
        output.console.print(t)
    if files:
        output.console.print(models)
    else:
        output.console.print("pretrained models: none shipped")
    return 0
