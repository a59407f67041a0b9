"""Random hierarchical specs on one map and team, each validated and, given a check, feasible.

A multi-task learner (one policy for any spec) trains on a distribution of specs and is tested on
specs it never saw. ``SpecSampler`` is that distribution: a ``SpecSource`` whose ``sample(rng)``
draws a spec tree from ``Knobs`` (depth, branching, relation kinds of composite nodes, leaf kinds,
robots, leaves), validates it (``load_spec``) and asks its ``feasible(spec, world)`` check
(``hltl_env.planning.sample.planner_check``: the fast planner with a small budget; the planning
layer's ``SpecSampler`` passes it), so infeasible specs never reach a learner; a draw that fails
is re-drawn and counted (``redraws``, by reason in ``redraw_reasons``). The check comes in as a
callable because spec sits below planning.

Relation kinds of a composite node with children ``a, b, c`` (the idioms of
``specs/opp_task1.yaml`` under the activation semantics, docs/semantics.md):

========== =========================================== ===================================
kind       formula                                     reading
========== =========================================== ===================================
sequence   ``F(a & F(b & F c))``                       a, then b, then c
any        ``F a & F b & F c``                         all of them, in any order
partial    ``F(a & F b) & F(a & F c)``, random DAG     a before b and c (opp_task1's root)
either     ``F a | F b``, ``F c & (F a | F b) & F x_r2``  one of them; ``x_r2``: a's first
                                                       visit, asked too (opp_task3's root)
avoid      ``(!v U a) & (!v U b)``, ``v`` a veto leaf  a and b; v must not finish first
wait       ``F w & F(y & F j)``, three leaves          X waits in R until Y arrives, then
                                                       they do j together (opp_task1's t1_1)
========== =========================================== ===================================

Leaf kinds: ``visit`` ``F grocery_r2``; ``joint`` ``F(pet_r1 & pet_r3)``; ``multi`` (two visits in
any order, one leaf) ``F health_r1 & F pet_r1``. With probability ``Knobs.returns`` a sequence,
any-order or partial node ends with "go back" leaves ``F packing_rX`` then ``F dock_rX`` after
all its other children (opp_task3's ``t1_1``), as their own sequence child with probability
``Knobs.nested_returns`` (opp_task1's ``t1_2``).

Held-out split: a spec's *canonical key* is its root formula with every child id replaced,
bottom up, by a hash of the child's own canonical key (robots and regions kept; ``&``/``|``
operands are sorted by the formula constructors), so renaming nodes or reordering siblings does
not change it. ``split="test"`` returns only specs whose key hashes to 0 mod ``test_mod``,
``split="train"`` only the others, and neither ever returns ``opp_task1``-``3`` (``EXCLUDED``).

>>> s = SpecSampler("supermarket_regions", knobs=Knobs.level(1))
>>> spec = s.sample(np.random.default_rng(0))
>>> spec.map, set(spec.agent_ids) <= set(s.agent_ids), len(spec.node_ids) <= s.max_nodes
('supermarket_regions', True, True)
"""

from __future__ import annotations

import hashlib
import time
import warnings
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from hltl_env import argtypes
from hltl_env.errors import HLTLError, SpecError
from hltl_env.logic import parse
from hltl_env.spec.model import Agent, Spec, load_spec
from hltl_env.spec.source import SpecSource
from hltl_env.world import WorldMap, load_map

Feasible = Callable[[Spec, WorldMap], bool]  # does the spec have a plan on the world?

RELATIONS = ("sequence", "any", "partial", "either", "avoid", "wait")
LEAF_KINDS = ("visit", "joint", "multi")
SPLITS = ("train", "test", "all")
#: the zero-shot test tasks: never sampled, in any split
EXCLUDED = ("opp_task1", "opp_task2", "opp_task3", "opp_task3_table4")
#: the regions maps the planner check may use instead of a grid (same regions and distances)
REGIONS_TWIN = {"supermarket": "supermarket_regions"}
DEFAULT_TEAM = {"r1": Agent(start="dock"), "r2": Agent(start="dock"), "r3": Agent(start="dock")}


def _span(value: Any, what: str, low: int, high: int | None = None) -> tuple[int, int]:
    """``value`` (an int or a (min, max) pair) as a checked pair of ints in [low, high]."""
    pair = (value, value) if isinstance(value, int | np.integer) else tuple(value)
    if len(pair) != 2 or not all(isinstance(v, int | np.integer) for v in pair):
        raise HLTLError(f"Knobs.{what} must be an int or a (min, max) pair of ints, got {value!r}")
    a, b = int(pair[0]), int(pair[1])
    if not low <= a <= b or (high is not None and b > high):
        top = "" if high is None else f" and <= {high}"
        raise HLTLError(f"Knobs.{what} = {value!r}: need {low} <= min <= max{top}")
    return a, b


