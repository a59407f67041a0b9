"""Tabular Q-learning over (robot positions, automaton configuration) with counterfactual updates.

The baseline that uses the hierarchy. The env's state factorises into the robots' map nodes,
whose dynamics ignore the spec, and the automaton configuration of every spec node (DFA state and
status, ``hltl_env.rl.automata``), which moves only through the label of the new positions.
That is the structure counterfactual reward machines (CRM; Toro Icarte et al., "Reward Machines",
JAIR 2022) exploit:

**Counterfactual update.** One real transition ``(pos, c) --a--> (pos', c')`` is also replayed
from other automaton configurations ``c~``: the robots' move ``pos --a--> pos'`` would have been
the same, and the compiled tables give what the letter of ``pos'`` would have done to ``c~``
(``c~'``, reward, termination). Each replay is an extra Q-learning update of
``Q[(pos, c~), a]`` -- experience for configurations the learner is not in. The configurations
replayed from are the *registry*: every non-terminal configuration reachable from the reset
configuration by letters the map can produce (enumerated breadth-first at the first reset; 42 for
opp_task2, 407 for opp_task1), plus any met later, capped at ``max_configs``. Per real step
at most ``replays`` of them are replayed, drawn from the seeded generator, plus the real one. With ``counterfactual=False`` this is plain Q-learning on
the product state.

Actions are joint (one move per robot, as ``HLTLMarket-v0``): only the moves the mask allows are
in the table, enumerated per position tuple. Exploration is epsilon-greedy with seeded ties, so
training with a fixed seed is deterministic. Intended for the regions map (85 nodes); the grid
works for one robot. Two simplifications the learner makes (it is evaluated in the real env):
moves ignore node capacity, which only matters for several robots on the grid, and the shaped
rewards are the automaton's alone (``AutomataStepper`` without positions: no travel term).
"""

from __future__ import annotations

import itertools
import pickle
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError
from hltl_env.files import write_bytes_atomic
from hltl_env.rl.automata import AutomataStepper, Config
from hltl_env.spec import REWARDS, CompiledSpec, load_spec
from hltl_env.world import WorldMap, load_map

DEFAULT_MAX_STEPS = 500


class Tables:
    """Moves, masks and starts of one spec on one map, built from the ``WorldMap`` alone, with
    the envs' conventions: action 0 stays, ``k`` takes neighbour slot ``k - 1`` (``neighbor``)
    or one shortest-path step toward region ``k - 1`` (``region``)."""

    def __init__(self, spec: Any, map: Any = None, reward: str = "progress", gamma: float = 0.99,
                 max_steps: int = DEFAULT_MAX_STEPS, action_mode: str = "neighbor",
                 start: Mapping[str, Any] | None = None, semantics: str = "activation"):
        if reward not in REWARDS:
            raise HLTLError(f"unknown reward {reward!r} (allowed: {', '.join(REWARDS)})")
        if action_mode not in ("neighbor", "region"):
            raise HLTLError(f"unknown action_mode {action_mode!r} (allowed: neighbor, region)")
        if map is None:
            probe = load_spec(spec)
            if not probe.map:
                raise HLTLError(f"spec {probe.name!r} names no map; pass map=")
            map = probe.map
        self.world: WorldMap = map if isinstance(map, WorldMap) else load_map(map)
        self.spec = load_spec(spec, self.world)
        self.compiled = CompiledSpec(self.spec, self.world, semantics)
        self.reward, self.gamma, self.max_steps = reward, float(gamma), int(max_steps)
        self.action_mode = action_mode
        self.agent_ids = self.spec.agent_ids
        w = self.world
        nbr = np.asarray(w.neighbors).tolist()
        self.move_list: list[list[int]] = []
        self.mask_list: list[list[int]] = []
        for v in range(w.num_nodes):
            if action_mode == "neighbor":
                dest = [v] + [u if u >= 0 else v for u in nbr[v]]
                ok = [1] + [int(u >= 0) for u in nbr[v]]
            else:
                dest, ok = [v], [1]
                for r in range(len(w.region_names)):
                    k = int(w.toward_region[r][v])
                    dest.append(nbr[v][k - 1] if k > 0 else v)
                    ok.append(int(k > 0 or w.region_mask[r][v]))
            self.move_list.append(dest)
            self.mask_list.append(ok)
        given = dict(start or {})
        self.start = {a: given.get(a, self.spec.agents[a].start) for a in self.agent_ids}

    def sample_start(self, rng: np.random.Generator) -> list[int]:
        """Start nodes: fixed nodes as given; agents sharing a start region get distinct cells."""
        w, pos = self.world, [0] * len(self.agent_ids)
        groups: dict[str, list[int]] = {}
        for i, a in enumerate(self.agent_ids):
            ref = self.start[a]
            if isinstance(ref, str) and ref in w.region_index:
                groups.setdefault(ref, []).append(i)
            elif ref is None:
                raise HLTLError(f"agent {a} has no start; pass start={{{a!r}: region or node}}")
            else:
                pos[i] = w.node(ref)
        for region, idx in groups.items():
            for i, v in zip(idx, w.start_nodes(region, len(idx), rng), strict=True):
                pos[i] = int(v)
        return pos

