"""The policies ``hltl run --policy`` drives (``make_policy``): the planner's (``PlannerPolicy``),
uniform over valid moves (``RandomPolicy``), a plain Stable-Baselines3 checkpoint
(``PlainSB3Policy``), and a saved learner built from its ``.json`` or weights file
(``ModelPolicy``), every checkpoint read without unpickling code (``rl.checkpoint``).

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
from hltl_env.rl.checkpoint import CheckpointError, read_checkpoint
from hltl_env.spec.model import Agent, load_spec
from hltl_env.spec.sample import DEFAULT_TEAM

# what a model fixes about its env
RUN_KEYS = ("action_mode", "map", "max_steps", "gamma", "observation_mode")
GRAPH_LEARNER = "graph_ppo"  # ``rl.multitask.LEARNER`` (not imported: it pulls in torch)
PRETRAINED = "pretrained:"   # ``rl.pretrained.PREFIX``
WEIGHTS_SUFFIX = ".safetensors"  # ``rl.pretrained.SUFFIX``


LEARNERS = ("maskable_ppo", "shared_ppo", "dqn", "dqn_crm", GRAPH_LEARNER)
#: env keys of a settings file and the types they may have (None: absent or null)
META_ENV_TYPES: dict[str, tuple[type, ...]] = {
    "action_mode": (str,), "map": (str,), "max_steps": (int,), "gamma": (int, float),
    "observation_mode": (str,), "max_nodes": (int,), "team": (dict,), "reward": (str,),
    "semantics": (str,)}


def check_meta(data: Any, where: str) -> dict[str, Any]:
    """A model's settings (``MODEL.json`` or a weights file's header) checked against their
    schema: ``learner`` one of ``LEARNERS``, ``env`` an object whose keys have the types of
    ``META_ENV_TYPES``; a graph model's ``env`` also needs ``map``, ``max_nodes`` (>= 1) and a
    ``team`` of ``{robot: {"start": node}}``. Anything else is a ``CheckpointError`` naming
    ``where``, the key and what is allowed."""
    if not isinstance(data, dict) or "learner" not in data or "env" not in data:
        raise CheckpointError(f"{where}: not a model settings file (no 'learner' / 'env')")
    learner, env = data["learner"], data["env"]
    if learner not in LEARNERS:
        raise CheckpointError(f"{where}: key 'learner' is {learner!r}; allowed: "
                              f"{', '.join(LEARNERS)}")
    if not isinstance(env, dict):
        raise CheckpointError(f"{where}: key 'env' must be an object of env settings, got "
                              f"{type(env).__name__}")
    for key, kinds in META_ENV_TYPES.items():
        v = env.get(key)
        if v is not None and (not isinstance(v, kinds) or isinstance(v, bool)):
            raise CheckpointError(f"{where}: key 'env.{key}' must be "
                                  f"{' or '.join(k.__name__ for k in kinds)}, got {v!r:.60}")
    if learner == GRAPH_LEARNER:
        if not isinstance(env.get("map"), str) or not isinstance(env.get("max_nodes"), int) \
                or env["max_nodes"] < 1:
            raise CheckpointError(f"{where}: a graph model's settings need env.map (a map "
                                  "name) and env.max_nodes (an integer >= 1)")
        team = env.get("team")
        if team is not None and not all(
                isinstance(a, str) and isinstance(g, dict) and isinstance(g.get("start"), str)
                and set(g) <= {"start", "type"} for a, g in team.items()):
            raise CheckpointError(f"{where}: key 'env.team' must map robot ids to "
                                  "{'start': node} objects")
    if "per_agent" in data and not isinstance(data["per_agent"], bool):
        raise CheckpointError(f"{where}: key 'per_agent' must be true or false")
    return data


def is_pretrained(policy: Any) -> bool:
    return isinstance(policy, str) and policy.startswith(PRETRAINED)


def is_model(policy: Any) -> bool:
    """``hltl run --policy`` names a saved model: ``pretrained:NAME``, a weights file or a
    checkpoint file (not ``planner`` / ``random``)."""
    return is_pretrained(policy) or Path(str(policy)).is_file()


def model_meta(path: str | Path, map: str | None = None) -> dict[str, Any] | None:
    """The settings of a saved model: the ``.json`` saved beside a checkpoint (None for a plain
    SB3 zip without one), the header of a ``.safetensors`` weights file, or for
    ``pretrained:NAME`` the header of the package's weights for ``map``."""
    if is_pretrained(path) or str(path).endswith(WEIGHTS_SUFFIX):
        _need_sb3(path)
        from hltl_env.rl import pretrained  # torch and the graph net: only for these

        if is_pretrained(path):
            return pretrained.read_meta(
                pretrained.pretrained_file(str(path)[len(PRETRAINED):], str(map)))
        return pretrained.read_meta(path)
    meta = Path(path).with_suffix(".json")
    if not meta.is_file():
        return None
    try:
        data = json.loads(meta.read_text())
    except (OSError, ValueError) as e:
        raise CheckpointError(f"{meta}: cannot read the model's settings ({e})") from None
    return check_meta(data, str(meta))