def _weights(value: Mapping[str, float], what: str, allowed: Sequence[str]) -> dict[str, float]:
    if not isinstance(value, Mapping):
        raise HLTLError(f"Knobs.{what} must map kinds to weights, got {value!r}")
    bad = [k for k in value if k not in allowed]
    if bad:
        raise HLTLError(f"Knobs.{what}: unknown kind(s) {bad} (allowed: {', '.join(allowed)})")
    out = {k: float(v) for k, v in value.items()}
    if any(not np.isfinite(v) or v < 0 for v in out.values()) or not any(out.values()):
        raise HLTLError(f"Knobs.{what} = {dict(value)}: weights must be >= 0, some > 0")
    return {k: v for k, v in out.items() if v > 0}


def _prob(value: float, what: str) -> float:
    if not 0.0 <= float(value) <= 1.0:
        raise HLTLError(f"Knobs.{what} = {value!r} must be a probability in [0, 1]")
    return float(value)


@dataclass(frozen=True)
class Knobs:
    """What a sampled spec looks like. Ranges are ``(min, max)`` pairs, drawn uniformly.

    - ``depth``: levels below the root (0: the root is the only, leaf node); an upper bound
      reached when the leaves allow it, ``min`` enforced by re-drawing the shape.
    - ``leaves``: number of leaves (exact per draw, so also a bound).
    - ``branching``: children per composite node, not counting a veto leaf, the go-back pair
      and the wait group's three leaves.
    - ``robots``: how many robots of the team a spec uses; ``robots_per_leaf``: 1 or 2 (2
      enables joint leaves, the wait group and two-robot multi leaves).
    - ``relations`` / ``leaf_kinds``: kind -> weight (0 or missing: never).
    - ``coherence``: probability that a child keeps its parent's robot (as the opp tasks give a
      subtree to one robot); otherwise it gets a random robot of the spec.
    - ``returns`` / ``nested_returns``: see the module docstring.
    - ``attempt``: probability that an either node also asks, with its own atoms, for the
      first visit of each alternative ("both must actually attempt it", opp_task3's root).
    - ``redundant``: probability that an either node's last two alternatives are one
      subtree for two robots ("Robot_2 or Robot_3 does it", opp_task3's ``t1_2``/``t1_3``).
    - ``flatten``: probability that a composite node whose children are all single visits
      (``F grocery_r1``, ``F(pet_r1 & pet_r3)``) is written as one node with the visits inline,
      as people write it (``F(grocery_r1 & F(health_r1 & F packing_r1))``, ``!pet_r1 U
      grocery_r1``, ``F health_r1 | F health_r2``); applied bottom up, so a depth-1 spec may
      become one flat node and deeper trees get flat leaves (``flatten_nodes``).
    """

    depth: tuple[int, int] = (1, 3)
    leaves: tuple[int, int] = (2, 14)
    branching: tuple[int, int] = (2, 4)
    robots: tuple[int, int] = (1, 3)
    robots_per_leaf: tuple[int, int] = (1, 2)
    relations: Mapping[str, float] = field(default_factory=lambda: {
        "sequence": 3.0, "any": 3.0, "partial": 2.0, "either": 1.0, "avoid": 1.0, "wait": 1.0})
    leaf_kinds: Mapping[str, float] = field(default_factory=lambda: {
        "visit": 6.0, "joint": 1.0, "multi": 1.0})
    coherence: float = 0.75
    returns: float = 0.35
    nested_returns: float = 0.3
    attempt: float = 0.5
    redundant: float = 0.4
    flatten: float = 0.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "depth", _span(self.depth, "depth", 0, 3))
        set_(self, "leaves", _span(self.leaves, "leaves", 1))
        set_(self, "branching", _span(self.branching, "branching", 2))
        set_(self, "robots", _span(self.robots, "robots", 1))
        set_(self, "robots_per_leaf", _span(self.robots_per_leaf, "robots_per_leaf", 1, 2))
        set_(self, "relations", _weights(self.relations, "relations", RELATIONS))
        set_(self, "leaf_kinds", _weights(self.leaf_kinds, "leaf_kinds", LEAF_KINDS))
        for name in ("coherence", "returns", "nested_returns", "attempt", "redundant",
                     "flatten"):
            set_(self, name, _prob(getattr(self, name), name))
        if self.depth[1] == 0 and self.leaves[0] > 1:
            raise HLTLError(f"Knobs.depth = {self.depth} allows only one leaf, but leaves = "
                            f"{self.leaves}")
        if self.depth[0] > 0 and self.leaves[1] < 2:
            raise HLTLError(f"Knobs.depth = {self.depth} needs at least 2 leaves, but leaves "
                            f"= {self.leaves}")

    @property
    def max_children(self) -> int:
        """The most children a composite node can have."""
        extra = 0
        if set(self.relations) & {"sequence", "any", "partial"} and self.returns > 0:
            extra = 2
        if "avoid" in self.relations:
            extra = max(extra, 1)
        most = self.branching[1] + extra
        if "wait" in self.relations:
            most = max(most, 3)
        return most

    def max_nodes(self) -> int:
        """A true bound on the nodes of any spec these knobs give: every composite node has at
        least two children (so fewer composites than leaves), and a tree of ``depth[1]`` levels
        below the root has at most ``sum(max_children ** l)`` nodes."""
        by_leaves = 2 * self.leaves[1] - 1
        c = self.max_children
        by_depth = sum(c ** lv for lv in range(self.depth[1] + 1))
        return min(by_leaves, by_depth)

    @staticmethod
    def level(k: int) -> Knobs:
        """Curriculum: knob sets from easy (0) to the opp tasks' size (``LEVELS - 1``)."""
        if not 0 <= int(k) < len(_LEVELS):
            raise HLTLError(f"Knobs.level({k!r}): levels are 0..{len(_LEVELS) - 1}")
        return replace(_LEVELS[int(k)])

    def to_dict(self) -> dict[str, Any]:
        return {f.name: (dict(v) if isinstance(v := getattr(self, f.name), Mapping) else v)
                for f in fields(self)}


