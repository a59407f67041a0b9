"""SB3 DQN with counterfactual (CRM) experience in its replay buffer (``hltl_env.rl.dqn``).

    python scripts/train_dqn.py --spec opp_task2 --map supermarket_regions --reward sparse \
        --action-mode region --steps 300000      # trains, saves runs/dqn_crm/..., evaluates
    python scripts/train_dqn.py --spec opp_task2 --map supermarket_regions --eval CKPT.zip

``--replays 0`` is plain DQN. Single-step actions only (``region`` or ``neighbor``), and only
rewards the automata alone determine (``sparse``): the env checks the replay against every
real step and refuses otherwise. Evaluated like the other scripts: greedy, and "sampled" =
epsilon-greedy with epsilon 0.05 (DQN has no policy distribution), on the same seeded starts.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import default_out, env_parser, finish  # noqa: E402

from hltl_env.rl import dqn  # noqa: E402
from hltl_env.rl.sb3 import env_kwargs, evaluate_model  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    p = env_parser(__doc__.splitlines()[0], default_steps=300_000)
    p.add_argument("--replays", type=int, default=16, help="counterfactual transitions per step")
    p.add_argument("--eval-every", type=int, default=0, help="learning-curve point every N steps")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--verbose", type=int, default=0)
    args = p.parse_args(argv)
    from stable_baselines3 import DQN

    kw = env_kwargs(args.spec, args.map, args.reward, args.action_mode, args.max_steps)
    learner = "dqn_crm" if args.replays else "dqn"
    train, path = None, args.eval
    if path is None:
        r = dqn.train_dqn_crm(kw, args.steps, args.out or default_out(learner, args),
                              seed=args.seed, replays=args.replays, threads=args.threads,
                              verbose=args.verbose, eval_every=args.eval_every,
                              eval_episodes=args.eval_episodes, eval_seed=args.eval_seed)
        path = r.path
        meta = json.loads(r.path.with_suffix(".json").read_text())
        train = {"steps": r.steps, "seconds": r.seconds, "steps_per_second": r.steps_per_second,
                 "checkpoint": str(r.path), "curve": meta["curve"]}
    meta = Path(path).with_suffix(".json")
    if meta.exists():
        kw = {**kw, **json.loads(meta.read_text())["env"]}
        learner = json.loads(meta.read_text())["learner"]
    from hltl_env.rl.checkpoint import load_sb3, read_checkpoint

    model = load_sb3(DQN, read_checkpoint(Path(path).with_suffix(".zip")))  # no unpickling
    from hltl_env.envs.core import MarketCore

    core = MarketCore(**kw)
    greedy = evaluate_model(dqn.dqn_policy(model, core), kw, args.eval_episodes, args.eval_seed)
    sampled = evaluate_model(dqn.dqn_policy(model, core, 0.05, args.seed), kw,
                             args.eval_episodes, args.eval_seed)
    return finish(args, learner, greedy, train, sampled)


if __name__ == "__main__":
    main()
