"""Graph-policy weights as one safetensors file, and the pretrained ones the package ships.

A checkpoint that a user or the package hands to ``hltl run`` should not be able to run code,
so the shipped multi-task policies are *weights only*: a ``.safetensors`` file (tensors and a
string header, nothing executable) whose header metadata ``hltl`` holds, as JSON, what
``MODEL.json`` holds for a training run (learner, env kwargs, node bound, team) plus the net's
settings and layout. ``export_weights`` writes one from a trained graph policy;
``read_weights`` rebuilds the net from it without Stable-Baselines3.

``load_pretrained("multitask", map=...)`` loads the package's policy for that map from
``hltl_env/data/models/multitask-<map>.safetensors``; ``hltl run SPEC --policy
pretrained:multitask`` does the same with the spec's (or ``--map``'s) map.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from hltl_env.errors import HLTLError
from hltl_env.rl.checkpoint import CheckpointError
from hltl_env.rl.graph_policy import GraphLayout, GraphNet, graph_space

MODELS_DIR = Path(__file__).resolve().parent.parent / "data" / "models"
PREFIX = "pretrained:"
FORMAT = 1
SUFFIX = ".safetensors"


@dataclass
class GraphWeights:
    """A graph net rebuilt from weights: ``net`` (eval mode), ``meta`` (the header's settings),
    ``observation_space`` (the graph space of its shapes, node bound ``env.max_nodes``) and
    ``path``. Anything that drives a graph policy by its ``.net`` drives it."""

    net: GraphNet
    meta: dict[str, Any]
    observation_space: Any
    path: Path


def pretrained_names() -> list[str]:
    """``name-map`` stems of the shipped weight files."""
    return sorted(p.name[:-len(SUFFIX)] for p in MODELS_DIR.glob(f"*{SUFFIX}"))


def pretrained_file(name: str, map: str) -> Path:
    """The shipped weights of policy ``name`` for ``map``, or an error listing what ships."""
    p = MODELS_DIR / f"{name}-{map}{SUFFIX}"
    if not p.is_file():
        have = ", ".join(f"{PREFIX}{n.rsplit('-', 1)[0]} (map {n.rsplit('-', 1)[1]})"
                         for n in pretrained_names()) or "none"
        raise HLTLError(f"no pretrained policy {name!r} for map {map!r} (shipped: {have})")
    return p


def export_weights(policy: Any, meta: dict[str, Any], out: str | Path) -> Path:
    """Write ``policy.net``'s weights and ``meta`` (the run's ``MODEL.json`` content; the net's
    width, rounds and layout are added) to ``out`` (``.safetensors``), atomically."""
    from safetensors.torch import save

    from hltl_env.files import write_bytes_atomic

    net = policy.net
    header = {k: v for k, v in meta.items() if k not in ("curve",)}
    header.update(format=FORMAT, learner="graph_ppo", d=int(net.d),
                  layers=len(net.tree), layout=asdict(net.layout))
    state = {k: v.detach().contiguous().clone() for k, v in net.state_dict().items()}
    out = Path(out).with_suffix(SUFFIX)
    write_bytes_atomic(out, save(state, metadata={"hltl": json.dumps(header, default=float)}))
    return out


def read_meta(path: str | Path) -> dict[str, Any]:
    """The ``hltl`` header of a weights file (no tensors read)."""
    from safetensors import SafetensorError, safe_open

    path = Path(path)
    try:
        with safe_open(str(path), framework="pt") as f:
            raw = (f.metadata() or {}).get("hltl")
    except (SafetensorError, OSError, ValueError) as e:
        raise CheckpointError(f"{path}: not a safetensors weights file ({e})") from None
    if raw is None:
        raise CheckpointError(f"{path}: a safetensors file without the 'hltl' header "
                              "(write it with hltl_env.rl.pretrained.export_weights)")
    try:
        meta = json.loads(raw)
    except ValueError as e:
        raise CheckpointError(f"{path}: its 'hltl' header is not JSON ({e})") from None
    from hltl_env.rl.policies import check_meta

    check_meta(meta, f"{path} (header 'hltl')")
    for key, kind in (("format", int), ("d", int), ("layers", int), ("layout", dict)):
        if not isinstance(meta.get(key), kind) or isinstance(meta.get(key), bool):
            raise CheckpointError(f"{path}: header key {key!r} must be a {kind.__name__}, "
                                  f"got {meta.get(key)!r}")
    if meta["format"] != FORMAT:
        raise CheckpointError(f"{path}: weights format {meta['format']}, this version reads "
                              f"format {FORMAT}")
    return meta


def read_weights(path: str | Path) -> GraphWeights:
    """The graph net of a weights file (``export_weights``); shapes checked against the header's
    layout before loading, so a file of another net is a one-line error."""
    from safetensors.torch import load_file

    path = Path(path)
    meta = read_meta(path)
    try:
        layout = GraphLayout(**{k: int(v) for k, v in meta["layout"].items()})
        net = GraphNet(layout, meta["d"], meta["layers"])
    except (TypeError, ValueError, HLTLError) as e:
        raise CheckpointError(f"{path}: header layout {meta['layout']} does not make a graph "
                              f"net ({e})") from None
    state = load_file(str(path))
    want = net.state_dict()
    bad = sorted(set(want) ^ set(state)) or [k for k in want if want[k].shape != state[k].shape]
    if bad:
        raise CheckpointError(f"{path}: its tensors do not fit the net of its header (first: "
                              f"{bad[0]}); the file was written by another version")
    net.load_state_dict(state)
    net.eval()
    L = layout
    space = graph_space(int(meta["env"]["max_nodes"]), L.robots, L.regions, L.node_features,
                        L.robot_features)
    return GraphWeights(net, meta, space, path)


def load_pretrained(name: str = "multitask", map: str = "supermarket_regions") -> GraphWeights:
    """The package's pretrained ``name`` policy for ``map`` (weights only, no pickle)."""
    return read_weights(pretrained_file(str(name), str(map)))


def is_weights_file(path: str | Path) -> bool:
    return str(path).endswith(SUFFIX)
