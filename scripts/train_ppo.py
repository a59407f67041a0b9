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

from rl_common import sb3_main  # noqa: E402

from hltl_env.rl import sb3  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    return sb3_main(argv, __doc__.splitlines()[0], "maskable_ppo", sb3.train_maskable_ppo,
                    sb3.load_maskable_ppo, sb3.maskable_policy)


if __name__ == "__main__":
    main()
