"""MaskablePPO (sb3-contrib) on ``HLTLMarket-v0``: one policy moves every robot (joint control).

    python scripts/train_ppo.py --spec opp_task2 --map supermarket_regions --reward progress \
        --steps 200000 --seed 0                      # trains, saves runs/maskable_ppo/..., evaluates
    python scripts/train_ppo.py --spec opp_task2 --map supermarket_regions \
        --eval runs/maskable_ppo/opp_task2-supermarket_regions-progress-neighbor-s0.zip

Evaluation: greedy episodes on seeded starts; success rate, mean steps to success, violations,
and the fast planner's makespan on the same starts. Needs the ``rl`` extra (``make`` installs it).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import default_out, env_parser, finish  # noqa: E402

from hltl_env.rl import sb3  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    p = env_parser(__doc__.splitlines()[0])
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--verbose", type=int, default=0)
    args = p.parse_args(argv)
    kw = sb3.env_kwargs(args.spec, args.map, args.reward, args.action_mode, args.max_steps)
    train = None
    path = args.eval
    if path is None:
        out = args.out or default_out("maskable_ppo", args)
        r = sb3.train_maskable_ppo(kw, args.steps, out, seed=args.seed, n_envs=args.n_envs,
                                   threads=args.threads, verbose=args.verbose)
        path = r.path
        train = {"steps": r.steps, "seconds": r.seconds, "steps_per_second": r.steps_per_second,
                 "checkpoint": str(r.path)}
    model = sb3.load_maskable_ppo(path)
    result = sb3.evaluate_model(sb3.maskable_policy(model), kw, args.eval_episodes,
                                args.eval_seed)
    return finish(args, "maskable_ppo", result, train)


if __name__ == "__main__":
    main()
