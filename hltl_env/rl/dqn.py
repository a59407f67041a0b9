"""SB3 ``DQN`` whose replay buffer is also fed counterfactual (CRM) transitions.

The deep counterpart of ``crm.CRMAgent`` (Toro Icarte et al., "Reward Machines", JAIR 2022:
DDQN + CRM). Every real step ``(pos, c) --a--> (pos', c')`` is replayed from up to
``replays`` other automaton configurations ``c~``: the robots' move is the same, and
``AutomataStepper`` gives what the letter of ``pos'`` does to ``c~`` (``c~'``, reward, end).
The observation of ``(pos, c~)`` is the env's own vector with the per-node block
(active, done, failed, progress) recomputed for ``c~``.

- ``CRMEnv`` (a Gymnasium wrapper over ``HLTLMarket-v0``): a ``Discrete`` joint action (the
  ``MultiDiscrete`` one, flattened: DQN takes only ``Discrete``), the ``observation`` vector as
  a ``Box``, and the counterfactual transitions of each step in ``info["crm"]``. It checks, on
  every real step, that its per-node block and the stepper's reward equal the env's: the replay
  is exact or it raises. That holds for rewards the automata alone determine (``sparse``;
  a reward that depends on map distances cannot be replayed from the automaton and is refused).
- ``CRMReplayBuffer``: a ``ReplayBuffer`` whose ``add`` also stores ``info["crm"]``.

Single-step actions only (``neighbor`` or ``region``): an option's counterfactual would also
need the env's rule for where the option ends, which the automaton does not know.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from hltl_env.errors import HLTLError
from hltl_env.rl.automata import AutomataStepper, Config
from hltl_env.rl.evaluate import evaluate
from hltl_env.rl.sb3 import TrainResult, make_env, save_meta, torch_threads
from hltl_env.spec import DONE, FAILED, PENDING

INF = math.inf


def node_features(stepper: AutomataStepper, config: Config) -> np.ndarray:
    """The env's per-node block (active, done, failed, progress) of a configuration."""
    K = stepper.K
    status, dist, rd = config[K:], stepper.distances(config), stepper.reset_distance
    out = []
    for s, d, r in zip(status, dist, rd, strict=True):
        p = 1.0 if s == DONE else 0.0 if s or r == INF or r == 0 else \
            max(0.0, min(1.0, 1.0 - d / r))
        out += [s == PENDING, s == DONE, s == FAILED, p]
    return np.array(out, dtype=np.float32)


class Transitions(list):
    """The counterfactual transitions of one step; SB3's ``DummyVecEnv`` deep-copies every
    info, and these arrays are never changed afterwards, so a copy is the list itself."""

    def __deepcopy__(self, memo: dict) -> Transitions:
        return self


