"""The spec-graph observation (``observation_mode="graph"``): padded arrays a learner batches.

One policy for any spec needs features that mean the same in every spec. Per spec node (rows in
breadth-first order from the root, children in spec order, padded to ``Kmax`` rows of zeros):

| columns                         | feature                                                    |
|---------------------------------|------------------------------------------------------------|
| ``DEPTH`` (0)                   | depth / the spec's max depth (root 0)                      |
| ``LEAF`` (1)                    | 1 for a leaf                                               |
| ``KIND`` (2..11)                | kind one-hot: composites ``spec.shape.COMPOSITE_KINDS`` (5) then leaves ``LEAF_KINDS`` (5) |
| ``STATUS`` (12..15)             | status one-hot: inactive, pending, done, failed            |
| ``REMAINING`` (16)              | 1 - the monitor's progress of the node (1 = nothing done)  |
| ``RELEVANT`` (17)               | relevant in its parent's current DFA state (root: 1)       |
| ``ROBOTS`` (18..18+R-1)         | the robots a leaf names                                    |
| ``REGIONS`` (18+R..18+R+G-1)    | the regions a leaf names (``world.region_names`` order)    |
| ``ADVANCE`` (18+R+G..+R*G)      | pending leaf: bit r*G+g set when robot r standing in region g sets atoms of the leaf that a letter advancing its DFA now needs (with the others' atoms; ``spec.travel.advancing``) |

Per robot (``robot_columns``): region one-hot of its node (G, 0 in corridors), x, y in [0, 1],
hop distance to each region / map diameter (G; 1 if unreachable), in option mode the running
option one-hot (G + 1, 0 = none/stay), then the three that let a policy see congestion and time
on maps with node capacity: ``blocked`` (its last move was blocked), ``clock`` (steps /
max_steps, capped at 1: without it an action that changes nothing gives the same observation
again, so a greedy policy repeats it forever) and ``ahead`` (G: the next step toward region g
goes into a node that other robots fill now; always 0 without capacity), and last whether the
current spec names the robot.

The static part (depth, leaf, kind, robots, regions, the row order, parents) is built once per
spec (``GraphTables``); the dynamic part is a function of the monitor's configuration (state,
status, progress), so the single env caches it per configuration and the vector env rewrites a
row only when its monitor changed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from hltl_env.envs.kernel import write_robots
from hltl_env.spec.shape import COMPOSITE_KINDS, LEAF_KINDS, node_kind
from hltl_env.spec.travel import MAX_ATOMS, advancing

DEPTH, LEAF, KIND, STATUS, REMAINING, RELEVANT, ROBOTS = 0, 1, 2, 12, 16, 17, 18
# monitor status code (PENDING 0, DONE 1, FAILED 2, INACTIVE 3) -> column within STATUS
STATUS_COLUMN = np.array([1, 2, 3, 0], dtype=np.int64)


def node_feature_size(R: int, G: int) -> int:
    return ROBOTS + R + G + R * G


def robot_feature_size(G: int, options: bool) -> int:
    return 3 * G + 5 + (G + 1 if options else 0)


def node_columns(R: int, G: int) -> dict[str, tuple[int, int]]:
    """Each block of the node features as ``(first column, width)``."""
    return {"depth": (DEPTH, 1), "leaf": (LEAF, 1), "kind": (KIND, 10), "status": (STATUS, 4),
            "remaining": (REMAINING, 1), "relevant": (RELEVANT, 1), "robots": (ROBOTS, R),
            "regions": (ROBOTS + R, G), "advance": (ROBOTS + R + G, R * G)}


def robot_columns(G: int, options: bool) -> dict[str, tuple[int, int]]:
    """Each block of the robot features as ``(first column, width)``."""
    cols = {"region": (0, G), "xy": (G, 2), "distance": (G + 2, G)}
    at = 2 * G + 2
    if options:
        cols["option"] = (at, G + 1)
        at += G + 1
    cols.update(blocked=(at, 1), clock=(at + 1, 1), ahead=(at + 2, G), named=(at + 2 + G, 1))
    return cols


def graph_spaces(max_nodes: int, R: int, G: int, n: int, options: bool) -> dict[str, Any]:
    """The joint env's graph observation spaces (the vector env batches them)."""
    return {
        "nodes": spaces.Box(0.0, 1.0, (max_nodes, node_feature_size(R, G)), dtype=np.float32),
        "node_mask": spaces.Box(0, 1, (max_nodes,), dtype=np.int8),
        "parent": spaces.Box(-1, max_nodes - 1, (max_nodes,), dtype=np.int64),
        "robots": spaces.Box(0.0, 1.0, (R, robot_feature_size(G, options)), dtype=np.float32),
        "action_mask": spaces.Box(0, 1, (R * n,), dtype=np.int8),
    }


