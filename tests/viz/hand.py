"""Hand-written specs and paths for the activation tests, independent of the shipped specs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

# Hand-written specs for the activation tests, so they do not depend on the shipped formulas:
# "seq" is "t1_1, then t1_2" (t1_2 inactive until t1_1 is done); "either" is "t1_1 or t1_2"
# (when t1_2 is done the root is, and t1_1's subtree is reset to inactive); "veto" is "no outdoor
# before furniture" (t1_2 is active at once, as a veto: visiting outdoor first fails t1).
HAND_SPECS = {
    "seq": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F furniture_r1", "t1_2": "F outdoor_r1"},
    "either": {"t1": "F t1_1 | F t1_2", "t1_1": "F(t1_1_1 & F t1_1_2)",
               "t1_1_1": "F furniture_r1", "t1_1_2": "F pet_r1", "t1_2": "F outdoor_r1"},
    "veto": {"t1": "!t1_2 U t1_1", "t1_1": "F furniture_r1", "t1_2": "F outdoor_r1"},
}


def write_spec(path: Path, name: str, nodes: dict[str, str]) -> Path:
    body = "".join(f'  {n}: "{f}"\n' for n, f in nodes.items())
    path.write_text(f"name: {name}\nmap: supermarket\nagents: {{r1: {{start: dock}}}}\n"
                    f"root: t1\nnodes:\n{body}", encoding="utf-8")
    return path


def walk(world: Any, *regions: str) -> list[int]:
    """A path through the given regions' first nodes along shortest paths."""
    import networkx as nx

    nodes = [world.regions[r][0] for r in regions]
    path = [int(nodes[0])]
    for a, b in zip(nodes, nodes[1:], strict=False):
        path += [int(v) for v in nx.shortest_path(world.graph, int(a), int(b))[1:]]
    return path
