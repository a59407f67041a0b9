"""Which nodes of a spec run where: per DFA state the children that are active (relevant,
docs/semantics.md, rule 5), and the nodes active before letter 0 (rule 2). Read from the
spec alone (not ``CompiledSpec``, which refuses unbound roles), for showing a spec."""

from __future__ import annotations

from hltl_env.logic import translate
from hltl_env.spec.model import Spec
from hltl_env.spec.monitor import node_relevance


def active_children(spec: Spec, semantics: str = "activation") -> dict[str, list[list[str]]]:
    """Per node: for every state of its DFA, the children active (relevant) there, in the
    order of the DFA's propositions -- ``CompiledSpec.relevant``. Under ``"event"`` every
    child, always. Leaves map to lists of empty lists."""
    relevant, kids = [], []
    for n in spec.node_ids:
        dfa = translate(spec.formulas[n])
        ks = [(1 << i, ap) for i, ap in enumerate(dfa.aps) if ap in spec.nodes]
        relevant.append(node_relevance(dfa, sum(b for b, _ in ks), semantics))
        kids.append(ks)
    return {n: [[c for b, c in kids[k] if r & b] for r in relevant[k]]
            for k, n in enumerate(spec.node_ids)}


def active_at_start(spec: Spec, semantics: str = "activation") -> set[str]:
    """The nodes active before letter 0 is read: the root, and down from it every child
    relevant in its active parent's initial DFA state (rule 2); every node under ``event``."""
    if semantics != "activation":
        return set(spec.node_ids)
    rel = active_children(spec, semantics)
    out, todo = set(), [spec.root]
    while todo:
        n = todo.pop()
        out.add(n)
        todo += rel[n][0] if rel[n] else []
    return out
