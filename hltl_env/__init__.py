"""hltl_env: hierarchical LTL from human instructions, and a multi-robot supermarket to act in.

Importing the package registers ``HLTLMarket-v0`` with Gymnasium.
"""

from hltl_env.errors import HLTLError, MapError, ParseError, PlanError, SpecError, TranslationError

__version__ = "0.1.0"
__all__ = ["HLTLError", "MapError", "ParseError", "PlanError", "SpecError", "TranslationError"]
