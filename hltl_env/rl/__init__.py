"""RL baselines on the market envs: a tabular learner that uses the hierarchy (``CRMAgent``),
evaluation shared by all learners, and the adapters the deep learners need.

One concept per module: ``vec`` (an SB3 ``VecEnv`` over the compiled vector env), ``smdp``
(``gamma ** duration`` in PPO's GAE for option actions), ``sb3`` (the PPO learners), ``dqn``
(DQN with counterfactual experience), ``crm`` / ``automata`` (tabular CRM), ``rllib``,
``adapters`` (PettingZoo observation adapters), ``evaluate`` (greedy / sampled evaluation on
seeded starts), ``policies`` (a saved model for ``hltl run --policy``), ``checkpoint``
(reading SB3 checkpoints without running code from them), ``pretrained`` (weights-only graph
policies, the shipped ones: ``load_pretrained("multitask", map=...)``, loaded on first use). The scripts in
``scripts/`` drive them; the deep learners need the ``rl`` (or ``rllib``) extra, imported only
by those modules. This package's ``__init__`` needs only numpy.
"""

from hltl_env.rl.automata import AutomataStepper
from hltl_env.rl.crm import CRMAgent, TrainStats
from hltl_env.rl.evaluate import EvalResult, agent_views, attach_makespans, evaluate

__all__ = ["AutomataStepper", "CRMAgent", "EvalResult", "TrainStats", "agent_views",
           "attach_makespans", "evaluate", "load_pretrained"]


def __getattr__(name: str):
    if name == "load_pretrained":  # needs torch: imported on first use, not with the package
        from hltl_env.rl.pretrained import load_pretrained

        return load_pretrained
    raise AttributeError(f"module 'hltl_env.rl' has no attribute {name!r}")
