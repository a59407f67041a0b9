"""PPO with Ray RLlib on the PettingZoo env: one shared, action-masked policy for all robots.

    .venv-rllib/bin/python scripts/train_rllib.py --spec opp_task1 --map supermarket_regions \
        --iters 20                                   # local Ray: ray.init()
    .venv-rllib/bin/python scripts/train_rllib.py --address auto --num-env-runners 32 ...
                                                     # an existing cluster: ray.init(address=...)

``--steps`` is a budget of primitive env steps (options count their duration; counted in the
driver, so with ``--num-env-runners 0``), ``--iters`` a cap on iterations. RLlib's PPO has no
SMDP discount: with options it discounts per decision (``gamma``, not ``gamma ** duration``).
``--eval-every N`` adds a greedy / sampled success point every N iterations.

Needs the ``rllib`` extra in its own venv (it pins gymnasium 1.2.2): ``make test-rllib`` builds
``.venv-rllib``. Saves an RLlib checkpoint directory; ``--eval DIR`` restores and evaluates it in
the joint env (same starts, success, steps, planner makespan) like the other scripts.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import default_out, env_parser, finish  # noqa: E402

from hltl_env.rl import rllib  # noqa: E402
from hltl_env.rl.evaluate import evaluate  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    p = env_parser(__doc__.splitlines()[0])
    p.add_argument("--iters", type=int, default=10**6, help="cap on training iterations")
    p.add_argument("--eval-every", type=int, default=0, help="curve point every N iterations")
    p.add_argument("--train-batch", type=int, default=2000, help="env steps per iteration")
    p.add_argument("--num-env-runners", type=int, default=0,
                   help="rollout workers (0: sample in the driver)")
    p.add_argument("--address", default=None,
                   help="Ray cluster address for ray.init(address=...); default: a local Ray")
    args = p.parse_args(argv)
    import ray

    from hltl_env.rl.sb3 import env_kwargs, make_env

    ray.init(address=args.address, include_dashboard=False, ignore_reinit_error=True,
             log_to_driver=False)
    kw = env_kwargs(args.spec, args.map, args.reward, args.action_mode, args.max_steps)
    train = None
    try:
        if args.eval:
            from ray.rllib.algorithms.algorithm import Algorithm

            rllib.register()
            algo = Algorithm.from_checkpoint(str(Path(args.eval).resolve()))
        else:
            config = rllib.build_config(kw, num_env_runners=args.num_env_runners,
                                        seed=args.seed, train_batch_size=args.train_batch)
            algo = config.build_algo()
            from hltl_env.rl.adapters import RLlibObsParallelEnv as Counted

            t0 = time.perf_counter()
            result, curve, i = {}, [], 0
            while i < args.iters and Counted.primitive_steps < args.steps:
                result = algo.train()
                i += 1
                print(f"iter {i}: env steps {rllib.env_steps(result)}  primitive "
                      f"{Counted.primitive_steps}  return "
                      f"{result.get('env_runners', {}).get('episode_return_mean', float('nan'))}",
                      flush=True)
                if args.eval_every and i % args.eval_every == 0:
                    curve.append(_point(algo, kw, args, Counted.primitive_steps))
            seconds = time.perf_counter() - t0
            if args.eval_every and (not curve or curve[-1][0] != Counted.primitive_steps):
                curve.append(_point(algo, kw, args, Counted.primitive_steps))
            out = Path(args.out or default_out("rllib_ppo", args)).resolve()
            out.mkdir(parents=True, exist_ok=True)
            algo.save(str(out))
            steps = Counted.primitive_steps
            train = {"steps": steps, "decisions": rllib.env_steps(result), "seconds": seconds,
                     "steps_per_second": steps / seconds if seconds else float("nan"),
                     "iterations": i, "checkpoint": str(out), "curve": curve}
        env = make_env(**kw)
        res = evaluate(env, rllib.greedy_policy(algo), args.eval_episodes, args.eval_seed)
        sampled = evaluate(env, rllib.greedy_policy(algo, False, args.seed), args.eval_episodes,
                           args.eval_seed)
        algo.stop()
    finally:
        ray.shutdown()
    return finish(args, "rllib_ppo", res, train, sampled)


def _point(algo, kw: dict, args, steps: int) -> tuple[int, float, float]:
    """Greedy and sampled success on the evaluation starts (a learning-curve point)."""
    from hltl_env.rl.sb3 import make_env

    env = make_env(**kw)
    rates = [evaluate(env, rllib.greedy_policy(algo, det, args.seed), args.eval_episodes,
                      args.eval_seed).success_rate for det in (True, False)]
    env.close()
    print(f"  primitive steps {steps}: greedy {rates[0]:.2f}  sampled {rates[1]:.2f}", flush=True)
    return (steps, *rates)


if __name__ == "__main__":
    main()
