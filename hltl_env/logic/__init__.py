"""LTLf core: Spot-syntax parser, formula AST, LTLf semantics, LTLf -> minimal DFA, HOA/DOT.

>>> from hltl_env.logic import parse, translate
>>> dfa = translate(parse("F(a & F b)"))
>>> dfa.num_states, dfa.accepts([{"a"}, {"b"}]), dfa.accepts([{"b"}, {"a"}])
(3, True, False)
"""

from hltl_env.logic.dfa import DFA
from hltl_env.logic.formula import (
    FALSE,
    TRUE,
    WX,
    And,
    Equiv,
    F,
    Formula,
    G,
    Implies,
    M,
    Not,
    Or,
    R,
    U,
    W,
    X,
    Xor,
    atom,
)
from hltl_env.logic.parser import atom_positions, parse
from hltl_env.logic.semantics import evaluate
from hltl_env.logic.translate import equivalent, translate

__all__ = [
    "DFA", "FALSE", "TRUE", "WX", "And", "Equiv", "F", "Formula", "G", "Implies", "M", "Not", "Or",
    "R", "U", "W", "X", "Xor", "atom", "atom_positions", "equivalent", "evaluate", "parse",
    "translate",
]
