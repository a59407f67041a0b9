"""RL baselines on the market envs: a tabular learner that uses the hierarchy (``CRMAgent``),
evaluation shared by all learners, and the adapters the PPO / RLlib scripts need.

The deep-RL learners live in ``scripts/`` (``train_ppo.py``, ``train_ppo_shared.py``,
``train_rllib.py``); they need the ``rl`` (or ``rllib``) extra. This package needs only numpy.
"""

from hltl_env.rl.automata import AutomataStepper
from hltl_env.rl.crm import CRMAgent, TrainStats
from hltl_env.rl.evaluate import EvalResult, agent_views, attach_makespans, evaluate

__all__ = ["AutomataStepper", "CRMAgent", "EvalResult", "TrainStats", "agent_views",
           "attach_makespans", "evaluate"]