_ALL = {"sequence": 3.0, "any": 3.0, "partial": 2.0, "either": 1.0, "avoid": 1.0, "wait": 1.0}
_LEVELS: tuple[Knobs, ...] = (
    # 0: one robot, one or two visits
    Knobs(depth=(0, 1), leaves=(1, 2), branching=(2, 2), robots=(1, 1),
          robots_per_leaf=(1, 1), relations={"sequence": 1.0, "any": 1.0},
          leaf_kinds={"visit": 1.0}, returns=0.0),
    # 1: one or two robots, a few leaves, sequences / any order / either, go-back leaves
    Knobs(depth=(1, 2), leaves=(2, 4), branching=(2, 3), robots=(1, 2),
          relations={"sequence": 2.0, "any": 2.0, "either": 1.0},
          leaf_kinds={"visit": 4.0, "joint": 1.0}, returns=0.3),
    # 2: up to three robots, every relation kind, medium size
    Knobs(depth=(1, 2), leaves=(3, 8), branching=(2, 3), robots=(1, 3), relations=_ALL,
          returns=0.35),
    # 3: the opp tasks' size: 3 robots, 8-14 leaves, depth 2-3, every kind
    Knobs(depth=(2, 3), leaves=(8, 14), branching=(2, 4), robots=(1, 3), relations=_ALL,
          returns=0.4),
)
LEVELS = len(_LEVELS)


# ---------------------------------------------------------------------------------------------
# canonical keys and the split


def canonical_key(spec: Spec) -> str:
    """The spec's formulas as one string, independent of node ids and sibling order: bottom
    up, every child id is replaced by a hash of the child's own key (robots, regions kept)."""
    keys: dict[str, str] = {}
    for n in spec.bottom_up:
        sub = {c: "k" + _digest(keys[c])[:16] for c in spec.children[n]}
        f = spec.formulas[n]
        keys[n] = str(f.substitute(sub)) if sub else str(f)
    return keys[spec.root]


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def split_of(spec: Spec, test_mod: int = 10) -> str:
    """``"test"`` when the canonical key's hash is 0 mod ``test_mod``, else ``"train"``."""
    return "test" if int(_digest(canonical_key(spec))[:15], 16) % test_mod == 0 else "train"


def structure_key(spec: Spec) -> str:
    """Like ``canonical_key``, with each node's robots and regions renamed to placeholders
    (the least renaming, so the names do not matter): specs of the same tree, relations and
    leaf kinds -- what a learner must generalise over -- share it. Which regions or robots
    two different nodes share is not kept."""
    from itertools import permutations

    keys: dict[str, str] = {}
    for n in spec.bottom_up:
        sub: dict[str, str] = {c: "k" + _digest(keys[c])[:16] for c in spec.children[n]}
        f = spec.formulas[n].substitute(sub) if sub else spec.formulas[n]
        atoms = sorted(spec.atoms(n))
        regions = sorted({a.rsplit("_", 1)[0] for a in atoms})
        robots = sorted({a.rsplit("_", 1)[1] for a in atoms})
        best: str | None = None
        for pr in permutations(range(len(regions))):
            for pa in permutations(range(len(robots))):
                ren = {a: f"p{pr[regions.index(a.rsplit('_', 1)[0])]}_"
                          f"a{pa[robots.index(a.rsplit('_', 1)[1])]}" for a in atoms}
                text = str(f.substitute(ren)) if ren else str(f)
                best = text if best is None or text < best else best
        assert best is not None  # there is at least one permutation
        keys[n] = best
    return keys[spec.root]


# ---------------------------------------------------------------------------------------------
# the sampler


