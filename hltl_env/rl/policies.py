"""The policies ``hltl run --policy`` drives (``make_policy``): the planner's (``PlannerPolicy``),
uniform over valid moves (``RandomPolicy``), a plain Stable-Baselines3 checkpoint
(``SB3Policy``), and a saved learner built from its ``.json`` (``ModelPolicy``).

Every training function here saves ``MODEL.zip`` beside ``MODEL.json``, whose ``env`` entry
holds the env kwargs the model was trained with (action mode, map, step limit, gamma) and
whose ``learner`` says how its actions are read: ``maskable_ppo`` (joint ``MultiDiscrete``),
``shared_ppo`` (one policy per robot's view; ``per_agent`` for the masked ``MarketVecEnv``
kind, else the SuperSuit kind), ``dqn`` / ``dqn_crm`` (flat joint index), ``graph_ppo`` (the
multi-task graph policy of ``rl.multitask``). An option-mode model needs an option-mode env, so
``run_env_kwargs`` gives the kwargs to build the env with, and ``load_policy`` the policy for it.

A graph model runs zero-shot on any spec that fits it: its map, its team (r1-r3 at the dock; a
spec naming fewer robots still has the whole team in the world and in the observation) and its
node bound ``max_nodes`` (the spec is padded to it). ``run_env_kwargs`` checks the fit and says
in one line what does not fit.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError

# what a model fixes about its env
RUN_KEYS = ("action_mode", "map", "max_steps", "gamma", "observation_mode")
GRAPH_LEARNER = "graph_ppo"  # ``rl.multitask.LEARNER`` (not imported: it pulls in torch)


def model_meta(path: str | Path) -> dict[str, Any] | None:
    """The ``.json`` saved beside a checkpoint, or None (e.g. a plain SB3 zip)."""
    meta = Path(path).with_suffix(".json")
    if not meta.is_file():
        return None
    try:
        data = json.loads(meta.read_text())
    except (OSError, ValueError) as e:
        raise HLTLError(f"{meta}: cannot read the model's settings ({e})") from None
    if not isinstance(data, dict) or "learner" not in data or "env" not in data:
        raise HLTLError(f"{meta}: not a model settings file (no 'learner' / 'env')")
    return data


def run_env_kwargs(path: str | Path, given: dict[str, Any]) -> dict[str, Any]:
    """``given`` env kwargs plus what the model fixes (``RUN_KEYS``); a map or step limit
    given explicitly wins, a different action or observation mode is an error (the model
    cannot act). A graph model: the spec becomes a one-spec source padded to the model's
    node bound over its team, on its map; a spec or map that does not fit is an error."""
    meta = model_meta(path)
    if meta is None:
        return dict(given)
    saved = {k: meta["env"][k] for k in RUN_KEYS if meta["env"].get(k) is not None}
    for key, default in (("action_mode", "neighbor"), ("observation_mode", "flat")):
        if given.get(key) is not None and given[key] != saved.get(key, default):
            raise HLTLError(f"{path} was trained with {key}={saved.get(key, default)!r}, "
                            f"not {given[key]!r}")
    if meta["learner"] == GRAPH_LEARNER:
        return _graph_env_kwargs(path, meta, saved, given)
    out = {**saved, **{k: v for k, v in given.items() if v is not None}}
    out["action_mode"] = saved.get("action_mode", "neighbor")
    return out


def _graph_env_kwargs(path: str | Path, meta: dict[str, Any], saved: dict[str, Any],
                      given: dict[str, Any]) -> dict[str, Any]:
    """The env of a graph model: the spec padded to the model's ``max_nodes`` over its team,
    on its map (the net's region features are the map's), or a one-line error on a misfit."""
    from hltl_env.planning.sample import DEFAULT_TEAM
    from hltl_env.rl.multitask import padded
    from hltl_env.spec.model import Agent, load_spec

    map_, bound = saved.get("map"), meta["env"].get("max_nodes")
    if map_ is None or not isinstance(bound, int):
        raise HLTLError(f"{Path(path).with_suffix('.json')}: a graph model's settings need "
                        "env.map and env.max_nodes")
    if given.get("map") is not None and str(given["map"]) != str(map_):
        raise HLTLError(f"map {given['map']!r} does not fit {path}: it was trained on map "
                        f"{map_!r} (leave out --map, or give --map {map_})")
    # the team it trained with (models saved before the team was written: the sampler's)
    saved_team = meta["env"].get("team")
    team = dict(DEFAULT_TEAM) if saved_team is None else {
        a: Agent(**g) for a, g in saved_team.items()}
    shown = given.get("spec", "opp_task1")
    try:
        spec = load_spec(shown, world=map_)
    except HLTLError as e:
        raise HLTLError(f"spec {shown!s:.80} does not fit {path} (map {map_!r}): {e}") from None
    name = f"spec {spec.name!r}"
    extra = [a for a in spec.agent_ids if a not in team]
    if extra:
        raise HLTLError(f"{name} does not fit {path}: robot(s) {', '.join(extra)} outside the "
                        f"model's team {', '.join(team)}")
    moved = [a for a in spec.agent_ids if spec.agents[a] != team[a]]
    if moved:
        a = moved[0]

        def start(g: Any) -> str:
            return f"{g.start!r}" + (f" (type {g.type!r})" if g.type is not None else "")
        raise HLTLError(f"{name} does not fit {path}: robot {a} starts at "
                        f"{start(spec.agents[a])}, in the model's team at {start(team[a])}")
    if len(spec.node_ids) > bound:
        raise HLTLError(f"{name} does not fit {path}: it has {len(spec.node_ids)} nodes, the "
                        f"model takes at most {bound} (its max_nodes)")
    source = padded([spec], map_, bound, team)
    out = {**saved, **{k: v for k, v in given.items() if v is not None}}
    out.update(spec=source, map=map_, observation_mode="graph",
               action_mode=saved.get("action_mode", "option"))
    return out


SB3_HINT = ("loading a checkpoint needs stable-baselines3 (and sb3-contrib for MaskablePPO); "
            "install a CPU torch first, pinned, then the extra:\n"
            "  pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu\n"
            "  pip install 'hltl_env[rl]'")


class PlannerPolicy:
    """Plans once per episode from the env's start positions, then follows the paths.

    ``plan(spec, world, starts=...)`` is the planner, passed in (rl sits beside planning and
    does not import it); it returns a plan with per-agent ``paths`` and a ``makespan``."""

    def __init__(self, env: Any, plan: Callable[..., Any]):
        self.env, self.plan = env, plan

    def reset(self) -> None:
        base = self.env.unwrapped
        starts = dict(zip(base.agent_ids, base.positions, strict=True))
        p = self.plan(base.hltl_spec, base.world, starts=starts)
        self.paths = [p.paths[a] for a in base.agent_ids]
        self.t = 0
        self.makespan = p.makespan

    def __call__(self, obs: Any) -> Any:
        base = self.env.unwrapped
        nbr = base.world.neighbors
        acts = []
        for path, v in zip(self.paths, base.positions, strict=True):
            nxt = path[min(self.t + 1, len(path) - 1)]
            hits = np.flatnonzero(nbr[v] == nxt)
            acts.append(int(hits[0]) + 1 if nxt != v and hits.size else 0)
        self.t += 1
        return np.array(acts, dtype=np.int64)


class RandomPolicy:
    """Uniform over each robot's valid actions (the action mask), seeded."""

    def __init__(self, env: Any, seed: int | None):
        self.env = env
        self.rng = np.random.default_rng(seed)
        self.nvec = env.action_space.nvec

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        mask = np.asarray(obs["action_mask"]).reshape(len(self.nvec), -1)
        return np.array([self.rng.choice(np.flatnonzero(m)) for m in mask], dtype=np.int64)