class CRMEnv(gym.Wrapper):
    """``HLTLMarket-v0`` for DQN, with counterfactual transitions in ``info["crm"]``."""

    def __init__(self, env: gym.Env, replays: int = 16, max_configs: int = 5000, seed: int = 0):
        super().__init__(env)
        core = env.unwrapped.core
        if core.action_mode not in ("neighbor", "region"):
            raise HLTLError(f"DQN + CRM needs single-step actions (neighbor or region), got "
                            f"action_mode={core.action_mode!r}")
        self.core = core
        self.stepper = AutomataStepper(core.compiled, reward=core.reward, gamma=core.gamma)
        self.replays, self.max_configs = int(replays), int(max_configs)
        self.rng = np.random.default_rng(seed)
        self.nvec = [core.num_actions] * core.num_agents
        self.action_space = spaces.Discrete(int(np.prod(self.nvec)))
        self.observation_space = env.observation_space["observation"]
        self._bits = core.compiled.agent_bits.tolist()
        self._feat = slice(core.pos_size, core.pos_size + core.feat_size)
        self._letters = self._letter_set()
        self.registry: list[Config] = []
        self._known: set[Config] = set()
        self._roots: set[Config] = set()
        self._features: dict[Config, np.ndarray] = {}
        self._config: Config = ()
        self._obs: np.ndarray | None = None

    def _letter_set(self) -> list[int]:
        out = set()
        for combo in itertools.product(*[sorted(set(row)) for row in self._bits]):
            g = 0
            for x in combo:
                g |= x
            out.add(g)
        return sorted(out)

    def _atoms(self, positions: list[int]) -> int:
        g = 0
        for row, p in zip(self._bits, positions, strict=True):
            g |= row[p]
        return g

    def _register(self, config: Config) -> None:
        if config not in self._known and len(self.registry) < self.max_configs \
                and not self.stepper.terminal(config):
            self._known.add(config)
            self.registry.append(config)

    def _enumerate(self, initial: Config) -> None:
        """Register the configurations reachable from ``initial`` by letters the map makes."""
        if initial in self._roots:
            return
        self._roots.add(initial)
        self._register(initial)
        frontier = [initial]
        while frontier and len(self.registry) < self.max_configs:
            nxt = []
            for cf in frontier:
                for g in self._letters:
                    n, _, end = self.stepper.step(cf, g)
                    if not end and n not in self._known:
                        self._register(n)
                        nxt.append(n)
            frontier = nxt

    def joint(self, action: int) -> np.ndarray:
        """The ``MultiDiscrete`` action of a flat index."""
        return np.array(np.unravel_index(int(action), self.nvec), dtype=np.int64)

    def reset(self, **kwargs: Any):
        obs, info = self.env.reset(**kwargs)
        before = self.stepper.reset_distance
        self._config = self.stepper.initial(self._atoms(self.env.unwrapped.positions))
        if self.stepper.reset_distance != before:
            self._features.clear()
        self._enumerate(self._config)
        self._obs = obs["observation"]
        self._check(self._obs, self._config)
        return self._obs, info

    def features(self, config: Config) -> np.ndarray:
        """``node_features`` of a configuration, cached (the reset distances are fixed)."""
        got = self._features.get(config)
        if got is None:
            got = self._features[config] = node_features(self.stepper, config)
        return got

    def _check(self, obs: np.ndarray, config: Config) -> None:
        if not np.allclose(obs[self._feat], self.features(config), atol=1e-5):
            raise HLTLError("CRM replay: the env's per-node observation differs from the "
                            "automaton stepper's; counterfactual observations would be wrong")

    def step(self, action: int):
        obs, r, term, trunc, info = self.env.step(self.joint(action))
        nxt = obs["observation"]
        letter = self._atoms(self.env.unwrapped.positions)
        config, st = self._config, self.stepper
        new, r_auto, end = st.step(config, letter)
        self._check(nxt, new)
        if not math.isclose(r_auto, float(r), rel_tol=1e-5, abs_tol=1e-6) or end != term:
            raise HLTLError(f"CRM replay: reward {self.core.reward!r} is not the automaton's "
                            f"alone (env {float(r):.4f}, automaton {r_auto:.4f}); use "
                            f"reward='sparse' for counterfactual experience")
        self._register(new)
        reg = self.registry
        picks = reg if len(reg) <= self.replays else \
            [reg[j] for j in self.rng.choice(len(reg), self.replays, replace=False)]
        crm = Transitions()
        prev = self._obs
        for cf in picks:
            if cf == config:
                continue
            ncf, rcf, tcf = st.step(cf, letter)
            self._register(ncf)
            o, o2 = prev.copy(), nxt.copy()
            o[self._feat] = self.features(cf)
            o2[self._feat] = self.features(ncf)
            crm.append((o, o2, int(action), float(rcf), bool(tcf)))
        info["crm"] = crm
        self._config, self._obs = new, nxt
        return nxt, r, term, trunc, info


class CRMReplayBuffer(ReplayBuffer):
    """Stores each step's counterfactual transitions (``info["crm"]``) beside the real one."""

    def add(self, obs, next_obs, action, reward, done, infos) -> None:
        super().add(obs, next_obs, action, reward, done, infos)
        for info in infos:
            for o, o2, a, r, d in info.get("crm", ()):
                super().add(o[None], o2[None], np.array([[a]]), np.array([r]), np.array([d]),
                            [{}])


