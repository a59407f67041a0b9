"""``HLTLMarket-v0``: the joint Gymnasium env, and its numpy-vectorised twin.

One module holds both, as Gymnasium's cartpole does; the package registers both with one
``register(id=..., entry_point=..., vector_entry_point=...)`` (see ``hltl_env.envs.register_envs``).
"""

from __future__ import annotations

import ctypes
import functools
import sys
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hltl_env.envs.core import (
    DEFAULT_MAX_STEPS,
    RESET_OPTIONS_SPEC,
    Episode,
    InvalidActionError,
    MarketCore,
    SpecEpisodes,
    StartStream,
    check_options,
    check_positive_int,
    check_seed,
    draw_key,
    reject_unknown,
)
from hltl_env.envs.graph import graph_spaces
from hltl_env.envs.kernel import (
    detour_work,
    finish_rows,
    move_rows,
    observed_arrays,
    option_rows,
    unit_work,
)
from hltl_env.envs.pool import SpecPool, pool_advance
from hltl_env.envs.render import (
    RENDER_MODES,
    Frame,
    RendererState,
    close_renderer,
    make_renderer,
    render_frame,
)
from hltl_env.errors import HLTLError
from hltl_env.spec import REWARDS, BatchMonitor, SpecLike
from hltl_env.spec.source import SpecSource
from hltl_env.world import MapLike

MAX_NUM_ENVS = 1 << 20  # sub-envs of one vector env (about 1 GB of state for opp_task1)
ENV_ARGUMENTS = ("spec", "map", "reward", "gamma", "max_steps", "action_mode", "start",
                 "render_mode", "renderer", "core", "semantics", "observation_mode")
POOL_SIZE = 64  # compiled specs a vector env with a spec source keeps at once
POOL_REFRESH = 1024  # resets between two replacements of a pool slot by a fresh sample


def market_core(core: MarketCore | None, spec: SpecLike | SpecSource | None,
                map: MapLike | None,
                reward: str, gamma: float,
          max_steps: int | None, action_mode: str, start: Mapping[str, Any] | None,
          semantics: str = "activation", observation_mode: str = "flat") -> MarketCore:
    """The env's ``MarketCore``: ``core`` when given (then no other kwarg may differ from its
    default), else one built from the kwargs. Shared by the joint, vector and parallel envs."""
    if core is not None:
        if not isinstance(core, MarketCore):
            raise HLTLError(f"core must be a MarketCore (or None), got {type(core).__name__}")
        given = {k: v for k, v, default in (
            ("spec", spec, None), ("map", map, None), ("reward", reward, "progress"),
            ("gamma", gamma, 0.99), ("max_steps", max_steps, DEFAULT_MAX_STEPS),
            ("action_mode", action_mode, "neighbor"), ("start", start, None),
            ("semantics", semantics, "activation"),
            ("observation_mode", observation_mode, "flat")) if _differs(v, default)
            and not (k == "max_steps" and v is None)
            and not (k == "spec" and isinstance(v, str) and v == _spec_name(core))}
        if given:
            shown = ", ".join(f"{k}={v!r:.40}" for k, v in given.items())
            raise HLTLError(f"core= already fixes spec, map, reward, gamma, max_steps, "
                            f"action_mode, start, semantics and observation_mode; also got "
                            f"{shown} (build "
                            f"MarketCore(...) with them instead)")
        return core
    return MarketCore(spec, map=map, reward=reward, gamma=gamma,
                      max_steps=DEFAULT_MAX_STEPS if max_steps is None else max_steps,
                      action_mode=action_mode, start=start, semantics=semantics,
                      observation_mode=observation_mode)


def _spec_name(core: MarketCore) -> str | None:
    """The name a spec= that repeats the core's own spec gives (not a conflict)."""
    return core.spec.name if core.spec is not None else None


def _differs(value: Any, default: Any) -> bool:
    """``value`` is not the default (compared without trusting ``==`` on arbitrary objects)."""
    if value is default:
        return False
    return not (type(value) is type(default) and value == default)


def _spaces(core: MarketCore) -> tuple[spaces.Dict, spaces.MultiDiscrete]:
    if core.graph_mode:
        obs = spaces.Dict(graph_spaces(core.max_nodes, core.num_agents,
                                       len(core.world.region_names), core.num_actions,
                                       core.options))
    else:
        obs = spaces.Dict({
            "observation": spaces.Box(0.0, 1.0, (core.obs_size,), dtype=np.float32),
            "action_mask": spaces.Box(0, 1, (core.mask_size,), dtype=np.int8),
        })
    act = spaces.MultiDiscrete(np.full(core.num_agents, core.num_actions, dtype=np.int64))
    return obs, act


class EpisodeViews(RendererState):
    """Read-only views of the running episode, shared by the joint and the parallel env.

    Before the first ``reset()`` there is no episode: ``state()``, ``positions``, ``frame()``
    (so ``render()``) and ``action_masks()`` raise ``HLTLError``. Both envs pickle and
    deep-copy, before and after ``reset()``; a copy steps exactly as the original.
    """

    _episode: Episode
    _started: bool

    def _running(self, what: str) -> Episode:
        if not self._started:
            raise HLTLError(f"call reset() before {what}: no episode is running yet")
        return self._episode

    def state(self) -> np.ndarray:
        """The global state: the ``observation`` vector."""
        return self._running("state()").global_obs()

    @property
    def action_names(self) -> dict[str, list[str]]:
        """Per robot, the name of each of its actions where it stands now (``MarketCore.
        action_names``): "stay", "north", "east", ... in neighbour mode, "stay" and the region
        names in region and option mode (those need no reset)."""
        c = self.core
        if c.action_mode != "neighbor" and not self._started:
            return {a: c.action_names(0) for a in c.agent_ids}
        pos = self._running("action_names").positions
        return {a: c.action_names(int(v)) for a, v in zip(c.agent_ids, pos, strict=True)}

    @property
    def positions(self) -> list[int]:
        """Current map node of every robot, in ``agent_ids`` order."""
        return list(self._running("positions").positions)

    @property
    def monitor(self):
        """The spec monitor of the running episode (``hltl_env.spec.Monitor``)."""
        return self._episode.monitor

    def frame(self) -> Frame:
        """A snapshot for renderers (see ``hltl_env.envs.render``)."""
        return episode_frame(self._running("frame() or render()"))


