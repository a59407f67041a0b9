"""RL baselines on the market envs: a tabular learner that uses the hierarchy (``CRMAgent``),
evaluation shared by all learners, and the adapters the deep learners need.

One concept per module: ``vec`` (an SB3 ``VecEnv`` over the compiled vector env), ``smdp``
(``gamma ** duration`` in PPO's GAE for option actions), ``sb3`` (the PPO learners), ``dqn``
(DQN with counterfactual experience), ``crm`` / ``automata`` (tabular CRM), ``rllib``,
``adapters`` (PettingZoo observation adapters), ``evaluate`` (greedy / sampled evaluation on
seeded starts), ``policies`` (a saved model for ``hltl run --policy``). The scripts in
``scripts/`` drive them; the deep learners need the ``rl`` (or ``rllib``) extra, imported only
by those modules. This package's ``__init__`` needs only numpy.
"""

from hltl_env.rl.automata import AutomataStepper
from hltl_env.rl.crm import CRMAgent, TrainStats
from hltl_env.rl.evaluate import EvalResult, agent_views, attach_makespans, evaluate

__all__ = ["AutomataStepper", "CRMAgent", "EvalResult", "TrainStats", "agent_views",
           "attach_makespans", "evaluate"]
