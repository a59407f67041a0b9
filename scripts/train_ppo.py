"""MaskablePPO (sb3-contrib) on ``HLTLMarket-v0``: one policy moves every robot (joint control).

    python scripts/train_ppo.py --spec opp_task2 --map supermarket_regions --action-mode option \
        --steps 1000000 --eval-every 50000     # trains, saves runs/maskable_ppo/..., evaluates
    python scripts/train_ppo.py --spec opp_task2 --map supermarket_regions \
        --eval runs/maskable_ppo/opp_task2-supermarket_regions-progress-option-s0.zip

Trains on ``hltl_env.rl.vec.MarketVecEnv`` (``--n-envs`` sub-envs of the compiled vector env in
one process), SMDP-correct for options (``hltl_env.rl.smdp``), ``--steps`` in primitive env
steps; ``--dummy-vec`` is the previous setup (8 ``HLTLMarket-v0`` in a ``DummyVecEnv``).
Evaluation: greedy and sampled episodes on seeded starts; success rate, mean steps to success,
violations, and the fast planner's makespan on the same starts. Needs the ``rl`` extra.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import sb3_main  # noqa: E402

from hltl_env.rl import sb3  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    return sb3_main(argv, __doc__.splitlines()[0], "maskable_ppo", sb3.train_vec_ppo,
                    sb3.load_maskable_ppo, sb3.maskable_policy,
                    legacy=("dummy-vec", sb3.train_maskable_ppo, sb3.maskable_policy))


if __name__ == "__main__":
    main()
