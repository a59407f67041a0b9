"""What every market env shares: spec + world resolution, move and mask tables, observation layout.

The envs are thin adapters (docs/envs.md); this module turns the kwargs they all accept
into plain numpy tables once, so a step is table look-ups plus one monitor step:

- ``move[node, action] -> node`` and ``mask[node, action] -> int8`` for the chosen action mode
  (``"option"`` moves with the region tables; ``arrived[node, action]`` says when an option
  ends);
- ``xy[node] -> (x, y)`` normalised to [0, 1];
- the global state vector: every agent's (x, y), then ``(active, done, failed, progress)`` per
  spec node, then the elapsed-time fraction. An agent's observation is the same vector with its
  own (x, y) moved to the front (``agent_index[i]`` gathers it).

Start positions come from a counter-based draw from a key the env's seeded ``np_random`` gives:
``sample_one`` in plain Python for the single envs (``StartStream``), and the compiled
``envs.kernel.sample_start`` (``sample_starts``, the vector env's resets) draw the same cells.

Node capacity (``world.capacity``; ``limited`` when any node has one): moves go through
``world.occupancy.resolve_moves`` (``Episode._settle``; ``envs.kernel`` in the vector env) and
starts draw among the nodes with room.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections import OrderedDict
from collections.abc import Mapping
from numbers import Real
from typing import Any

import numpy as np

from hltl_env.envs.graph import GraphTables, robot_rows, robot_table
from hltl_env.envs.kernel import detour_row, detour_tables, detour_work, sample_rows
from hltl_env.errors import HLTLError, MapError, did_you_mean
from hltl_env.spec import (
    DONE,
    FAILED,
    PENDING,
    REWARDS,
    SEMANTICS,
    CompiledSpec,
    Monitor,
    Spec,
    SpecLike,
    load_spec,
)
from hltl_env.spec.source import SpecSource
from hltl_env.world import MapLike, WorldMap, load_map
from hltl_env.world.occupancy import resolve_moves

ACTION_MODES = ("neighbor", "region", "option")
DEFAULT_MAX_STEPS = 500
COMPASS = ("east", "north-east", "north", "north-west", "west", "south-west", "south",
           "south-east")  # by angle from +x, in eighths of a turn (+y is north)
MAX_STEPS_LIMIT = 10**9  # max_steps above this is refused (the vector env counts in int64)
RESET_OPTIONS = ("start",)  # the keys reset(options=...) reads (the vector env adds reset_mask)
RESET_OPTIONS_SPEC = ("start", "spec")  # with a spec source: "spec" runs that spec next
NODE_FEATURES = ("active", "done", "failed", "progress")  # per spec node, in this order
OBSERVATION_MODES = ("flat", "graph")
SPEC_CACHE_SIZE = 256  # compiled specs a source core keeps (least recently used dropped)


class InvalidActionError(HLTLError, ValueError):
    """An action outside the action space (not merely masked out: those keep the robot still)."""


class UnknownArgumentError(HLTLError, TypeError):
    """A keyword argument an env does not take (a ``TypeError`` too, as Python's own is)."""


def reject_unknown(owner: str, unknown: Mapping[str, Any], known: Any) -> None:
    """Raise ``UnknownArgumentError`` naming the first of ``unknown`` (a constructor's
    ``**unknown``) with the closest known argument."""
    if unknown:
        bad = sorted(map(str, unknown))[0]
        raise UnknownArgumentError(f"{owner}() got an unknown argument {bad!r} "
                                   f"{did_you_mean(bad, known)}")


def _name(value: Any) -> str:
    """``int 5``: a value with its type, for messages."""
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 60 else text[:57] + '...'}"


def check_choice(what: str, value: Any, allowed: tuple[str, ...]) -> str:
    """``value`` if it is one of the strings ``allowed``, else an ``HLTLError`` listing them."""
    if not isinstance(value, str) or value not in allowed:
        shown = repr(value) if isinstance(value, str) else _name(value)
        raise HLTLError(f"unknown {what} {shown} (allowed: {', '.join(allowed)})")
    return value


