"""Travel tables: how far the robots are from a letter that advances a leaf, as a fraction.

The ``progress`` reward (``hltl_env.spec.monitor``) counts a pending leaf as ``d - 1 + f`` steps
of automaton distance, ``f`` in [0, 1] the part of the next step still to travel, so that it
pays while the robots walk and not only when a letter finally moves the automaton. ``f`` is read
from tables built once per compiled spec and map, one lookup per robot.

For leaf ``k`` in DFA state ``q``, robot ``a`` and map node ``n``, ``T[q, a, n]`` is the hop
distance from ``n`` to the nearest map node at which robot ``a``'s share of the leaf's letter
can be completed, by some valuation of the other robots' atoms, to a letter on an edge that
lowers the DFA's distance. ``tau = max_a T[q, a, pos_a]`` is a lower bound of the steps until
the leaf can move on; ``f = tau / tau_max(q)``, with ``tau_max(q)`` the largest finite entry of
the state (``f = 0`` when that is 0, ``f = 1`` where no such node is reachable). The table
stores ``f`` per robot; the maximum over robots of the quotients is the quotient of the
maximum, bit for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

MAX_ATOMS = 16  # a leaf with more atoms is not enumerated: it has no table (its f is 1)


def travel_tables(compiled: Any) -> list[np.ndarray | None]:
    """Per node of ``compiled`` (a ``CompiledSpec`` with a world): for a leaf of at most
    ``MAX_ATOMS`` atoms, ``f`` as a float64 array (DFA states, agents, map nodes); else None.
    Agents with no atom in the leaf have ``f = 0``, so they never raise the maximum."""
    world = compiled.world
    hops = np.where(world.dist >= 0, world.dist, np.inf).astype(np.float64)
    out: list[np.ndarray | None] = []
    for k, dfa in enumerate(compiled.dfas):
        if compiled.child_bits[k] or len(dfa.aps) > MAX_ATOMS:
            out.append(None)
            continue
        out.append(_leaf_table(dfa, compiled.node_letters[:, :, k], hops))
    return out


def advancing(dfa: Any, shares: np.ndarray, needed: bool = False) -> np.ndarray:
    """``good[q, a, n]``: robot ``a`` standing at map node ``n`` has a share of a letter that
    lowers the DFA's distance from state ``q`` (by some valuation of the other robots' atoms;
    the robot's bits are set, bits only it can set are not). False in done or failed states
    and for robots with no atom in the leaf. ``shares[a, n]`` is robot ``a``'s part of the
    leaf's letter at ``n``.

    ``needed``: only shares the letter needs: some such letter stops lowering without the
    robot's bits (in ``F health_r1 | F health_r2`` robot 1 away from health, or in
    ``!packing_r2 U pet_r1`` robot 2 in packing, fits a lowering letter but does nothing)."""
    A, n = shares.shape
    own = np.bitwise_or.reduce(shares, axis=1)  # the bits each robot can set
    settable = int(np.bitwise_or.reduce(own))
    letters = np.arange(dfa.table.shape[1])
    good = np.zeros((dfa.num_states, A, n), dtype=bool)
    for q in range(dfa.num_states):
        d = dfa.distance[q]
        if not 0 < d < np.inf:
            continue
        lower = letters[(dfa.distance[dfa.table[q]] < d) & (letters & ~settable == 0)]
        for a in range(A):
            if not own[a]:
                continue
            alone = int(own[a]) & ~int(np.bitwise_or.reduce(np.delete(own, a)) if A > 1 else 0)
            for share in np.unique(shares[a]):
                s = int(share)
                fits = lower[((lower & s) == s) & ((lower & alone & ~s) == 0)]
                if needed:
                    fits = fits[dfa.distance[dfa.table[q, fits & ~s]] >= d] if s else fits[:0]
                if fits.size:
                    good[q, a] |= shares[a] == share
    return good


def _leaf_table(dfa: Any, shares: np.ndarray, hops: np.ndarray) -> np.ndarray:
    """``f`` of one leaf; ``shares[a, n]`` is robot ``a``'s part of the leaf's letter at ``n``."""
    A, n = shares.shape
    own = np.bitwise_or.reduce(shares, axis=1)
    good = advancing(dfa, shares)
    f = np.zeros((dfa.num_states, A, n))
    for q in range(dfa.num_states):
        if not 0 < dfa.distance[q] < np.inf:
            continue  # done or failed: never read
        T = np.zeros((A, n))
        for a in range(A):
            if own[a]:
                T[a] = hops[:, good[q, a]].min(axis=1) if good[q, a].any() else np.inf
        finite = T[np.isfinite(T)]
        top = finite.max() if finite.size else 0.0
        f[q] = np.where(np.isfinite(T), T / top if top > 0 else 0.0, 1.0)
    return f