class SpecSampler(SpecSource):
    """Random hierarchical specs on ``map`` for ``agents`` (default r1-r3 at the dock).

    ``sample(rng)`` draws a seed from ``rng`` and builds the spec of that seed (``draw(seed)``
    rebuilds it; the spec's name carries it), so the same rng state gives the same spec. A draw
    is re-drawn when it falls in the other split, is an excluded task, fails validation, or
    ``feasible(spec, world)`` says no (counted in ``redraws`` and ``redraw_reasons``; None: no
    such check). ``check_map``: the map the check runs on -- ``"own"`` (the spec's map) or
    ``"regions"`` (a grid spec is checked on its regions twin, ``REGIONS_TWIN``: same regions
    and distances, no cell capacities; see the README for how often the two agree).
    """

    def __init__(self, map: str = "supermarket_regions", knobs: Knobs | None = None, *,
                 agents: Mapping[str, Agent | Mapping[str, Any]] | None = None,
                 split: str = "train", test_mod: int = 10, check_map: str = "own",
                 feasible: Feasible | None = None, exclude: Sequence[Any] = EXCLUDED,
                 max_tries: int = 200):
        if split not in SPLITS:
            raise HLTLError(f"unknown split {split!r} (allowed: {', '.join(SPLITS)})")
        if check_map not in ("own", "regions"):
            raise HLTLError(f"unknown check_map {check_map!r} (allowed: own, regions)")
        test_mod = argtypes.integer(test_mod, "SpecSampler test_mod", 2)
        max_tries = argtypes.integer(max_tries, "SpecSampler max_tries", 1)
        self.knobs = knobs if knobs is not None else Knobs()
        if not isinstance(self.knobs, Knobs):
            raise HLTLError(f"knobs must be a Knobs, got {type(knobs).__name__}")
        self.map = str(map)
        self.world = load_map(self.map)
        team = DEFAULT_TEAM if agents is None else argtypes.mapping(
            agents, "SpecSampler agents (robot id -> Agent or {start, type})")
        self.agents = {}
        for a, g in team.items():
            what = f"SpecSampler agents[{a!r}]"
            argtypes.text(a, "SpecSampler agents: a robot id")
            if not isinstance(g, Agent):
                g = Agent(**argtypes.mapping(g, f"{what} (an Agent or {{start, type}})",
                                             ("start", "type"), "field"))
            self.agents[a] = g
        if not self.agents:
            raise HLTLError("SpecSampler needs at least one robot in agents")
        regions = tuple(self.world.region_names)
        missing = [r for r in ("dock", "packing") if r not in regions]
        self.visit_regions = tuple(r for r in regions if r not in ("dock", "packing"))
        if len(self.visit_regions) < 2:
            raise HLTLError(f"map {self.map!r} has too few regions to sample from: {regions}")
        self._returns = not missing
        self.split, self.test_mod = split, int(test_mod)
        self.check_map = check_map
        if check_map == "regions" and self.map in REGIONS_TWIN:
            self.check_world = load_map(REGIONS_TWIN[self.map])
        else:
            self.check_world = self.world
        self.feasible = feasible
        self.max_tries = int(max_tries)
        self.max_nodes = self.knobs.max_nodes()
        self.excluded = frozenset(canonical_key(load_spec(s)) for s in exclude)
        self.redraws = 0
        self.draws = 0
        self.redraw_reasons: Counter[str] = Counter()
        self.check_seconds = 0.0  # CPU seconds spent in validation + planning
        self._checked: dict[str, bool] = {}

    def __repr__(self) -> str:
        return (f"SpecSampler({self.map!r}, split={self.split!r}, max_nodes={self.max_nodes}, "
                f"agents={list(self.agents)})")

    # -- drawing -------------------------------------------------------------------------------

    def sample(self, rng: np.random.Generator) -> Spec:
        """The next spec of this split, validated and planner-checked."""
        argtypes.generator(rng, "SpecSampler.sample() rng")
        for _ in range(self.max_tries):
            seed = int(rng.integers(2 ** 62))
            spec = self._attempt(seed)
            if spec is not None:
                return spec
        raise HLTLError(f"{self!r}: no acceptable spec in {self.max_tries} draws "
                        f"(re-draws by reason: {dict(self.redraw_reasons)}); loosen the knobs")

    def draw(self, seed: int) -> Spec | None:
        """The spec of one seed (its name says the seed), or None if it would be re-drawn."""
        return self._attempt(argtypes.integer(seed, "SpecSampler.draw() seed", 0,
                                              argtypes.MAX_SEED))

    def pool(self, n: int, seed: int = 0, progress: bool | None = None) -> list[Spec]:
        """``n`` distinct checked specs of this split from ``seed`` (a progress bar for n > 50)."""
        rng = np.random.default_rng(seed)
        out: list[Spec] = []
        seen: set[str] = set()
        show = n > 50 if progress is None else progress
        bar = None
        if show:
            from rich.progress import Progress

            bar = Progress(transient=True)
            task = bar.add_task(f"sampling {n} specs", total=n)
            bar.start()
        try:
            stale = 0
            while len(out) < n:
                spec = self.sample(rng)
                key = canonical_key(spec)
                if key in seen:
                    stale += 1
                    if stale > 20 * n + 100:
                        raise HLTLError(f"{self!r}: only {len(out)} distinct specs found for a "
                                        f"pool of {n}; loosen the knobs")
                    continue
                seen.add(key)
                out.append(spec)
                if bar is not None:
                    bar.update(task, advance=1)
        finally:
            if bar is not None:
                bar.stop()
        return out

    def _attempt(self, seed: int) -> Spec | None:
        self.draws += 1
        data = build(seed, self.knobs, self.agents, self.map, self.visit_regions, self._returns)
        if data is None:
            self._reject("shape")
            return None
        t0 = time.process_time()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                spec = load_spec(data, self.world)
        except (SpecError, Warning):
            self.check_seconds += time.process_time() - t0
            self._reject("invalid")
            return None
        key = canonical_key(spec)
        if key in self.excluded:
            self._reject("excluded")
            return None
        if self.split != "all" and split_of(spec, self.test_mod) != self.split:
            self._reject("split")
            return None
        ok = self._checked.get(key)
        if ok is None:
            ok = self._feasible(spec)
            self._checked[key] = ok
        self.check_seconds += time.process_time() - t0
        if not ok:
            self._reject("planner")
            return None
        return self.check(spec)

    def _reject(self, reason: str) -> None:
        self.redraws += 1
        self.redraw_reasons[reason] += 1

    def _feasible(self, spec: Spec) -> bool:
        if self.feasible is None:
            return True
        world = self.check_world
        if world is not self.world:
            spec = load_spec(spec.to_dict() | {"map": REGIONS_TWIN[self.map]}, world)
        return self.feasible(spec, world)


