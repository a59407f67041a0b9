"""Generator of larger order-picking specs (n robots, k orders, partial orders, cooperative
pick-ups) for scale tests and benchmarks.

Order ``j`` has two leaves and two robots ``A = r(2j-1)``, ``B = r(2j)`` (robots are reused
round-robin when there are fewer than ``2k``): ``A`` picks in one section, ``B`` in another --
or, for a cooperative order, ``A`` and ``B`` pick there together (``F(sec_A & sec_B)``). The
order node is either a sequence (``F(o_1 & F o_2)``) or "any order" (``F o_1 & F o_2``).
The root asks for every order through a tree of wave nodes (at most ``fanout`` children each,
as a node's automaton grows exponentially with its children); with probability ``precedence``
an order (or wave) must be finished before its next sibling (``F(o_j & F o_j+1)``), which
couples their robots.

>>> spec = generate(30, 30, seed=0)      # 30 robots, 30 leaves (15 orders)
>>> sum(1 for n in spec["nodes"] if "_" in n)   # leaves o<j>_1, o<j>_2
30
"""

from __future__ import annotations

from typing import Any

import numpy as np

SECTIONS = ("grocery", "health", "outdoor", "pet", "furniture", "electronics")


def generate(n_robots: int, n_leaves: int, *, coop: float = 0.2, precedence: float = 0.2,
             sequence: float = 0.5, seed: int | None = 0, map: str = "supermarket",
             sections: tuple[str, ...] = SECTIONS, fanout: int = 3) -> dict[str, Any]:
    """A spec dict (``load_spec`` reads it) with ``n_leaves`` leaves (rounded up to even)."""
    if n_robots < 1 or n_leaves < 1:
        raise ValueError("need at least one robot and one leaf")
    rng = np.random.default_rng(seed)
    k = (n_leaves + 1) // 2
    robots = [f"r{i + 1}" for i in range(n_robots)]
    nodes: dict[str, str] = {}
    parts = []
    for j in range(k):
        a = robots[(2 * j) % n_robots]
        b = robots[(2 * j + 1) % n_robots]
        s1, s2 = rng.choice(len(sections), size=2, replace=False)
        o = f"o{j + 1}"
        nodes[f"{o}_1"] = f"F {sections[s1]}_{a}"
        if a != b and rng.random() < coop:
            nodes[f"{o}_2"] = f"F({sections[s2]}_{a} & {sections[s2]}_{b})"
        else:
            nodes[f"{o}_2"] = f"F {sections[s2]}_{b}"
        nodes[o] = (f"F({o}_1 & F {o}_2)" if rng.random() < sequence
                    else f"F {o}_1 & F {o}_2")
        parts.append(o)
    # the root asks for every order through a tree of "wave" nodes of at most ``fanout``
    # children (a node's automaton is exponential in its children); inside a wave, with
    # probability ``precedence`` an order must be finished before the next one
    ordered: dict[str, str] = {}
    level, n = parts, 0
    waves: dict[str, str] = {}
    while len(level) > fanout:
        nxt = []
        for g in range(0, len(level), fanout):
            n += 1
            w = f"w{n}"
            waves[w] = _conj(level[g:g + fanout], rng, precedence)
            nxt.append(w)
        level = nxt
    ordered["t"] = _conj(level, rng, precedence)
    ordered.update(waves)
    for j in range(k):
        o = f"o{j + 1}"
        ordered[o] = nodes[o]
        ordered[f"{o}_1"] = nodes[f"{o}_1"]
        ordered[f"{o}_2"] = nodes[f"{o}_2"]
    return {
        "name": f"opp_gen_{n_robots}r_{2 * k}l_s{seed}",
        "instruction": f"Generated order picking: {n_robots} robots, {k} orders.",
        "map": map,
        "agents": {r: {"start": s} for r, s in zip(robots, _starts(n_robots, map), strict=True)},
        "root": "t",
        "nodes": ordered,
    }


ROOM = (("dock", 24), ("packing", 16)) + tuple((sec, 10) for sec in SECTIONS)  # grid cells


def _starts(n: int, map: str) -> list[str]:
    """Start region of each robot: the dock; on the grid (one robot per cell) the robots the
    dock has no room for start in the packing area, then in the sections (up to 100 robots)."""
    if map != "supermarket":
        return ["dock"] * n
    out = [region for region, room in ROOM for _ in range(room)]
    if n > len(out):
        raise ValueError(f"the grid has start room for {len(out)} robots, not {n}")
    return out[:n]


def _conj(children: list[str], rng: np.random.Generator, precedence: float) -> str:
    terms, j = [], 0
    while j < len(children):
        if j + 1 < len(children) and rng.random() < precedence:
            terms.append(f"F({children[j]} & F {children[j + 1]})")
            j += 2
        else:
            terms.append(f"F {children[j]}")
            j += 1
    return " & ".join(terms)
