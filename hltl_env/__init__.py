"""hltl_env: hierarchical LTL from human instructions, and a multi-robot supermarket to act in.

Importing the package registers ``HLTLMarket-v0`` with Gymnasium and the ``rgb_array`` and
``rerun`` render modes (drawn by ``hltl_env.viz``; Rerun and matplotlib load on first use).
"""

from hltl_env.envs import register_envs
from hltl_env.errors import HLTLError, MapError, ParseError, PlanError, SpecError, TranslationError
from hltl_env.viz import register_render_modes

__version__ = "0.1.0"
__all__ = ["HLTLError", "MapError", "ParseError", "PlanError", "SpecError", "TranslationError"]


def _register() -> None:
    register_envs()
    register_render_modes()


_register()
