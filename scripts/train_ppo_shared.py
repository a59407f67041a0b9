"""Parameter-sharing PPO (SB3) on the PettingZoo env through SuperSuit: one set of weights, one
decision per robot from that robot's own view (own position first).

    python scripts/train_ppo_shared.py --spec opp_task1 --map supermarket_regions --steps 200000
    python scripts/train_ppo_shared.py --spec opp_task1 --map supermarket_regions --eval CKPT.zip

Adaptations (``hltl_env.rl.adapters`` / ``hltl_env.rl.sb3``): observations become one Box
``[observation, action_mask]`` (SuperSuit needs Box); the mask is an input, not enforced (a
masked-out move is a "stay"); all robots terminate together, so no ``black_death``; SuperSuit's
SB3 wrapper is replaced by one that seeds and marks truncation (``TimeLimit.truncated``).
``--steps`` counts env steps (SB3 counts one per robot). Evaluated in the joint env like
``train_ppo.py``.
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
        out = args.out or default_out("shared_ppo", args)
        r = sb3.train_shared_ppo(kw, args.steps, out, seed=args.seed, n_envs=args.n_envs,
                                 threads=args.threads, verbose=args.verbose)
        path = r.path
        train = {"steps": r.steps, "seconds": r.seconds, "steps_per_second": r.steps_per_second,
                 "checkpoint": str(r.path)}
    model = sb3.load_shared_ppo(path)
    result = sb3.evaluate_model(sb3.shared_policy(model), kw, args.eval_episodes, args.eval_seed)
    return finish(args, "shared_ppo", result, train)


if __name__ == "__main__":
    main()