class SB3Policy:
    """A Stable-Baselines3 checkpoint (``.zip``): MaskablePPO when sb3-contrib has it, else PPO."""

    def __init__(self, env: Any, path: Path):
        try:
            import stable_baselines3 as sb3
        except ImportError:
            raise HLTLError(f"cannot load {path}: {SB3_HINT}") from None
        self.env, self.masked = env, False
        errors = []
        loaders = []
        try:
            from sb3_contrib import MaskablePPO

            loaders.append((MaskablePPO, True))
        except ImportError:
            pass
        loaders += [(sb3.PPO, False), (sb3.A2C, False), (sb3.DQN, False)]
        for cls, masked in loaders:
            try:
                self.model = cls.load(str(path), device="cpu")
                self.masked = masked
                break
            except Exception as e:  # noqa: BLE001 -- try the next algorithm
                errors.append(f"{cls.__name__}: {e}")
        else:
            raise HLTLError(f"cannot load {path} as a Stable-Baselines3 checkpoint:\n  "
                            + "\n  ".join(errors))
        want, got = env.observation_space, self.model.observation_space
        if want != got or env.action_space != self.model.action_space:
            raise HLTLError(f"{path} was trained on other spaces than this env's "
                            f"(observation {got} vs {want}; action {self.model.action_space} "
                            f"vs {env.action_space}); use the same spec, map and action mode")

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        kw = {"action_masks": self.env.unwrapped.action_masks()} if self.masked else {}
        action, _ = self.model.predict(obs, deterministic=True, **kw)
        return action


