"""``hltl_market_v0``: the PettingZoo parallel env, one learner per robot.

``parallel_env(**kwargs)`` builds it; ``env(**kwargs)`` is its AEC form (PettingZoo's
``parallel_to_aec`` conversion, with the order checks raising ``HLTLError``).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper
from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from hltl_env import argtypes
from hltl_env.envs.core import (
    DEFAULT_MAX_STEPS,
    RESET_OPTIONS_SPEC,
    MarketCore,
    SpecEpisodes,
    StartStream,
    check_options,
    check_positive_int,
    check_seed,
    reject_unknown,
)
from hltl_env.envs.graph import graph_spaces
from hltl_env.envs.market import ENV_ARGUMENTS, EpisodeViews, market_core
from hltl_env.envs.render import (
    RENDER_MODES,
    close_renderer,
    make_renderer,
    render_frame,
)
from hltl_env.errors import HLTLError
from hltl_env.spec import SpecLike
from hltl_env.spec.source import SpecSource
from hltl_env.world import MapLike

# PettingZoo's test suites build ``parallel_env()`` with no arguments: its spec defaults to
# opp_task1 (HLTLMarket-v0 has no default); ``spec=None`` is the error that lists the choices
_DEFAULT_SPEC: Any = type("DefaultSpec", (), {"__repr__": lambda self: "'opp_task1'"})()


class MarketParallelEnv(EpisodeViews, ParallelEnv):
    """
    ## Description

    The multi-robot supermarket of ``HLTLMarket-v0`` with one PettingZoo agent per robot of the
    spec (``possible_agents == list(spec.agent_ids)``, e.g. ``["r1", "r2", "r3"]`` for
    opp_task1). The environment runs the automaton of every node of the hierarchical spec and
    pays its progress to all robots alike (a team reward).

    ## Action Space

    Per agent ``Discrete(max_degree + 1)``: ``0`` stays, ``k`` moves to
    ``world.neighbors[node, k - 1]``; with ``action_mode="region"``, ``Discrete(num_regions + 1)``:
    ``k`` steps toward region ``world.region_names[k - 1]``; with ``action_mode="option"``,
    the same space, ``k`` going all the way to that region (a step lasts until some robot
    arrives or the hierarchy changes; see ``HLTLMarketEnv``): an agent whose option runs on
    may only pass ``0`` (its mask), anything else is ignored (``infos[agent]["ignored"]``),
    and ``infos[agent]["choosing"]`` says whether it chooses now. A masked-out action keeps
    the robot in place (``infos[agent]["invalid_move"]``); an action outside the space raises
    ``InvalidActionError``. An agent missing from the action dict stays (or keeps its option).
    On a map with node capacity, a move into a full node or a swap is blocked
    (``infos[agent]["blocked"]``; see ``HLTLMarketEnv``).

    ## Observation Space

    Per agent ``Dict(observation=Box(0, 1, (2 A + 4 K + 1,), float32),
    action_mask=Box(0, 1, (n,), int8))``; the vector is the joint env's with the agent's own
    position first:

    | index               | observation                                            | min | max |
    |---------------------|--------------------------------------------------------|-----|-----|
    | 0, 1                | own x, y (map coordinates scaled to [0, 1])            | 0   | 1   |
    | 2j, 2j+1 (j >= 1)   | x, y of the j-th other robot (``possible_agents`` order)| 0   | 1   |
    | 2A + 4k             | node k (``spec.node_ids`` order) is active (pending)   | 0   | 1   |
    | 2A + 4k + 1         | node k is done                                         | 0   | 1   |
    | 2A + 4k + 2         | node k has failed                                      | 0   | 1   |
    | 2A + 4k + 3         | progress of node k (1 - distance / reset distance)     | 0   | 1   |
    | 2A + 4K             | steps elapsed / ``max_steps``                          | 0   | 1   |

    None of active, done, failed: the node is inactive (``semantics="activation"``, the
    default: it has not started, or its parent no longer needs it; docs/semantics.md).

    ``state()`` is the global vector (every robot in ``possible_agents`` order), as
    ``state_space`` describes.

    ``observation_mode="graph"``: per agent the joint env's graph arrays (``nodes``,
    ``node_mask``, ``parent``, ``robots``; see ``HLTLMarketEnv``), its own ``action_mask``
    (n,) and ``agent``, its one-hot (A,) int8. ``spec=`` a ``SpecSource``: a new spec at every
    reset, as in ``HLTLMarketEnv`` (``infos[agent]["spec"]`` names it; ``possible_agents``
    is the source's team).

    ## Rewards, Starting State, Episode End

    As ``HLTLMarketEnv``: the monitor's reward (``progress``, ``potential`` or ``sparse``) for
    every agent; starts on the spec's start regions (distinct seeded cells) or ``start=``; all
    agents terminate together when the root node is done or failed, and are truncated together
    after ``max_steps`` (alias ``max_cycles``). Finished agents leave ``self.agents``.
    ``infos[agent]``: the joint env's info keys, with ``invalid_move``, ``blocked`` (and in
    option mode ``choosing``, ``ignored``, ``option``) for that agent; option steps pay every
    agent the discounted sum of their primitive rewards and carry ``duration``.

    ## Arguments

    ``parallel_env(spec="opp_task1", map=None, reward="progress", gamma=0.99, max_steps=500,
    action_mode="neighbor", start=None, render_mode=None, renderer=None,
    semantics="activation", max_cycles=None, observation_mode="flat")``; see
    ``HLTLMarketEnv``. ``max_cycles`` is
    PettingZoo's name for ``max_steps`` (give one of them); the same checks apply, and
    ``step`` takes a dict ``{agent: action}`` (anything else is an ``HLTLError``).

    Agent names are the spec's robot names (``r1``, ``r2``, ...), the names its propositions
    carry (``grocery_r1``), so PettingZoo's ``api_test`` warns that it recommends names like
    ``robot_0``; renaming would make the agents differ from the spec they serve.

    >>> from hltl_env.envs import parallel_env
    >>> env = parallel_env(spec="opp_task1", map="supermarket_regions")
    >>> obs, infos = env.reset(seed=0)
    >>> env.agents, obs["r1"]["observation"].shape == (env.core.obs_size,), env.action_space("r1")
    (['r1', 'r2', 'r3'], True, Discrete(4))

    ## Version History

    * v0: initial version.
    """

    metadata = {"name": "hltl_market_v0", "render_modes": RENDER_MODES, "render_fps": 4,
                "is_parallelizable": True}

    def __init__(self, spec: SpecLike | SpecSource | None = _DEFAULT_SPEC,
                 map: MapLike | None = None, reward: str = "progress",
                 gamma: float = 0.99, max_steps: int = DEFAULT_MAX_STEPS,
                 action_mode: str = "neighbor", start: Mapping[str, Any] | None = None,
                 render_mode: str | None = None, renderer: Any = None,
                 core: MarketCore | None = None, semantics: str = "activation",
                 max_cycles: int | None = None, observation_mode: str = "flat",
                 **unknown: Any):
        reject_unknown(type(self).__name__, unknown, ("max_cycles", *ENV_ARGUMENTS))
        if max_cycles is not None:
            max_cycles = check_positive_int("max_cycles", max_cycles)
            max_steps = check_positive_int("max_steps", max_steps)
            if max_steps not in (DEFAULT_MAX_STEPS, max_cycles):
                raise HLTLError(f"max_cycles={max_cycles} and max_steps={max_steps!r} disagree "
                                "(max_cycles is PettingZoo's name for max_steps: give one)")
            if core is None:
                max_steps = max_cycles  # (with core=, the core is copied below)
        self._renderer_given = renderer is not None
        self._renderer = make_renderer(self, render_mode, renderer)  # (checks both)
        self.render_mode = render_mode
        if spec is _DEFAULT_SPEC:  # opp_task1, unless a core fixes the spec
            spec = None if core is not None else "opp_task1"
        self.core = c = market_core(core, spec, map, reward, gamma, max_steps, action_mode, start,
                              semantics, observation_mode)
        if core is not None and max_cycles is not None and c.max_steps != max_cycles:
            c = copy.copy(c)
            c.max_steps = max_cycles
            self.core = c
        self.hltl_spec, self.world = c.only_spec(), c.world
        self.spec_source = c.source
        self.possible_agents = list(c.agent_ids)
        self.agents: list[str] = []
        # one space object per agent, the same on every call (PettingZoo's tests rely on it)
        self.observation_spaces = {a: spaces.Dict(self._agent_spaces(c))
                                   for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(c.num_actions) for a in self.possible_agents}
        self.state_space = spaces.Box(0.0, 1.0, (c.obs_size,), dtype=np.float32)
        self._human = render_mode == "human"
        self._episodes = SpecEpisodes(c)
        self._episode = self._episodes.of(c) if c.source is None else None
        self._starts = StartStream(c)
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._np_random: np.random.Generator | None = None
        self._started = False

    @staticmethod
    def _agent_spaces(c: MarketCore) -> dict[str, spaces.Space]:
        if not c.graph_mode:
            return {"observation": spaces.Box(0.0, 1.0, (c.obs_size,), dtype=np.float32),
                    "action_mask": spaces.Box(0, 1, (c.num_actions,), dtype=np.int8)}
        out = graph_spaces(c.max_nodes, c.num_agents, len(c.world.region_names),
                           c.num_actions, c.options)
        out["action_mask"] = spaces.Box(0, 1, (c.num_actions,), dtype=np.int8)
        out["agent"] = spaces.Box(0, 1, (c.num_agents,), dtype=np.int8)
        return out

    def observation_space(self, agent: str) -> spaces.Dict:
        space = self.observation_spaces.get(agent) if isinstance(agent, str) else None
        if space is None:
            argtypes.one_of(agent, "observation_space()", self.possible_agents, "agent")
        return space

    def action_space(self, agent: str) -> spaces.Discrete:
        space = self.action_spaces.get(agent) if isinstance(agent, str) else None
        if space is None:
            argtypes.one_of(agent, "action_space()", self.possible_agents, "agent")
        return space

    @property
    def max_cycles(self) -> int:
        """PettingZoo's name for ``max_steps``."""
        return self.core.max_steps

    @max_cycles.setter
    def max_cycles(self, value: int) -> None:
        value = check_positive_int("max_cycles", value)
        if self.core.max_steps != value:
            self.core = copy.copy(self.core)
            self.core.max_steps = value
            self.core._cores = type(self.core._cores)()  # (per-spec cores copy max_steps)
            self._episodes = SpecEpisodes(self.core)
            self._episode = self._episodes.of(self.core) if self.core.source is None else None
            self._starts = StartStream(self.core)
            self._started = False
            self.agents = []

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self._np_random, _ = seeding.np_random(None)
        return self._np_random

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = check_seed(seed)
        options = check_options(options, RESET_OPTIONS_SPEC)
        start = self.core.start_option(options)
        if seed is not None or self._np_random is None:
            self._np_random, _ = seeding.np_random(seed)
        self._episode = self._episodes.draw(self._np_random, options.get("spec"))
        self.hltl_spec = self._episode.core.spec
        self._episode.reset(self._starts.next(self._np_random, seed is not None, start))
        self.agents = list(self.possible_agents)
        self._started = True
        if self._human:
            self.render()
        info = self._episode.info()
        return self._observations(), self._infos(info)

    def step(self, actions: Mapping[str, Any]):
        if not self._started:
            raise HLTLError("call reset() before step()")
        if not self.agents:
            raise HLTLError("the episode is over (every agent is done); call reset()")
        if type(actions) is not dict and not isinstance(actions, Mapping):
            raise HLTLError(f"step() takes a dict {{agent: action}} over "
                            f"{', '.join(self.possible_agents)}, got {type(actions).__name__} "
                            f"{actions!r:.60}")
        c = self.core
        if actions.keys() == self._index.keys():  # the usual case: one action per agent
            acts = [c.check_action(agent, actions[agent]) for agent in self.possible_agents]
        else:  # agents without an action stay
            acts = [0] * c.num_agents
            for agent, a in actions.items():
                i = self._index.get(agent)
                if i is None:
                    raise HLTLError(f"action for unknown agent {agent!r} "
                                    f"(agents: {', '.join(self.possible_agents)})")
                acts[i] = c.check_action(agent, a)
        ep = self._episode
        r = ep.step(acts)
        if self._human:
            self.render()
        term, trunc = ep.terminated, ep.truncated
        agents = self.agents
        obs = self._observations()
        infos = self._infos(ep.info())
        rewards = dict.fromkeys(agents, r)
        terminations = dict.fromkeys(agents, term)
        truncations = dict.fromkeys(agents, trunc)
        if term or trunc:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def _observations(self) -> dict[str, dict[str, np.ndarray]]:
        ep, c = self._episode, self.core
        if c.graph_mode:
            joint = ep.graph_obs()
            out = {}
            for i, (a, p, ch) in enumerate(zip(self.possible_agents, ep.positions, ep.choosing,
                                               strict=True)):
                own = {k: v.copy() for k, v in joint.items()}
                own["action_mask"] = (c.mask[p] if ch else c.busy).copy()
                own["agent"] = np.zeros(c.num_agents, dtype=np.int8)
                own["agent"][i] = 1
                out[a] = own
            return out
        g = ep.global_obs()
        mask, busy, idx = c.mask, c.busy, c.agent_index  # (busy: an option runs on)
        return {a: {"observation": g[idx[i]], "action_mask": (mask[p] if ch else busy).copy()}
                for i, (a, p, ch) in enumerate(zip(self.possible_agents, ep.positions,
                                                   ep.choosing, strict=True))}

    def _infos(self, info: dict[str, Any]) -> dict[str, dict[str, Any]]:
        infos, ep = {}, self._episode
        if self.spec_source is not None:
            info["spec"] = ep.spec_name
        for agent, invalid, blocked in zip(self.possible_agents, ep.invalid,  # noqa: B905
                                           ep.blocked):
            infos[agent] = own = info.copy()  # (dict.copy beats {**info, ...} twofold)
            own["invalid_move"], own["blocked"] = invalid, blocked
        if ep.options:
            for i, own in enumerate(infos.values()):
                own["choosing"], own["ignored"] = ep.choosing[i], ep.ignored[i]
                own["option"] = ep.option[i]
        return infos

    def render(self):
        if self.render_mode is None:
            return None
        return render_frame(self.frame(), self.render_mode, self._renderer)

    def close(self) -> None:
        if self._renderer is not None:
            close_renderer(self._renderer)
            self._renderer = None