class HLTLMarketEnv(EpisodeViews, gym.Env):
    """
    ## Description

    Several robots move on the supermarket graph (docs/maps.md) while the environment runs
    the automaton of **every node** of a hierarchical LTL spec (``spec=``) and pays out their
    progress as reward. One learner controls all robots: the action is one move per robot. The
    PettingZoo twin with one learner per robot is ``hltl_env.envs.parallel_env``.

    ## Action Space

    ``MultiDiscrete([max_degree + 1] * num_agents)``, one entry per robot in ``spec.agent_ids``
    order. With ``action_mode="neighbor"`` (default): ``0`` stays, ``k`` moves to
    ``world.neighbors[node, k - 1]``. With ``action_mode="region"`` the space is
    ``MultiDiscrete([num_regions + 1] * num_agents)``: ``0`` stays, ``k`` takes one step along a
    shortest path toward region ``world.region_names[k - 1]`` (staying once inside).
    An action that the mask forbids (no such neighbour, unreachable region) keeps the robot in
    place and sets ``info["invalid_move"]``; one outside the space raises ``InvalidActionError``.

    Node capacity (the map's ``capacity``: 1 per cell on the grid supermarket, unlimited on the
    regions map): the robots' moves are resolved together by ``world.occupancy.resolve_moves``.
    A move into a node that stays full, or a swap of two robots along one edge, is blocked: the
    robot stays and ``info["blocked"]`` says so (lower robot indices win a contested node;
    following a robot that leaves is allowed). Maps without capacity never block.

    With ``action_mode="option"`` (semi-MDP options, docs/envs.md) the space is the
    region mode's, but ``k`` means *go to region k-1 along a shortest path and stay there*
    (``0``: stay for one primitive step). One env step runs primitive steps (each a
    region-mode step and one letter of the monitor) until some robot's option ends (it is
    inside its target region; choosing the region it is in ends after one primitive step),
    any node's DFA state or status changes (an event or an activation: every option ends, as
    the targets may have become useless), or the episode ends; always at least one. With node
    capacity an option goes around robots in the way (``envs.kernel.detour_row``): when a
    robot holds the region node its path ends in, or the next node holds a robot that stays
    or swaps with it, it steps along a shortest path over free nodes to the nearest region
    node with room (a robot that moves on is followed). A robot whose move is still blocked
    ends its option too, so it chooses again. Robots
    whose option runs on keep it: their mask allows only ``0``, their action is ignored (a
    non-zero one sets ``info["ignored"]``), and ``info["choosing"]`` says who chooses now.

    ## Observation Space

    ``Dict(observation=Box(0, 1, (2 A + 4 K + 1,), float32), action_mask=Box(0, 1, (A n,), int8))``
    for ``A`` robots, ``K`` spec nodes and ``n`` actions per robot (``core.obs_size``,
    ``core.num_actions``; opp_task1 on the grid: 3 robots, 15 actions each):

    | index               | observation                                            | min | max |
    |---------------------|--------------------------------------------------------|-----|-----|
    | 2i, 2i+1            | x, y of robot i (map coordinates scaled to [0, 1])     | 0   | 1   |
    | 2A + 4k             | node k (``spec.node_ids`` order) is active (pending)   | 0   | 1   |
    | 2A + 4k + 1         | node k is done                                         | 0   | 1   |
    | 2A + 4k + 2         | node k has failed                                      | 0   | 1   |
    | 2A + 4k + 3         | progress of node k (1 - distance / reset distance)     | 0   | 1   |
    | 2A + 4K             | steps elapsed / ``max_steps``                          | 0   | 1   |

    A node with none of active, done, failed set is inactive: under ``semantics="activation"``
    (default) a node runs only while its parent needs it (docs/semantics.md); under
    ``"event"`` every node is active from the first step until it is done or failed.

    ``action_mask`` is the concatenation of every robot's mask (1 = the action moves or stays as
    intended; staying is always allowed), the flat form ``MaskablePPO`` wants; ``action_masks()``
    returns it too. ``state()`` is the ``observation`` vector. ``env.unwrapped.core
    .observation_table()`` lists the rows for a concrete spec.

    ## Multi-task: a new spec at every reset

    ``spec=`` may be a ``hltl_env.spec.source.SpecSource`` (``SpecList([...])``, or the
    planning layer's ``SpecSampler``): every reset draws a spec from it with the env's
    ``np_random`` (seeded resets reproduce the sequence; ``reset(options={"spec": s})`` runs
    ``s`` -- a name of the list, a shipped name, a dict or a ``Spec`` -- instead). The spaces are
    the source's: ``A = len(source.agents)`` robots (a spec that names fewer keeps the others in
    the world at their team start, with no propositions), actions by the map, ``K =
    source.max_nodes`` node blocks (the flat entries of the nodes past the spec's own are 0).
    ``info["spec"]`` is the running spec's name, ``self.hltl_spec`` the spec itself. Compiled
    specs are cached per content (bounded, least recently used), so a spec seen before costs
    no compilation.

    ## Graph observation (``observation_mode="graph"``)

    A ``Dict`` of padded arrays a learner batches, the same for every spec of a source (the
    multi-task contract; column constants in ``hltl_env.envs.graph``). ``Kmax`` is
    ``source.max_nodes`` (a fixed spec: its node count), ``R`` the robots, ``G`` the map's
    regions (``world.region_names`` order), ``n`` the actions per robot:

    | key           | space                                  | content                                |
    |---------------|----------------------------------------|----------------------------------------|
    | ``nodes``     | ``Box(0, 1, (Kmax, F), float32)``      | node features; row 0 the root, rows breadth-first (children in spec order), padding rows 0 |
    | ``node_mask`` | ``Box(0, 1, (Kmax,), int8)``           | 1 for the spec's nodes                 |
    | ``parent``    | ``Box(-1, Kmax-1, (Kmax,), int64)``    | parent row; -1 for the root and padding|
    | ``robots``    | ``Box(0, 1, (R, Fr), float32)``        | robot features                         |
    | ``action_mask``| ``Box(0, 1, (R n,), int8)``           | as in the flat observation             |

    Node features, ``F = 18 + R + G + R G`` columns:

    | columns                   | feature                                                         |
    |---------------------------|-----------------------------------------------------------------|
    | 0                         | depth / the spec's max depth (root 0)                           |
    | 1                         | is a leaf                                                       |
    | 2-6                       | composite kind one-hot: sequence ``F(a & F b)``, any order ``F a & F b``, either (``F a`` or ``F b``), avoid-until ``!b U a``, other (``spec.shape``) |
    | 7-11                      | leaf kind one-hot: visit, joint visit, several visits, wait-for, other |
    | 12-15                     | status one-hot: inactive, pending, done, failed                 |
    | 16                        | remaining: 1 - the node's progress (1 = nothing done)           |
    | 17                        | relevant in its parent's current DFA state (root: 1)            |
    | 18 .. 18+R-1              | the robots a leaf names                                         |
    | 18+R .. 18+R+G-1          | the regions a leaf names                                        |
    | 18+R+G + r G + g          | pending leaf: robot r standing in region g sets atoms of the leaf that a letter advancing its DFA now needs (``spec.travel.advancing(needed=True)``: in "F health_r1 or F health_r2" only health, for both robots); 0 otherwise |

    Robot features, ``Fr = 3 G + 5`` (``4 G + 6`` in option mode) columns
    (``envs.graph.robot_columns``): ``0..G-1`` region one-hot of its node (all 0 in
    corridors), ``G, G+1`` x, y in [0, 1], ``G+2 .. 2G+1`` hop distance to each region / map
    diameter (1 if unreachable), in option mode ``2G+2 .. 3G+2`` the running option one-hot
    (index 0 = none/stay); then ``blocked`` (its last primitive move was blocked, as
    ``info["blocked"]``), ``clock`` (steps / max_steps, capped at 1), G ``ahead`` bits (its
    next step toward region g goes into a node that the other robots fill now; 0 on maps
    without capacity), last: the current spec names this robot. ``state()`` stays the flat
    vector.

    ## Rewards

    The spec monitor's (docs/semantics.md), the same for every robot: ``"progress"`` (default)
    pays each node's normalised drop in distance to acceptance (1 in total for a node that gets
    done, 0 for one that fails) plus +1 / -1 on success / failure; ``"potential"`` pays
    ``gamma * Phi(s') - Phi(s)`` with ``Phi = -sum of distances`` plus the +1 / -1;
    ``"sparse"`` pays only the +1 / -1.

    In option mode a step pays the discounted sum of its primitive rewards,
    ``sum_i gamma**i * r_i`` with the env's ``gamma``, and ``info["duration"]`` is the number of
    primitive steps, so ``gamma ** duration`` bootstraps the next value (SMDP Q-learning).

    ## Starting State

    Each robot starts on its spec start region (``agents: {r1: {start: dock}}``): robots sharing a
    region get distinct cells of it, drawn from the env's seeded ``np_random``. ``start=`` (or
    ``reset(options={"start": ...})`` for one episode) overrides it per robot with a region name,
    a node name (``"3,2"`` on the grid) or a node index. With node capacity every robot starts
    on a node with room; a start that puts more robots on a node (or into a region) than it
    holds is an ``HLTLError``.

    ## Episode End

    1. Termination: the root node of the spec is done (success) or has failed (violation: its
       automaton can no longer accept, e.g. a sub-task finished in the wrong order).
    2. Truncation: ``max_steps`` steps (default 500) without termination (primitive steps in
       option mode; ``info["step"]`` counts them).

    ``info`` (every step and at reset): ``node_ids``; per node, as tuples in that order,
    ``node_state`` (DFA state), ``node_distance`` (effective distance to acceptance, whole
    numbers, ``inf`` once failed), ``node_status`` (0 pending, 1 done, 2 failed, 3 inactive:
    ``hltl_env.spec.STATUS_NAMES``), ``node_active`` (1 while pending, else 0) and
    ``node_progress`` (0 to 1); ``events`` (``((node, "done" | "failed"), ...)`` this step);
    ``success``; ``violation``; ``invalid_move``, ``blocked`` (bool arrays, per robot);
    ``step``. The tuples are immutable and shared by every step in the same configuration: kept
    infos never change.
    Option mode adds ``duration`` (primitive steps of this step, 0 at reset), ``choosing``,
    ``ignored`` (bool arrays per robot) and ``option`` (per robot the action its option
    repeats). The observation layout is the same in every mode.

    ## Arguments

    | kwarg         | default        | meaning                                                  |
    |---------------|----------------|----------------------------------------------------------|
    | ``spec``      | required       | shipped spec name, path, dict, ``Spec`` or spec source (``self.hltl_spec``); the variant ids fix it |
    | ``map``       | the spec's     | shipped map name (``supermarket``, ``supermarket_regions``), path or ``WorldMap`` |
    | ``reward``    | ``"progress"`` | ``progress``, ``potential`` or ``sparse``                |
    | ``gamma``     | 0.99           | discount of the ``potential`` shaping and of options     |
    | ``max_steps`` | 500            | truncation length                                        |
    | ``action_mode``| ``"neighbor"``| ``neighbor``, ``region`` or ``option``                   |
    | ``start``     | spec's regions | ``{agent: region, node name or index}``                  |
    | ``semantics`` | ``"activation"``| ``activation`` or ``event`` (docs/semantics.md)       |
    | ``observation_mode``| ``"flat"`` | ``flat`` (the vector above) or ``graph`` (the arrays above) |
    | ``render_mode``| None          | ``ansi``, ``human``; ``rgb_array``, ``rerun`` (``viz``)  |
    | ``renderer``  | None           | an object with ``render(frame)`` used for other modes    |

    ``render_mode="ansi"``: ``render()`` returns a text picture; ``"human"``: that picture is
    printed to stdout at every ``reset`` and ``step`` (and ``render()`` returns None).

    Every argument is checked when the env is built: a wrong type or value (``gamma=nan``,
    ``gamma`` outside (0, 1], ``max_steps`` not an int from 1 to 10**9, ``spec=5``, a
    ``start`` that is not a dict) and an unknown keyword raise ``HLTLError`` saying what is
    allowed. ``reset(seed=..., options=...)`` takes a seed ``None`` or int >= 0 and options
    ``None`` or a dict (key ``start``, as ``start=``; other keys are ignored).

    >>> import gymnasium as gym
    >>> import hltl_env
    >>> env = gym.make("HLTLMarket-v0", spec="opp_task1", map="supermarket_regions")
    >>> obs, info = env.reset(seed=0)
    >>> obs["observation"].shape == (env.unwrapped.core.obs_size,), obs["action_mask"].shape
    (True, (12,))
    >>> env.action_space, env.unwrapped.core.semantics
    (MultiDiscrete([4 4 4]), 'activation')

    Variants (``hltl_env.envs.ENV_IDS``): ``HLTLMarket-OPP1-v0`` .. ``-OPP3-`` (the paper's
    tasks on the grid), ``HLTLMarket-Regions-OPP1-v0`` .. (on the region graph),
    ``HLTLMarket-Sampled-L0-v0`` .. ``-L3-`` and ``HLTLMarket-Regions-Sampled-L0-v0`` .. (a new
    sampled spec at every reset, curriculum level 0 to 3). Without ``spec=``,
    ``HLTLMarket-v0`` raises ``HLTLError`` listing the shipped specs and these ids.
    ``action_names`` names every robot's actions where it stands ("stay", "north", ...; the
    region names in region and option mode).

    ## Vectorized environment

    ``gym.make_vec("HLTLMarket-v0", num_envs=N, vectorization_mode="vector_entry_point")`` gives
    ``HLTLMarketVectorEnv``: N copies stepped together by compiled loops (``BatchMonitor``,
    ``hltl_env.envs.kernel``), with next-step auto-reset, producing exactly what N of these envs
    produce. With a spec source it keeps a bounded pool of compiled specs (``pool_size``).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(self, spec: SpecLike | SpecSource | None = None, map: MapLike | None = None,
                 reward: str = "progress",
                 gamma: float = 0.99, max_steps: int = DEFAULT_MAX_STEPS,
                 action_mode: str = "neighbor", start: Mapping[str, Any] | None = None,
                 render_mode: str | None = None, renderer: Any = None,
                 core: MarketCore | None = None, semantics: str = "activation",
                 observation_mode: str = "flat", **unknown: Any):
        reject_unknown(type(self).__name__, unknown, ENV_ARGUMENTS)
        self._renderer_given = renderer is not None
        self._renderer = make_renderer(self, render_mode, renderer)  # (checks both)
        self.render_mode = render_mode
        self.core = c = market_core(core, spec, map, reward, gamma, max_steps, action_mode, start,
                              semantics, observation_mode)
        self.hltl_spec, self.world = c.only_spec(), c.world
        self.spec_source = c.source
        self.agent_ids = c.agent_ids
        self.observation_space, self.action_space = _spaces(c)
        self._episodes = SpecEpisodes(c)
        self._episode = self._episodes.of(c) if c.source is None else None
        self._starts = StartStream(c)
        self._started = False
        self._human = render_mode == "human"

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = check_seed(seed)
        options = check_options(options, RESET_OPTIONS_SPEC)
        start = self.core.start_option(options)
        super().reset(seed=seed)
        self._episode = self._episodes.draw(self.np_random, options.get("spec"))
        self.hltl_spec = self._episode.core.spec
        self._episode.reset(self._starts.next(self.np_random, seed is not None, start))
        self._started = True
        if self._human:
            self.render()
        return self._obs(), self._info()

    def step(self, action: Any):
        if not self._started:
            raise HLTLError("call reset() before step()")
        ep = self._episode
        reward = ep.step(self.core.check_joint_action(action))
        if self._human:
            self.render()
        return self._obs(), reward, ep.terminated, ep.truncated, self._info()

    def _obs(self) -> dict[str, np.ndarray]:
        ep = self._episode
        mask = ep.action_mask() if ep.options else self.core.mask[ep.positions]
        if self.core.graph_mode:
            obs = ep.graph_obs()
            obs["action_mask"] = mask.ravel()
            return obs
        return {"observation": ep.global_obs(), "action_mask": mask.ravel()}

    def _info(self) -> dict[str, Any]:
        ep = self._episode
        info = ep.info()
        if self.spec_source is not None:
            info["spec"] = ep.spec_name
        info["invalid_move"] = np.array(ep.invalid, dtype=bool)
        info["blocked"] = np.array(ep.blocked, dtype=bool) if ep.limited \
            else np.zeros(len(ep.blocked), dtype=bool)
        if ep.options:
            info["choosing"] = np.array(ep.choosing, dtype=bool)
            info["ignored"] = np.array(ep.ignored, dtype=bool)
            info["option"] = np.array(ep.option, dtype=np.int64)
        return info

    def action_masks(self) -> np.ndarray:
        """The flat boolean mask over ``sum(nvec)`` actions (sb3-contrib ``MaskablePPO``)."""
        return self._running("action_masks()").action_mask().ravel().astype(bool)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; e.g. "
                            'gym.make("HLTLMarket-OPP1-v0", render_mode="ansi")')
            return None
        return render_frame(self.frame(), self.render_mode, self._renderer)

    def close(self) -> None:
        if self._renderer is not None:
            close_renderer(self._renderer)
            self._renderer = None


def _space_bytes(space: spaces.Space) -> int:
    """Bytes of one sample of ``space`` (Dict/Tuple of arrays)."""
    if isinstance(space, spaces.Dict):
        return sum(_space_bytes(s) for s in space.spaces.values())
    if isinstance(space, spaces.Tuple):
        return sum(_space_bytes(s) for s in space.spaces)
    dtype = np.dtype(space.dtype) if space.dtype is not None else np.dtype(np.int64)
    return int(np.prod(space.shape or (), dtype=np.int64)) * dtype.itemsize


def _memory_available() -> int | None:
    """Bytes this process may still allocate: the smaller of the system's available memory
    and its address-space limit (``RLIMIT_AS``) left; None where neither can be read."""
    import resource

    avail = []
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail.append(int(line.split()[1]) * 1024)
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm", encoding="ascii") as fh:
                used = int(fh.read().split()[0]) * resource.getpagesize()
            avail.append(max(soft - used, 0))
    except (OSError, ValueError, IndexError):
        pass
    return min(avail) if avail else None


def check_batch_memory(num_envs: int, space: spaces.Space, what: str) -> None:
    """Refuse a vector env whose observation batch cannot fit in memory, before allocating it:
    the error gives the estimate (four batches: the batched space's low and high bounds, the
    observations kept and the ones returned)."""
    need = 4 * num_envs * _space_bytes(space)
    avail = _memory_available()
    if avail is not None and need > avail:
        raise HLTLError(f"num_envs={num_envs} with {what} needs about {need / 2**30:.2f} GiB "
                        f"for its observation arrays ({_space_bytes(space)} bytes per "
                        f"sub-env), more than the {avail / 2**30:.2f} GiB this process can "
                        "allocate: use fewer sub-envs (or a smaller observation)")


@functools.cache
def _keep_freed_memory() -> None:
    """Ask glibc to keep freed memory in the heap (Linux; once per process).

    A step of 4096 sub-envs returns ~4 MB of fresh arrays. By default glibc serves blocks that
    large with ``mmap`` and hands freed memory back to the OS at once, so every step would
    page-fault its outputs in again (twice the step time). Elsewhere this does nothing.
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
    mallopt(M_MMAP_THRESHOLD, 32 << 20)  # glibc's maximum
    mallopt(M_TRIM_THRESHOLD, 256 << 20)