# ---------------------------------------------------------------------------------------------
# building one spec


def build(seed: int, knobs: Knobs, team: Mapping[str, Agent], map: str,
          regions: Sequence[str], returns: bool = True) -> dict[str, Any] | None:
    """The spec dict of ``seed`` (not yet validated), or None when the shape misses
    ``knobs.depth[0]``."""
    rng = np.random.default_rng(seed)
    b = _Builder(rng, knobs, list(team), list(regions), returns)
    nodes = b.spec()
    if nodes is None:
        return None
    if knobs.flatten > 0:
        nodes = flatten_nodes(nodes, "t1", rng, knobs.flatten)
    used = [a for a in team if a in b.used]
    return {
        "name": f"sample_{seed}",
        "instruction": b.sentence(),
        "map": map,
        "agents": {a: {k: v for k, v in vars(team[a]).items() if v is not None} for a in used},
        "root": "t1",
        "nodes": nodes,
    }


def _visit_atoms(formula: Any) -> Any:
    """``phi`` of a single-visit leaf ``F phi`` (phi an atom or a conjunction of atoms), else
    None."""
    if formula.op != "F":
        return None
    phi = formula.args[0]
    parts = [phi]
    while parts:
        f = parts.pop()
        if f.op == "&":
            parts.extend(f.args)
        elif f.op != "ap":
            return None
    return phi


def flatten_nodes(nodes: Mapping[str, str], root: str, rng: np.random.Generator,
                  p: float) -> dict[str, str]:
    """``nodes`` with, bottom up and each with probability ``p``, every composite node whose
    children are all single visits rewritten as one leaf: each child id replaced by the atoms
    its visit needs (``F(t1 & F t2)`` over ``F grocery_r1``, ``F health_r1`` becomes
    ``F(grocery_r1 & F health_r1)``). The children are dropped. The result is a new spec
    (validated and planner-checked like any draw), not a rewrite that keeps the meaning: a
    composite proposition holds at one letter, the inline atoms at every letter they are true."""
    out = dict(nodes)
    parsed = {n: parse(f) for n, f in out.items()}
    children = {n: [c for c in sorted(parsed[n].aps) if c in out] for n in out}
    order: list[str] = []
    stack = [root]
    while stack:  # top-down order; reversed below for bottom up
        n = stack.pop()
        order.append(n)
        stack.extend(children[n])
    for n in reversed(order):
        kids = children[n]
        if not kids or n not in out:
            continue
        inline = {c: _visit_atoms(parsed[c]) for c in kids}
        if any(v is None for v in inline.values()) or rng.random() >= p:
            continue
        flat = parsed[n].substitute(inline)
        for c in kids:
            del out[c]
        out[n] = str(flat)
        parsed[n] = flat
        children[n] = []
    return out


