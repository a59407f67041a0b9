"""Split a spec into independent parts: root conjuncts that share no robot and no child.

``F a & F b`` over disjoint robots is done when both parts are done, and either part's plan is
unaffected by the other's robots. Each part becomes a sub-spec (same root id, its conjuncts, the
subtrees they mention); the planners solve parts separately and the joined plan is replayed
through the full spec's monitor like any other.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from hltl_env.logic import And, Formula
from hltl_env.spec import Spec, validate


def conjuncts(f: Formula) -> list[Formula]:
    return list(f.args) if f.op == "&" else [f]


def split(spec: Spec, world: Any, agent_of_atom: dict[str, int]) -> list[Spec]:
    """Independent sub-specs (one when the root does not split)."""
    root = spec.root
    parts = conjuncts(spec.formulas[root])
    if len(parts) < 2:
        return [spec]
    nodes = set(spec.node_ids)

    def subtree(n: str) -> set[str]:
        out, todo = set(), [n]
        while todo:
            x = todo.pop()
            out.add(x)
            todo.extend(spec.children[x])
        return out

    keys: list[set] = []
    for c in parts:
        k: set = set()
        for ap in c.aps:
            if ap in nodes:
                k.add(("node", ap))
                for x in subtree(ap):
                    for a in spec.atoms(x):
                        k.add(("agent", agent_of_atom.get(a, a)))
            else:
                k.add(("agent", agent_of_atom.get(ap, ap)))
        keys.append(k)
    # union-find over conjuncts sharing a key
    group = list(range(len(parts)))

    def find(x: int) -> int:
        while group[x] != x:
            group[x] = group[group[x]]
            x = group[x]
        return x

    for i in range(len(parts)):
        for j in range(i + 1, len(parts)):
            if keys[i] & keys[j]:
                group[find(i)] = find(j)
    groups: dict[int, list[int]] = {}
    for i in range(len(parts)):
        groups.setdefault(find(i), []).append(i)
    if len(groups) < 2:
        return [spec]
    out = []
    for members in groups.values():
        f = And(*(parts[i] for i in members))
        keep = {root}
        for i in members:
            for ap in parts[i].aps:
                if ap in nodes:
                    keep |= subtree(ap)
        sub_nodes = {n: (str(f) if n == root else spec.nodes[n]) for n in spec.node_ids
                     if n in keep}
        sub = replace(spec, nodes=sub_nodes, source=None, lines={})
        out.append(validate(sub, world))
    return out


def agent_of_atom(spec: Spec) -> dict[str, Any]:
    """Atom -> the agent it depends on (``"*"`` for propositions any agent can make true)."""
    out: dict[str, Any] = {}
    agents = sorted(spec.agents, key=len, reverse=True)
    for a in spec.atomic_propositions:
        if a in spec.propositions:
            p = spec.propositions[a]
            out[a] = p.agents[0] if p.agents and len(p.agents) == 1 else "*"
            continue
        for x in agents:
            if a.endswith("_" + x):
                out[a] = x
                break
    return out


def join(parts: list[dict[str, list[int]]], agents: tuple[str, ...],
         starts: dict[str, int]) -> dict[str, list[int]]:
    """Merge per-part paths (a robot moves in at most one part); pad with its last node."""
    T = max((len(p) for part in parts for p in part.values()), default=1)
    out = {}
    for a in agents:
        moving = [part[a] for part in parts if a in part and len(set(part[a])) > 1]
        p = moving[0] if moving else [starts[a]]
        out[a] = list(p) + [p[-1]] * (T - len(p))
    return out