def episode_frame(ep: Episode) -> Frame:
    m, c = ep.monitor, ep.core
    hs = m.hstate
    return Frame(world=c.world, spec=c.spec, agent_ids=c.agent_ids,
                 positions=tuple(ep.positions), node_ids=c.node_ids,
                 node_state=hs.state, node_status=hs.status,
                 node_distance=hs.distance, node_progress=hs.progress,
                 events=m.event_tuple, t=ep.t, max_steps=c.max_steps, reward=ep.reward,
                 success=hs.success, violation=hs.failed)


class HLTLMarketVectorEnv(RendererState, VectorEnv):
    """``num_envs`` copies of ``HLTLMarketEnv`` stepped at once.

    A step is three compiled passes over the sub-envs, with no numpy temporaries: move (or draw
    the next start), read the letters (``BatchMonitor``), write rewards, ends and observations
    (``hltl_env.envs.kernel``). At N = 4096 that is ~90% of the bare movement's speed.

    Same kwargs, spaces (batched), rewards and info as ``HLTLMarketEnv``; sub-env ``i`` equals a
    ``HLTLMarketEnv`` reset with seed ``seed + i`` (or ``seed[i]`` for a list) and stepped with
    the same actions, including across resets. Auto-reset is ``NextStep`` (Gymnasium's default):
    the step after a sub-env terminated or truncated resets it, ignores its action and returns
    its reset observation with reward 0 and ``info`` of the reset. ``reset(options=
    {"reset_mask": mask})`` resets only the masked sub-envs (the first reset resets them all).

    ``info`` holds ``(num_envs, ...)`` arrays of the single env's keys (``node_ids`` is the
    attribute ``self.node_ids``), each with its ``_key`` mask as Gymnasium's vector infos have;
    the events are ``node_event`` (int8 per node: 0, 1 done now, 2 failed now), as a list
    cannot batch; ``node_active`` is an int8 ``(num_envs, K)`` array (always fresh).
    **Pool** (``spec=`` a ``SpecSource``, or ``observation_mode="graph"``): the passes of
    ``hltl_env.envs.pool``. The env keeps ``pool_size`` (default 64) compiled specs, one
    ``BatchMonitor`` per slot over the rows running it; a sub-env draws a slot (uniformly, from
    the env's ``np_random``) at each reset. A ``SpecList`` of at most ``pool_size`` specs is
    the pool; a larger source is sampled, and every ``pool_refresh`` (default 1024) resets the
    oldest slot is retired (dropped once its last row resets) and a fresh sample takes a slot
    (one ``source.sample``: a planner-checked ``SpecSampler`` draw takes ~0.3 s here).
    The pool is built at the first reset, and again at each seeded reset of a sampled pool.
    Sub-env i equals a ``HLTLMarketEnv`` of the same source reset with the same seed and
    ``options={"spec": <its spec>}`` at each episode. ``info`` then holds ``spec`` (the slot
    index of each row; ``self.pool_names`` names the slots), ``success``, ``violation``,
    ``invalid_move``, ``blocked``, ``step`` and the option keys; the per-node arrays, whose
    width varies from spec to spec, are not in it (``frame(i)`` shows a row's nodes).

    ``copy=False`` skips copying the observations (a read-only view of the env's buffer) and
    the other per-node arrays (then they are valid until the next step). In option mode one
    compiled call runs every row's primitive steps (rows that finished their option step skip
    the rest); ``duration``, ``choosing``, ``ignored`` and ``option`` are ``(num_envs,)`` /
    ``(num_envs, agents)`` arrays.

    Arguments are checked as the single env's; ``num_envs`` is an int from 1 to 2**20,
    ``pool_size`` from 1 to 2**16, ``pool_refresh`` None (never) or an int >= 1. ``reset``
    takes ``seed`` None, an int >= 0 or a sequence of ``num_envs`` of them, and ``options`` None
    or a dict (``start``, ``reset_mask``: a bool array of shape ``(num_envs,)``). It pickles and
    deep-copies (the compiled kernels are module functions; the monitor's tables are arrays).

    >>> import gymnasium as gym
    >>> import hltl_env
    >>> envs = gym.make_vec("HLTLMarket-OPP1-v0", num_envs=8,
    ...                     vectorization_mode="vector_entry_point")
    >>> obs, info = envs.reset(seed=0)
    >>> obs["observation"].shape == (8, envs.unwrapped.core.obs_size), info["node_active"].dtype
    (True, dtype('int8'))
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, spec: SpecLike | SpecSource | None = None,
                 map: MapLike | None = None,
                 reward: str = "progress", gamma: float = 0.99, max_steps: int | None = None,
                 action_mode: str = "neighbor", start: Mapping[str, Any] | None = None,
                 render_mode: str | None = None, renderer: Any = None,
                 max_episode_steps: int | None = None, copy: bool = True,
                 core: MarketCore | None = None, semantics: str = "activation",
                 observation_mode: str = "flat", pool_size: int = POOL_SIZE,
                 pool_refresh: int | None = POOL_REFRESH, **unknown: Any):
        reject_unknown(type(self).__name__, unknown,
                       ("num_envs", "max_episode_steps", "copy", "pool_size", "pool_refresh",
                        *ENV_ARGUMENTS))
        pool_size = check_positive_int("pool_size", pool_size, 1 << 16)
        if pool_refresh is not None:
            pool_refresh = check_positive_int("pool_refresh", pool_refresh)
        N = check_positive_int("num_envs", num_envs, MAX_NUM_ENVS)
        if not isinstance(copy, bool | np.bool_):
            raise HLTLError(f"copy must be a bool, got {type(copy).__name__} {copy!r:.60}")
        if max_steps is None:
            max_steps = max_episode_steps
        self._renderer_given = renderer is not None
        self._renderer = make_renderer(self, render_mode, renderer)  # (checks both)
        self.render_mode = render_mode
        self.core = c = market_core(core, spec, map, reward, gamma, max_steps, action_mode, start,
                              semantics, observation_mode)
        self.hltl_spec, self.world = c.only_spec(), c.world
        self.spec_source = c.source
        self.agent_ids, self.node_ids = c.agent_ids, c.node_ids
        self.num_envs = N
        self.copy = bool(copy)
        self.single_observation_space, self.single_action_space = _spaces(c)
        check_batch_memory(N, self.single_observation_space,
                           f"observation_mode={c.observation_mode!r}")
        self.observation_space = batch_space(self.single_observation_space, N)
        self.action_space = batch_space(self.single_action_space, N)
        # a spec source or the graph observation: the pool's passes (``envs.pool``)
        self._pooled = c.source is not None or c.graph_mode
        if self._pooled:
            self._init_pool(pool_size, pool_refresh)
            return
        self.monitor = BatchMonitor(c.spec, c.world, N, reward=c.reward, gamma=c.gamma,
                                    compiled=c.compiled)
        _keep_freed_memory()
        A, K, n = c.num_agents, c.num_tree_nodes, c.num_actions
        self._init_rows()
        m = self.monitor
        self._mode = REWARDS.index(m.reward_mode)
        # the observations, kept from step to step: ``finish_rows`` rewrites a row's per-node
        # block only when the monitor changed it
        self._obs = np.zeros((N, c.obs_size), dtype=np.float32)
        self._option_monitor = (m.reward, m.terminated, m.quiet)
        # the kernels' slots (``option_rows``): the one monitor as a pool of one slot whose
        # row i is row i, its positions and sub-step ``what`` the env's own
        rows = np.arange(N, dtype=np.int64)
        self._slot = (np.array([N], dtype=np.int64), (rows,), (self._option_scratch[0],),
                      (self.positions,), (m.rows,), (m.tables,), (m.start_cache,), (m.work,))
        self._finish_slot = (self._slot[0], (rows,), (observed_arrays(m),), ((np.zeros(1),),),
                             m.success, m.failed, self._obs, None, None)
        self._dims = (N, A, K, n)

    def _init_rows(self) -> None:
        """The per-sub-env state both vector steps (fixed spec, pool) keep."""
        c, N = self.core, self.num_envs
        A = c.num_agents
        self.positions = np.zeros((N, A), dtype=np.int64)
        self.t = np.zeros(N, dtype=np.int64)  # steps of each sub-env's episode
        self._done = np.zeros(N, dtype=bool)  # ended at the last step: the next step resets it
        self._invalid = np.zeros((N, A), dtype=bool)
        self._blocked = np.zeros((N, A), dtype=bool)
        self._capacity = c.capacity if c.limited else None  # (None: the kernels skip the rule)
        self._keys: np.ndarray | None = None  # per sub-env start key and episode counter
        self._episodes = np.zeros(N, dtype=np.int64)
        self._starts = c.flat_start_groups()
        self._what = np.zeros(N, dtype=np.int8)  # per sub-env, this step: STEP or RESET
        self._unit = unit_work(A, c.move.shape[0])  # (``unit_moves``' scratch)
        self._detour = detour_work(c, N)  # (``detour_row``'s, option moves around robots)
        # option mode: the running options, each row's last step and what option_rows reads
        self._option = np.zeros((N, A), dtype=np.int64)
        self._choosing = np.ones((N, A), dtype=bool)
        self._ignored = np.zeros((N, A), dtype=bool)
        self._duration = np.zeros(N, dtype=np.int64)
        self._return = np.zeros(N)
        self._option_scratch = (np.zeros(N, dtype=np.int8), np.ones(N),
                                np.zeros(N, dtype=np.int64), np.zeros(N, dtype=np.int64))
        self._all = np.ones(N, dtype=bool)
        self._all.setflags(write=False)

    def _init_pool(self, pool_size: int, pool_refresh: int | None) -> None:
        """The state of a pooled vector env (``envs.pool``): per-row arrays; the pool itself
        is built at the first reset (from the seeded generator when it samples)."""
        c, N = self.core, self.num_envs
        A, n = c.num_agents, c.num_actions
        self._pool_args = (pool_size, pool_refresh)
        self._pool: SpecPool | None = None
        self.monitor = None
        self._init_rows()
        self._mon = (np.zeros(N), np.zeros(N, dtype=bool), np.zeros(N, dtype=bool))
        self._success = np.zeros(N, dtype=bool)
        self._failed = np.zeros(N, dtype=bool)
        self._dims = (N, A, c.max_nodes, n)
        space = self.single_observation_space
        self._obs = None if c.graph_mode else np.zeros((N, c.obs_size), dtype=np.float32)
        self._graph = tuple(np.zeros((N,) + space[k].shape, dtype=space[k].dtype)
                            for k in ("nodes", "node_mask", "parent", "robots")) \
            if c.graph_mode else None
        if c.graph_mode:
            self._graph[2][:] = -1

    @property
    def pool_names(self) -> list[str]:
        """The spec name of every pool slot (``info["spec"]`` holds slot indices)."""
        if self._pool is None:
            raise HLTLError("call reset() first: the pool is built at the first reset")
        return self._pool.names

    @property
    def pool(self) -> SpecPool | None:
        """The compiled specs and which row runs which (None before the first reset and for
        a fixed spec with the flat observation)."""
        return self._pool if self._pooled else None

    def _pool_reset(self, rows: np.ndarray, which: np.ndarray, seeded: bool) -> Any:
        N, c = self.num_envs, self.core
        if self._pool is None or (seeded and self._pool.sampled):
            self._pool = SpecPool(c, N, *self._pool_args, self.np_random)
        self._pool.assign(which, self.np_random)
        what = np.zeros(N, dtype=np.int8)
        what[which] = 2  # RESET
        pool_advance(what, self.positions, REWARDS.index(c.reward), c.gamma,
                     *self._pool.lists, *self._mon)
        self._restart(rows, which)
        mask = np.empty((N, c.mask_size), dtype=np.int8)
        self._pool_finish(None, mask, None, None, None)
        return self._pool_obs(mask), self._pool_info()

    def _pool_finish(self, what, mask, rewards, terminated, truncated) -> None:
        c = self.core
        reward, quiet, term = self._mon  # (option steps pay their discounted sums)
        finish_rows(what, c.max_steps, self.positions, self.t, c.xy, c.mask,
                    (self._return if c.options and what is not None else reward, term, quiet),
                    mask,
                    rewards, terminated, truncated, self._done,
                    self._choosing if c.options else None, *self._pool.finish_lists,
                    self._success, self._failed, self._obs, self._graph,
                    self._robot_in() if c.graph_mode else None)

    def _robot_in(self) -> tuple:
        """``envs.kernel.write_robots``'s inputs (graph mode)."""
        c = self.core
        return (c.robot_table, self._option if c.options else None, self._blocked, c.toward,
                c.capacity if c.limited else np.zeros(0, np.int32))

    def _pool_obs(self, mask: np.ndarray) -> dict[str, np.ndarray]:
        if self._graph is None:
            return {"observation": self._observation(), "action_mask": mask}
        out = {}
        for k, a in zip(("nodes", "node_mask", "parent", "robots"), self._graph, strict=True):
            if self.copy:
                out[k] = a.copy()
            else:
                out[k] = v = a.view()
                v.flags.writeable = False
        out["action_mask"] = mask
        return out

    def _pool_step(self, a: np.ndarray):
        N, A, K, n = self._dims
        c, what, pool = self.core, self._what, self._pool
        if a.size and (a.min() < 0 or a.max() >= n):
            bad = int(np.flatnonzero((a.ravel() < 0) | (a.ravel() >= n))[0])
            i, j = divmod(bad, A)
            raise InvalidActionError(
                f"env {i}, agent {self.agent_ids[j]}: action {a[i, j]} is not in Discrete({n}) "
                f"({c.describe_actions()})")
        pool.assign(np.flatnonzero(self._done), self.np_random)
        invalid, blocked = np.empty((N, A), dtype=bool), np.empty((N, A), dtype=bool)
        mode = REWARDS.index(c.reward)
        if c.options:
            ignored = np.empty((N, A), dtype=bool)
            option_rows(a, self._done, self.positions, self._keys, self._episodes, self.t,
                        c.move, c.mask, c.arrived, self._starts, self._option, self._choosing,
                        what, invalid, ignored, self._duration, self._return,
                        self._option_scratch, c.max_steps, c.gamma,
                        (self._mon[0], self._mon[2], self._mon[1]), mode, c.gamma,
                        self._capacity, blocked, self._unit, self._detour, *pool.lists)
            self._ignored = ignored
        else:
            move_rows(a, self._done, self.positions, self._keys, self._episodes, self.t, c.move,
                      c.mask, self._starts, what, invalid, self._capacity, blocked, self._unit)
            pool_advance(what, self.positions, mode, c.gamma, *pool.lists, *self._mon)
        self._invalid, self._blocked = invalid, blocked
        mask = np.empty((N, c.mask_size), dtype=np.int8)
        rewards, terminated, truncated = np.empty(N), np.empty(N, bool), np.empty(N, bool)
        self._pool_finish(what, mask, rewards, terminated, truncated)
        return (self._pool_obs(mask), rewards, terminated, truncated, self._pool_info())

    def _pool_info(self) -> dict[str, Any]:
        return self._batched_info({"spec": self._pool.slot_of.copy()}, self._success,
                                  self._failed)

    def _batched_info(self, head: dict[str, Any], success: np.ndarray,
                      failed: np.ndarray) -> dict[str, Any]:
        """``head`` and the keys every vector step reports, each with its all-true ``_key`` mask."""
        info = {
            **head,
            "success": success.copy(),
            "violation": failed.copy(),
            "invalid_move": self._invalid,
            "blocked": self._blocked,
            "step": self.t.copy(),
        }
        if self.core.options:
            info.update(duration=self._duration.copy(), choosing=self._choosing.copy(),
                        ignored=self._ignored, option=self._option.copy())
        for k in list(info):
            info["_" + k] = self._all
        return info

    # -- reset / step --------------------------------------------------------------------------

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None):
        N = self.num_envs
        seeds = self._check_seeds(seed)
        options = check_options(options, ("start", "reset_mask"))
        rows = np.ones(N, dtype=bool)
        if options.get("reset_mask") is not None:
            rows = np.asarray(options["reset_mask"])
            if rows.shape != (N,) or rows.dtype != bool:
                raise HLTLError(f"reset_mask must be a bool array of shape ({N},), got "
                                f"{type(options['reset_mask']).__name__} of {rows.dtype} "
                                f"{rows.shape}")
            if self._keys is None:  # the first reset: no sub-env has a state to keep yet
                rows = np.ones(N, dtype=bool)
        start = self.core.start_option(options)
        super().reset(seed=seeds[0] if isinstance(seed, int | np.integer) else None)
        # the start stream of each reset row: reseeded (as the single env), or its next episode
        self._episodes[rows] += 1
        if self._keys is None:
            self._keys = self.np_random.integers(0, 2**63, size=N).astype(np.uint64)
            self._episodes[:] = 0
        for i, s in enumerate(seeds):
            if s is not None and rows[i]:
                self._keys[i] = draw_key(seeding.np_random(s)[0])
                self._episodes[i] = 0
        which = np.flatnonzero(rows)
        if which.size:
            self.positions[which] = self.core.sample_starts(self._keys[which],
                                                            self._episodes[which], start)
        if self._pooled:
            return self._pool_reset(rows, which, seed is not None)
        self.monitor.reset(self.positions, which)
        self._restart(rows, which)
        c = self.core
        mask = np.empty((N, c.mask_size), dtype=np.int8)
        m = self.monitor
        finish_rows(None, c.max_steps, self.positions, self.t, c.xy, c.mask,
                    (m.reward, m.terminated, m.quiet), mask, None, None, None, None,
                    self._choosing if c.options else None, *self._finish_slot)
        return {"observation": self._observation(), "action_mask": mask}, self._info()

    def _restart(self, rows: np.ndarray, which: np.ndarray) -> None:
        """Clear the step count and the flags of the rows that reset now (in fresh flag arrays:
        the last step's info holds the old ones)."""
        self.t[which] = 0
        self._done[rows] = False
        self._invalid, self._blocked = self._invalid.copy(), self._blocked.copy()
        self._ignored = self._ignored.copy()
        self._invalid[rows] = self._blocked[rows] = self._ignored[rows] = False
        self._option[rows], self._choosing[rows] = 0, True
        self._duration[rows] = 0

    def _check_seeds(self, seed: Any) -> list[int | None]:
        """One seed (or None) per sub-env: ``seed + i`` for an int, the entries of a sequence."""
        N = self.num_envs
        if seed is None:
            return [None] * N
        if isinstance(seed, int | np.integer) and not isinstance(seed, bool):
            first = check_seed(seed)
            return [first + i for i in range(N)]
        if isinstance(seed, str | bytes) or not isinstance(seed, Sequence | np.ndarray):
            raise HLTLError(f"seed must be None, an int >= 0 or a list of {N} of them (None "
                            f"for no reseeding), got {type(seed).__name__} {seed!r:.60}")
        seeds = [check_seed(s) for s in seed]
        if len(seeds) != N:
            raise HLTLError(f"reset: {len(seeds)} seeds for {N} envs")
        return seeds

    def _observation(self) -> np.ndarray:
        """A fresh copy of the observations, or (``copy=False``) a read-only view of the buffer:
        the next step rewrites it, and a caller's writes would leak into the rows it keeps."""
        if self.copy:
            return self._obs.copy()
        view = self._obs.view()
        view.flags.writeable = False
        return view

    def step(self, actions: Any):
        if self._keys is None:
            raise HLTLError("call reset() before step()")
        N, A, K, n = self._dims
        a = np.asarray(actions)
        if a.shape != (N, A) or a.dtype.kind not in "iu":
            raise InvalidActionError(
                f"actions must be an int array of shape ({N}, {A}) (one action per env and "
                f"agent {list(self.agent_ids)}), got {a.dtype} {a.shape}")
        if self._pooled:
            return self._pool_step(a)
        c, mon, what = self.core, self.monitor, self._what
        invalid, blocked = np.empty((N, A), dtype=bool), np.empty((N, A), dtype=bool)
        if c.options:
            ignored = np.empty((N, A), dtype=bool)
            bad = option_rows(a, self._done, self.positions, self._keys, self._episodes, self.t,
                              c.move, c.mask, c.arrived, self._starts, self._option,
                              self._choosing, what, invalid, ignored, self._duration,
                              self._return, self._option_scratch, c.max_steps, c.gamma,
                              self._option_monitor, self._mode, mon.gamma,
                              self._capacity, blocked, self._unit, self._detour, *self._slot)
        else:
            bad = move_rows(a, self._done, self.positions, self._keys, self._episodes, self.t,
                            c.move, c.mask, self._starts, what, invalid, self._capacity,
                            blocked, self._unit)
        if bad >= 0:
            i, j = divmod(bad, A)
            raise InvalidActionError(
                f"env {i}, agent {self.agent_ids[j]}: action {a[i, j]} is not in Discrete({n}) "
                f"({c.describe_actions()})")
        self._invalid, self._blocked = invalid, blocked
        if c.options:
            self._ignored = ignored
        else:
            mon.advance(what, self.positions)
        mask = np.empty((N, c.mask_size), dtype=np.int8)
        rewards, terminated, truncated = np.empty(N), np.empty(N, bool), np.empty(N, bool)
        finish_rows(what, c.max_steps, self.positions, self.t, c.xy, c.mask,
                    (self._return if c.options else mon.reward, mon.terminated, mon.quiet), mask,
                    rewards, terminated, truncated, self._done,
                    self._choosing if c.options else None, *self._finish_slot)
        return ({"observation": self._observation(), "action_mask": mask}, rewards, terminated,
                truncated, self._info())

    def _info(self) -> dict[str, Any]:
        mon, cp = self.monitor, self.copy
        return self._batched_info({
            "node_state": mon.state.copy() if cp else mon.state,
            "node_distance": mon.distance.copy() if cp else mon.distance,
            "node_status": mon.status.copy() if cp else mon.status,
            "node_active": mon.active,
            "node_progress": mon.progress.copy() if cp else mon.progress,
            "node_event": mon.event.copy(),
        }, mon.success, mon.failed)

    def action_masks(self) -> np.ndarray:
        """``(num_envs, sum(nvec))`` boolean masks of the current positions."""
        if self._keys is None:
            raise HLTLError("call reset() before action_masks(): no episode is running yet")
        N, A, K, n = self._dims
        m = self.core.mask[self.positions]
        if self.core.options:
            m[~self._choosing] = self.core.busy
        return m.reshape(N, A * n).astype(bool)

    # -- rendering -----------------------------------------------------------------------------

    def frame(self, i: int = 0) -> Frame:
        """A snapshot of sub-env ``i`` for renderers."""
        if self._keys is None:
            raise HLTLError("call reset() before frame() or render(): no episode is running yet")
        if isinstance(i, bool) or not isinstance(i, int | np.integer) \
                or not 0 <= i < self.num_envs:
            raise HLTLError(f"frame(i): i must be an int from 0 to {self.num_envs - 1}, got "
                            f"{type(i).__name__} {i!r:.60}")
        mon, c, j = self.monitor, self.core, i
        if self._pooled:  # the row's slot: its spec, and the row's place in its monitor
            slot = self._pool.slots[int(self._pool.slot_of[i])]
            mon, c, j = slot.monitor, slot.core, int(self._pool.local_of[i])
        events = tuple((c.node_ids[k], "done") for k in np.flatnonzero(mon.event[j] == 1)) + \
            tuple((c.node_ids[k], "failed") for k in np.flatnonzero(mon.event[j] == 2))
        return Frame(world=c.world, spec=c.spec, agent_ids=c.agent_ids,
                     positions=tuple(self.positions[i].tolist()), node_ids=c.node_ids,
                     node_state=tuple(mon.state[j].tolist()),
                     node_status=tuple(mon.status[j].tolist()),
                     node_distance=tuple(mon.distance[j].tolist()),
                     node_progress=tuple(mon.progress[j].tolist()), events=events,
                     t=int(self.t[i]), max_steps=c.max_steps, reward=float("nan"),
                     success=bool(mon.success[j]), violation=bool(mon.failed[j]))

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        return tuple(render_frame(self.frame(i), self.render_mode, self._renderer)
                     for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            close_renderer(self._renderer)
            self._renderer = None