def _spec_map(given: dict[str, Any]) -> str:
    """The map a pretrained policy is picked for: ``--map``, else the spec's."""
    from hltl_env.spec.model import load_spec

    if given.get("map") is not None:
        return str(given["map"])
    shown = given.get("spec", "opp_task1")
    try:
        spec = load_spec(shown)
    except HLTLError as e:
        raise HLTLError(f"spec {shown!s:.80}: {e}") from None
    if not spec.map:
        raise HLTLError(f"spec {spec.name!r} names no map: give --map to pick the pretrained "
                        "policy's map")
    return str(spec.map)


def run_env_kwargs(path: str | Path, given: dict[str, Any]) -> dict[str, Any]:
    """``given`` env kwargs plus what the model fixes (``RUN_KEYS``); a map or step limit
    given explicitly wins, a different action or observation mode is an error (the model
    cannot act). A graph model: the spec becomes a one-spec source padded to the model's
    node bound over its team, on its map; a spec or map that does not fit is an error. A
    per-spec model (not graph) must be given the spec it was trained on."""
    meta = model_meta(path, _spec_map(given) if is_pretrained(path) else None)
    if meta is None:
        return dict(given)
    saved = {k: meta["env"][k] for k in RUN_KEYS if meta["env"].get(k) is not None}
    for key, default in (("action_mode", "neighbor"), ("observation_mode", "flat")):
        if given.get(key) is not None and given[key] != saved.get(key, default):
            raise HLTLError(f"{path} was trained with {key}={saved.get(key, default)!r}, "
                            f"not {given[key]!r}")
    if meta["learner"] == GRAPH_LEARNER:
        return _graph_env_kwargs(path, meta, saved, given)
    _check_same_spec(path, meta, given)
    out = {**saved, **{k: v for k, v in given.items() if v is not None}}
    out["action_mode"] = saved.get("action_mode", "neighbor")
    return out


def _check_same_spec(path: str | Path, meta: dict[str, Any], given: dict[str, Any]) -> None:
    """A per-spec model acts only in the spec it learned (its observation is that spec's node
    blocks): a different spec is an error naming both. A trained-on spec that no longer loads
    (a moved file) is not checked here; the spaces are, when the model loads."""
    from hltl_env.spec.model import load_spec

    trained, shown = meta["env"].get("spec"), given.get("spec")
    if trained is None or shown is None:
        return
    try:
        a = load_spec(trained).to_dict()
    except HLTLError:
        return
    b = load_spec(shown).to_dict()
    keep = ("root", "nodes", "agents", "propositions")
    if {k: a.get(k) for k in keep} != {k: b.get(k) for k in keep}:
        raise CheckpointError(f"spec {b.get('name')!r} does not fit {path}: it was trained on "
                              f"spec {a.get('name')!r} (a per-spec model acts only in the spec "
                              "it learned; use a multi-task graph model for other specs)")


