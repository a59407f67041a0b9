"""Helpers for env tests: cached env cores, shortest-path scripts, step-by-step comparisons."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from functools import cache
from typing import Any

import networkx as nx
import numpy as np

from hltl_env.envs import MarketCore
from hltl_env.world import load_map

SPECS = ("opp_task1", "opp_task2", "opp_task3")
MAPS = ("supermarket", "supermarket_regions")
COMBOS = [(s, m) for s in SPECS for m in MAPS]
SEMANTICS = ("activation", "event")

# small specs written here, so that tests of the env's semantics do not follow the shipped
# specs' formulas: a sequence, an alternative with a sub-sequence, and a veto
INLINE = {
    "seq": {"name": "seq", "map": "supermarket",
            "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}}, "root": "t1",
            "nodes": {"t1": "F(t1_1 & F t1_2) & F t1_3",
                      "t1_1": "F grocery_r1", "t1_2": "F(pet_r1 & F packing_r1)",
                      "t1_3": "F t1_3_1 | F t1_3_2", "t1_3_1": "F outdoor_r2",
                      "t1_3_2": "F(health_r2 & X F electronics_r2)"}},
    "veto": {"name": "veto", "map": "supermarket",
             "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}}, "root": "t1",
             "nodes": {"t1": "F t1_1 | F t1_2", "t1_1": "!pet_r1 U packing_r1",
                       "t1_2": "!pet_r2 U packing_r2"}},
}


# the grid without node capacities: scripts that walk one robot through the cells of others
UNLIMITED = "supermarket/unlimited"


@cache
def world(map: str) -> Any:
    """A shipped map by name, or ``UNLIMITED``."""
    if map != UNLIMITED:
        return load_map(map)
    w = load_map("supermarket")
    return dataclasses.replace(w, capacity=np.zeros_like(w.capacity))


@cache
def core(spec: str = "opp_task1", map: str = "supermarket", **kwargs: Any) -> MarketCore:
    """One shared (immutable) core per configuration: building one compiles the spec
    (a shipped spec name, or a key of ``INLINE``); ``map`` a shipped name or ``UNLIMITED``."""
    return MarketCore(INLINE.get(spec, spec), map=world(map), **kwargs)


def path_to_region(world, src: int, region: str) -> list[int]:
    """A shortest path from ``src`` into ``region`` through no region but the target and the
    one being left (so a script fires only the events it means to); nearest cell, ties by index."""
    ok = {region, *world.regions_of(src)}
    free = [v for v in range(world.num_nodes) if set(world.regions_of(v)) <= ok]
    sub = world.graph.subgraph(free)
    paths = nx.single_source_shortest_path(sub, src)
    goals = [v for v in world.regions[region].tolist() if v in paths]
    assert goals, f"{region} unreachable from {world.node_names[src]} avoiding other regions"
    best = min(goals, key=lambda v: (len(paths[v]), v))
    return paths[best]


def action_to(world, v: int, u: int) -> int:
    """The neighbour-mode action that moves from ``v`` to its neighbour ``u``."""
    if u == v:
        return 0
    return int(np.flatnonzero(world.neighbors[v] == u)[0]) + 1


def run_phases(env, phases: list[Mapping[str, str]], out: list | None = None) -> list:
    """Drive a joint env (neighbour actions) through ``phases``: in each phase every named agent
    walks into its region (others stay), all at once; a phase ends when every walker arrived.
    Returns ``[(reward, terminated, truncated, info), ...]``; stops at termination."""
    u = env.unwrapped
    world, agents = u.world, list(u.agent_ids)
    out = [] if out is None else out
    for phase in phases:
        pos = u.positions
        paths = {a: path_to_region(world, pos[agents.index(a)], r) for a, r in phase.items()}
        for k in range(1, max(len(p) for p in paths.values())):
            pos = u.positions
            act = [0] * len(agents)
            for a, p in paths.items():
                i = agents.index(a)
                if k < len(p):
                    act[i] = action_to(world, pos[i], p[k])
            _, r, term, trunc, info = env.step(np.array(act))
            out.append((r, term, trunc, info))
            if term or trunc:
                return out
    return out


def stay(env, n: int, out: list | None = None) -> list:
    out = [] if out is None else out
    for _ in range(n):
        _, r, term, trunc, info = env.step(np.zeros(len(env.unwrapped.agent_ids), dtype=int))
        out.append((r, term, trunc, info))
    return out


def assert_same(a: Any, b: Any, where: str = "") -> None:
    """Exact equality of nested dict/list/array data, with a useful message."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{where}: keys {a.keys()} {b}"
        for k in a:
            assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list | tuple) and not isinstance(b, np.ndarray):
        assert type(a) is type(b) and len(a) == len(b), f"{where}: {a!r} != {b!r}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.dtype == b.dtype and a.shape == b.shape, f"{where}: {a.dtype}{a.shape} " \
            f"vs {b.dtype}{b.shape}"
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), f"{where}: {a} != {b}"
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"
