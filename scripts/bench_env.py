#!/usr/bin/env python
"""Steps per second of the market envs, each beside a bare baseline measured in the same run.

The baseline is the same env with no monitor: the same spaces, action checks, movement tables,
start draws and observation/info containers, but no automaton, no per-node features and no
per-node info. Both follow one stream of uniformly random actions (masked-out moves included)
and reset at the same steps (the baseline replays the env's episode ends), so the ratio is the
price of tracking the hierarchy. Rounds alternate env and baseline; the best round counts.

Targets: the parallel and joint envs keep >= 75% of their baseline's speed; the vector
env reaches 5 million env-steps/s at N = 4096 on one core (BLAS is pinned to one thread). That
table runs the map without node capacities (the baselines do not resolve moves); two more
tables follow: each env with the map's capacities beside the same env without them,
and the vector env under each action mode (option steps and the primitive steps inside them).

    python scripts/bench_env.py [--spec opp_task1] [--map supermarket] [--rounds 3]
                                [--semantics activation event]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core; idle BLAS threads also spin on a busy machine

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv, MarketCore, MarketParallelEnv  # noqa: E402
from hltl_env.envs.core import StartStream, draw_key  # noqa: E402
from hltl_env.world import WorldMap, load_map  # noqa: E402

VECTOR_TARGET = 5e6
RATIO_TARGET = 0.75


def unlimited(name: str) -> WorldMap:
    """The map ``name`` with every node capacity dropped (0 = unlimited)."""
    w = load_map(name)
    return dataclasses.replace(w, capacity=np.zeros_like(w.capacity)) if w.capacity.any() else w


# -- bare baselines: the envs minus the monitor ----------------------------------------------


class BareJoint(gym.Env):
    def __init__(self, core: MarketCore):
        self.core = c = core
        ref = HLTLMarketEnv(core=c)
        self.observation_space, self.action_space = ref.observation_space, ref.action_space
        self._xy = c.xy.tolist()
        self._template = np.zeros(c.obs_size, dtype=np.float32)
        self._starts = StartStream(c)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = self._starts.next(self.np_random, seed is not None)
        self.t, self.invalid = 0, [False] * self.core.num_agents
        return self._obs(), self._info()

    def step(self, action):
        self._move(self.core.check_joint_action(action))
        return self._obs(), 0.0, False, self.t >= self.core.max_steps, self._info()

    def _move(self, acts):  # as the envs' Episode.step
        move, mask = self.core.move_list, self.core.mask_list
        self.invalid = [not mask[p][a] for p, a in zip(self.pos, acts)]  # noqa: B905
        self.pos = [move[p][a] for p, a in zip(self.pos, acts)]  # noqa: B905
        self.t += 1

    def _global(self):
        g = self._template.copy()
        g[:self.core.pos_size] = [v for p in self.pos for v in self._xy[p]]
        g[-1] = min(self.t / self.core.max_steps, 1.0)
        return g

    def _obs(self):
        return {"observation": self._global(), "action_mask": self.core.mask[self.pos].ravel()}

    def _info(self):
        return {"invalid_move": np.array(self.invalid, dtype=bool),
                "blocked": np.zeros(self.core.num_agents, dtype=bool), "step": self.t}


class BareParallel(BareJoint):
    def __init__(self, core: MarketCore):
        super().__init__(core)
        self.agents = self.possible_agents = list(core.agent_ids)

    def reset(self, seed=None, options=None):
        return super().reset(seed=seed)

    def step(self, actions):
        c = self.core
        self._move([c.check_action(a, actions[a]) for a in self.possible_agents])
        ags, trunc = self.possible_agents, self.t >= c.max_steps
        return (self._obs(), dict.fromkeys(ags, 0.0), dict.fromkeys(ags, False),
                dict.fromkeys(ags, trunc), self._info())

    def _obs(self):
        g, c = self._global(), self.core
        return {a: {"observation": g[c.agent_index[i]], "action_mask": c.mask[p].copy()}
                for i, (a, p) in enumerate(zip(self.possible_agents, self.pos, strict=True))}

    def _info(self):
        return {a: {"invalid_move": self.invalid[i], "blocked": False, "step": self.t}
                for i, a in enumerate(self.possible_agents)}


class BareVector:
    def __init__(self, core: MarketCore, n: int):
        self.core, self.n = core, n
        c = core
        self._move, self._mask = c.move.ravel(), c.mask.ravel()

    def reset(self, seed=0):
        from gymnasium.utils import seeding

        c, N = self.core, self.n
        self.keys = np.array([draw_key(seeding.np_random(seed + i)[0]) for i in range(N)],
                             dtype=np.uint64)
        self.episodes = np.zeros(N, dtype=np.int64)
        self.pos = c.sample_starts(self.keys, self.episodes)
        self.t = np.zeros(N, dtype=np.int64)

    def step(self, a, reset_rows):
        c = self.core
        N, A, n = self.n, c.num_agents, c.num_actions
        a = np.asarray(a)
        if a.shape != (N, A) or a.min() < 0 or a.max() >= n:
            raise ValueError("bad actions")
        flat = self.pos * n + a
        new = self._move[flat]
        invalid = self._mask[flat] == 0
        self.pos = new
        self.t += 1
        if reset_rows.size:
            self.episodes[reset_rows] += 1
            self.pos[reset_rows] = c.sample_starts(self.keys[reset_rows],
                                                   self.episodes[reset_rows])
            self.t[reset_rows] = 0
        obs = np.zeros((N, c.obs_size), dtype=np.float32)
        obs[:, :c.pos_size] = c.xy[self.pos].reshape(N, 2 * A)
        np.minimum(self.t * (1.0 / c.max_steps), 1.0, out=obs[:, -1], casting="unsafe")
        mask = c.mask[self.pos].reshape(N, A * n)
        trunc = self.t >= c.max_steps
        return ({"observation": obs, "action_mask": mask}, np.zeros(N), np.zeros(N, bool), trunc,
                {"invalid_move": invalid, "blocked": np.zeros((N, A), bool), "step": self.t.copy()})


# -- timing ----------------------------------------------------------------------------------


def time_single(env, actions, parallel: bool, schedule=None):
    """Seconds for ``len(actions)`` steps; returns (seconds, episode-end schedule)."""
    env.reset(seed=0)
    ends = []
    agents = list(env.core.agent_ids)
    if parallel:
        actions = [dict(zip(agents, a.tolist(), strict=True)) for a in actions]
    t0 = time.perf_counter()
    for k, a in enumerate(actions):
        out = env.step(a)
        if schedule is None:
            term, trunc = out[2], out[3]
            done = (term[agents[0]] or trunc[agents[0]]) if parallel else (term or trunc)
            ends.append(done)
        else:
            done = schedule[k]
        if done:
            env.reset()
    return time.perf_counter() - t0, ends


def time_vector(env, actions, schedule=None):
    if schedule is None:
        env.reset(seed=0)
        ends = []
        t0 = time.perf_counter()
        for a in actions:
            out = env.step(a)
            ends.append(np.flatnonzero(out[2] | out[3]))
        return time.perf_counter() - t0, ends
    env.reset(seed=0)
    none = np.zeros(0, dtype=np.int64)
    t0 = time.perf_counter()
    for k, a in enumerate(actions):
        env.step(a, schedule[k - 1] if k else none)  # NextStep: reset one step after the end
    return time.perf_counter() - t0, None


def best_of(rounds: int, run_env, run_base):
    te = tb = float("inf")
    schedule = None
    for _ in range(rounds):
        t, s = run_env()
        schedule = s if schedule is None else schedule
        te = min(te, t)
        tb = min(tb, run_base(schedule)[0])
    return te, tb, schedule


def mean_episode(steps: int, ended: float) -> str:
    """Steps per finished episode, or "> steps" when none finished in the timed run."""
    return f"{steps / ended:.0f}" if ended else f"> {steps}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default="opp_task1")
    ap.add_argument("--map", default="supermarket")
    ap.add_argument("--steps", type=int, default=20000, help="steps of the single envs")
    ap.add_argument("--vec-env-steps", type=int, default=1_000_000,
                    help="env-steps per vector-env measurement (N copies x at most 2000 steps)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 256, 4096])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--semantics", nargs="+", default=["activation"],
                    choices=["activation", "event"], help="one table per semantics")
    ap.add_argument("--mode-sizes", type=int, nargs="+", default=[256, 4096],
                    help="sub-envs of the action-mode table")
    ap.add_argument("--no-recording", action="store_true",
                    help="skip the recording-overhead table (scripts/bench_recording.py)")
    args = ap.parse_args(argv)

    console = Console()
    ok = True
    for semantics in args.semantics:
        ok &= bench(args, console, semantics)
    bench_capacity(args, console)
    bench_modes(args, console)
    if not args.no_recording:  # steps/s with and without the Rerun recorder and rgb frames
        import bench_recording

        bench_recording.main(["--spec", args.spec, "--map", args.map])
    return 0 if ok else 1


def bench(args: argparse.Namespace, console: Console, semantics: str) -> bool:
    """One table: the envs under ``semantics`` beside their bare baselines; True if it passes."""
    core = MarketCore(args.spec, map=unlimited(args.map), semantics=semantics)
    rng = np.random.default_rng(0)
    A, n = core.num_agents, core.num_actions
    rows = []

    actions = list(rng.integers(0, n, (args.steps, A)))
    for name, make_env, make_base, parallel in [
        ("parallel env", lambda: MarketParallelEnv(core=core), lambda: BareParallel(core), True),
        ("joint env (HLTLMarket-v0)", lambda: HLTLMarketEnv(core=core), lambda: BareJoint(core),
         False),
    ]:
        env, base = make_env(), make_base()
        te, tb, ends = best_of(args.rounds,
                               lambda e=env, p=parallel: time_single(e, actions, p),
                               lambda s, b=base, p=parallel: time_single(b, actions, p, s))
        rows.append((name, args.steps / te, args.steps / tb, mean_episode(args.steps, sum(ends)),
                     "ratio"))

    for N in args.sizes:
        steps = max(20, min(2000, args.vec_env_steps // N))
        acts = list(rng.integers(0, n, (steps, N, A)))
        env, base = HLTLMarketVectorEnv(num_envs=N, core=core), BareVector(core, N)
        te, tb, ends = best_of(args.rounds, lambda e=env, a=acts: time_vector(e, a),
                               lambda s, b=base, a=acts: time_vector(b, a, s))
        rows.append((f"vector env N={N}", N * steps / te, N * steps / tb,
                     mean_episode(steps, sum(len(e) for e in ends) / N),
                     "absolute" if N == 4096 else None))

    table = Table(title=f"env steps/s on {args.spec} / {core.world.name} without capacities, "
                        f"semantics={semantics} (uniform random actions, best of {args.rounds} "
                        f"rounds)")
    for col in ("env", "steps/s", "bare baseline", "ratio", "mean episode", "target", "result"):
        table.add_column(col, justify="left" if col == "env" else "right")
    ok = True
    for name, se, sb, ep_len, kind in rows:
        if kind == "ratio":
            target, passed = f">= {RATIO_TARGET:.0%} of baseline", se / sb >= RATIO_TARGET
        elif kind == "absolute":
            target, passed = f">= {VECTOR_TARGET / 1e6:g}M/s", se >= VECTOR_TARGET
        else:
            target, passed = "-", None
        ok &= passed is not False
        result = "-" if passed is None else ("[green]PASS" if passed else "[red]FAIL")
        table.add_row(name, f"{se:,.0f}", f"{sb:,.0f}", f"{se / sb:.0%}", ep_len,
                      target, result)
    console.print(table)
    return ok


def bench_capacity(args: argparse.Namespace, console: Console) -> None:
    """Each env on the map with its node capacities beside the same env without them, on the
    same actions, rounds alternating; the ratio is the price of resolving moves."""
    world = load_map(args.map)
    if not world.capacity.any():
        console.print(f"(map {args.map} has no node capacities: no capacity table)")
        return
    cores = {"capacity": MarketCore(args.spec, map=world),
             "none": MarketCore(args.spec, map=unlimited(args.map))}
    A, n = cores["none"].num_agents, cores["none"].num_actions
    rng = np.random.default_rng(0)
    actions = list(rng.integers(0, n, (args.steps, A)))
    N = max(args.sizes)
    steps = max(20, min(500, args.vec_env_steps // N))
    vec_actions = list(rng.integers(0, n, (steps, N, A)))
    kinds = [("parallel env", lambda c: MarketParallelEnv(core=c),
              lambda e: time_single(e, actions, True)[0], args.steps),
             ("joint env (HLTLMarket-v0)", lambda c: HLTLMarketEnv(core=c),
              lambda e: time_single(e, actions, False)[0], args.steps),
             (f"vector env N={N}", lambda c: HLTLMarketVectorEnv(num_envs=N, core=c),
              lambda e: time_vector(e, vec_actions)[0], N * steps)]
    table = Table(title=f"node capacity on {args.spec} / {args.map}: steps/s with the map's "
                        f"capacities and without (same actions, best of {args.rounds} rounds)")
    for col in ("env", "no capacity", "capacity", "ratio", "blocked moves"):
        table.add_column(col, justify="left" if col == "env" else "right")
    for name, make, run, total in kinds:
        envs = {k: make(c) for k, c in cores.items()}
        best = dict.fromkeys(envs, float("inf"))
        for _ in range(args.rounds):
            for k, e in envs.items():
                best[k] = min(best[k], run(e))
        blocked = blocked_share(envs["capacity"], name.startswith("vector"), actions, vec_actions)
        table.add_row(name, f"{total / best['none']:,.0f}", f"{total / best['capacity']:,.0f}",
                      f"{best['none'] / best['capacity']:.0%}", f"{blocked:.1%}")
    console.print(table)


def blocked_share(env, vector: bool, actions, vec_actions) -> float:
    """The share of robot moves that capacity blocked, on a short replay of the actions."""
    if vector:
        env.reset(seed=0)
        return float(np.mean([env.step(a)[4]["blocked"].mean() for a in vec_actions[:50]]))
    env.reset(seed=0)
    out = []
    agents = list(env.core.agent_ids)
    for a in actions[:2000]:
        if hasattr(env, "possible_agents"):
            if not env.agents:
                env.reset()
            info = env.step(dict(zip(agents, a.tolist(), strict=True)))[4]
            out.append(np.mean([info[x]["blocked"] for x in agents]))
        else:
            o, r, term, trunc, info = env.step(a)
            out.append(info["blocked"].mean())
            if term or trunc:
                env.reset()
    return float(np.mean(out))


def run_mode(env, actions) -> tuple[float, int, int]:
    """Best-of-one timing of ``env`` on ``actions``: (seconds, env-steps, primitive steps)."""
    env.reset(seed=0)
    env.step(actions[0])  # (compiled kernels warmed up)
    primitive = 0
    t0 = time.perf_counter()
    for a in actions:
        info = env.step(a)[4]
        primitive += int(info["duration"].sum()) if "duration" in info else a.shape[0]
    return time.perf_counter() - t0, len(actions) * actions[0].shape[0], primitive


def bench_modes(args: argparse.Namespace, console: Console) -> None:
    """The vector env under each action mode, in the same run: option steps and the primitive
    steps inside them, beside neighbour mode's steps (uniform random actions; a busy robot's
    action is ignored)."""
    rows = []
    for N in args.mode_sizes:
        steps = max(20, min(500, args.vec_env_steps // N))
        for mode in ("neighbor", "region", "option"):
            c = MarketCore(args.spec, map=args.map, action_mode=mode)
            acts = list(np.random.default_rng(0).integers(0, c.num_actions,
                                                          (steps, N, c.num_agents)))
            env = HLTLMarketVectorEnv(num_envs=N, core=c)
            best = min((run_mode(env, acts) for _ in range(args.rounds)), key=lambda r: r[0])
            rows.append((N, mode, *best))
    table = Table(title=f"vector env by action mode on {args.spec} / {args.map} (its node "
                        f"capacities included; best of {args.rounds} rounds)")
    for col in ("N", "action_mode", "env-steps/s", "primitive steps/s", "mean duration",
                "primitive vs neighbor"):
        table.add_column(col, justify="right")
    base = {N: prim / sec for N, mode, sec, _, prim in rows if mode == "neighbor"}
    for N, mode, sec, n_steps, prim in rows:
        table.add_row(str(N), mode, f"{n_steps / sec:,.0f}", f"{prim / sec:,.0f}",
                      f"{prim / n_steps:.2f}", f"{prim / sec / base[N]:.0%}")
    console.print(table)


if __name__ == "__main__":
    raise SystemExit(main())
