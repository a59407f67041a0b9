"""Build the shipped cassettes ``specs/cassettes/*.json`` from the seed paper's GPT-4 answers.

    .venv/bin/python tests/nl/make_cassettes.py          # build from the texts below
    .venv/bin/python tests/nl/make_cassettes.py --rekey  # after a prompt change: same answers

Which text is whose is recorded per exchange (``source``):
- decompose: GPT-4's outline from the paper (Figs. 6, 9, 11, 13), verbatim (the files
  ``specs/eval/paper/*.outline``), given to the paper's prompt (Fig. 3), not to ours;
- relations: ``LTL_description`` is GPT-4's sentence from the paper (Tables I-IV); ``reasoning``
  and ``relations`` were written for the cassette (the paper turned the sentences into LTL by hand);
- grounding: written for the cassette (the paper wrote the leaf formulas by hand).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from hltl_env.nl.cassettes import CASSETTE_DIR, replay_args  # noqa: E402
from hltl_env.nl.client import Cassette, CassetteLLM, ScriptedLLM, rekey_cassette  # noqa: E402
from hltl_env.spec import load_spec  # noqa: E402

FIG = {"opp_task1": "Fig. 9", "opp_task2": "Fig. 11", "opp_task3": "Fig. 13", "dishwasher": "Fig. 6"}
TABLE = {"opp_task1": "Table II", "opp_task2": "Table III", "opp_task3": "Table IV",
         "dishwasher": "Table I"}

# parent -> (GPT-4's sentence from the paper, relations written for the cassette)
R = dict
RELATIONS: dict[str, dict[str, tuple[str, list[dict]]]] = {
    "dishwasher": {
        "1": ("Always Task_1.1 must precede Task_1.2 and eventually Task_1.1 must be executed.",
              [R(kind="precedes", tasks=["Task_1.1"], targets=["Task_1.2"])]),
        "1.1": ("Eventually Task_1.1.1 is executed and eventually Task_1.1.2 is executed and "
                "eventually Task_1.1.3 is executed.",
                [R(kind="any_order", tasks=["Task_1.1.1", "Task_1.1.2", "Task_1.1.3"], targets=[])]),
        "1.2": ("Always Task_1.2.1 precedes Task_1.2.2 and eventually Task_1.2.1 is executed and "
                "eventually Task_1.2.2 is executed.",
                [R(kind="precedes", tasks=["Task_1.2.1"], targets=["Task_1.2.2"])]),
    },
    "opp_task1": {
        "1": ("Task_1.1 and Task_1.4 can be executed at any time, while Task_1.2 and Task_1.3 must "
              "be executed after Task_1.1 is completed.",
              [R(kind="any_order", tasks=["Task_1.1", "Task_1.4"], targets=[]),
               R(kind="precedes", tasks=["Task_1.1"], targets=["Task_1.2", "Task_1.3"])]),
        "1.1": ("Task_1.1.1 will keep on until Task_1.1.2 happens, after which Task_1.1.3 will "
                "eventually happen.",
                [R(kind="until", tasks=["Task_1.1.1"], targets=["Task_1.1.2"]),
                 R(kind="precedes", tasks=["Task_1.1.2"], targets=["Task_1.1.3"])]),
        "1.2": ("Task_1.2.1 can be executed independently, after which Task_1.2.2 can be executed.",
                [R(kind="sequence", tasks=["Task_1.2.1", "Task_1.2.2"], targets=[])]),
        "1.3": ("Task_1.3.1 must be completed first, followed by Task_1.3.2, then Task_1.3.3, and "
                "finally Task_1.3.4.",
                [R(kind="sequence", tasks=["Task_1.3.1", "Task_1.3.2", "Task_1.3.3", "Task_1.3.4"],
                   targets=[])]),
        "1.4": ("Task_1.4.1 is always executed first, followed by Task_1.4.2, then Task_1.4.3, and "
                "finally Task_1.4.4.",
                [R(kind="sequence", tasks=["Task_1.4.1", "Task_1.4.2", "Task_1.4.3", "Task_1.4.4"],
                   targets=[])]),
    },
    "opp_task2": {
        "1": ("Task_1.1 must be completed before Task_1.2 begins, and Task_1.2 must be completed "
              "before Task_1.3 begins.",
              [R(kind="sequence", tasks=["Task_1.1", "Task_1.2", "Task_1.3"], targets=[])]),
        "1.1": ("Task_1.1.1 must be completed before Task_1.1.2 can begin, and Task_1.1.2 must be "
                "completed before Task_1.1.3 can begin.",
                [R(kind="sequence", tasks=["Task_1.1.1", "Task_1.1.2", "Task_1.1.3"], targets=[])]),
        "1.1.1": ("Either Task_1.1.1.1 or Task_1.1.1.2 can be executed first, and their completion "
                  "is independent of each other, satisfying co-safe properties.",
                  [R(kind="any_order", tasks=["Task_1.1.1.1", "Task_1.1.1.2"], targets=[])]),
        "1.1.2": ("Either Task_1.1.2.1 or Task_1.1.2.2 can be performed first, and completing one "
                  "does not restrict the initiation or completion of the other.",
                  [R(kind="any_order", tasks=["Task_1.1.2.1", "Task_1.1.2.2"], targets=[])]),
        "1.1.3": ("Task_1.1.3.1 and Task_1.1.3.2 can be executed independently, and both should "
                  "eventually be completed.",
                  [R(kind="any_order", tasks=["Task_1.1.3.1", "Task_1.1.3.2"], targets=[])]),
    },
    "opp_task3": {
        # Table IV drops the instruction's "However, both must actually attempt the task"; the
        # written relations keep it (attempt), as the shipped spec does.
        "1": ("Task_1.1, Task_1.2, and Task_1.3 can execute in parallel, and either Task_1.2 or "
              "Task_1.3 completing ensures the overall success of their shared objective.",
              [R(kind="any_order", tasks=["Task_1.1"], targets=[]),
               R(kind="either", tasks=["Task_1.2", "Task_1.3"], targets=[]),
               R(kind="attempt", tasks=["Task_1.2", "Task_1.3"], targets=[])]),
        "1.1": ("Task_1.1.1, Task_1.1.2, Task_1.1.3, and Task_1.1.4 can execute in any order, but "
                "Task_1.1.5 must occur after all these tasks are completed, followed by Task_1.1.6.",
                [R(kind="any_order", tasks=["Task_1.1.1", "Task_1.1.2", "Task_1.1.3", "Task_1.1.4"],
                   targets=[]),
                 R(kind="precedes", tasks=["Task_1.1.1", "Task_1.1.2", "Task_1.1.3", "Task_1.1.4"],
                   targets=["Task_1.1.5"]),
                 R(kind="precedes", tasks=["Task_1.1.5"], targets=["Task_1.1.6"])]),
        "1.2": ("Task_1.2.1 must be completed before Task_1.2.2 can start, and Task_1.2.2 must be "
                "completed before Task_1.2.3 can start.",
                [R(kind="sequence", tasks=["Task_1.2.1", "Task_1.2.2", "Task_1.2.3"], targets=[])]),
        "1.3": ("Task_1.3.1 must be completed before Task_1.3.2 can start, and Task_1.3.2 must be "
                "completed before Task_1.3.3 can start.",
                [R(kind="sequence", tasks=["Task_1.3.1", "Task_1.3.2", "Task_1.3.3"], targets=[])]),
    },
}
REASONING = ("The constraints in parentheses relate the sub-tasks by order only; orders and "
             "eventualities are co-safe (something good eventually happens), \"not before\" is "
             "a safe property bounded by an until.")


def answers(name: str) -> tuple[dict, dict]:
    """(stage, target) -> answer text, and (stage, target) -> source label."""
    gold = load_spec(name)
    outline = (CASSETTE_DIR.parent / "eval" / "paper" / f"{name}.outline").read_text()
    table: dict = {("decompose", "Task_1"): outline}
    src = {("decompose", "Task_1"): f"paper: GPT-4's outline (seed paper {FIG[name]}), verbatim; "
                                     "answered to the paper's prompt (Fig. 3), not to this one"}
    for parent, (sentence, rels) in RELATIONS[name].items():
        key = ("relations", f"Task_{parent}")
        table[key] = json.dumps({"reasoning": REASONING, "LTL_description": sentence,
                                 "relations": rels}, indent=1)
        src[key] = (f"LTL_description: paper, GPT-4's sentence ({TABLE[name]}); reasoning and "
                    "relations: written for this cassette")
    groups: dict[str, list[str]] = {}
    for leaf in gold.leaves:
        parent = gold.parent[leaf] or leaf
        groups.setdefault(parent, []).append(leaf)
    for parent, leaves in groups.items():
        label = "Task_" + parent[1:].replace("_", ".")
        items = [{"task_id": "Task_" + n[1:].replace("_", "."), "formula": gold.nodes[n]}
                 for n in leaves]
        table[("grounding", label)] = json.dumps(
            {"reasoning": "Each bottom task is one robot reaching one region; going back to the "
                          "dock is a plain visit, since that task starts only after packing.",
             "leaves": items},
            indent=1)
        src[("grounding", label)] = "written for this cassette (the paper grounded leaves by hand)"
    return table, src


def build(name: str) -> Path:
    from hltl_env.nl.cassettes import run_replay

    table, src = answers(name)
    path = CASSETTE_DIR / f"{name}.json"
    args = replay_args(name)
    cas = Cassette(path, "gpt-4", {}, {
        "about": f"Offline replay of the seed paper's {name}: hltl translate --replay {name}",
        "args": args})
    llm = CassetteLLM(cas, "record", ScriptedLLM(table, model="gpt-4"),
                      source=lambda r: src[(r.stage, r.target)], autosave=False)
    run_replay(llm, args)
    return cas.save()


if __name__ == "__main__":
    from hltl_env.nl.cassettes import run_replay

    for n in RELATIONS:
        if "--rekey" in sys.argv:
            p = CASSETTE_DIR / f"{n}.json"
            args = Cassette.load(p).meta["args"]
            rekey_cassette(p, lambda llm, a=args: run_replay(llm, a))
        else:
            p = build(n)
        print("wrote", p)
