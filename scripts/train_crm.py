"""Tabular Q-learning with counterfactual automaton updates (``hltl_env.rl.CRMAgent``).

    python scripts/train_crm.py --spec opp_task2 --map supermarket_regions --reward sparse \
        --steps 300000                    # trains, saves runs/crm/....pkl, evaluates
    python scripts/train_crm.py --spec opp_task2 --map supermarket_regions --eval CKPT.pkl

``--no-counterfactual`` gives plain Q-learning on (positions, automaton configuration).
The agent learns from the automaton's reward (``AutomataStepper``), not from the env's: with a
reward that also depends on map distances (the current ``progress``, ``potential``) it learns
the automaton-only version of that mode. "Sampled" evaluation = epsilon-greedy, epsilon 0.05;
``--eval-every N`` adds a greedy learning-curve point every N env steps.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from rl_common import default_out, env_parser, finish  # noqa: E402

from hltl_env.rl import CRMAgent  # noqa: E402
from hltl_env.rl.evaluate import evaluate  # noqa: E402
from hltl_env.rl.sb3 import env_kwargs, make_env  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    p = env_parser(__doc__.splitlines()[0], default_steps=300_000)
    p.add_argument("--no-counterfactual", action="store_true")
    p.add_argument("--alpha", type=float, default=0.5)
    p.add_argument("--epsilon", type=float, default=0.1)
    p.add_argument("--q-init", type=float, default=5.0, help="optimistic initial Q-value")
    p.add_argument("--replays", type=int, default=64, help="counterfactual replays per step")
    p.add_argument("--log-every", type=int, default=0, help="print every N episodes")
    p.add_argument("--eval-every", type=int, default=0, help="learning-curve point every N steps")
    args = p.parse_args(argv)
    train = None
    if args.eval:
        agent = CRMAgent.load(args.eval)
    else:
        agent = CRMAgent(args.spec, map=args.map, reward=args.reward,
                         action_mode=args.action_mode, max_steps=args.max_steps,
                         alpha=args.alpha, epsilon=args.epsilon, q_init=args.q_init,
                         counterfactual=not args.no_counterfactual, replays=args.replays,
                         seed=args.seed)
        kw = env_kwargs(args.spec, args.map, args.reward, args.action_mode, args.max_steps)
        curve = []
        chunk = args.eval_every or args.steps
        while agent.stats.steps < args.steps:
            st = agent.train(min(chunk, args.steps - agent.stats.steps),
                             log_every=args.log_every)
            if args.eval_every:
                env = make_env(**kw)
                r = evaluate(env, lambda obs, e: agent.act_env(e), args.eval_episodes,
                             args.eval_seed)
                curve.append((st.steps, r.success_rate, float("nan")))
        learner = "crm" if agent.counterfactual else "qlearning"
        path = agent.save(Path(args.out or default_out(learner, args)).with_suffix(".pkl"))
        train = {"steps": st.steps, "seconds": st.seconds, "steps_per_second": st.steps_per_second,
                 "episodes": st.episodes, "train_successes": st.successes,
                 "updates": st.updates, "configs": st.configs, "checkpoint": str(path),
                 "curve": curve}
    env = make_env(**env_kwargs(args.spec, args.map, args.reward, args.action_mode,
                                args.max_steps))
    result = evaluate(env, lambda obs, e: agent.act_env(e), args.eval_episodes, args.eval_seed)
    rng = np.random.default_rng(args.seed)

    def sampled_act(obs, e):
        if rng.random() < 0.05:
            acts = agent.actions(tuple(e.unwrapped.positions))
            return np.array(acts[int(rng.integers(len(acts)))], dtype=np.int64)
        return agent.act_env(e)

    sampled = evaluate(env, sampled_act, args.eval_episodes, args.eval_seed)
    return finish(args, "crm" if agent.counterfactual else "qlearning", result, train, sampled)


if __name__ == "__main__":
    main()
