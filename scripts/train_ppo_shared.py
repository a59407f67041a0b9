"""Parameter-sharing PPO: one set of weights, one decision per robot from that robot's own view
(own position first) and its own action mask.

    python scripts/train_ppo_shared.py --spec opp_task1 --map supermarket_regions \
        --action-mode option --steps 1000000
    python scripts/train_ppo_shared.py --spec opp_task1 --map supermarket_regions --eval CKPT.zip

Default: ``MaskablePPO`` on ``MarketVecEnv(per_agent=True)``, every (sub-env, robot) a row,
masks enforced, SMDP discounting with options; ``--steps`` in primitive env steps.

``--supersuit`` is the previous path (SB3 ``PPO`` on the PettingZoo env through SuperSuit);
its adaptations (``hltl_env.rl.adapters`` / ``hltl_env.rl.sb3``): observations become one Box
``[observation, action_mask]`` (SuperSuit needs Box); the mask is an input, not enforced (a
masked-out move is a "stay"); all robots terminate together, so no ``black_death``; SuperSuit's
SB3 wrapper is replaced by one that seeds and marks truncation (``TimeLimit.truncated``).
``--steps`` counts env steps (SB3 counts one per robot). Both are evaluated in the joint env
like ``train_ppo.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import sb3_main  # noqa: E402

from hltl_env.rl import sb3  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    return sb3_main(argv, __doc__.splitlines()[0], "shared_ppo", sb3.train_vec_shared_ppo,
                    sb3.load_maskable_ppo, sb3.shared_masked_policy,
                    legacy=("supersuit", sb3.train_shared_ppo, sb3.shared_policy))


if __name__ == "__main__":
    main()