def check_positive_int(what: str, value: Any, limit: int = MAX_STEPS_LIMIT) -> int:
    """``value`` as an int in ``1..limit`` (bools refused), else an ``HLTLError``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) \
            or not 1 <= value <= limit:
        raise HLTLError(f"{what} must be an int from 1 to {limit}, got {_name(value)}")
    return int(value)


def check_gamma(gamma: Any) -> float:
    """The discount as a float in (0, 1], else an ``HLTLError`` (NaN would poison rewards)."""
    if isinstance(gamma, bool) or not isinstance(gamma, Real) \
            or not math.isfinite(gamma) or not 0 < gamma <= 1:
        raise HLTLError(f"gamma must be a number in (0, 1], got {_name(gamma)}")
    return float(gamma)


def check_seed(seed: Any) -> int | None:
    """A reset seed: None or an int >= 0 (Gymnasium's rule), as a Python int."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise HLTLError(f"seed must be None or an int >= 0, got {_name(seed)}")
    return int(seed)


def check_options(options: Any, allowed: tuple[str, ...] = RESET_OPTIONS) -> Mapping[str, Any]:
    """``reset(options=...)``: None or a mapping (keys other than ``allowed`` are ignored, as
    PettingZoo's ``api_test`` passes its own); returned as a mapping."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise HLTLError(f"reset options must be None or a dict with the keys "
                        f"{', '.join(allowed)} (e.g. {{'start': {{'r1': 'dock'}}}}), "
                        f"got {_name(options)}")
    return options


def resolve_spec_and_world(spec: SpecLike | None, map: MapLike | None = None
                           ) -> tuple[Spec, WorldMap]:
    """The validated spec and the world it is grounded in (``map`` overrides the spec's map)."""
    if spec is None:
        raise HLTLError("the market env needs spec= (a shipped name such as 'opp_task1', a path, "
                        "a dict or a Spec)")
    if map is None:
        loaded = load_spec(spec)
        if not loaded.map:
            raise HLTLError(f"spec {loaded.name!r} names no map; pass map= (e.g. 'supermarket')")
        return loaded, load_map(loaded.map)
    world = load_map(map)
    return load_spec(spec, world), world


class NoSpecError(HLTLError):
    """An env made without ``spec=`` (and without ``core=``): the message lists the choices."""

    def __init__(self) -> None:
        from hltl_env import data
        from hltl_env.envs import ENV_ID, ENV_IDS

        super().__init__(
            f"{ENV_ID} needs spec=: a shipped spec name ({', '.join(data.shipped('specs'))}), "
            "a spec file path, a Spec, a dict, or a spec source (a SpecSampler); or make one "
            f"of the ids that fix it: {', '.join(i for i in ENV_IDS if i != ENV_ID)}")


class MarketCore:
    """The tables one market configuration needs; shared by the single, parallel and vector envs.

    Arguments are those of the envs (see ``HLTLMarketEnv``). Build it once and pass it as
    ``core=`` to create many envs cheaply (the vector env and the tests do).
    """

    def __init__(self, spec: SpecLike | SpecSource | None, map: MapLike | None = None,
                 reward: str = "progress", gamma: float = 0.99,
                 max_steps: int = DEFAULT_MAX_STEPS, action_mode: str = "neighbor",
                 start: Mapping[str, Any] | None = None, semantics: str = "activation",
                 observation_mode: str = "flat"):
        # every argument is checked before the (slow) spec compilation
        check_choice("reward", reward, REWARDS)
        check_choice("action_mode", action_mode, ACTION_MODES)
        self.observation_mode = check_choice("observation_mode", observation_mode,
                                             OBSERVATION_MODES)
        self.graph_mode = observation_mode == "graph"
        max_steps = check_positive_int("max_steps", max_steps)
        gamma = check_gamma(gamma)
        self.semantics = check_choice("semantics", semantics, SEMANTICS)
        if start is not None and not isinstance(start, Mapping):
            raise HLTLError(_START_HINT.format(got=_name(start)))
        if spec is None:
            raise NoSpecError()
        self.reward, self.gamma = reward, gamma
        self.max_steps, self.action_mode = max_steps, action_mode
        self.options = action_mode == "option"
        # a spec source (a new spec at every reset) or one fixed spec; ``team``: every robot
        # of the world, in order, with its start (a source's team; the spec's agents)
        self.source: SpecSource | None = spec if isinstance(spec, SpecSource) else None
        self._cores: OrderedDict[Any, MarketCore] = OrderedDict()
        if self.source is not None:
            self.world = load_map(map if map is not None else self.source.map)
            self.team: dict[str, Any] = dict(self.source.agents)
            self.max_nodes = check_positive_int("the source's max_nodes", self.source.max_nodes,
                                                10**6)
            self.spec, self.compiled, self.node_ids = None, None, ()
            self.num_tree_nodes = 0
        else:
            self.spec, self.world = resolve_spec_and_world(spec, map)
            self.team = dict(self.spec.agents)
            self.max_nodes = len(self.spec.node_ids)
        self.agent_ids: tuple[str, ...] = tuple(self.team)
        if not self.agent_ids:
            raise HLTLError(f"spec {getattr(self.spec, 'name', self.source)!r} has no agents")
        self.num_agents = len(self.agent_ids)
        # node capacities (0 = unlimited); ``limited``: some node has one, so moves are resolved
        # by ``world.occupancy.resolve_moves`` and robots start on nodes with room
        self.capacity = np.ascontiguousarray(self.world.capacity, dtype=np.int32)
        self.limited = bool(self.capacity.any())
        self._build_actions()
        self._build_layout()
        self._default_groups: list | None = None
        self._default_flat: tuple[np.ndarray, ...] | None = None
        self.start = self.parse_start(start)
        self.start_groups()  # (checks the start against the capacities)
        self.graph = None
        self.named = np.ones(self.num_agents, dtype=bool)
        if self.source is None:
            self._bind(self.spec, self.spec.agent_ids)

    # -- specs ---------------------------------------------------------------------------------

    def _bind(self, spec: Spec, named: tuple[str, ...]) -> None:
        """Make this core the one of ``spec`` (whose agents are the team, in order)."""
        self.spec = spec
        self.compiled = CompiledSpec(spec, self.world, self.semantics)
        self.node_ids = spec.node_ids
        self.num_tree_nodes = len(self.node_ids)
        self.named = np.array([a in named for a in self.agent_ids], dtype=bool)
        if self.graph_mode:
            self.graph = GraphTables(self.compiled, named, self.max_nodes)

    def only_spec(self) -> Spec | None:
        """The spec every reset runs: the fixed spec, or that of a source of exactly one spec
        (over the whole team); None when resets draw from several."""
        if self.source is None:
            return self.spec
        specs = getattr(self.source, "specs", ())
        return self.for_spec(specs[0]).spec if len(specs) == 1 else None

    def for_spec(self, spec: SpecLike) -> MarketCore:
        """The core of one spec of this core's source (the same world, team, actions and
        observation layout), compiled once per distinct spec content and kept in a bounded
        least-recently-used cache (``SPEC_CACHE_SIZE``), so drawing a spec seen before costs
        no compilation. Robots of the team the spec does not name stay in the world, at
        their team start, with no propositions."""
        if self.source is None:
            raise HLTLError("for_spec() needs a core built from a SpecSource (spec=SpecList(...))")
        if isinstance(spec, Spec):  # (a source's samples: seen before, no validation)
            core = self._cores.get(spec_key(spec))
            if core is not None:
                self._cores.move_to_end(core.key)
                return core
        spec = self.source.check(load_spec(spec, self.world))
        key = spec_key(spec)
        core = self._cores.get(key)
        if core is not None:
            self._cores.move_to_end(key)
            return core
        team_spec = spec if spec.agent_ids == self.agent_ids else dataclasses.replace(
            spec, agents={a: self.team[a] for a in self.agent_ids})
        core = copy.copy(self)
        core._bind(team_spec, spec.agent_ids)
        core.key = key
        self._cores[key] = core
        if len(self._cores) > SPEC_CACHE_SIZE:
            self._cores.popitem(last=False)
        return core

    def draw(self, rng: np.random.Generator, given: Any = None) -> Spec:
        """The next episode's spec: ``given`` (``reset(options={"spec": ...})``) or a draw
        from the source with ``rng``; the fixed spec without a source."""
        if self.source is None:
            if given is not None:
                raise HLTLError("reset option 'spec' needs an env built with a SpecSource "
                                "(spec=SpecList([...])); this env's spec is fixed")
            return self.spec
        if given is None:
            return self.source.sample(rng)
        if isinstance(given, str):  # a name of the source's list first, then a shipped spec
            for s in getattr(self.source, "specs", ()):
                if s.name == given:
                    return s
        return load_spec(given, self.world)

    # -- actions -------------------------------------------------------------------------------

    def _build_actions(self) -> None:
        w = self.world
        n = w.num_nodes
        here = np.arange(n)
        nbr = np.asarray(w.neighbors, dtype=np.int64)
        toward = np.asarray(w.toward_region, dtype=np.int64).T  # (N, R)
        slot = np.maximum(toward - 1, 0)
        step_to = np.take_along_axis(nbr, slot, axis=1) if nbr.shape[1] else here[:, None]
        # the next node of a shortest path toward each region (itself inside or unreachable)
        self.toward = np.ascontiguousarray(np.where(toward > 0, step_to, here[:, None]))
        if self.action_mode == "neighbor":
            self.num_actions = w.max_degree + 1
            dest = np.where(nbr >= 0, nbr, here[:, None])
            ok = nbr >= 0
        else:
            self.num_actions = len(w.region_names) + 1
            dest = self.toward
            ok = np.asarray(w.region_dist).T >= 0  # reachable (inside: acts as stay)
        self.move = np.concatenate([here[:, None], dest], axis=1).astype(np.int64)
        self.mask = np.concatenate([np.ones((n, 1), bool), ok], axis=1).astype(np.int8)
        # option mode: the option of action a, standing on a node, is over (0 = stay lasts one
        # step; k: the robot is inside region k-1, where the region move stays); ``busy`` is
        # the mask of a robot whose option runs on
        inside = np.asarray(w.region_dist).T == 0 if self.action_mode != "neighbor" \
            else np.zeros((n, self.num_actions - 1), bool)
        self.arrived = np.concatenate([np.ones((n, 1), bool), inside], axis=1).astype(np.int8)
        self.busy = np.zeros(self.num_actions, np.int8)
        self.busy[0] = 1
        for a in (self.move, self.mask, self.arrived, self.busy, self.toward):
            a.setflags(write=False)
        # options around robots in the way (capacity): ``kernel.detour_row``'s tables
        self.detour_tables = detour_tables(self.move, w) if self.options and self.limited \
            else None
        self.move_list: list[list[int]] = self.move.tolist()
        self.mask_list: list[list[int]] = self.mask.tolist()
        self.arrived_list: list[list[int]] = self.arrived.tolist()

    def check_action(self, agent: str, action: Any) -> int:
        """``action`` as an int in ``0..num_actions-1``, or ``InvalidActionError``."""
        try:
            a = int(action.__index__())
        except (AttributeError, TypeError):
            a = None
        if a is None or not 0 <= a < self.num_actions:
            raise InvalidActionError(
                f"agent {agent}: action {action!r} is not in Discrete({self.num_actions}) "
                f"({self.describe_actions()})")
        return a

    def check_joint_action(self, action: Any) -> list[int]:
        """A joint action (one int per agent, in ``agent_ids`` order) as a list of ints."""
        try:
            acts = np.asarray(action)
        except Exception:  # noqa: BLE001 -- anything that is not array-like
            acts = None
        A = self.num_agents
        if acts is None or acts.shape != (A,) or acts.dtype.kind not in "iub":
            raise InvalidActionError(
                f"joint action {action!r} is not in MultiDiscrete([{self.num_actions}] * {A}): "
                f"give one int per agent {list(self.agent_ids)} ({self.describe_actions()})")
        out = acts.tolist()
        n = self.num_actions
        if min(out) >= 0 and max(out) < n:
            return out
        for i, a in enumerate(out):
            if not 0 <= a < n:
                raise InvalidActionError(
                    f"agent {self.agent_ids[i]}: action {a} is not in Discrete({n}) "
                    f"({self.describe_actions()})")
        return out

    def action_names(self, node: int) -> list[str]:
        """The names of a robot's actions standing on ``node``: "stay", then, in neighbour mode,
        the compass direction of each neighbour slot from the node coordinates (+y is north;
        "-" for an empty slot; "east to n5" when two slots share a direction), in region and
        option mode the region names."""
        if self.action_mode != "neighbor":
            return ["stay", *self.world.region_names]
        w = self.world
        x, y = w.positions[node]
        names = []
        for k in range(self.num_actions - 1):
            v = int(w.neighbors[node, k]) if k < w.neighbors.shape[1] else -1
            if v < 0:
                names.append("-")
                continue
            vx, vy = w.positions[v]
            names.append(COMPASS[round(math.atan2(vy - y, vx - x) / (math.pi / 4)) % 8])
        for k, n in enumerate(names):
            if n != "-" and names.count(n) > 1:
                names[k] = f"{n} to {w.node_names[int(w.neighbors[node, k])]}"
        return ["stay", *names]

    def describe_actions(self) -> str:
        if self.action_mode == "neighbor":
            return f"0 = stay, k = neighbour slot k-1, k <= {self.num_actions - 1}"
        what = "go to region k-1 and stay" if self.options else "one step toward region k-1"
        return f"0 = stay, k = {what}: " + ", ".join(
            f"{k + 1} {r}" for k, r in enumerate(self.world.region_names))

    # -- observations --------------------------------------------------------------------------

    def _build_layout(self) -> None:
        p = np.asarray(self.world.positions, dtype=np.float64)
        lo, span = p.min(axis=0), np.ptp(p, axis=0)
        xy = np.where(span > 0, (p - lo) / np.where(span > 0, span, 1.0), 0.0)
        self.xy = xy.astype(np.float32)
        self.xy.setflags(write=False)
        A, K = self.num_agents, self.max_nodes
        self.pos_size = 2 * A
        self.feat_size = len(NODE_FEATURES) * K
        self.obs_size = self.pos_size + self.feat_size + 1
        # per agent: gather index from the global vector (own x, y first, others in order)
        rest = np.arange(self.pos_size, self.obs_size)
        self.agent_index = []
        for i in range(A):
            order = [i] + [j for j in range(A) if j != i]
            xyi = np.array([[2 * j, 2 * j + 1] for j in order]).ravel()
            self.agent_index.append(np.concatenate([xyi, rest]).astype(np.intp))
        self.mask_size = A * self.num_actions
        if self.graph_mode:
            self.robot_table = robot_table(self.world, self.xy)
            self.robot_table.setflags(write=False)

    def observation_table(self, agent: str | None = None) -> list[tuple[str, str, float, float]]:
        """Rows (index, meaning, min, max) of the observation vector, for docs and debugging."""
        A = self.agent_ids
        order = list(A) if agent is None else [agent] + [a for a in A if a != agent]
        rows = []
        for j, a in enumerate(order):
            rows += [(str(2 * j), f"x of {a}", 0.0, 1.0), (str(2 * j + 1), f"y of {a}", 0.0, 1.0)]
        base = self.pos_size
        names = self.node_ids if self.source is None else [
            f"slot {k} (padding past the spec's nodes: 0)" for k in range(self.max_nodes)]
        for k, n in enumerate(names):
            for f, name in enumerate(NODE_FEATURES):
                rows.append((str(base + len(NODE_FEATURES) * k + f), f"{name} of node {n}",
                             0.0, 1.0))
        rows.append((str(self.obs_size - 1), "steps elapsed / max_steps", 0.0, 1.0))
        return rows

    # -- starts --------------------------------------------------------------------------------

    def start_option(self, options: Mapping[str, Any]) -> dict[str, tuple[str, Any]] | None:
        """``reset(options={"start": ...})`` parsed (``options`` checked by ``check_options``);
        None (the default starts) when not given."""
        if "start" not in options:
            return None
        start = self.parse_start(options["start"])
        self.start_groups(start)  # (checks it against the capacities before anything changes)
        return start

    def parse_start(self, start: Mapping[str, Any] | None) -> dict[str, tuple[str, Any]]:
        """Per agent: ``("node", index)`` or ``("region", name)``; the spec's start by default."""
        w, out = self.world, {}
        if start is not None and not isinstance(start, Mapping):
            raise HLTLError(_START_HINT.format(got=_name(start)))
        given = dict(start or {})
        unknown = [a for a in given if not isinstance(a, str) or a not in self.agent_ids]
        if unknown:
            bad = unknown[0]
            shown = repr(bad) if isinstance(bad, str) else _name(bad)
            raise HLTLError(f"start: unknown agent {shown} "
                            f"{did_you_mean(str(bad), self.agent_ids)}")
        for a in self.agent_ids:
            ref = given.get(a, self.team[a].start)
            if ref is None:
                out[a] = ("any", None)
            elif isinstance(ref, str) and ref in w.region_index:
                out[a] = ("region", ref)
            else:
                try:
                    out[a] = ("node", w.node(ref))
                except MapError as e:
                    raise HLTLError(f"start of agent {a}: {e} (or a region: "
                                    f"{', '.join(w.region_names)})") from None
        return out

    def start_groups(self, start: dict[str, tuple[str, Any]] | None = None) -> list:
        """``[(agent indices, candidate cells or None for a fixed node, fixed node)]``."""
        if start is None or start is self.start:
            if self._default_groups is None:
                self._default_groups = self._start_groups(self.start)
            return self._default_groups
        return self._start_groups(start)

    def _start_groups(self, start: dict[str, tuple[str, Any]]) -> list:
        groups: dict[Any, list[int]] = {}
        out = []
        for i, a in enumerate(self.agent_ids):
            kind, ref = start[a]
            if kind == "node":
                out.append(([i], None, ref))
            else:
                groups.setdefault(ref, []).append(i)
        drawn = []
        for region, idx in groups.items():
            cells = (np.flatnonzero(~np.asarray(self.world.corridor)) if region is None
                     else np.asarray(self.world.regions[region]))
            drawn.append((idx, cells.astype(np.int64), -1))
        if self.limited:
            # with capacity the groups share the nodes' room: smaller regions draw first
            drawn.sort(key=lambda g: len(g[1]))
            self._check_room(out, drawn)
        return out + drawn

    def _check_room(self, fixed: list, drawn: list) -> None:
        """An ``HLTLError`` unless the starts fit the capacities: no node given more robots than
        it holds, and every region group finds room whatever the groups drawn before it chose
        (the room of its nodes, less the fixed robots on them, covers it and every earlier
        group of an overlapping region)."""
        cap, names, ids = self.capacity, self.world.node_names, self.agent_ids
        load: dict[int, list[str]] = {}
        for idx, _, node in fixed:
            load.setdefault(node, []).append(ids[idx[0]])
        for node, who in load.items():
            if cap[node] and len(who) > cap[node]:
                raise HLTLError(f"start: {', '.join(who)} on node {names[node]!r}, which holds "
                                f"{cap[node]} robot{'s' if cap[node] > 1 else ''} at once")
        for g, (idx, cells, _) in enumerate(drawn):
            if (cap[cells] == 0).any():
                continue
            room = int(cap[cells].sum()) - sum(len(load.get(int(c), ())) for c in cells)
            before = [h for h, c, _ in drawn[:g] if np.intersect1d(c, cells).size]
            need = len(idx) + sum(len(h) for h in before)
            if room < need:
                who = ", ".join(ids[i] for h in [idx, *before] for i in h)
                raise HLTLError(f"start: {who} start in a region of {len(cells)} nodes with "
                                f"room for {room} robots (node capacity) but need {need}")

    def flat_start_groups(self, start: dict[str, tuple[str, Any]] | None = None
                          ) -> tuple[np.ndarray, ...]:
        """``start_groups(start)`` as the flat arrays ``envs.kernel.sample_start`` reads."""
        if (start is None or start is self.start) and self._default_flat is not None:
            return self._default_flat
        groups = self.start_groups(start)
        cells = [np.zeros(0, np.int64) if c is None else c for _, c, _ in groups]
        flat = (np.array([a for idx, _, _ in groups for a in idx], dtype=np.int64),
                np.cumsum([0] + [len(idx) for idx, _, _ in groups]).astype(np.int64),
                np.concatenate(cells).astype(np.int64),
                np.cumsum([0] + [len(c) for c in cells]).astype(np.int64),
                np.array([f if c is None else -1 for _, c, f in groups], dtype=np.int64),
                np.zeros(self.num_agents, dtype=np.int64),
                self.capacity if self.limited else np.zeros(0, np.int32),
                np.zeros(self.world.num_nodes if self.limited else 0, dtype=np.int64))
        if start is None or start is self.start:
            self._default_flat = flat
        return flat

    def sample_starts(self, keys: np.ndarray, episodes: np.ndarray,
                      start: dict[str, tuple[str, Any]] | None = None) -> np.ndarray:
        """Start nodes ``(M, agents)`` for M episodes, each given by a 63-bit ``key`` (drawn from
        the env's seeded ``np_random``) and its episode number since that seeding.

        Agents sharing a start region get distinct cells of it (every cell is used once before
        any repeats when the region is smaller than the group), uniformly, as
        ``world.start_nodes`` draws them. With node capacities (``limited``) each agent draws
        among the nodes of its region that still have room, smaller regions first. The draw is
        a counter-based hash of (key, episode, agent), so the vector env resets any set of
        sub-envs in one compiled pass and still reproduces each sub-env's single-env twin
        (``sample_one``) exactly.
        """
        keys = np.asarray(keys, dtype=np.uint64).reshape(-1)
        episodes = np.asarray(episodes, dtype=np.int64).reshape(-1)
        if episodes.shape != keys.shape:
            raise HLTLError(f"sample_starts: {keys.size} keys but {episodes.size} episode numbers")
        out = np.empty((keys.size, self.num_agents), dtype=np.int64)
        sample_rows(keys, episodes, out, self.flat_start_groups(start))
        return out

    def sample_one(self, key: int, episode: int,
                   start: dict[str, tuple[str, Any]] | None = None) -> list[int]:
        """``sample_starts`` for one episode in plain Python ints: the same numbers, with nothing
        to compile when a single env starts."""
        A = self.num_agents
        base = key ^ _mix_int((episode * A + _G) & _MASK)
        out = [0] * A
        if self.limited:
            return self._sample_room(base, out, start)
        for idx, cells, fixed in self.start_groups(start):
            if cells is None:
                out[idx[0]] = fixed
                continue
            cl = cells.tolist()
            m, chosen = len(cl), []
            for j, agent in enumerate(idx):
                if j % m == 0:
                    chosen = []
                bits = _mix_int((base + (agent + 1) * _G) & _MASK)
                pick = bits % (m - len(chosen))
                for c in sorted(chosen):
                    pick += pick >= c
                chosen.append(pick)
                out[agent] = cl[pick]
        return out

    def _sample_room(self, base: int, out: list[int], start: Any) -> list[int]:
        """``sample_one`` with capacity: each robot draws uniformly among its region's nodes
        that still have room (fixed nodes count first)."""
        cap, load = self.capacity.tolist(), {}
        for idx, cells, fixed in self.start_groups(start):
            if cells is None:
                out[idx[0]] = fixed
                load[fixed] = load.get(fixed, 0) + 1
                continue
            cl = cells.tolist()
            for agent in idx:
                free = [c for c in cl if not cap[c] or load.get(c, 0) < cap[c]]
                c = free[_mix_int((base + (agent + 1) * _G) & _MASK) % len(free)]
                load[c] = load.get(c, 0) + 1
                out[agent] = c
        return out


def spec_key(spec: Spec) -> tuple:
    """What makes two specs the same task (not their names or instructions): the cache key
    of compiled specs."""
    return (spec.root, tuple(sorted(spec.nodes.items())),
            tuple((a, g.start) for a, g in spec.agents.items()),
            tuple(sorted((k, p.region, p.agents) for k, p in spec.propositions.items())))


_START_HINT = ("start must be None or a dict from agent name to a region name, a node name or a "
               "node index (e.g. {{'r1': 'dock', 'r2': '3,2'}}), got {got}")

_G, _MASK = 0x9E3779B97F4A7C15, (1 << 64) - 1


def _mix_int(x: int) -> int:
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK
    return x ^ (x >> 31)


class StartStream:
    """Episode starts of one single env: a key from ``np_random`` at each seeding (and at the
    first reset), then the episode counter (reset without a seed = next episode)."""

    def __init__(self, core: MarketCore):
        self.core, self.key, self.episode = core, None, 0

    def next(self, rng: np.random.Generator, seeded: bool,
             start: dict[str, tuple[str, Any]] | None = None) -> list[int]:
        if seeded or self.key is None:
            self.key, self.episode = draw_key(rng), 0
        else:
            self.episode += 1
        return self.core.sample_one(self.key, self.episode, start)


def draw_key(rng: np.random.Generator) -> int:
    """The 63-bit start key an env draws from its generator when seeded."""
    return int(rng.integers(0, 2**63))


class SpecEpisodes:
    """The ``Episode`` of each spec a single env has run (bounded, least recently used
    dropped): a spec's monitor keeps its memoised transitions across the episodes that draw
    it, so a spec seen before costs neither compilation nor a cold monitor."""

    def __init__(self, core: MarketCore, size: int = SPEC_CACHE_SIZE):
        self.core, self.size = core, size
        self._cache: OrderedDict[Any, Episode] = OrderedDict()

    def of(self, core: MarketCore) -> Episode:
        key = getattr(core, "key", None)
        ep = self._cache.get(key)
        if ep is None or ep.core is not core:
            ep = self._cache[key] = Episode(core)
            if len(self._cache) > self.size:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        return ep

    def draw(self, rng: np.random.Generator, given: Any = None) -> Episode:
        """The episode object of the next spec (``MarketCore.draw``), named ``spec_name``."""
        spec = self.core.draw(rng, given)
        ep = self.of(self.core if self.core.source is None else self.core.for_spec(spec))
        ep.spec_name = spec.name
        return ep


class Episode:
    """One running episode: positions, step count and the spec monitor.

    Everything per node depends only on the monitor's configuration (an interned
    ``HierarchyState``): ``info`` hands out its tuples as they are (immutable, so no copies),
    and the observation template is built once per configuration and kept on it
    (``hstate.cache``).

    With ``action_mode="option"`` a step runs whole options (``step`` documents the rule);
    ``t`` counts primitive steps, ``duration`` those of the last step, ``option[i]`` is the
    region action robot i's option repeats and ``choosing[i]`` says whether it picks anew.
    """

    def __init__(self, core: MarketCore):
        self.core = core
        self.spec_name = core.spec.name
        self.monitor = Monitor(core.spec, core.world, reward=core.reward, gamma=core.gamma,
                               compiled=core.compiled)
        A = core.num_agents
        self.positions: list[int] = [0] * A
        self.t = 0
        self.reward = 0.0
        self.terminated = self.truncated = False
        self.invalid: list[bool] = [False] * A
        self.options = core.options
        self.option: list[int] = [0] * A
        self.choosing: list[bool] = [True] * A
        self.ignored: list[bool] = [False] * A
        self.duration = 0
        self.blocked: list[bool] = [False] * A
        self.limited = core.limited
        self._settle_arrays = tuple(np.zeros(A, np.int64) for _ in range(3)) + (
            np.zeros(A, bool),)
        self._xy = core.xy.tolist()
        self._move, self._mask = core.move_list, core.mask_list
        self._detour = detour_work(core, 1)
        self._detour_in = (np.zeros(A, np.int64), np.zeros(A, np.int64))  # positions, options
        self._inv_t = 1.0 / core.max_steps
        self._max_steps = core.max_steps

    def reset(self, positions: list[int]) -> None:
        A = self.core.num_agents
        self.positions = list(positions)
        self.t, self.reward = 0, 0.0
        self.invalid, self.blocked = [False] * A, [False] * A
        self.option, self.choosing, self.ignored = [0] * A, [True] * A, [False] * A
        self.duration = 0
        self.monitor.reset(self.positions)
        self._refresh()

    def step(self, actions: list[int]) -> float:
        """Move every agent (masked-out actions stay in place), then step the monitor."""
        if self.options:
            return self._step_options(actions)
        move, mask = self._move, self._mask
        pos = self.positions  # one action per agent (checked by the env): zip needs no strict=
        self.invalid = [not mask[p][a] for p, a in zip(pos, actions)]  # noqa: B905
        pos = [move[p][a] for p, a in zip(pos, actions)]  # noqa: B905
        self.positions = pos = self._settle(self.positions, pos) if self.limited else pos
        self.t += 1
        self.reward = r = self.monitor.step(pos)
        self._refresh()
        return r

    def _step_options(self, actions: list[int]) -> float:
        """One option step: robots that choose start the option of their action (a masked-out
        one stays for one step, ``invalid``), busy robots keep theirs (a non-zero action is
        ``ignored``); then region-mode primitive steps, one letter each, until a robot arrives
        or is blocked (capacity), the hierarchy's configuration (any node's DFA state or
        status) changes, or the episode ends. Returns ``sum_i gamma**i r_i``. The vector env's
        ``kernel.option_rows`` is this loop compiled (numba cannot call the monitor), number
        for number."""
        mask, arrived, move = self._mask, self.core.arrived_list, self._move
        pos, option = self.positions, self.option
        A = len(pos)
        self.invalid, self.ignored = [False] * A, [False] * A
        for i, a in enumerate(actions):
            if not self.choosing[i]:
                self.ignored[i] = a != 0
            elif mask[pos[i]][a]:
                option[i] = a
            else:
                option[i], self.invalid[i] = 0, True
        m, gamma = self.monitor, self.core.gamma
        ret, disc, d = 0.0, 1.0, 0
        detour = self._detour
        while True:
            hs = m.hstate
            if detour is None:
                wanted = [move[p][o] for p, o in zip(pos, option)]  # noqa: B905
            else:  # with capacity: around the robots in the way (``kernel.detour_row``)
                (here, opt), via = self._detour_in, detour[0][0]
                here[:], opt[:] = pos, option
                detour_row(here, opt, via, self.core.move, *detour[2:])
                wanted = detour[1][here, via].tolist()
            pos = self._settle(pos, wanted) if self.limited else wanted
            self.t += 1
            d += 1
            ret += disc * m.step(pos)
            disc *= gamma
            nxt = m.hstate
            changed = nxt is not hs and (nxt.state != hs.state or nxt.status != hs.status)
            if changed or nxt.terminated or self.t >= self._max_steps:
                self.choosing = [True] * A
                break
            self.choosing = ends = [arrived[p][o] == 1 or b for p, o, b in
                                    zip(pos, option, self.blocked)]  # noqa: B905
            if any(ends):
                break
        self.positions, self.duration, self.reward = pos, d, ret
        self._refresh()
        return ret

    def _settle(self, pos: list[int], wanted: list[int]) -> list[int]:
        """Where the robots end when they want ``wanted``: ``world.occupancy.resolve_moves``
        (sets ``blocked``), called only when two robots want one node or two want to swap,
        the only ways a move can be blocked (``envs.kernel._clash`` checks the same)."""
        A = len(pos)
        moves = {(p, w) for p, w in zip(pos, wanted) if p != w}  # noqa: B905
        if len(set(wanted)) == A and moves.isdisjoint([(w, p) for p, w in moves]):
            self.blocked = [False] * A
            return wanted
        cur, want, out, blocked = self._settle_arrays
        cur[:], want[:] = pos, wanted
        resolve_moves(cur, want, self.core.capacity, out, blocked)
        self.blocked = blocked.tolist()
        return out.tolist()

    def action_mask(self) -> np.ndarray:
        """``(agents, actions)`` int8: the valid actions of every robot; a robot whose option
        runs on may only pass (0)."""
        m = self.core.mask[self.positions]
        if self.options and not all(self.choosing):
            m[np.logical_not(self.choosing)] = self.core.busy
        return m

    def _refresh(self) -> None:
        hs = self.monitor.hstate
        template = hs.cache
        if template is None:
            template = hs.cache = self._template_of(hs)
        if self.core.graph is not None:
            template, self._nodes = template
        self._template = template
        self.terminated = term = hs.terminated
        self.truncated = self.t >= self._max_steps and not term

    def _template_of(self, hs: Any) -> np.ndarray:
        """The observation of a configuration with positions and time still zero."""
        c = self.core
        feats = [f for s, p in zip(hs.status, hs.progress, strict=True)
                 for f in (s == PENDING, s == DONE, s == FAILED, p)]
        pad = [0.0] * (len(NODE_FEATURES) * (c.max_nodes - c.num_tree_nodes) + 1)
        flat = np.array([0.0] * c.pos_size + feats + pad, dtype=np.float32)
        if c.graph is not None:  # graph mode: both (``state()`` is the flat vector)
            return flat, c.graph.nodes(hs.state, hs.status, hs.progress)
        return flat

    def graph_obs(self) -> dict[str, np.ndarray]:
        """The graph observation but ``action_mask`` (see ``envs.graph``): ``nodes`` (a copy
        of the configuration's array), ``node_mask``, ``parent``, ``robots``."""
        c = self.core
        g = c.graph
        blocked = self.blocked if self.limited else [False] * c.num_agents
        robots = robot_rows(c.robot_table, self.positions, self.option if self.options else None,
                            blocked, self.t, c.max_steps, c.toward, c.capacity, c.named)
        return {"nodes": self._nodes.copy(), "node_mask": g.node_mask.copy(),
                "parent": g.parent_row.copy(), "robots": robots}

    def global_obs(self) -> np.ndarray:
        """The global state vector (see ``MarketCore``): positions, node features, time."""
        g = self._template.copy()
        xy = self._xy
        g[:self.core.pos_size] = [c for p in self.positions for c in xy[p]]
        g[-1] = min(self.t * self._inv_t, 1.0)
        return g

    def info(self) -> dict[str, Any]:
        """The monitor's info (fresh; its per-node tuples are shared, being immutable) and the
        step count (primitive steps); in option mode also ``duration``."""
        info = self.monitor.info()
        info["step"] = self.t
        if self.options:
            info["duration"] = self.duration
        return info