FORMAT = "hltl-crm-q/1"


@dataclass
class TrainStats:
    """What ``CRMAgent.train`` did: env steps, episodes, successes, updates, wall time."""

    steps: int = 0
    episodes: int = 0
    successes: int = 0
    updates: int = 0
    seconds: float = 0.0
    configs: int = 0
    history: list[tuple[int, bool, int]] = field(default_factory=list)  # (step, success, length)

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.seconds if self.seconds > 0 else float("nan")


class CRMAgent:
    """Q-learning with counterfactual automaton updates (see the module docstring).

    ``spec``/``map``/``reward``/``gamma``/``max_steps``/``action_mode``/``start``/``semantics``
    as the envs take
    them (``MarketCore``); ``alpha`` the step size, ``epsilon`` the exploration rate,
    ``replays`` the counterfactual configurations per real step, ``q_init`` the initial
    Q-value (optimism drives systematic exploration), ``seed`` the generator of
    starts, exploration and replays.
    """

    def __init__(self, spec: Any, map: Any = None, reward: str = "progress", gamma: float = 0.99,
                 max_steps: int = DEFAULT_MAX_STEPS, action_mode: str = "neighbor",
                 start: Mapping[str, Any] | None = None, alpha: float = 0.5,
                 epsilon: float = 0.1, counterfactual: bool = True, replays: int = 64,
                 max_configs: int = 20_000, q_init: float = 0.0, seed: int = 0,
                 semantics: str = "activation"):
        self.core = c = Tables(spec, map=map, reward=reward, gamma=gamma, max_steps=max_steps,
                               action_mode=action_mode, start=start, semantics=semantics)
        self.kwargs = {"spec": c.spec.to_dict(), "map": c.world.name, "reward": c.reward,
                       "gamma": c.gamma, "max_steps": c.max_steps, "action_mode": c.action_mode,
                       "start": dict(c.start), "semantics": semantics}
        self.gamma, self.alpha, self.epsilon = c.gamma, float(alpha), float(epsilon)
        self.counterfactual, self.replays = bool(counterfactual), int(replays)
        self.max_configs, self.seed = int(max_configs), int(seed)
        self.q_init = float(q_init)
        self.rng = np.random.default_rng(seed)
        self.stepper = AutomataStepper(c.compiled, reward=c.reward, gamma=c.gamma)
        self._bits = c.compiled.agent_bits.tolist()
        self.Q: dict[tuple[tuple[int, ...], Config], list[float]] = {}
        self._actions: dict[tuple[int, ...], list[tuple[int, ...]]] = {}
        self._dest: dict[tuple[int, ...], list[tuple[int, ...]]] = {}
        self.registry: list[Config] = []
        self._registered: set[Config] = set()
        self._roots: set[Config] = set()
        self._letter_set: list[int] | None = None
        self.stats = TrainStats()

    # -- tables ----------------------------------------------------------------------------------

    def atoms_mask(self, positions: tuple[int, ...]) -> int:
        g = 0
        for row, p in zip(self._bits, positions, strict=True):
            g |= row[p]
        return g

    def actions(self, positions: tuple[int, ...]) -> list[tuple[int, ...]]:
        """The joint actions the mask allows at ``positions`` (table order)."""
        got = self._actions.get(positions)
        if got is None:
            mask, move = self.core.mask_list, self.core.move_list
            per_agent = [[a for a, ok in enumerate(mask[p]) if ok] for p in positions]
            got = self._actions[positions] = list(itertools.product(*per_agent))
            self._dest[positions] = [tuple(move[p][a] for p, a in zip(positions, acts,
                                                                      strict=True))
                                     for acts in got]
        return got

    def q(self, positions: tuple[int, ...], config: Config) -> list[float]:
        key = (positions, config)
        row = self.Q.get(key)
        if row is None:
            row = self.Q[key] = [self.q_init] * len(self.actions(positions))
        return row

    def letter_set(self) -> list[int]:
        """Every atoms mask some position tuple produces (OR over robots of their own masks)."""
        per = [sorted(set(row)) for row in self._bits]
        out: set[int] = set()
        for combo in itertools.product(*per):
            g = 0
            for x in combo:
                g |= x
            out.add(g)
        return sorted(out)

    def _enumerate(self, initial: Config) -> None:
        """Register every configuration reachable from ``initial`` by letters the map can
        produce (breadth first, up to ``max_configs``)."""
        if initial in self._roots:
            return
        self._roots.add(initial)
        letters = self._letter_set = self._letter_set or self.letter_set()
        st = self.stepper
        self._register(initial)
        frontier = [initial]
        while frontier and len(self.registry) < self.max_configs:
            nxt = []
            for cf in frontier:
                for g in letters:
                    n, _, terminal = st.step(cf, g)
                    if not terminal and n not in self._registered:
                        self._register(n)
                        nxt.append(n)
            frontier = nxt

    def _register(self, config: Config) -> None:
        if config not in self._registered and len(self.registry) < self.max_configs \
                and not self.stepper.terminal(config):
            self._registered.add(config)
            self.registry.append(config)

    # -- acting ----------------------------------------------------------------------------------

    def greedy_index(self, positions: tuple[int, ...], config: Config,
                     rng: np.random.Generator | None = None) -> int:
        """Index of a best joint action; ties broken by ``rng`` (first best without one)."""
        row = self.q(positions, config)
        best = max(row)
        if rng is None:
            return row.index(best)
        ties = [i for i, v in enumerate(row) if v == best]
        return ties[0] if len(ties) == 1 else ties[int(rng.integers(len(ties)))]

    def act(self, positions: tuple[int, ...], config: Config) -> np.ndarray:
        """The greedy joint action (``MultiDiscrete`` form) for a state."""
        positions = tuple(int(p) for p in positions)
        i = self.greedy_index(positions, config)
        return np.array(self.actions(positions)[i], dtype=np.int64)

    def act_env(self, env: Any) -> np.ndarray:
        """The greedy joint action in a running ``HLTLMarketEnv`` (reads positions and monitor)."""
        u = env.unwrapped
        m = u.monitor
        return self.act(tuple(u.positions), tuple(m.state) + tuple(m.status))

    # -- learning --------------------------------------------------------------------------------

    def _update(self, positions: tuple[int, ...], config: Config, i: int, nxt: tuple[int, ...],
                nconfig: Config, r: float, terminal: bool) -> None:
        row = self.q(positions, config)
        target = r if terminal else r + self.gamma * max(self.q(nxt, nconfig))
        row[i] += self.alpha * (target - row[i])

    def train(self, steps: int, log_every: int = 0) -> TrainStats:
        """Run ``steps`` env steps of epsilon-greedy Q-learning (continues previous training)."""
        c, st, rng = self.core, self.stepper, self.rng
        stats = self.stats
        t0 = time.perf_counter()
        done_steps = 0
        while done_steps < steps:
            pos = tuple(c.sample_start(rng))
            config = st.initial(self.atoms_mask(pos))
            if self.counterfactual:
                self._enumerate(config)
            stats.episodes += 1
            t, success = 0, False
            while t < c.max_steps and done_steps < steps:
                acts = self.actions(pos)
                if rng.random() < self.epsilon:
                    i = int(rng.integers(len(acts)))
                else:
                    i = self.greedy_index(pos, config, rng)
                nxt = self._dest[pos][i]
                letter = self.atoms_mask(nxt)
                nconfig, r, terminal = st.step(config, letter)
                self._update(pos, config, i, nxt, nconfig, r, terminal)
                stats.updates += 1
                if self.counterfactual:
                    self._register(nconfig)
                    reg = self.registry
                    picks = reg if len(reg) <= self.replays else \
                        [reg[j] for j in rng.choice(len(reg), self.replays, replace=False)]
                    for cf in picks:
                        if cf == config:
                            continue
                        ncf, rcf, tcf = st.step(cf, letter)
                        self._update(pos, cf, i, nxt, ncf, rcf, tcf)
                        self._register(ncf)
                        stats.updates += 1
                pos, config = nxt, nconfig
                t += 1
                done_steps += 1
                if terminal:
                    success = st.success(config)
                    break
            stats.successes += success
            stats.history.append((stats.steps + done_steps, success, t))
            if log_every and stats.episodes % log_every == 0:
                recent = stats.history[-log_every:]
                print(f"episode {stats.episodes:6d}  steps {stats.steps + done_steps:8d}  "
                      f"success {sum(s for _, s, _ in recent) / len(recent):.2f}  "
                      f"configs {len(self.registry)}", flush=True)
        stats.steps += done_steps
        stats.seconds += time.perf_counter() - t0
        stats.configs = len(self.registry)
        return stats

    # -- persistence -----------------------------------------------------------------------------

    def save(self, path: str | Path) -> Path:
        """Pickle the Q-table and settings (plain values: ``load`` reads them without unpickling
        code)."""
        data = {"format": FORMAT, "kwargs": self.kwargs, "alpha": self.alpha,
                "epsilon": self.epsilon, "counterfactual": self.counterfactual,
                "replays": self.replays, "max_configs": self.max_configs, "q_init": self.q_init, "seed": self.seed,
                "Q": self.Q, "registry": self.registry, "roots": sorted(self._roots), "stats": self.stats,
                "rng": self.rng.bit_generator.state}
        return write_bytes_atomic(path, pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))

    @classmethod
    def load(cls, path: str | Path, trust: bool = False) -> CRMAgent:
        """A checkpoint of ``save``, read without running code from it (``rl.checkpoint``:
        only plain values and ``TrainStats``; ``trust=True``: plain pickle)."""
        from hltl_env.rl.checkpoint import load_pickle_file

        data = load_pickle_file(path, "CRM checkpoint", {"hltl_env.rl.crm": {"TrainStats"}},
                                trust)
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise HLTLError(f"{path}: not a CRM checkpoint (expected format {FORMAT})")
        agent = cls(**data["kwargs"], alpha=data["alpha"], epsilon=data["epsilon"],
                    counterfactual=data["counterfactual"], replays=data["replays"],
                    max_configs=data["max_configs"], q_init=data["q_init"],
                    seed=data["seed"])
        agent.Q = data["Q"]
        agent.registry = list(data["registry"])
        agent._registered = set(agent.registry)
        agent._roots = set(data["roots"])
        agent.stats = data["stats"]
        agent.rng.bit_generator.state = data["rng"]
        for pos, _ in agent.Q:
            agent.actions(pos)
        return agent