def parallel_env(**kwargs: Any) -> MarketParallelEnv:
    """The PettingZoo parallel env (kwargs as ``MarketParallelEnv``)."""
    return MarketParallelEnv(**kwargs)


class NotResetError(HLTLError, AttributeError):
    """An episode attribute of the AEC env read before ``reset()`` (an ``AttributeError`` too,
    so ``hasattr`` keeps working)."""


class MarketAECEnv(OrderEnforcingWrapper):
    """PettingZoo's ``parallel_to_aec`` conversion of ``MarketParallelEnv`` (what ``env()``
    returns): its order checks, raising ``HLTLError`` instead of ``AssertionError``, and each
    agent's action checked when it is given (so a bad one is refused at once and nothing of it
    is kept for the end of the cycle). A finished agent's only action is ``None``."""

    _EPISODE_ATTRIBUTES = frozenset({"rewards", "terminations", "truncations", "infos",
                                     "agent_selection", "num_agents", "agents"})

    def __init__(self, par_env: MarketParallelEnv):
        super().__init__(parallel_to_aec_wrapper(par_env))

    def __getattr__(self, name: str) -> Any:
        if name in MarketAECEnv._EPISODE_ATTRIBUTES and not self.__dict__.get("_has_reset"):
            raise NotResetError(f"call reset() before reading {name}: no episode is running yet")
        return super().__getattr__(name)

    def _require_reset(self, what: str) -> None:
        if not self._has_reset:
            raise HLTLError(f"call reset() before {what}: no episode is running yet")

    def step(self, action: Any) -> None:
        self._require_reset("step()")
        if self.agents:
            agent = self.agent_selection
            if self.terminations[agent] or self.truncations[agent]:
                if action is not None:
                    raise HLTLError(f"agent {agent} has finished: its only action is None, "
                                    f"got {action!r:.60}")
            else:
                self.unwrapped.core.check_action(agent, action)
        super().step(action)

    def render(self) -> Any:
        self._require_reset("render()")
        return super().render()

    def observe(self, agent: str) -> Any:
        self._require_reset("observe()")
        argtypes.one_of(agent, "observe()", self.possible_agents, "agent")
        return super().observe(agent)

    def state(self) -> np.ndarray:
        self._require_reset("state()")
        return super().state()

    def agent_iter(self, max_iter: int = 2**63):
        self._require_reset("agent_iter()")
        return super().agent_iter(max_iter)


def env(**kwargs: Any) -> MarketAECEnv:
    """The AEC form of the env (PettingZoo's ``parallel_to_aec``; see ``MarketAECEnv``)."""
    return MarketAECEnv(parallel_env(**kwargs))


raw_env = MarketParallelEnv
