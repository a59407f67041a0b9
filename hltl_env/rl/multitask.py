"""One policy for any spec: PPO with the graph policy on sampled specs, with a curriculum.

The per-spec experts (``sb3.train_vec_ppo``) learn one spec each. Here one
``graph_policy.GraphActorCriticPolicy`` trains on specs drawn from
``spec.sample.SpecSampler`` (``split="train"``, planner-checked) and is tested on specs it never saw:

- ``CurriculumSource``: a ``SpecSource`` over pre-drawn, planner-checked pools, one per sampler
  level (planning a spec at every reset would cost more than the episode). It draws from the
  current level, and with probability ``replay`` from an earlier one, so the easy skills stay.
  Every pool is padded to one ``max_nodes`` (the largest level's bound), so the observation
  shapes never change while the level does.
- ``CurriculumCallback`` (an ``smdp.SMDPCallback``: durations into the buffer, ``gamma**d``
  time-limit bootstrap, budget in primitive steps): every ``eval_every`` primitive steps it
  measures greedy success on held-out specs of the current level (``split="test"``) and, for
  the curve, on any fixed eval sources (e.g. ``opp_task1``-``3``, never trained on); it moves
  to the next level when held-out success reaches ``threshold``, or after ``level_steps[k]``
  primitive steps at level ``k`` (the schedule), and saves a checkpoint.
- ``train_multitask``: the loop, ``MaskablePPO`` on ``vec.MarketVecEnv`` (option actions,
  graph observation, the env's spec pool), SMDP rollout buffer with minibatches of similar
  spec size (``SizeSortedRolloutBuffer``, so padding rows cost little); it saves ``MODEL.zip``,
  ``MODEL.json`` (learner ``graph_ppo``, the env kwargs, the curve, the throughput) and
  ``MODEL.safetensors`` (the weights and those settings, no pickle: ``rl.pretrained``).
- ``graph_batch_policy`` / ``evaluate_specs``: greedy or sampled batched evaluation of a
  graph policy on a list of specs, each spec on its own seeded starts (``evaluate_vec``).
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from hltl_env.data import data_dir
from hltl_env.errors import HLTLError
from hltl_env.files import check_writable, open_atomic, write_text_atomic
from hltl_env.rl.evaluate import BatchPolicy, EvalResult, evaluate_vec
from hltl_env.rl.graph_policy import GRAPH_KEYS, GraphActorCriticPolicy
from hltl_env.rl.pretrained import export_weights
from hltl_env.rl.smdp import SMDPCallback, SMDPDictRolloutBuffer
from hltl_env.rl.vec import MarketVecEnv
from hltl_env.spec.model import Spec, load_spec
from hltl_env.spec.sample import DEFAULT_TEAM, EXCLUDED, Feasible, Knobs, SpecSampler
from hltl_env.spec.source import SpecList, SpecSource

LEARNER = "graph_ppo"
#: PPO settings of the multi-task runs (``train_multitask(ppo=...)`` overrides them)
MULTITASK_PPO: dict[str, Any] = {"n_steps": 32, "batch_size": 2048, "n_epochs": 1,
                                 "gamma": 0.99, "gae_lambda": 0.95, "learning_rate": 5e-4,
                                 "ent_coef": 0.01, "clip_range": 0.2, "max_grad_norm": 0.5}
#: ``GraphActorCriticPolicy`` settings (width, tree rounds)
POLICY_DEFAULTS: dict[str, Any] = {"d": 32, "layers": 2}


# -- spec sources --------------------------------------------------------------------------------

class CurriculumSource(SpecSource):
    """Pre-drawn spec pools, one per curriculum level; ``level`` picks where ``sample`` draws.

    ``sample``: with probability ``replay`` (and a level above 0) a spec of a uniformly drawn
    earlier level, else one of the current level, uniformly within the pool.
    """

    def __init__(self, pools: Sequence[Sequence[Spec]], agents: Any, map: str,
                 max_nodes: int, level: int = 0, replay: float = 0.2):
        if not pools or any(not p for p in pools):
            raise HLTLError("CurriculumSource needs one non-empty spec pool per level")
        self.agents, self.map, self.max_nodes = dict(agents), str(map), int(max_nodes)
        self.pools = [tuple(self.check(s) for s in p) for p in pools]
        self.replay = float(replay)
        self.level = 0
        self.set_level(level)

    @property
    def levels(self) -> int:
        return len(self.pools)

    def set_level(self, level: int) -> None:
        if not 0 <= int(level) < self.levels:
            raise HLTLError(f"curriculum level {level!r}: levels are 0..{self.levels - 1}")
        self.level = int(level)

    def sample(self, rng: np.random.Generator) -> Spec:
        lv = self.level
        if lv > 0 and rng.random() < self.replay:
            lv = int(rng.integers(lv))
        pool = self.pools[lv]
        return pool[int(rng.integers(len(pool)))]

    def __repr__(self) -> str:
        return (f"CurriculumSource({self.map!r}, level={self.level}, "
                f"pools={[len(p) for p in self.pools]}, max_nodes={self.max_nodes})")


def sampled_pools(map: str, sizes: Sequence[int], split: str = "train", seed: int = 0,
                  levels: Sequence[int] | None = None, cache: str | Path | None = None,
                  flatten: float = 0.0, *, feasible: Feasible | None
                  ) -> tuple[list[list[Spec]], Any]:
    """``sizes[i]`` distinct planner-checked specs of sampler level ``levels[i]`` (default
    ``i``) on ``map``, and the last sampler (its team and bound); ``split`` as the sampler's.

    A level with fewer distinct specs than asked gives as many as it has (halving the ask).
    ``cache``: a directory where each pool is kept as JSON (``Spec.to_dict``) and read back on
    the next call with the same arguments, so runs do not re-plan the same specs.
    ``flatten``: the sampler's ``Knobs.flatten`` (visits written inline in one node); then the
    hand-written holdout specs (``specs/handwritten``) are excluded like ``opp_task1``-``3``.
    ``feasible``: the sampler's check, ``hltl_env.planning.sample.planner_check()`` for
    planner-checked pools (rl does not import the planners; the scripts pass it)."""
    levels = list(range(len(sizes))) if levels is None else list(levels)
    pools, sampler = [], None
    for lv, n in zip(levels, sizes, strict=True):
        exclude = (*EXCLUDED, *(sorted(data_dir("specs").glob("handwritten/*.yaml"))
                                 if flatten else ()))
        sampler = SpecSampler(map, knobs=replace(Knobs.level(lv), flatten=flatten), split=split,
                              exclude=exclude, feasible=feasible)
        s = seed + 7919 * lv
        tag = f"-f{flatten:g}" if flatten else ""
        file = None if cache is None else Path(cache) / f"{map}-{split}-L{lv}-n{n}-s{s}{tag}.json"
        if file is not None and file.is_file():
            pools.append([load_spec(d) for d in json.loads(file.read_text())])
            continue
        pool = None
        while pool is None:
            try:
                pool = sampler.pool(int(n), seed=s, progress=False)
            except HLTLError:  # a small level has fewer distinct specs (level 0: ~16 per split)
                if n <= 1:
                    raise
                n = max(1, int(n) // 2)
        if file is not None:
            file.parent.mkdir(parents=True, exist_ok=True)
            write_text_atomic(file, json.dumps([p.to_dict() for p in pool]) + "\n")
        pools.append(pool)
    return pools, sampler


def max_nodes_of(map: str, levels: Sequence[int], extra: Sequence[Any] = ()) -> int:
    """The node bound that fits every sampler level in ``levels`` and the ``extra`` specs."""
    most = max(Knobs.level(lv).max_nodes() for lv in levels)
    for s in extra:
        most = max(most, len(load_spec(s).node_ids))
    return most


def padded(specs: Sequence[Any], map: str, max_nodes: int, agents: Any = None) -> SpecList:
    """A ``SpecList`` of ``specs`` padded to ``max_nodes`` (the policy's observation shape),
    over the team ``agents`` (default r1-r3 at the dock: a spec that names fewer robots, such
    as opp_task2, still has the whole team in the world and in the observation)."""
    out = SpecList(list(specs), map=map, max_nodes=max_nodes)
    team = dict(DEFAULT_TEAM if agents is None else agents)
    for a, agent in out.agents.items():
        if team.get(a, agent) != agent:
            raise HLTLError(f"robot {a!r} starts at {agent} in a spec, at {team[a]} in the team")
    out.agents = {**team, **{a: g for a, g in out.agents.items() if a not in team}}
    return out


# -- evaluation ----------------------------------------------------------------------------------

def graph_batch_policy(policy: GraphActorCriticPolicy, deterministic: bool = True,
                       seed: int = 0) -> BatchPolicy:
    """The graph net as ``evaluate_vec`` wants it: masked argmax, or a masked sample.

    Calls the net directly (no SB3 shape check), so the node bound of the env may differ
    from the training one: the net does not depend on it."""
    net = policy.net
    R = net.layout.robots
    gen = th.Generator().manual_seed(int(seed))

    def act(obs: dict[str, np.ndarray], masks: np.ndarray) -> np.ndarray:
        E = masks.shape[0]
        with th.no_grad():
            logits, _ = net({k: th.as_tensor(np.asarray(obs[k])) for k in GRAPH_KEYS})
            logits = logits.view(E, R, -1)
            m = th.as_tensor(np.asarray(masks, dtype=bool)).view(E, R, -1)
            logits = logits.masked_fill(~m, -th.inf)
            if deterministic:
                a = logits.argmax(-1)
            else:
                p = logits.softmax(-1).view(E * R, -1)
                a = th.multinomial(p, 1, generator=gen).view(E, R)
        return a.numpy().astype(np.int64)
    return act


def evaluate_specs(policy: GraphActorCriticPolicy, specs: Sequence[Any], kwargs: dict[str, Any],
                   max_nodes: int, episodes: int = 10, seed: int = 10_000,
                   deterministic: bool = True, agents: Any = None) -> list[EvalResult]:
    """Per spec: ``episodes`` seeded episodes (starts ``seed + i``) in a graph vector env
    padded to ``max_nodes``; ``kwargs`` are the other env kwargs (map, action mode, ...)."""
    out = []
    for spec in specs:
        kw = {**kwargs, "spec": padded([spec], kwargs["map"], max_nodes, agents),
              "observation_mode": "graph", "pool_size": 1, "pool_refresh": None}
        out.append(evaluate_vec(graph_batch_policy(policy, deterministic, seed), kw, episodes,
                                seed))
    return out


def success_of(results: Sequence[EvalResult]) -> float:
    return float(np.mean([r.success_rate for r in results])) if results else math.nan


# -- the curriculum callback ---------------------------------------------------------------------

@dataclass
class EvalSet:
    """Specs measured at every curve point: ``name`` (a CSV column), the specs, episodes each."""

    name: str
    specs: Sequence[Any]
    episodes: int = 5


@dataclass
class Curriculum:
    """When to move up: held-out greedy success >= ``threshold`` at the current level, or
    ``level_steps[level]`` primitive steps spent there (0 or missing: no forced move)."""

    threshold: float = 0.8
    level_steps: Sequence[int] = field(default_factory=list)
    heldout: Sequence[Sequence[Any]] = field(default_factory=list)  # per level, test specs
    heldout_episodes: int = 2


class CurriculumCallback(SMDPCallback):
    """``SMDPCallback`` plus the curriculum, the curve rows, checkpoints and a rich progress bar."""

    def __init__(self, budget: int, source: CurriculumSource, curriculum: Curriculum,
                 env_kwargs: dict[str, Any], eval_sets: Sequence[EvalSet] = (),
                 eval_every: int = 250_000, path: Path | None = None, meta: Any = None,
                 progress: bool = True, verbose: int = 0, redraw_every: int = 1,
                 seed: int = 0):
        super().__init__(budget, None, eval_every, verbose)
        self.redraw_every, self.seed, self.redraws = int(redraw_every), int(seed), 0
        self.source, self.curriculum = source, curriculum
        self.env_kwargs, self.eval_sets = env_kwargs, list(eval_sets)
        self.path, self.meta = path, meta
        self.rows: list[dict[str, Any]] = []
        self.level_since = 0
        self.show = progress
        self._bar: Any = None
        self._t0 = time.perf_counter()
        self._c0 = time.process_time()
        self.eval_seconds = 0.0
        self.eval_cpu = 0.0

    def _on_training_start(self) -> None:
        # the clocks start here, after the env's first reset (pool build, kernel compiles)
        self._t0, self._c0 = time.perf_counter(), time.process_time()
        if self.show:
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self._bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                                 TextColumn("{task.completed:,.0f}/{task.total:,.0f} steps"),
                                 TextColumn("{task.fields[info]}"), TimeRemainingColumn())
            self._task = self._bar.add_task("graph PPO", total=self.budget, info="")
            self._bar.start()

    def throughput(self) -> tuple[float, float]:
        """Primitive env steps per wall second and per CPU second of this process, over the
        loop (rollouts and updates), without the evaluations."""
        steps = self.training_env.primitive_steps
        wall = time.perf_counter() - self._t0 - self.eval_seconds
        return steps / max(wall, 1e-9), steps / max(time.process_time() - self._c0
                                                   - self.eval_cpu, 1e-9)

    def _on_step(self) -> bool:
        go = super()._on_step()
        if self._bar is not None and self.n_calls % 8 == 0:
            wall, cpu = self.throughput()
            last = self.rows[-1] if self.rows else {}
            info = (f"level {self.source.level}  {wall:,.0f} steps/s (cpu {cpu:,.0f})  "
                    f"held-out {last.get('heldout', math.nan):.0%}")
            for s in self.eval_sets:
                info += f"  {s.name} {last.get(s.name, math.nan):.0%}"
            self._bar.update(self._task, completed=min(self.training_env.primitive_steps,
                                                       self.budget), info=info)
        return go

    def _maybe_eval(self, steps: int, force: bool = False) -> None:
        if not (force or (self.eval_every and steps >= self._next_eval)):
            return
        t0, c0 = time.perf_counter(), time.process_time()
        policy = self.model.policy
        policy.set_training_mode(False)
        lv = self.source.level
        kw, K = self.env_kwargs, self.source.max_nodes
        c = self.curriculum
        row: dict[str, Any] = {"steps": int(steps), "level": lv,
                               "episodes": int(self.training_env.episodes)}
        held = c.heldout[lv] if lv < len(c.heldout) else []
        row["heldout"] = success_of(evaluate_specs(policy, held, kw, K, c.heldout_episodes))
        for s in self.eval_sets:
            row[s.name] = success_of(evaluate_specs(policy, s.specs, kw, K, s.episodes))
        wall, cpu = self.throughput()
        row["steps_per_s"], row["cpu_steps_per_s"] = wall, cpu
        row["train_seconds"] = time.perf_counter() - self._t0 - self.eval_seconds
        row["eval_seconds"] = self.eval_seconds + time.perf_counter() - t0  # (so far)
        self.rows.append(row)
        self.curve.append((int(steps), row["heldout"], math.nan))
        if self.verbose:
            print("  ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                            for k, v in row.items()), flush=True)
        # the curriculum: the threshold, or the schedule
        spent = steps - self.level_since
        limit = c.level_steps[lv] if lv < len(c.level_steps) else 0
        if lv + 1 < self.source.levels and (row["heldout"] >= c.threshold
                                            or (limit and spent >= limit)):
            self.source.set_level(lv + 1)
            self.level_since = steps
            self._redraw_pool()
        elif self.redraw_every and len(self.rows) % self.redraw_every == 0:
            self._redraw_pool()
        while self.eval_every and self._next_eval <= steps:
            self._next_eval += self.eval_every
        if self.path is not None and self.meta is not None:
            self.meta(self)
        self.eval_seconds += time.perf_counter() - t0
        self.eval_cpu += time.process_time() - c0

    def _redraw_pool(self) -> None:
        """A fresh pool of specs from the source (at its new level): a seeded reset of every
        sub-env, written into the rollout's next observation in place (the transition before it
        counts as an episode end: one truncated step per sub-env, once per redraw)."""
        if "new_obs" not in self.locals:
            return
        env = self.training_env
        self.redraws += 1
        env.seed(self.seed + 7_777 * self.redraws)
        fresh = env.reset()
        for k, v in self.locals["new_obs"].items():
            v[...] = fresh[k]
        self.locals["dones"][...] = True

    def _on_training_end(self) -> None:
        super()._on_training_end()
        if self._bar is not None:
            self._bar.stop()


# -- training ------------------------------------------------------------------------------------

def size_sorted_batches(sizes: np.ndarray, batch_size: int,
                        rng: np.random.Generator) -> list[np.ndarray]:
    """Minibatches of the indices ``0 .. len(sizes) - 1``, each index once, of samples of
    similar size (a random order, stably sorted by size, cut every ``batch_size``), in a
    random order of batches.

    ``trim_padding`` cuts a batch's node rows at its largest spec; with random minibatches
    that is nearly always the largest spec of the rollout, so a batch of small specs pays for
    the padding of the big one (on level-3 pools half the rows are padding)."""
    n = len(sizes)
    order = rng.permutation(n)
    order = order[np.argsort(np.asarray(sizes)[order], kind="stable")]
    batches = [order[i:i + batch_size] for i in range(0, n, batch_size)]
    return [batches[j] for j in rng.permutation(len(batches))]


class SizeSortedRolloutBuffer(SMDPDictRolloutBuffer):
    """``SMDPDictRolloutBuffer`` whose minibatches hold specs of similar size
    (``size_sorted_batches``; the same samples per epoch, each once)."""

    def get(self, batch_size: int | None = None):
        assert self.full, ""
        if not self.generator_ready:
            for key, obs in self.observations.items():
                self.observations[key] = self.swap_and_flatten(obs)
            for name in ("actions", "values", "log_probs", "advantages", "returns",
                         "action_masks"):
                self.__dict__[name] = self.swap_and_flatten(self.__dict__[name])
            self.generator_ready = True
        n = self.buffer_size * self.n_envs
        sizes = self.observations["node_mask"].reshape(n, -1).sum(1)
        rng = np.random.default_rng(int(np.random.randint(2**31)))  # SB3's seeded global
        for batch in size_sorted_batches(sizes, batch_size or n, rng):
            yield self._get_samples(batch)


@dataclass
class MultitaskResult:
    path: Path
    steps: int
    seconds: float
    steps_per_second: float
    cpu_steps_per_second: float
    rows: list[dict[str, Any]]


def write_curve(rows: Sequence[dict[str, Any]], path: str | Path) -> None:
    """The learning curve rows as CSV (one row per evaluation point)."""
    if not rows:
        return
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open_atomic(path, "w") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)


def train_multitask(source: CurriculumSource, env_kwargs: dict[str, Any], steps: int,
                    path: str | Path, curriculum: Curriculum, eval_sets: Sequence[EvalSet] = (),
                    seed: int = 0, n_envs: int = 512, eval_every: int = 250_000,
                    ppo: dict[str, Any] | None = None, policy: dict[str, Any] | None = None,
                    threads: int = 1, progress: bool = True, verbose: int = 0,
                    init: str | Path | None = None, env_extra: dict[str, Any] | None = None,
                    redraw_every: int = 1, sorted_batches: bool = True) -> MultitaskResult:
    """Train the graph policy for ``steps`` primitive env steps on ``source`` (module docstring).

    ``env_kwargs``: map, reward, action mode (``option``), max_steps; ``env_extra``: kwargs
    only the training vector env takes (its spec pool: 128 slots, no refresh by default; the
    pool is redrawn from the source every ``redraw_every`` curve points and at every level
    change instead, see ``CurriculumCallback._redraw_pool``). ``init``: start from this
    checkpoint's weights. ``sorted_batches``: minibatches of similar spec size
    (``SizeSortedRolloutBuffer``; False: SB3's random ones). Saves ``path`` (.zip) and ``path``.json at every curve point and at
    the end; the ``.json`` holds the env kwargs, the curve rows and the throughput."""
    from sb3_contrib import MaskablePPO

    path = check_writable(Path(path).with_suffix(".zip"))  # before training, not after
    th.set_num_threads(threads)
    params = {**MULTITASK_PPO, **(ppo or {})}
    pol = {**POLICY_DEFAULTS, **(policy or {})}
    kw = {**env_kwargs, "gamma": params["gamma"], "action_mode": "option"}
    extra = {"pool_size": 128, "pool_refresh": None, **(env_extra or {})}
    venv = MarketVecEnv(n_envs, spec=source, observation_mode="graph", **kw, **extra)
    venv.seed(seed)
    model = MaskablePPO(GraphActorCriticPolicy, venv, seed=seed, device="cpu",
                        rollout_buffer_class=SizeSortedRolloutBuffer if sorted_batches
                        else SMDPDictRolloutBuffer, policy_kwargs=pol,
                        verbose=0, **params)
    if init is not None:
        model.policy.load_state_dict(load_graph_policy(init).state_dict())

    def save(cb: CurriculumCallback) -> None:
        with open_atomic(path) as f:  # a checkpoint is whole or the previous one
            model.save(f)
        wall, cpu = cb.throughput()
        team = {a: {"start": g.start} for a, g in source.agents.items()}
        meta = {"learner": LEARNER, "env": {**kw, "observation_mode": "graph",
                                            "max_nodes": source.max_nodes, "team": team},
                "steps": venv.primitive_steps, "decisions": int(model.num_timesteps),
                "episodes": venv.episodes, "seed": seed, "n_envs": n_envs, "ppo": params,
                "policy": pol, "sorted_batches": sorted_batches, "threads": threads,
                "level": source.level, "pools": [len(p) for p in source.pools],
                "replay": source.replay, "threshold": curriculum.threshold,
                "level_steps": list(curriculum.level_steps), "steps_per_second": wall,
                "cpu_steps_per_second": cpu, "curve": cb.rows}
        write_text_atomic(path.with_suffix(".json"),
                          json.dumps(meta, indent=1, default=float) + "\n")
        write_curve(cb.rows, path.with_suffix(".csv"))
        export_weights(model.policy, meta, path.with_suffix(".safetensors"))

    cb = CurriculumCallback(steps, source, curriculum, kw, eval_sets, eval_every, path, save,
                            progress, verbose, redraw_every, seed)
    t0 = time.perf_counter()
    model.learn(total_timesteps=10**12, callback=cb)
    seconds = time.perf_counter() - t0
    save(cb)
    wall, cpu = cb.throughput()
    venv.close()
    return MultitaskResult(path, venv.primitive_steps, seconds, wall, cpu, cb.rows)


def load_graph_policy(ckpt: Any, trust: bool = False) -> GraphActorCriticPolicy:
    """The graph policy of a checkpoint (a path, or a ``checkpoint.Checkpoint``), rebuilt from
    its spaces and settings and its ``policy.pth`` (weights only); no unpickling of code
    (``rl.checkpoint``) and no rollout buffer. One written by an older graph policy (other
    weight shapes) is an ``HLTLError`` that says so."""
    from hltl_env.rl.checkpoint import CheckpointError, read_checkpoint

    if not hasattr(ckpt, "objects"):
        ckpt = read_checkpoint(Path(ckpt).with_suffix(".zip"), trust)
    path = ckpt.path
    obs, act = ckpt.data.get("observation_space"), ckpt.data.get("action_space")
    kwargs = ckpt.data.get("policy_kwargs") or {}
    if not hasattr(obs, "spaces") or not hasattr(act, "nvec") or not isinstance(kwargs, dict):
        raise CheckpointError(f"{path}: not a graph-policy checkpoint (its data has no graph "
                              "observation space, MultiDiscrete action space or policy_kwargs)")
    kwargs = {k: v for k, v in kwargs.items() if k in ("d", "layers", "layout")}
    try:
        policy = GraphActorCriticPolicy(obs, act, lambda _: 0.0, **kwargs)
    except (TypeError, ValueError) as e:
        raise CheckpointError(f"{path}: its policy settings {kwargs} do not make a graph "
                              f"policy ({e})") from None
    state, want = ckpt.weights("policy"), policy.state_dict()
    if set(state) != set(want) or any(state[k].shape != want[k].shape for k in want):
        raise HLTLError(f"{path} was saved by an older graph policy or observation layout "
                        "(its weights do not fit the current net): retrain it")
    policy.load_state_dict(state)
    policy.set_training_mode(False)
    return policy


def load_graph_model(model: str | Path, map: str | None = None,
                     trust: bool = False) -> tuple[Any, dict[str, Any]]:
    """A graph policy (anything with ``.net``) and its settings from ``pretrained:NAME`` (the
    package's weights for ``map``), a ``.safetensors`` weights file, or a training run's
    ``MODEL.zip`` with its ``MODEL.json``."""
    from hltl_env.rl import pretrained
    from hltl_env.rl.policies import model_meta

    if str(model).startswith(pretrained.PREFIX):
        w = pretrained.load_pretrained(str(model)[len(pretrained.PREFIX):],
                                       map or "supermarket_regions")
        return w, w.meta
    if pretrained.is_weights_file(model):
        w = pretrained.read_weights(model)
        return w, w.meta
    meta = model_meta(model)
    if meta is None or meta["learner"] != LEARNER:
        raise HLTLError(f"{model}: not a graph model (no MODEL.json of learner {LEARNER!r})")
    return load_graph_policy(model, trust), meta


def graph_model_policy(policy: Any, env: Any, deterministic: bool = True, seed: int = 0):
    """A loaded graph policy (anything with its ``.net``: ``load_graph_policy``,
    ``pretrained.read_weights``) acting in one ``HLTLMarket-v0`` with
    ``observation_mode="graph"`` (``policy(obs, env)``, as ``rl.policies`` drives saved
    models); greedy, or sampled with a generator seeded by ``seed``."""
    act = graph_batch_policy(policy, deterministic, seed)

    def policy(obs: dict[str, np.ndarray], env: Any = env) -> np.ndarray:
        batch = {k: np.asarray(obs[k])[None] for k in GRAPH_KEYS}
        return act(batch, batch["action_mask"] > 0)[0]
    return policy
