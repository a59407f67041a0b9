"""``WorldMap``: a loaded map as a frozen networkx graph plus the numpy tables envs and planners use.

Everything is computed once at load time (all-pairs distances by a vectorised BFS, the
neighbour/action table, the step-toward-region table), so an environment step is table look-ups.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np

from hltl_env.errors import MapError, did_you_mean
from hltl_env.world.mapfile import MapData

NodeRef = int | str


@dataclass(frozen=True, eq=False)
class WorldMap:
    """A graph world: nodes agents stand on, regions propositions refer to, and lookup tables.

    Nodes are ints ``0..N-1``. ``neighbors[v, k-1]`` is where action ``k`` (1..``max_degree``)
    moves from ``v`` (``-1`` = no such move; valid moves come first, sorted by node index);
    action 0 is stay. ``dist`` is the hop distance (``-1`` unreachable). ``region_dist[r, v]`` is
    the distance from ``v`` to the nearest node of region ``r``; ``toward_region[r, v]`` is the
    action that takes one step along a shortest path to it (the lowest such action; 0 inside the
    region or when unreachable). ``capacity[v]`` is how many robots ``v`` holds at once (0 =
    unlimited). All arrays are read-only; dict-like fields are read-only views.
    """

    name: str
    description: str
    source: Path | None
    graph: nx.Graph
    num_nodes: int
    node_names: tuple[str, ...]
    positions: np.ndarray
    region_names: tuple[str, ...]
    region_index: Mapping[str, int]
    regions: Mapping[str, np.ndarray]
    region_mask: np.ndarray
    neighbors: np.ndarray
    degree: np.ndarray
    max_degree: int
    dist: np.ndarray
    region_dist: np.ndarray
    toward_region: np.ndarray
    synonyms: Mapping[str, tuple[str, ...]]
    grid: tuple[int, int] | None
    corridor: np.ndarray
    capacity: np.ndarray
    _name_index: Mapping[str, int]
    _node_regions: tuple[tuple[str, ...], ...]

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # mappingproxy cannot be pickled: send plain dicts, rebuild the read-only views
        state = {}
        for f in fields(self):
            v = getattr(self, f.name)
            state[f.name] = dict(v) if isinstance(v, MappingProxyType) else v
        return (_rebuild, (state,))

    def __copy__(self) -> WorldMap:
        return self  # immutable: a copy may share everything

    def __deepcopy__(self, memo: dict[int, Any]) -> WorldMap:
        return self

    def __repr__(self) -> str:
        kind = f"grid {self.grid[0]}x{self.grid[1]}" if self.grid else "graph"
        return (f"WorldMap({self.name!r}, {kind}, {self.num_nodes} nodes, "
                f"regions={list(self.region_names)})")

    @property
    def connected(self) -> bool:
        """Whether every node can reach every other (disconnected maps are allowed)."""
        return bool((self.dist >= 0).all())

    def node(self, name: NodeRef) -> int:
        """The node index of a node name (``"x,y"`` on grids); ints are range-checked."""
        if isinstance(name, int | np.integer) and not isinstance(name, bool):
            if 0 <= int(name) < self.num_nodes:
                return int(name)
            raise MapError(f"map {self.name}: node {int(name)} out of range 0..{self.num_nodes - 1}")
        try:
            return self._name_index[name]  # type: ignore[index]  # not a str: the KeyError below
        except (KeyError, TypeError):
            known = [n for n, c in zip(self.node_names, self.corridor, strict=True) if not c]
            raise MapError(f"map {self.name}: unknown node {name!r} "
                           f"{did_you_mean(str(name), known)}") from None

    def regions_of(self, node: NodeRef) -> tuple[str, ...]:
        """Names of the regions containing a node, in ``region_names`` order."""
        return self._node_regions[self.node(node)]

    def _nodes(self, ref: NodeRef) -> np.ndarray:
        if isinstance(ref, str) and ref in self.region_index:
            return self.regions[ref]
        if isinstance(ref, str) and ref not in self._name_index:
            raise MapError(f"map {self.name}: unknown region or node {ref!r} "
                           f"{did_you_mean(ref, self.region_names)}")
        return np.array([self.node(ref)])

    def region_distance(self, a: NodeRef, b: NodeRef) -> int | float:
        """Shortest distance between two regions or nodes (min over node pairs); ``inf`` if none.

        A name is looked up as a region first, then as a node.
        """
        d = self.dist[np.ix_(self._nodes(a), self._nodes(b))]
        d = d[d >= 0]
        return int(d.min()) if d.size else float("inf")

    def start_nodes(self, region: str, k: int,
                    rng: np.random.Generator | int | None = None) -> list[int]:
        """``k`` random nodes of ``region``: distinct when it has >= k nodes, else every node is
        used before any repeats. ``rng`` is a numpy Generator or a seed, so starts are reproducible.
        """
        if not isinstance(k, int | np.integer) or isinstance(k, bool) or k < 0:
            raise MapError(f"start_nodes: k must be an integer >= 0, got {k!r}")
        if not isinstance(region, str):
            raise MapError(f"start_nodes: region must be a region name, got {region!r}")
        if not (rng is None or isinstance(rng, np.random.Generator)
                or isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng >= 0):
            raise MapError(f"start_nodes: rng must be a numpy Generator, a seed >= 0 or None, "
                           f"got {rng!r}")
        if region not in self.region_index:
            raise MapError(f"map {self.name}: unknown region {region!r} "
                           f"{did_you_mean(region, self.region_names)}")
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        nodes = self.regions[region]
        rounds = -(-k // len(nodes)) if k else 0
        picks = [gen.permutation(nodes) for _ in range(rounds)]
        return [int(v) for v in np.concatenate(picks)[:k]] if picks else []


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _rebuild(state: dict[str, Any]) -> WorldMap:
    """Unpickle a WorldMap: arrays read-only again, dict fields read-only views again."""
    for k, v in state.items():
        if isinstance(v, np.ndarray):
            _readonly(v)
        elif isinstance(v, dict):
            if k == "regions":
                v = {name: _readonly(a) for name, a in v.items()}
            state[k] = MappingProxyType(v)
    return WorldMap(**state)


def _all_pairs_bfs(nbr: np.ndarray) -> np.ndarray:
    """(N, N) int32 hop distances, -1 unreachable: one BFS from every source at once.

    Each level expands the frontier (the ``(node, source)`` pairs reached last level) in one of
    two ways, whichever is cheaper: pair by pair when there are few (long corridors), or with a
    bit-packed matrix whose row ``v`` holds the sources that reached ``v`` and which gathers the
    rows of ``v``'s neighbours (the graph is undirected) when there are many (open grids).
    """
    n, dmax = nbr.shape
    sink = np.where(nbr < 0, n, nbr)  # padding points at an always-empty row
    dist = np.full((n, n), -1, dtype=np.int32)
    np.fill_diagonal(dist, 0)
    if not dmax:
        return dist
    flat = dist.reshape(-1)
    nbytes = (n + 7) // 8
    dense_cost = n * nbytes * (dmax + 3)  # bytes a packed level touches
    vs = ss = np.arange(n, dtype=np.int64)  # the frontier as (node, source) pairs
    count = n
    frontier: np.ndarray | None = None
    reached: np.ndarray | None = None
    new: np.ndarray | None = None
    level = 0
    while True:
        level += 1
        if count * dmax * 30 < dense_cost:  # few pairs
            if frontier is not None:
                assert new is not None
                vs, ss = np.nonzero(new)
                frontier = None
            u = sink[vs].reshape(-1).astype(np.int64)
            src = np.repeat(ss, dmax)
            keep = u < n
            f = u[keep] * n + src[keep]
            f = f[flat[f] < 0]
            if not f.size:
                break
            f = np.unique(f)
            flat[f] = level
            vs, ss = np.divmod(f, n)
            count = f.size
        else:  # many pairs
            if frontier is None:
                frontier = np.zeros((n + 1, nbytes), dtype=np.uint8)
                np.bitwise_or.at(frontier, (vs, ss >> 3), (0x80 >> (ss & 7)).astype(np.uint8))
                reached = np.packbits(dist >= 0, axis=1)
            nxt = frontier[sink[:, 0]]
            for j in range(1, dmax):
                nxt |= frontier[sink[:, j]]
            assert reached is not None
            nxt &= ~reached
            if not nxt.any():
                break
            new = np.unpackbits(nxt, axis=1, count=n).astype(bool)
            dist[new] = level
            reached |= nxt
            frontier[:n] = nxt
            count = int(np.count_nonzero(new))
    return dist


def _toward_regions(nbr: np.ndarray, rdist: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Per region and node, the action (neighbour slot + 1) of one shortest-path step to it.

    Among shortest paths, the one entering the fewest nodes of *other* regions wins (then the
    lowest slot): walking to health must not pass through grocery when a corridor is as short,
    or it would visit grocery on the way. All regions advance together, one distance layer at a
    time (a layer only reads the one before).
    """
    r, n = rdist.shape
    toward = np.zeros((r, n), dtype=np.int32)
    if not nbr.shape[1] or not r:
        return toward
    sink = np.where(nbr < 0, n, nbr)
    in_region = mask.any(axis=0)
    other = np.zeros((r, n + 1), dtype=np.int64)  # entering costs 1
    other[:, :n] = in_region & ~mask
    rd = np.full((r, n + 1), -2, dtype=np.int64)
    rd[:, :n] = rdist
    never = np.iinfo(np.int64).max
    cost = np.full((r, n + 1), never // 4, dtype=np.int64)
    cost[:, :n][rdist == 0] = 0
    flat = rdist.reshape(-1)
    order = np.argsort(flat, kind="stable")
    dsorted = flat[order]
    for d in range(1, int(flat.max(initial=0)) + 1):
        lo, hi = np.searchsorted(dsorted, [d, d + 1])
        if lo == hi:
            break
        ri, vi = np.divmod(order[lo:hi], n)
        cand = sink[vi]
        rr = ri[:, None]
        through = np.where(rd[rr, cand] == d - 1, cost[rr, cand] + other[rr, cand], never)
        best = through.argmin(axis=1)
        cost[ri, vi] = through[np.arange(ri.size), best]
        toward[ri, vi] = best + 1
    return toward


def build_world(md: MapData) -> WorldMap:
    """Build the tables of a validated map."""
    n = len(md.node_names)
    adj: list[set[int]] = [set() for _ in range(n)]
    for a, b in md.edges:
        adj[a].add(b)
        adj[b].add(a)
    degree = np.array([len(s) for s in adj], dtype=np.int32)
    max_degree = int(degree.max()) if n else 0
    nbr = np.full((n, max_degree), -1, dtype=np.int32)
    for v, s in enumerate(adj):
        nbr[v, : len(s)] = sorted(s)
    dist = _all_pairs_bfs(nbr)

    region_names = tuple(md.regions)
    r = len(region_names)
    mask = np.zeros((r, n), dtype=bool)
    for i, name in enumerate(region_names):
        mask[i, md.regions[name]] = True
    # distance from every node to the nearest node of each region
    big = np.iinfo(np.int32).max
    dpos = np.where(dist >= 0, dist, big)
    rdist = np.stack([dpos[:, mask[i]].min(axis=1) for i in range(r)]) if r else \
        np.zeros((0, n), dtype=np.int64)
    rdist = np.where(rdist == big, -1, rdist).astype(np.int32)
    toward = _toward_regions(nbr, rdist, mask)

    node_regions = tuple(tuple(region_names[i] for i in np.flatnonzero(mask[:, v]))
                         for v in range(n))
    g = nx.Graph(name=md.name)
    for v in range(n):
        g.add_node(v, name=md.node_names[v], pos=md.positions[v], regions=node_regions[v],
                   corridor=md.corridor[v])
    g.add_edges_from(md.edges)
    nx.freeze(g)
    regions = {name: _readonly(np.array(md.regions[name], dtype=np.int64)) for name in region_names}
    return WorldMap(
        name=md.name,
        description=md.description,
        source=Path(md.source) if md.source and not md.source.startswith("<") else None,
        graph=g,
        num_nodes=n,
        node_names=tuple(md.node_names),
        positions=_readonly(np.array(md.positions, dtype=np.float64).reshape(n, 2)),
        region_names=region_names,
        region_index=MappingProxyType({name: i for i, name in enumerate(region_names)}),
        regions=MappingProxyType(regions),
        region_mask=_readonly(mask),
        neighbors=_readonly(nbr),
        degree=_readonly(degree),
        max_degree=max_degree,
        dist=_readonly(dist),
        region_dist=_readonly(rdist),
        toward_region=_readonly(toward),
        synonyms=MappingProxyType(dict(md.synonyms)),
        grid=md.grid,
        corridor=_readonly(np.array(md.corridor, dtype=bool)),
        capacity=_readonly(np.array(md.capacity or [0] * n, dtype=np.int32)),
        _name_index=MappingProxyType({name: i for i, name in enumerate(md.node_names)}),
        _node_regions=node_regions,
    )