def robot_table(world: Any, xy: np.ndarray) -> np.ndarray:
    """Per map node the spec-independent robot features: region one-hot, x, y, distances."""
    G = len(world.region_names)
    inside = np.asarray(world.region_mask, dtype=np.float32).T  # (nodes, G)
    rd = np.asarray(world.region_dist, dtype=np.float64).T
    dist = np.asarray(world.dist)
    diameter = max(float(dist.max()), 1.0)
    far = np.where(rd >= 0, rd / diameter, 1.0)
    out = np.concatenate([inside, xy.astype(np.float32), np.minimum(far, 1.0)], axis=1)
    assert out.shape[1] == 2 * G + 2
    return np.ascontiguousarray(out, dtype=np.float32)


def robot_rows(table: np.ndarray, positions: Any, option: Any, blocked: Any, t: int,
               max_steps: int, toward: np.ndarray, capacity: np.ndarray,
               named: np.ndarray) -> np.ndarray:
    """One env's ``robots`` array (``robot_columns``): the vector env's writer
    (``envs.kernel.write_robots``) on a batch of one, then ``named``. ``option`` is None
    outside option mode, ``toward`` (map nodes, G) the next node toward each region,
    ``capacity`` per map node (0: unlimited)."""
    pos = np.asarray(positions, dtype=np.int64)[None]
    R, G = pos.shape[1], toward.shape[1]
    out = np.zeros((1, R, robot_feature_size(G, option is not None)), dtype=np.float32)
    write_robots(out, pos, np.array([t], np.int64), 1.0 / max_steps, table,
                  None if option is None else np.asarray(option, dtype=np.int64)[None],
                  np.asarray(blocked, dtype=np.bool_)[None], toward, capacity)
    out[0, :, -1] = named
    return out[0]


def _regions_of_atom(spec: Any, atom: str) -> str | None:
    p = spec.propositions.get(atom)
    if p is not None:
        return p.region
    return atom.partition("_")[0]


