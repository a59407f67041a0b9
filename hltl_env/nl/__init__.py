"""The LLM pipeline: multi-sentence instructions -> hierarchical LTL spec, verified in a loop.

>>> from hltl_env.nl import Cassette, CassetteLLM, translate
>>> from hltl_env.nl.cassettes import resolve_cassette
>>> from hltl_env.spec import load_spec
>>> from hltl_env.world import load_map
>>> text = load_spec("opp_task2").instruction                 # the paper's order-picking task 2
>>> llm = CassetteLLM(Cassette.load(resolve_cassette("opp_task2")), "replay")  # GPT-4, offline
>>> tr = translate(text, world=load_map("supermarket"), agents={"r1": "dock"}, llm=llm,
...                name="opp_task2")
>>> tr.formulas["t1"]
'F(t1_1 & F(t1_2 & F t1_3))'

A live endpoint instead: ``llm=OpenAIChat("gpt-4o", base_url=...)``; ``write_spec(tr,
"task.yaml")`` then writes the spec (atomically).

Stages (``pipeline``): decompose (LLM, or offline the rule-based ``splitter``) -> structure
(``tree.parse_outline``) -> relations (``relations``: LLM or rule-based reader, compiled to LTLf;
the reader's families: ``negation``, ``ordering``, ``references``) -> grounding (``grounding``:
LLM or lexical matcher) -> assemble -> syntax and semantic verification, errors fed back to the
stage that caused them. Offline, ``consume`` checks that every meaningful word was read. ``client``: OpenAI-compatible endpoints and cassettes. ``prompts``: the prompt
texts. ``evaluation``: accuracy against ``specs/eval``. ``command``: ``hltl translate``.
Layer rule: nothing here imports ``planning``; the planner comes in as ``verify_plan``.
"""

from hltl_env.nl.client import (
    Cassette,
    CassetteLLM,
    CassetteMiss,
    ChatRequest,
    LLMError,
    OpenAIChat,
    ScriptedLLM,
)
from hltl_env.nl.grounding import GroundingError, LeafGrounding, Lexicon, ground_leaf
from hltl_env.nl.pipeline import StageEvent, Translation, translate, write_spec
from hltl_env.nl.relation_model import KINDS, ParentRelations, Relation, RelationError
from hltl_env.nl.relations import compile_relations, outline_relations, read_relations
from hltl_env.nl.splitter import split_text
from hltl_env.nl.tree import (
    OutlineError,
    Task,
    TaskTree,
    parse_outline,
    tree_from_json,
    tree_to_json,
)

__all__ = [
    "KINDS", "Cassette", "CassetteLLM", "CassetteMiss", "ChatRequest", "GroundingError", "LLMError",
    "LeafGrounding", "Lexicon", "OpenAIChat", "OutlineError", "ParentRelations", "Relation",
    "RelationError", "ScriptedLLM", "StageEvent", "Task", "TaskTree", "Translation",
    "compile_relations", "ground_leaf", "outline_relations", "parse_outline", "read_relations",
    "split_text", "translate", "tree_from_json", "tree_to_json", "write_spec",
]
