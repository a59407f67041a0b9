"""Env-steps/s of the vector env with a pool of 64 specs vs one spec, in the same run.

A multi-task learner draws a new spec per episode; the vector env keeps a bounded pool
of compiled specs (``hltl_env.envs.pool``). This measures what the pool costs: N sub-envs
(1024 and 256), option and neighbour actions, flat and graph observations, random valid
actions, for

- ``fixed``: today's vector env on one spec (``spec=<that spec>``; flat only -- the graph
  observation always runs the pool's passes),
- ``pool 1``: a ``SpecList`` of that one spec (the pool's passes, one slot),
- ``64 copies``: 64 renamed copies of that spec (64 slots, same work per row as ``pool 1``:
  the pool's own overhead),
- ``pool 64``: a ``SpecList`` of 64 different specs.

The 64 specs come from ``hltl_env.planning.sample.SpecSampler`` (``--sampler``, default when it
is importable) or ``hltl_env.planning.generate.generate`` (``--generate``). Times are CPU time
(``time.process_time``) of ``step`` alone (the random actions are drawn outside), the best of
``--repeats`` interleaved rounds, as the machine is shared.

    .venv/bin/python scripts/bench_multitask.py [--steps 200] [--repeats 3] [--generate]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np
from rich.console import Console
from rich.table import Table

import hltl_env  # noqa: F401 -- registers HLTLMarket-v0
from hltl_env.envs.market import HLTLMarketVectorEnv
from hltl_env.spec import load_spec
from hltl_env.spec.source import SpecList

MAP = "supermarket_regions"


def pool_specs(n: int, use_sampler: bool) -> list:
    """``n`` specs on ``MAP`` for one team."""
    if use_sampler:
        from hltl_env.planning.sample import Knobs, SpecSampler

        sampler = SpecSampler(MAP, knobs=Knobs.level(3), split="train")
        rng = np.random.default_rng(0)
        return [sampler.sample(rng) for _ in range(n)]
    from hltl_env.planning.generate import generate

    specs = []
    for j in range(n):
        d = generate(3, 4 + 2 * (j % 4), seed=j, map=MAP)
        d["name"] = f"gen{j}"
        d["agents"] = {f"r{i}": {"start": "dock"} for i in (1, 2, 3)}
        specs.append(d)
    return specs


def make(kind: str, specs: list, N: int, action_mode: str, obs: str) -> HLTLMarketVectorEnv:
    one = load_spec(specs[0], MAP)
    listed = {"pool 1": [one], "copies": [dataclasses.replace(one, name=f"copy{j}")
                                          for j in range(len(specs))], "pool": specs}
    spec = one if kind == "fixed" else SpecList(listed[kind], map=MAP)
    return HLTLMarketVectorEnv(num_envs=N, spec=spec, map=MAP if kind == "fixed" else None,
                               action_mode=action_mode, observation_mode=obs)


def run(env: HLTLMarketVectorEnv, steps: int, seed: int = 0) -> float:
    """CPU seconds of ``steps`` steps with random valid actions (drawn outside the timing)."""
    N, A = env.num_envs, len(env.agent_ids)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    spent = 0.0
    for _ in range(steps):
        m = obs["action_mask"].reshape(N, A, -1)
        a = (rng.random(m.shape) * m).argmax(-1)
        t0 = time.process_time()
        obs, *_ = env.step(a)
        spent += time.process_time() - t0
    return spent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--pool", type=int, default=64)
    ap.add_argument("--generate", action="store_true", help="specs from planning.generate")
    args = ap.parse_args()
    console = Console(width=170)
    use_sampler = not args.generate
    if use_sampler:
        try:
            import hltl_env.planning.sample  # noqa: F401
        except ImportError:
            use_sampler = False
    t0 = time.perf_counter()
    specs = pool_specs(args.pool, use_sampler)
    # the one spec (first) uses the whole team, so the fixed env has the same robots
    full = [s for s in specs if len(SpecList([s], map=MAP).agents) == 3]
    specs.remove(full[0])
    specs.insert(0, full[0])
    console.print(f"{len(specs)} specs from {'SpecSampler' if use_sampler else 'generate'} "
                  f"in {time.perf_counter() - t0:.1f} s")
    table = Table(title=f"vector env steps/s (CPU time, best of {args.repeats}), {MAP}")
    P = len(specs)
    for col in ("N", "actions", "obs", "fixed", "pool 1", f"{P} copies", f"pool {P}",
                f"{P} copies / pool 1", f"pool {P} / pool 1", f"pool {P} / fixed"):
        table.add_column(col, justify="right")
    for N in (1024, 256):
        for action_mode in ("option", "neighbor"):
            for obs in ("flat", "graph"):
                kinds = (["fixed"] if obs == "flat" else []) + ["pool 1", "copies", "pool"]
                envs = {k: make(k, specs, N, action_mode, obs) for k in kinds}
                for env in envs.values():
                    run(env, 10)  # compile and warm up
                best = dict.fromkeys(kinds, float("inf"))
                for r in range(args.repeats):
                    for k, env in envs.items():  # interleaved rounds
                        best[k] = min(best[k], run(env, args.steps, seed=r))
                rate = {k: N * args.steps / v for k, v in best.items()}
                many, one = rate["pool"], rate["pool 1"]
                table.add_row(str(N), action_mode, obs,
                              f"{rate['fixed']:,.0f}" if "fixed" in rate else "-",
                              f"{one:,.0f}", f"{rate['copies']:,.0f}", f"{many:,.0f}",
                              f"{rate['copies'] / one:.2f}", f"{many / one:.2f}",
                              f"{many / rate['fixed']:.2f}" if "fixed" in rate else "-")
    console.print(table)


if __name__ == "__main__":
    main()