class _Builder:
    """Top-down: each node gets an exact number of leaves and a "home" robot."""

    def __init__(self, rng: np.random.Generator, knobs: Knobs, team: list[str],
                 regions: list[str], returns: bool):
        self.rng, self.k, self.regions = rng, knobs, regions
        lo, hi = knobs.robots
        n = int(rng.integers(min(lo, len(team)), min(hi, len(team)) + 1))
        pick = sorted(rng.choice(len(team), size=n, replace=False).tolist())
        self.robots: list[str] = [team[i] for i in pick]
        self.pair = knobs.robots_per_leaf[1] >= 2 and len(self.robots) >= 2
        self.returns = returns
        self.nodes: dict[str, str] = {}
        self.used: set[str] = set()
        self.last: dict[str, str] = {}
        self.kind_of: dict[str, str] = {}
        self.kinds: Counter[str] = Counter()
        self.D = int(rng.integers(knobs.depth[0], knobs.depth[1] + 1))
        self.cap = self._capacity()

    def _capacity(self) -> list[int]:
        """cap[l]: the most leaves a subtree rooted at level l can hold."""
        cap = [1] * (self.D + 1)
        c = self.k.max_children
        for lv in range(self.D - 1, -1, -1):
            cap[lv] = c * cap[lv + 1]
        return cap

    def spec(self) -> dict[str, str] | None:
        lo, hi = self.k.leaves
        hi = min(hi, self.cap[0])
        if self.D == 0:
            lo = hi = 1
        lo = max(lo, 1 if self.D == 0 else 2)
        if lo > hi:
            return None
        L = int(self.rng.integers(lo, hi + 1))
        home = self.robots[int(self.rng.integers(len(self.robots)))]
        if not self._node("t1", 0, L, home):
            return None
        depth = max(n.count("_") for n in self.nodes)
        if depth < self.k.depth[0]:
            return None
        # parents first, as the shipped specs list them
        return dict(sorted(self.nodes.items(), key=lambda kv: _natural(kv[0])))

    # -- helpers -------------------------------------------------------------------------------

    def _robot(self, home: str) -> str:
        if self.rng.random() < self.k.coherence:
            return home
        return self.robots[int(self.rng.integers(len(self.robots)))]

    def _other(self, r: str) -> str:
        others = [a for a in self.robots if a != r]
        return others[int(self.rng.integers(len(others)))]

    def _region(self, avoid: Sequence[str] = (), robot: str | None = None) -> str:
        """A random visit region, not in ``avoid`` nor ``robot``'s previous one (a visit
        right after a visit to the same region would be done at once)."""
        last = [self.last[robot]] if robot in self.last else []
        pool = [g for g in self.regions if g not in avoid and g not in last] \
            or [g for g in self.regions if g not in avoid] or self.regions
        return pool[int(self.rng.integers(len(pool)))]

    def _choose(self, weights: Mapping[str, float]) -> str | None:
        if not weights:
            return None
        names = list(weights)
        p = np.array([weights[n] for n in names], dtype=float)
        return names[int(self.rng.choice(len(names), p=p / p.sum()))]

    def _ap(self, region: str, robot: str) -> str:
        self.used.add(robot)
        self.last[robot] = region
        return f"{region}_{robot}"

    # -- leaves --------------------------------------------------------------------------------

    def _leaf(self, nid: str, home: str) -> None:
        kinds = dict(self.k.leaf_kinds)
        if not self.pair:
            kinds.pop("joint", None)
        kind = self._choose(kinds) or "visit"
        r = self._robot(home)
        if kind == "visit":
            text = f"F {self._ap(self._region(robot=r), r)}"
        elif kind == "joint":
            s = self._other(r)
            g = self._region(robot=r)
            text = f"F({self._ap(g, r)} & {self._ap(g, s)})"
        else:  # multi: two visits in any order, by one robot (or two, when pairs are allowed)
            s = self._other(r) if self.pair and self.rng.random() < 0.3 else r
            g1 = self._region(robot=r)
            g2 = self._region(avoid=[g1], robot=s)
            text = f"F {self._ap(g1, r)} & F {self._ap(g2, s)}"
        self.kinds["leaf:" + kind] += 1
        self.kind_of[nid] = "leaf:" + kind
        self.nodes[nid] = text

    # -- composites ----------------------------------------------------------------------------

    def _node(self, nid: str, level: int, L: int, home: str) -> bool:
        """Build the subtree ``nid`` with exactly ``L`` leaves; False if that is impossible."""
        if L == 1:
            self._leaf(nid, home)
            return True
        if level >= self.D:
            return False
        options = self._relations(level, L)
        if not options:
            return False
        kind = self._choose(options)
        assert kind is not None  # options is not empty
        self.kinds[kind] += 1
        self.kind_of[nid] = kind
        if kind == "wait":
            self._wait(nid, home)
            return True
        if kind == "either" and len(self.robots) >= 2 and self.rng.random() < self.k.redundant \
                and self._redundant(nid, level, L, home):
            return True
        extra = 1 if kind == "avoid" else 0
        ret = 0
        if kind in ("sequence", "any", "partial") and (
                self._returns_fit(level, L) or not self._counts(level, L)):
            ret = 2 if self._counts(level, L - 2) else 0
        content = L - extra - ret
        k = self._children_count(level, content)
        if k is None:
            return False
        sizes = self._split(content, k, self.cap[level + 1])
        kids = self._children(nid, level, sizes, home)
        if kids is None:
            return False
        nxt = len(kids) + 1
        back: list[str] = []
        if ret:
            r = home
            nested = level + 1 < self.D and self.rng.random() < self.k.nested_returns
            if nested:  # one sequence child "packing, then dock" (opp_task1's t1_2)
                cid = f"{nid}_{nxt}"
                self.nodes[f"{cid}_1"] = f"F {self._ap('packing', r)}"
                self.nodes[f"{cid}_2"] = f"F {self._ap('dock', r)}"
                self.nodes[cid] = f"F({cid}_1 & F {cid}_2)"
                back = [cid]
            else:
                back = [f"{nid}_{nxt}", f"{nid}_{nxt + 1}"]
                self.nodes[back[0]] = f"F {self._ap('packing', r)}"
                self.nodes[back[1]] = f"F {self._ap('dock', r)}"
            self.kinds["returns"] += 1
        if kind == "avoid":
            vid = f"{nid}_{nxt}"
            r, free = self._veto(kids, home)
            self.nodes[vid] = f"F {self._ap(free[int(self.rng.integers(len(free)))], r)}"
            self.nodes[nid] = " & ".join(f"(!{vid} U {c})" if len(kids) > 1 else f"!{vid} U {c}"
                                         for c in kids)
            return True
        self.nodes[nid] = self._relation(kind, kids, back)
        return True

    def _children(self, nid: str, level: int, sizes: list[int], home: str) -> list[str] | None:
        """Build children ``<nid>_1``, ``<nid>_2``, ... of ``sizes`` leaves each (a leaf-sized
        child keeps ``home``'s robot); None when one of them cannot be built."""
        kids = []
        for i, size in enumerate(sizes):
            cid = f"{nid}_{i + 1}"
            if not self._node(cid, level + 1, size, self._robot(home) if size > 1 else home):
                return None
            kids.append(cid)
        return kids

    def _redundant(self, nid: str, level: int, L: int, home: str) -> bool:
        """Either robot X or robot Y does the same subtree (opp_task3's Robot_2 / Robot_3): the
        last two children are one subtree and its copy with X and Y swapped; False (nothing
        built) when ``L`` leaves cannot be shared that way."""
        cap = self.cap[level + 1]
        shapes = [(k, a) for k in self._counts(level, L) for a in range(1, cap + 1)
                  if (L - 2 * a == 0 and k == 2)
                  or (k > 2 and k - 2 <= L - 2 * a <= (k - 2) * cap)]
        if not shapes:
            return False
        k, a = shapes[int(self.rng.integers(len(shapes)))]
        need = self._split(L - 2 * a, k - 2, cap) if k > 2 else []
        kids = self._children(nid, level, need, home)
        if kids is None:
            return False
        first, second = f"{nid}_{k - 1}", f"{nid}_{k}"
        x = home
        y = self._other(x)
        saved = dict(self.nodes)
        knobs = self.k
        self.k = replace(knobs, coherence=1.0)  # one robot's subtree
        try:
            ok = self._node(first, level + 1, a, x)
        finally:
            self.k = knobs
        if not ok:
            self.nodes = saved
            return False
        import re

        swap = {x: y, y: x}
        ids = re.compile(rf"\b{first}((?:_\d+)*)\b")
        robots = re.compile(r"\b([a-z]+)_(r\d+)\b")
        for n in [n for n in self.nodes if n == first or n.startswith(first + "_")]:
            text = ids.sub(lambda m: second + m.group(1), self.nodes[n])
            text = robots.sub(lambda m: f"{m.group(1)}_{swap.get(m.group(2), m.group(2))}", text)
            self.nodes[second + n[len(first):]] = text
            if n in self.kind_of:
                self.kind_of[second + n[len(first):]] = self.kind_of[n]
        self.used.add(y)
        self.kinds["redundant"] += 1
        self.nodes[nid] = self._relation("either", kids + [first, second], [], m=2)
        return True

    def _veto(self, kids: list[str], home: str) -> tuple[str, list[str]]:
        """A robot and the regions it can stay out of while the goals ``kids`` are met: those
        its leaves there do not name (so the veto can be avoided); ``home`` first."""
        texts = [t for n, t in self.nodes.items()
                 if any(n == c or n.startswith(c + "_") for c in kids)]
        first = self._robot(home)
        order = [first] + [a for a in self.robots if a != first]
        for r in order:
            free = [g for g in self.regions if not any(f"{g}_{r}" in t for t in texts)]
            if free:
                return r, free
        return first, list(self.regions)  # no way out: the planner check re-draws it

    def _relations(self, level: int, L: int) -> dict[str, float]:
        """The relation kinds that can hold exactly ``L`` leaves at ``level``."""
        opts = dict(self.k.relations)
        if not self.pair or L != 3:
            opts.pop("wait", None)
        if not self._counts(level, L):
            opts.pop("either", None)
        if not self._counts(level, L - 1):
            opts.pop("avoid", None)
        can_return = self.returns and self.k.returns > 0 and bool(self._counts(level, L - 2))
        if not self._counts(level, L) and not can_return:
            for kind in ("sequence", "any", "partial"):
                opts.pop(kind, None)
        return opts

    def _returns_fit(self, level: int, L: int) -> bool:
        return (self.returns and self.k.returns > 0 and L >= 3
                and self.rng.random() < self.k.returns)

    def _counts(self, level: int, content: int) -> list[int]:
        """The numbers of children that can share ``content`` leaves under a node at
        ``level`` (each child at least one leaf, at most a full subtree)."""
        lo, hi = self.k.branching
        sub = self.cap[level + 1]
        return [k for k in range(lo, hi + 1) if k <= content <= k * sub]

    def _children_count(self, level: int, content: int) -> int | None:
        ks = self._counts(level, content)
        return ks[int(self.rng.integers(len(ks)))] if ks else None

    def _split(self, total: int, k: int, most: int) -> list[int]:
        """``total`` leaves into ``k`` parts, each in [1, most], at random."""
        sizes = [1] * k
        left = total - k
        while left > 0:
            open_ = [i for i in range(k) if sizes[i] < most]
            i = open_[int(self.rng.integers(len(open_)))]
            sizes[i] += 1
            left -= 1
        return sizes

    def _relation(self, kind: str, kids: list[str], back: list[str],
                  m: int | None = None) -> str:
        def chain(items: list[str]) -> str:
            text = f"F {items[-1]}"
            for c in reversed(items[:-1]):
                text = f"F({c} & {text})"
            return text

        if kind == "sequence":
            return chain(kids + back)
        if kind == "any":
            if back:
                return " & ".join(chain([c] + back) for c in kids)
            return " & ".join(f"F {c}" for c in kids)
        if kind == "partial":
            return " & ".join(chain(p + back) for p in self._dag_paths(kids))
        # either: two or more alternatives, the rest required
        if m is None:
            m = int(self.rng.integers(2, len(kids) + 1))
        alt = kids[len(kids) - m:]
        need = kids[:len(kids) - m]
        either = " | ".join(f"F {c}" for c in alt)
        # "both must actually attempt it" (opp_task3's root): each alternative's first visit
        # asked by the parent itself, with its own atoms
        attempts = []
        if self.rng.random() < self.k.attempt:
            firsts = [self._first_visit(c) for c in alt if self.kind_of.get(c) == "sequence"]
            attempts = [f"F {a}" for a in dict.fromkeys(firsts) if a]
        if need or attempts:
            return " & ".join([f"F {c}" for c in need] + [f"({either})"] + attempts)
        return either

    def _first_visit(self, nid: str) -> str | None:
        """The atom of the visit that starts ``nid``: a visit leaf's, or a sequence's first
        child's (None for other nodes)."""
        kind = self.kind_of.get(nid)
        if kind == "leaf:visit":
            return self.nodes[nid][2:]
        if kind == "sequence":
            return self._first_visit(f"{nid}_1")
        return None

    def _dag_paths(self, kids: list[str]) -> list[list[str]]:
        """Maximal paths of a random DAG over ``kids`` (edges only forward), at least one edge."""
        k = len(kids)
        edges = {(i, j) for i in range(k) for j in range(i + 1, k) if self.rng.random() < 0.4}
        if not edges:
            i = int(self.rng.integers(k - 1))
            edges = {(i, int(self.rng.integers(i + 1, k)))}
        # drop edges implied by others, so each path is a chain of direct successors
        succ = {i: {j for (a, j) in edges if a == i} for i in range(k)}
        for i in range(k):
            for j in list(succ[i]):
                if any(j in _reach(succ, m) for m in succ[i] if m != j):
                    succ[i].discard(j)
        preds = {j for s in succ.values() for j in s}
        paths: list[list[int]] = []

        def walk(path: list[int]) -> None:
            nxt = sorted(succ[path[-1]])
            if not nxt:
                paths.append(path)
            for j in nxt:
                walk(path + [j])

        for i in range(k):
            if i not in preds:
                walk([i])
        return [[kids[i] for i in p] for p in paths]

    def _wait(self, nid: str, home: str) -> None:
        x, y = home, self._other(home)
        g = self._region(robot=x)
        gj = g if self.rng.random() < 0.7 else self._region(avoid=[g])
        w, a, j = f"{nid}_1", f"{nid}_2", f"{nid}_3"
        X, Y = self._ap(g, x), self._ap(g, y)
        self.nodes[w] = f"F({X} & !{Y} & ({X} U ({X} & {Y})))"
        self.nodes[a] = f"F {Y}"
        self.nodes[j] = f"F({self._ap(gj, x)} & {self._ap(gj, y)})"
        self.nodes[nid] = f"F {w} & F({a} & F {j})"
        self.kinds["leaf:wait"] += 1

    def sentence(self) -> str:
        kinds = ", ".join(f"{k} x{n}" for k, n in sorted(self.kinds.items()))
        return f"Sampled spec for {', '.join(sorted(self.used))}: {kinds}."


def _reach(succ: Mapping[int, set[int]], i: int) -> set[int]:
    seen, todo = set(), [i]
    while todo:
        for j in succ[todo.pop()]:
            if j not in seen:
                seen.add(j)
                todo.append(j)
    return seen | {i}


def _natural(node: str) -> list[int]:
    return [int(p) for p in node[1:].split("_")]