class GraphTables:
    """The per-spec tables of the graph observation (see the module docstring).

    ``compiled`` is the team's compiled spec (every robot of the team, in team order);
    ``named`` the robots the spec itself names.
    """

    def __init__(self, compiled: Any, named: tuple[str, ...], max_nodes: int):
        spec, world = compiled.spec, compiled.world
        R, G = len(spec.agent_ids), len(world.region_names)
        K = compiled.num_nodes
        self.R, self.G, self.K, self.max_nodes = R, G, K, max_nodes
        F = node_feature_size(R, G)
        idx = compiled.index
        # breadth-first rows from the root, children in spec order
        order, head = [spec.root], 0
        while head < len(order):
            order.extend(spec.children[order[head]])
            head += 1
        perm = np.array([idx[n] for n in order], dtype=np.int64)  # row -> node index
        row_of = np.empty(K, dtype=np.int64)
        row_of[perm] = np.arange(K)
        self.perm, self.row_of = perm, row_of
        parent_row = np.full(max_nodes, -1, dtype=np.int64)
        for k in range(K):
            p = compiled.parent[k]
            if p >= 0:
                parent_row[row_of[k]] = row_of[p]
        self.parent_row = parent_row
        self.node_mask = np.zeros(max_nodes, dtype=np.int8)
        self.node_mask[:K] = 1
        static = np.zeros((max_nodes, F), dtype=np.float32)
        depth = max(spec.depth - 1, 1)
        region_index = world.region_index
        involved = compiled.node_letters.any(axis=1)  # (agents, K): robot sets atoms of node
        for k, n in enumerate(compiled.node_ids):
            r = row_of[k]
            leaf = not spec.children[n]
            static[r, DEPTH] = (spec.level[n] - 1) / depth
            static[r, LEAF] = float(leaf)
            kind = node_kind(spec.formulas[n], leaf)
            static[r, KIND + (5 + LEAF_KINDS.index(kind) if leaf
                              else COMPOSITE_KINDS.index(kind))] = 1.0
            if leaf:
                static[r, ROBOTS:ROBOTS + R] = involved[:, k]
                for atom in spec.atoms(n):
                    region = _regions_of_atom(spec, atom)
                    if region in region_index:
                        static[r, ROBOTS + R + region_index[region]] = 1.0
        self.static = static
        self.named = np.array([a in named for a in spec.agent_ids], dtype=np.float32)
        # relevance: per (parent node, its state) the bitmask of relevant children
        self.parent_node = np.array(compiled.parent, dtype=np.int64)
        self.bit_in_parent = np.array(compiled.bit_in_parent, dtype=np.int64)
        rel, aoff = [], []
        for k in range(K):
            aoff.append(len(rel))
            rel.extend(int(x) for x in compiled.relevant[k])
        self.relevant = np.array(rel, dtype=np.int64)
        self.aoff = np.array(aoff, dtype=np.int64)
        # advance table: per (leaf, DFA state) R x G bits: robot r in region g sets atoms of
        # the leaf there that some advancing letter needs (``spec.travel.advancing``, needed)
        members = np.asarray(world.region_mask, dtype=bool)  # (G, nodes)
        adv, voff = [], []
        for k in range(K):
            voff.append(len(adv))
            S = compiled.num_states[k]
            dfa, shares = compiled.dfas[k], compiled.node_letters[:, :, k]
            leaf_table = not compiled.child_bits[k] and len(dfa.aps) <= MAX_ATOMS
            here = advancing(dfa, shares, needed=True) if leaf_table else None
            for q in range(S):
                bits = np.zeros((R, G), dtype=np.float32)
                if here is not None:
                    bits = (here[q][:, None, :] & members[None]).any(axis=2).astype(np.float32)
                adv.append(bits.ravel())
        self.advance = np.array(adv, dtype=np.float32).reshape(-1, R * G)
        self.voff = np.array(voff, dtype=np.int64)
        self.is_leaf = np.array([not spec.children[n] for n in compiled.node_ids], dtype=bool)
        for a in (self.perm, self.row_of, self.parent_row, self.node_mask, self.static,
                  self.named, self.parent_node, self.bit_in_parent, self.relevant, self.aoff,
                  self.advance, self.voff, self.is_leaf):
            a.setflags(write=False)

    def as_tuple(self) -> tuple:
        """The arrays ``envs.pool``'s compiled writer reads, in its order."""
        return (self.static, self.row_of, self.parent_node, self.bit_in_parent, self.relevant,
                self.aoff, self.advance, self.voff, self.is_leaf, self.named)

    def nodes(self, state: Any, status: Any, progress: Any) -> np.ndarray:
        """The ``nodes`` array of one configuration (per node: DFA state, status, progress)."""
        out = self.static.copy()
        write_dynamic(out, np.asarray(state, dtype=np.int64),
                      np.asarray(status, dtype=np.int64),
                      np.asarray(progress, dtype=np.float32), self)
        return out


def write_dynamic(out: np.ndarray, state: np.ndarray, status: np.ndarray,
                  progress: np.ndarray, g: GraphTables) -> None:
    """The dynamic columns of ``out`` (status, remaining, relevant, advance), numpy; the
    vector env's ``pool._write_nodes`` writes the same float32 numbers."""
    rows = g.row_of
    out[rows, STATUS:STATUS + 4] = 0.0
    out[rows, STATUS + STATUS_COLUMN[status]] = 1.0
    out[rows, REMAINING] = np.float32(1.0) - progress
    p = g.parent_node
    has = p >= 0
    rel = np.ones(g.K, dtype=np.float32)
    rel[has] = (g.relevant[g.aoff[p[has]] + state[p[has]]] & g.bit_in_parent[has]) != 0
    out[rows, RELEVANT] = rel
    a0 = ROBOTS + g.R + g.G
    pending = (status == 0) & g.is_leaf
    adv = np.zeros((g.K, g.R * g.G), dtype=np.float32)
    adv[pending] = g.advance[g.voff[pending] + state[pending]]
    out[rows, a0:a0 + g.R * g.G] = adv
