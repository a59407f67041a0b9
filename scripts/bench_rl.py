"""End-to-end MaskablePPO training throughput: today's 8 Python envs vs ``MarketVecEnv``.

    python scripts/bench_rl.py                       # opp_task1 on the grid, neighbour actions
    python scripts/bench_rl.py --spec opp_task2 --map supermarket_regions --scale 4

Every row trains ``MaskablePPO`` from scratch in this process (one torch thread) and counts env
steps per second *including* the PPO updates. Rows: the scripts' previous setup
(``DummyVecEnv`` / ``SubprocVecEnv`` of 8 ``HLTLMarket-v0``, n_steps 256, batch 256), then
``hltl_env.rl.vec.MarketVecEnv`` over the compiled vector env with the same PPO settings
(what the adapter alone gives) and with the fast path's settings (n_steps 32, batch 2048: fewer,
larger gradient steps). Then option actions (``--options``), the setting the results use, both
ways with the results' PPO settings (``sb3.VEC_PPO_DEFAULTS``: n_steps 64, batch 256, 10
epochs): env steps are counted as *primitive* steps there (the sum of ``info["duration"]``), so
the rows compare with the neighbour rows and with each other.
"""

from __future__ import annotations

import argparse
import time

from hltl_env.rl import sb3


def _run(name: str, venv, steps: int, ppo: dict, n_envs: int) -> dict:
    """Train until ``steps`` primitive steps (``info["duration"]`` summed; 1 per env step
    without options), the PPO updates included in the time."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.callbacks import BaseCallback

    class Count(BaseCallback):
        primitive = 0

        def _on_step(self) -> bool:
            Count.primitive += sum(i.get("duration", 1) for i in self.locals["infos"])
            return Count.primitive < steps

    model = MaskablePPO("MultiInputPolicy", venv, seed=0, device="cpu", **ppo)
    t0 = time.perf_counter()
    model.learn(total_timesteps=10**12, callback=Count())
    seconds = time.perf_counter() - t0
    venv.close()
    return {"setup": name, "envs": n_envs, "n_steps": ppo["n_steps"],
            "batch": ppo["batch_size"], "epochs": ppo["n_epochs"], "steps": Count.primitive,
            "seconds": seconds, "rate": Count.primitive / seconds}


def main(argv: list[str] | None = None) -> list[dict]:
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from hltl_env.rl.vec import MarketVecEnv

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spec", default="opp_task1")
    p.add_argument("--map", default="supermarket")
    p.add_argument("--scale", type=float, default=1.0, help="multiply every row's steps")
    p.add_argument("--no-subproc", action="store_true", help="skip the SubprocVecEnv row")
    p.add_argument("--options", action="store_true", help="add the option-action rows")
    args = p.parse_args(argv)
    sb3.torch_threads(1)
    kw = sb3.env_kwargs(args.spec, args.map)
    old = dict(sb3.PPO_DEFAULTS)
    fast = {**sb3.VEC_PPO_DEFAULTS, "batch_size": 2048, "n_epochs": 4}
    s = args.scale
    rows = [_run("DummyVecEnv(8 x HLTLMarket-v0)",
                 DummyVecEnv([lambda: sb3.make_env(**kw)] * 8), int(16_384 * s), old, 8)]
    if not args.no_subproc:
        rows.append(_run("SubprocVecEnv(8 x HLTLMarket-v0)",
                         SubprocVecEnv([lambda: sb3.make_env(**kw)] * 8), int(16_384 * s),
                         old, 8))
    rows.append(_run("MarketVecEnv(256), same PPO settings", MarketVecEnv(256, **kw),
                     int(131_072 * s), {**old, "n_steps": 8}, 256))
    for n in (256, 1024):
        rows.append(_run(f"MarketVecEnv({n}), fast-path settings", MarketVecEnv(n, **kw),
                         int(1_048_576 * s), {**fast, "n_steps": max(8, 8192 // n)}, n))
    if args.options:
        okw, res = {**kw, "action_mode": "option"}, dict(sb3.VEC_PPO_DEFAULTS)
        rows.append(_run("options: DummyVecEnv(8 x HLTLMarket-v0)",
                         DummyVecEnv([lambda: sb3.make_env(**okw)] * 8), int(65_536 * s),
                         {**res, "n_steps": 256}, 8))
        rows.append(_run("options: MarketVecEnv(32), the results' settings",
                         MarketVecEnv(32, **okw), int(1_048_576 * s), res, 32))
        rows.append(_run("options: MarketVecEnv(256), fast-path settings",
                         MarketVecEnv(256, **okw), int(4_194_304 * s),
                         {**fast, "n_steps": 32}, 256))
    base = rows[0]["rate"]
    same = {r["setup"].startswith("options"): r["rate"] for r in rows[::-1]
            if "DummyVecEnv" in r["setup"]}
    print(f"\nMaskablePPO end-to-end training throughput, {args.spec} on {args.map}, "
          "neighbour actions, one torch thread (env steps/s including updates)\n")
    print("| setup | envs | n_steps | batch | epochs | primitive env steps | seconds | "
          "env steps/s | x today's (DummyVecEnv, neighbour) | x DummyVecEnv, same actions |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['setup']} | {r['envs']} | {r['n_steps']} | {r['batch']} | {r['epochs']} "
              f"| {r['steps']:,} "
              f"| {r['seconds']:.1f} | {r['rate']:,.0f} | {r['rate'] / base:.1f} | "
              f"{r['rate'] / same[r['setup'].startswith('options')]:.1f} |")
    return rows


if __name__ == "__main__":
    main()