def dqn_policy(model: Any, core: Any, epsilon: float = 0.0, seed: int = 0):
    """Joint action of a ``train_dqn_crm`` model in the joint env: greedy among the allowed
    moves, or with probability ``epsilon`` a uniformly random allowed one ("sampled")."""
    import torch as th

    nvec = [core.num_actions] * core.num_agents
    rng = np.random.default_rng(seed)

    def act(obs: dict[str, np.ndarray], env: Any) -> np.ndarray:
        per = env.unwrapped.action_masks().reshape(len(nvec), -1)
        allowed = per[0]
        for row in per[1:]:
            allowed = np.outer(allowed, row).ravel()
        with th.no_grad():
            q = model.q_net(th.as_tensor(obs["observation"][None])).numpy()[0]
        q[~allowed.astype(bool)] = -np.inf
        if epsilon and rng.random() < epsilon:
            q = np.where(np.isfinite(q), rng.random(q.size), -np.inf)
        return np.array(np.unravel_index(int(q.argmax()), nvec), dtype=np.int64)
    return act


DQN_DEFAULTS: dict[str, Any] = {"learning_rate": 5e-4, "buffer_size": 200_000,
                                "learning_starts": 2_000, "batch_size": 256, "gamma": 0.99,
                                "train_freq": 4, "gradient_steps": 2,
                                "target_update_interval": 2_000, "exploration_fraction": 0.3,
                                "exploration_final_eps": 0.05}


def train_dqn_crm(kwargs: dict[str, Any], steps: int, path: Any, seed: int = 0,
                  replays: int = 16, dqn: dict[str, Any] | None = None, threads: int = 1,
                  verbose: int = 0, eval_every: int = 0, eval_episodes: int = 20,
                  eval_seed: int = 10_000):
    """Train ``DQN`` on ``CRMEnv`` for ``steps`` env steps (``replays=0``: plain DQN).

    Saves ``path`` (.zip) and ``path``.json (env kwargs, curve of greedy and epsilon-0.05
    success on the evaluation starts every ``eval_every`` steps)."""
    import time
    from pathlib import Path

    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch_threads(threads)
    params = {**DQN_DEFAULTS, **(dqn or {})}
    kwargs = {**kwargs, "gamma": params["gamma"]}
    venv = DummyVecEnv([lambda: CRMEnv(make_env(**kwargs), replays=replays, seed=seed)])
    venv.seed(seed)
    model = DQN("MlpPolicy", venv, seed=seed, verbose=verbose, device="cpu",
                replay_buffer_class=CRMReplayBuffer, **params)
    core = venv.envs[0].core
    curve: list[tuple[int, float, float]] = []

    def point() -> None:
        env = make_env(**kwargs)
        rates = [evaluate(env, dqn_policy(model, core, eps), eval_episodes, eval_seed)
                 .success_rate for eps in (0.0, 0.05)]
        env.close()
        curve.append((int(model.num_timesteps), *rates))
        if verbose:
            print(f"env steps {model.num_timesteps:9d}  greedy {rates[0]:.2f}  "
                  f"sampled {rates[1]:.2f}", flush=True)

    class Curve(BaseCallback):
        def _on_step(self) -> bool:
            if eval_every and self.num_timesteps % eval_every == 0:
                point()
            return True

    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, callback=Curve())
    seconds = time.perf_counter() - t0
    if eval_every and (not curve or curve[-1][0] != model.num_timesteps):
        point()
    path = Path(path).with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path, exclude=["replay_buffer"])
    venv.close()
    learner = "dqn_crm" if replays else "dqn"
    save_meta(path, {"learner": learner, "env": kwargs, "steps": int(model.num_timesteps),
                      "seconds": seconds, "seed": seed, "replays": replays, "dqn": params,
                      "curve": curve})
    return TrainResult(learner, int(model.num_timesteps), seconds, path)