def make_policy(policy: str, env: Any, plan: Callable[..., Any], seed: int | None) -> Any:
    """``policy`` is ``planner`` (``plan`` drives it), ``random`` (seeded with ``seed``) or the
    path of a checkpoint: a model of ``scripts/train_*.py`` (it has a ``.json``) or a plain
    SB3 ``.zip``. Every policy has ``reset()`` and ``policy(obs) -> action``."""
    if policy == "planner":
        return PlannerPolicy(env, plan)
    if policy == "random":
        return RandomPolicy(env, seed)
    path = Path(policy)
    if not path.exists():
        raise HLTLError(f"--policy {policy!r}: not 'planner' or 'random', and no such "
                        "file (give a Stable-Baselines3 checkpoint .zip)")
    saved = load_policy(path, env)
    return saved if saved is not None else SB3Policy(env, path)


class ModelPolicy:
    """A saved model acting in a running ``HLTLMarket-v0`` (greedy): ``policy(obs)``."""

    def __init__(self, env: Any, path: str | Path, meta: dict[str, Any]):
        from hltl_env.rl import sb3

        self.env, zip_path = env, Path(path).with_suffix(".zip")
        learner = meta["learner"]
        try:
            if learner in ("dqn", "dqn_crm"):
                from stable_baselines3 import DQN

                from hltl_env.rl.dqn import dqn_policy

                self._act = dqn_policy(DQN.load(zip_path, device="cpu"), env.unwrapped.core)
            elif learner == "maskable_ppo":
                self._act = sb3.maskable_policy(sb3.load_maskable_ppo(zip_path))
            elif learner == "shared_ppo" and meta.get("per_agent"):
                self._act = sb3.shared_masked_policy(sb3.load_maskable_ppo(zip_path))
            elif learner == "shared_ppo":
                self._act = sb3.shared_policy(sb3.load_shared_ppo(zip_path))
            elif learner == GRAPH_LEARNER:
                from hltl_env.rl import multitask

                model = multitask.load_graph_ppo(zip_path)
                _check_graph_env(path, model, env)
                self._act = multitask.graph_model_policy(model, env)
            else:
                raise HLTLError(f"{path}: unknown learner {learner!r} in its .json")
        except ImportError as e:
            raise HLTLError(f"cannot load {zip_path}: needs the rl extra ({e})") from None
        self.learner = learner

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        return self._act(obs, self.env)


def _check_graph_env(path: str | Path, model: Any, env: Any) -> None:
    """The env's robot and node features are the ones the net was built for (not the node
    bound: the net does not depend on it), else a one-line error naming the difference."""
    got, want = env.observation_space, model.observation_space
    if not hasattr(got, "spaces") or "nodes" not in got.spaces:
        raise HLTLError(f"{path} is a graph model: it needs an env with "
                        "observation_mode='graph' (build it with run_env_kwargs)")
    for key, what in (("robots", "robots x robot features"), ("nodes", "node features")):
        g, w = got[key].shape, want[key].shape
        if (g if key == "robots" else g[1:]) != (w if key == "robots" else w[1:]):
            raise HLTLError(f"the env does not fit {path}: {what} {g} here, {w} in the model "
                            "(another map or team, or a model of an older observation "
                            "layout: retrain it)")


def load_policy(path: str | Path, env: Any) -> ModelPolicy | None:
    """The policy of a checkpoint with a ``.json``, or None when it has none."""
    meta = model_meta(path)
    return None if meta is None else ModelPolicy(env, path, meta)