def _graph_env_kwargs(path: str | Path, meta: dict[str, Any], saved: dict[str, Any],
                      given: dict[str, Any]) -> dict[str, Any]:
    """The env of a graph model: the spec padded to the model's ``max_nodes`` over its team,
    on its map (the net's region features are the map's), or a one-line error on a misfit."""
    from hltl_env.rl.multitask import padded  # torch: only for a graph model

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


def make_policy(policy: str, env: Any, plan: Callable[..., Any], seed: int | None,
                trust: bool = False, deterministic: bool = True) -> Any:
    """``policy`` is ``planner`` (``plan`` drives it), ``random`` (seeded with ``seed``),
    ``pretrained:NAME`` or the path of a saved model: a model of ``scripts/train_*.py`` (it has a
    ``.json``), a ``.safetensors`` weights file or a plain SB3 ``.zip``, read without unpickling
    code unless ``trust``; models act greedily unless not ``deterministic``. Every policy has
    ``reset()`` and ``policy(obs) -> action``."""
    if policy == "planner":
        return PlannerPolicy(env, plan)
    if policy == "random":
        return RandomPolicy(env, seed)
    if not is_model(policy):
        raise HLTLError(f"--policy {policy!r}: not 'planner', 'random' or "
                        "'pretrained:multitask', and no such file (give a Stable-Baselines3 "
                        "checkpoint .zip or a .safetensors weights file)")
    try:
        return load_policy(policy, env, trust=trust, deterministic=deterministic)
    except ImportError as e:
        raise HLTLError(f"cannot load {policy}: {SB3_HINT} ({e})") from None


#: learner -> the policy classes its checkpoint may hold (``module.Name``)
_MASKABLE = "sb3_contrib.common.maskable.policies.MaskableMultiInputActorCriticPolicy"
POLICY_CLASSES: dict[str, tuple[str, ...]] = {
    "maskable_ppo": (_MASKABLE,),
    "shared_ppo/per_agent": (_MASKABLE,),
    "shared_ppo": ("stable_baselines3.common.policies.ActorCriticPolicy",),
    "dqn": ("stable_baselines3.dqn.policies.DQNPolicy",),
    "dqn_crm": ("stable_baselines3.dqn.policies.DQNPolicy",),
    GRAPH_LEARNER: ("hltl_env.rl.graph_policy.GraphActorCriticPolicy",),
}


def _learner_key(meta: dict[str, Any]) -> str:
    learner = meta["learner"]
    return f"{learner}/per_agent" if learner == "shared_ppo" and meta.get("per_agent") \
        else learner


def check_learner(path: str | Path, meta: dict[str, Any], policy_class: str) -> None:
    """The checkpoint's policy class is the one its settings' learner trains, else a
    ``CheckpointError`` naming both (e.g. a ``MODEL.json`` edited to another learner)."""
    want = POLICY_CLASSES[_learner_key(meta)]
    if policy_class not in want:
        raise CheckpointError(f"{path}: its settings say learner {meta['learner']!r}, whose "
                              f"policy class is {want[0].rsplit('.', 1)[1]}, but the zip "
                              f"holds {policy_class} (a settings file of another model?)")


def _env_views(env: Any, shared_flat: bool) -> tuple[Any, Any]:
    """The observation and action space a per-robot (shared) model sees in ``env``."""
    from gymnasium import spaces

    core = env.unwrapped.core
    o, n = len(core.agent_index[0]), core.num_actions
    act = spaces.Discrete(n)
    if shared_flat:
        return (o + n,), act
    return {"observation": (o,), "action_mask": (n,)}, act


def _shapes(space: Any) -> Any:
    if hasattr(space, "spaces") and isinstance(space.spaces, dict):
        return {k: tuple(v.shape) for k, v in space.spaces.items()}
    return tuple(getattr(space, "shape", ()) or ())


