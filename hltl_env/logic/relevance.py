"""Which event propositions make a difference in a DFA state (docs/semantics.md, rule 5).

An *event* proposition (a child's completion, in a hierarchy) is relevant in state ``q`` when its
occurrence alone changes where ``q`` goes: some valuation ``A`` of the other propositions, with no
event true, leads where the empty letter leads, and ``A`` plus the event leads elsewhere. On a
minimal DFA different states are different residual languages, so "elsewhere" means "the
event matters". Computed symbolically, per state, on the BDD of the edge the empty letter takes:
``exists A. G(A, no events) & !G(A, only e)``, so no table of letters is enumerated.
"""

from __future__ import annotations

from hltl_env.logic.dfa import DFA
from hltl_env.logic.translate import new_bdd


def relevant_events(dfa: DFA, events: int) -> list[int]:
    """Per state of ``dfa``: the bits of ``events`` (a mask over ``dfa.aps``) relevant there."""
    if not events:
        return [0] * dfa.num_states
    k = len(dfa.aps)
    bdd = new_bdd()
    names = [f"p{i}" for i in range(k)]
    bdd.declare(*names)
    event_bits = [i for i in range(k) if events >> i & 1]
    none = {names[i]: bdd.false for i in event_bits}
    out = []
    for q in range(dfa.num_states):
        # the edge that the empty letter takes: its cube cover has a cube with value 0
        cubes = next(c for _, c in dfa.edge_cubes(q) if any(v == 0 for _, v in c))
        guard = bdd.false
        for care, value in cubes:
            term = bdd.true
            for i in range(k):
                if care >> i & 1:
                    x = bdd.var(names[i])
                    term &= x if value >> i & 1 else ~x
            guard |= term
        quiet = bdd.let(none, guard)  # atoms that go where the empty letter goes
        mask = 0
        for i in event_bits:
            fired = bdd.let({**none, names[i]: bdd.true}, guard)
            if quiet & ~fired != bdd.false:
                mask |= 1 << i
        out.append(mask)
    return out
