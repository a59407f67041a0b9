"""The offline reader: instruction sentences -> LTLf, by a grammar instead of a phrase list.

1. *normalise* (``words``): words -> word classes from a table, places from the map's lexicon,
   typos fixed by edit distance, fillers dropped; any other word is refused by name;
2. *parse* (``grammar.lark``, Earley, explicit ambiguity): one sentence at a time;
3. *compose* (``compose``): the parse tree -> steps, waypoints, places to avoid, robots;
   two parses of different meaning are refused showing both;
4. *formulas* (``formulas``): the reading -> an LTLf formula in the shipped specs' idioms.

>>> from hltl_env.nl.reader import read_command
>>> from hltl_env.nl.reader.words import Vocabulary
>>> v = Vocabulary({"red": ("red", "red room"), "green": ("green", "green room")}, ("r1",))
>>> str(read_command("go through the red room to the green room", v))
'F(red_r1 & F green_r1)'
"""

from hltl_env.nl.reader.compose import ReadError, Reading
from hltl_env.nl.reader.read import read_command, read_sentence, read_text

__all__ = ["ReadError", "Reading", "read_command", "read_sentence", "read_text"]