def check_spaces(path: str | Path, meta: dict[str, Any], ckpt: Any, env: Any) -> None:
    """The checkpoint's observation and action spaces fit ``env`` (the one it will act in),
    else a ``CheckpointError`` saying which differs: checked before SB3 builds the model."""
    obs, act = ckpt.objects.get("observation_space"), ckpt.objects.get("action_space")
    if obs is None or act is None:
        if ckpt.untrusted:  # trusted items: SB3 reads them; the model's spaces are checked then
            return
        raise CheckpointError(f"{path}: the checkpoint has no observation_space / action_space")
    key = _learner_key(meta)
    if key == "shared_ppo/per_agent":
        want_obs, want_act = _env_views(env, False)
        ok = _shapes(obs) == want_obs and getattr(act, "n", None) == want_act.n
    elif key == "shared_ppo":
        want_obs, want_act = _env_views(env, True)
        ok = _shapes(obs) == want_obs and getattr(act, "n", None) == want_act.n
    elif key in ("dqn", "dqn_crm"):
        want_obs, want_act = _shapes(env.observation_space["observation"]), None
        ok = _shapes(obs) == want_obs
    else:
        want_obs, want_act = _shapes(env.observation_space), env.action_space
        ok = _shapes(obs) == want_obs and act == want_act
    if not ok:
        spec = env.unwrapped.hltl_spec
        raise CheckpointError(
            f"{path} does not fit spec {spec.name!r} on map {env.unwrapped.world.name!r}: it "
            f"was trained on observations {_shapes(obs)} and actions {act}, this env has "
            f"{want_obs} and {want_act if want_act is not None else env.action_space} (another "
            "spec, map or action mode)")


class ModelPolicy:
    """A saved model acting in a running ``HLTLMarket-v0``: ``policy(obs)``.

    Greedy by default (``deterministic=False``: sampled). The checkpoint is read without
    unpickling code (``rl.checkpoint``; ``trust=True`` lets SB3 unpickle what the safe reader
    refuses) and checked against the env (learner, spaces) before SB3 builds the model."""

    def __init__(self, env: Any, path: str | Path, meta: dict[str, Any], trust: bool = False,
                 deterministic: bool = True):
        from hltl_env.rl import pretrained  # torch and the graph net

        self.env, self.learner = env, meta["learner"]
        try:
            if is_pretrained(path) or pretrained.is_weights_file(path):
                from hltl_env.rl import multitask

                file = (pretrained.pretrained_file(str(path)[len(PRETRAINED):],
                                                   meta["env"]["map"])
                        if is_pretrained(path) else path)
                policy = pretrained.read_weights(file)
                _check_graph_env(path, policy, env)
                self._act = multitask.graph_model_policy(policy, env, deterministic)
                return
            self._act = self._load(env, Path(path).with_suffix(".zip"), meta, trust,
                                   deterministic)
        except ImportError as e:
            raise HLTLError(f"cannot load {path}: needs the rl extra ({e})") from None

    @staticmethod
    def _load(env: Any, zip_path: Path, meta: dict[str, Any], trust: bool,
              deterministic: bool) -> Any:
        from hltl_env.rl import sb3
        from hltl_env.rl.checkpoint import load_sb3

        learner = meta["learner"]
        ckpt = read_checkpoint(zip_path, trust)
        check_learner(zip_path, meta, ckpt.policy_class)
        if learner == GRAPH_LEARNER:
            from hltl_env.rl import multitask

            policy = multitask.load_graph_policy(ckpt)
            _check_graph_env(zip_path, policy, env)
            return multitask.graph_model_policy(policy, env, deterministic)
        check_spaces(zip_path, meta, ckpt, env)
        if learner in ("dqn", "dqn_crm"):
            from stable_baselines3 import DQN

            from hltl_env.rl.dqn import dqn_policy

            return dqn_policy(load_sb3(DQN, ckpt), env.unwrapped.core,
                              epsilon=0.0 if deterministic else 0.05)
        if learner == "shared_ppo" and not meta.get("per_agent"):
            from stable_baselines3 import PPO

            return sb3.shared_policy(load_sb3(PPO, ckpt), deterministic)
        from sb3_contrib import MaskablePPO

        model = load_sb3(MaskablePPO, ckpt)
        if learner == "maskable_ppo":
            return sb3.maskable_policy(model, deterministic)
        return sb3.shared_masked_policy(model, deterministic)

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        return self._act(obs, self.env)


#: a plain SB3 zip (no settings file): the algorithm its policy class is trained by
_PLAIN = {_MASKABLE: ("MaskablePPO", True),
          "sb3_contrib.common.maskable.policies.MaskableActorCriticPolicy": ("MaskablePPO", True),
          "stable_baselines3.common.policies.ActorCriticPolicy": ("PPO", False),
          "stable_baselines3.common.policies.MultiInputActorCriticPolicy": ("PPO", False),
          "stable_baselines3.dqn.policies.DQNPolicy": ("DQN", False),
          "stable_baselines3.dqn.policies.MultiInputPolicy": ("DQN", False)}


class PlainSB3Policy:
    """A Stable-Baselines3 ``.zip`` without a settings file, acting in the env as it is (greedy
    by default): the algorithm comes from its policy class, its spaces must equal the env's."""

    def __init__(self, env: Any, path: str | Path, trust: bool = False,
                 deterministic: bool = True):
        from hltl_env.rl.checkpoint import load_sb3

        self.env, self.deterministic = env, deterministic
        ckpt = read_checkpoint(path, trust)
        cls = ckpt.policy_class
        if cls not in _PLAIN and not ckpt.untrusted:
            raise CheckpointError(f"{path}: policy class {cls} is not one hltl run drives "
                                  f"(known: {', '.join(sorted(c.rsplit('.', 1)[1] for c in _PLAIN))})")
        algo, self.masked = _PLAIN.get(cls, ("PPO", False))
        if algo == "PPO" and "n_epochs" not in ckpt.data:
            algo = "A2C"
        want, act = ckpt.objects.get("observation_space"), ckpt.objects.get("action_space")
        if (want is not None and _shapes(want) != _shapes(env.observation_space)) or (
                act is not None and act != env.action_space):
            raise CheckpointError(f"{path} was trained on other spaces than this env's "
                                  f"(observation {_shapes(want)} vs "
                                  f"{_shapes(env.observation_space)}; action {act} vs "
                                  f"{env.action_space}); use the same spec, map and action mode")
        try:
            if algo == "MaskablePPO":
                from sb3_contrib import MaskablePPO as Algo
            else:
                import stable_baselines3 as sb

                Algo = getattr(sb, algo)
        except ImportError as e:
            raise HLTLError(f"cannot load {path}: needs the rl extra ({e})") from None
        self.model = load_sb3(Algo, ckpt)
        self.learner = algo

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        kw = {"action_masks": self.env.unwrapped.action_masks()} if self.masked else {}
        action, _ = self.model.predict(obs, deterministic=self.deterministic, **kw)
        return action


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
            raise CheckpointError(f"the env does not fit {path}: {what} {g} here, {w} in the "
                                  "model (another map or team, or a model of an older "
                                  "observation layout: retrain it)")


def _need_sb3(path: Any) -> None:
    """A one-line install hint when the ``rl`` extra is missing (before any loading)."""
    try:
        import sb3_contrib  # noqa: F401
        import stable_baselines3  # noqa: F401
    except ImportError:
        raise HLTLError(f"cannot load {path}: {SB3_HINT}") from None


def load_policy(path: str | Path, env: Any, trust: bool = False,
                deterministic: bool = True) -> ModelPolicy | PlainSB3Policy:
    """The policy of a saved model (``pretrained:NAME``, a weights file, a checkpoint with its
    ``.json``, or a plain SB3 zip), read safely and checked against ``env`` (``ModelPolicy``)."""
    _need_sb3(path)
    meta = model_meta(path, env.unwrapped.world.name if is_pretrained(path) else None)
    if meta is None:
        return PlainSB3Policy(env, path, trust, deterministic)
    return ModelPolicy(env, path, meta, trust, deterministic)
