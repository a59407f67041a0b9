"""Zero-shot evaluation of a multi-task graph policy on specs it never trained on.

    python scripts/eval_multitask.py runs/multitask/supermarket_regions-s0.zip \
        --map supermarket_regions            # writes docs/multitask_results.{csv,md}

Three sets, none of them in the training split: ``opp_task1``-``3`` (never sampled; opp_task2
has one robot, the others stand at the dock), the NL evaluation specs under ``specs/eval/``
that fit the map and the team (the others are listed with the reason they were skipped), and
``--heldout`` samples of ``SpecSampler(split="test")`` at the top curriculum level. Per spec:
greedy and sampled success on ``--episodes`` seeded starts (start ``i``: seed
``--eval-seed + i``), mean primitive steps of the greedy successes against the fast planner's
makespan on the same starts, beside the per-spec expert of ``docs/rl_results.csv``
(MaskablePPO, options, progress reward, trained on that spec alone) at its budget.
Rows of other maps already in the CSV are kept, so the two maps can be run one after the other.
"""

from __future__ import annotations

import argparse
import csv
import glob
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rl_common import planner_makespans  # noqa: E402

from hltl_env.files import open_atomic, write_text_atomic  # noqa: E402

OPP = ("opp_task1", "opp_task2", "opp_task3")
FIELDS = ("map", "set", "spec", "nodes", "robots", "episodes", "greedy_success",
          "sampled_success", "violation_rate", "mean_steps", "planner_makespan",
          "steps_over_makespan", "sampled_mean_steps", "sampled_steps_over_makespan",
          "expert_greedy", "expert_budget", "expert_steps_over_makespan",
          "train_steps", "seed")


def eval_specs(model_path: str, map: str, episodes: int, heldout: int, seed: int,
               eval_seed: int, names: list[str] | None = None,
               other_episodes: int | None = None,
               extra: str | None = None) -> tuple[list[dict], list[str]]:
    from hltl_env.errors import HLTLError
    from hltl_env.rl import multitask as mt
    from hltl_env.spec.model import load_spec

    policy, meta = mt.load_graph_model(model_path, map)
    K = int(meta["env"]["max_nodes"])
    team = ("r1", "r2", "r3")
    kw = {"map": map, "reward": meta["env"].get("reward", "progress"), "action_mode": "option",
          "max_steps": meta["env"].get("max_steps", 500), "gamma": meta["env"]["gamma"]}
    sets: list[tuple[str, Any, str]] = [("opp", s, s) for s in OPP]
    skipped = []
    for f in sorted(glob.glob("specs/eval/*/*.yaml")):
        name = Path(f).stem
        try:
            s = load_spec(f)
        except HLTLError as e:
            skipped.append(f"{name}: does not load ({e})")
            continue
        if s.map is None:
            skipped.append(f"{name}: no map (mapless spec)")
        elif s.map not in ("supermarket", map):
            skipped.append(f"{name}: map {s.map}")
        elif any(a not in team or s.agents[a].start != "dock" for a in s.agent_ids):
            skipped.append(f"{name}: robots {dict(s.agents)} outside the team r1-r3 at dock")
        elif len(s.node_ids) > K:
            skipped.append(f"{name}: {len(s.node_ids)} nodes > the policy's bound {K}")
        else:
            sets.append(("nl_eval", f, name))
    for f in sorted(glob.glob(extra)) if extra else []:
        sets.append(("handwritten", f, Path(f).stem))
    if heldout:
        from hltl_env.planning.sample import LEVELS, planner_check

        pools, _ = mt.sampled_pools(map, [heldout], "test", seed=20_000, levels=[LEVELS - 1],
                                    feasible=planner_check())
        sets += [("heldout", s, s.name) for s in pools[0]]
    if names:
        sets = [x for x in sets if x[2] in names or x[0] in names]
    rows = []
    for which, spec, name in sets:
        n = episodes if which == "opp" or other_episodes is None else other_episodes
        try:
            g = mt.evaluate_specs(policy, [spec], kw, K, n, eval_seed, True)[0]
            s = mt.evaluate_specs(policy, [spec], kw, K, n, eval_seed, False)[0]
        except HLTLError as e:
            skipped.append(f"{name}: the env refuses it ({str(e)[:120]})")
            continue
        loaded = load_spec(spec, world=map) if not hasattr(spec, "node_ids") else spec
        agents = loaded.agent_ids
        starts = [{a: p for a, p in st.items() if a in agents} for st in g.starts]
        ms = planner_makespans(spec if isinstance(spec, str) else loaded, map, starts)
        ok = [(st, m) for st, good, m in zip(g.steps, g.success, ms, strict=True)
              if good and not math.isnan(m) and m > 0]
        ok_s = [(st, m) for st, good, m in zip(s.steps, s.success, ms, strict=True)
                if good and not math.isnan(m) and m > 0]
        rows.append({"map": map, "set": which, "spec": name, "nodes": len(loaded.node_ids),
                     "robots": len(agents), "episodes": n,
                     "greedy_success": g.success_rate, "sampled_success": s.success_rate,
                     "violation_rate": g.violation_rate, "mean_steps": g.mean_steps,
                     "planner_makespan": _mean_finite(ms),
                     "steps_over_makespan": float(np.mean([a / b for a, b in ok])) if ok
                     else math.nan,
                     "sampled_mean_steps": s.mean_steps,
                     "sampled_steps_over_makespan": float(np.mean([a / b for a, b in ok_s]))
                     if ok_s else math.nan,
                     "train_steps": meta["steps"], "seed": meta["seed"]})
        print(f"{which:8s} {name:38s} greedy {g.success_rate:4.0%} sampled "
              f"{s.success_rate:4.0%}  steps {g.mean_steps:6.1f}  planner "
              f"{rows[-1]['planner_makespan']:6.1f}", flush=True)
    return rows, skipped


def _mean_finite(xs: list[float]) -> float:
    good = [x for x in xs if not math.isnan(x)]
    return float(np.mean(good)) if good else math.nan


def attach_experts(rows: list[dict], csv_path: Path) -> None:
    """The per-spec expert (MaskablePPO, options, progress) of ``docs/rl_results.csv``."""
    if not csv_path.exists():
        return
    with open(csv_path) as f:
        ex = {(r["spec"], r["map"]): r for r in csv.DictReader(f)
              if r["learner"] == "maskable_ppo" and r["reward"] == "progress"
              and r["actions"] == "option" and r["greedy_success"]}
    for r in rows:
        e = ex.get((r["spec"], r["map"]))
        if e:
            r["expert_greedy"] = float(e["greedy_success"])
            r["expert_budget"] = int(e["budget_steps"])
            r["expert_steps_over_makespan"] = float(e["steps_over_makespan"])


def _has(x: Any) -> bool:
    return x is not None and x != "" and not (isinstance(x, float) and math.isnan(x))


def pct(x: Any) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.0%}"


def num(x: Any, f: str = ".1f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, f)


def summary(rows: list[dict]) -> list[dict]:
    """One line per (map, opp spec) and one per (map, set) for the NL and held-out sets."""
    out = []
    for r in rows:
        if r["set"] == "opp":
            out.append({**r, "label": r["spec"]})
    for m in dict.fromkeys(r["map"] for r in rows):
        for which, label in (("opp", "opp_task1-3 (mean)"), ("nl_eval", "NL eval specs"),
                             ("heldout", "held-out samples")):
            rs = [r for r in rows if r["map"] == m and r["set"] == which]
            if not rs:
                continue
            ratios = [r["steps_over_makespan"] for r in rs
                      if not math.isnan(float(r["steps_over_makespan"]))]
            sratios = [float(r["sampled_steps_over_makespan"]) for r in rs
                       if not math.isnan(float(r.get("sampled_steps_over_makespan", math.nan)))]
            experts = [r for r in rs if _has(r.get("expert_budget"))]
            expert = {} if len(experts) != len(rs) else {
                "expert_greedy": float(np.mean([r["expert_greedy"] for r in rs])),
                "expert_budget": max(r["expert_budget"] for r in rs),
                "expert_steps_over_makespan": _mean_finite(
                    [r["expert_steps_over_makespan"] for r in rs])}
            out.append({**expert, "map": m, "label": f"{label}, {len(rs)} specs",
                        "greedy_success": float(np.mean([r["greedy_success"] for r in rs])),
                        "sampled_success": float(np.mean([r["sampled_success"] for r in rs])),
                        "violation_rate": float(np.mean([r["violation_rate"] for r in rs])),
                        "mean_steps": math.nan, "planner_makespan": math.nan,
                        "steps_over_makespan": float(np.mean(ratios)) if ratios else math.nan,
                        "sampled_steps_over_makespan": float(np.mean(sratios)) if sratios
                        else math.nan,
                        "train_steps": rs[0]["train_steps"], "seed": rs[0]["seed"]})
    return out


def write(rows: list[dict], skipped: dict[str, list[str]], docs: Path) -> None:
    with open_atomic(docs / "multitask_results.csv", "w") as f:
        w = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    lines = ["# One policy for any spec: zero-shot results", "",
             "Written by `scripts/eval_multitask.py`. One graph-conditioned MaskablePPO policy per "
             "map (`hltl_env.rl.graph_policy`), trained on sampled specs (`SpecSampler`, "
             "`split=\"train\"`) with a curriculum, evaluated on specs it never saw. Success is "
             "over seeded starts per spec (greedy and sampled); steps are primitive steps of the "
             "greedy successes; steps / makespan is the mean per-episode ratio to the fast "
             "planner's makespan on the same start. The expert is MaskablePPO trained on that "
             "spec alone (docs/rl_results.csv: options, progress reward, seed 0) at its budget.",
             "", "| map | specs | train steps (seed) | greedy | sampled | violations | mean "
             "steps | planner makespan | steps / makespan (greedy) | steps / makespan (sampled) "
             "| expert greedy @ budget | expert steps / makespan |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in summary(rows):
        exp = (f"{pct(r.get('expert_greedy'))} @ {r['expert_budget'] / 1e6:.1f} M"
               if _has(r.get("expert_budget")) else "-")
        lines.append(f"| {r['map']} | {r['label']} | {r['train_steps'] / 1e6:.1f} M "
                     f"({r['seed']}) | {pct(r['greedy_success'])} | "
                     f"{pct(r['sampled_success'])} | {pct(r['violation_rate'])} | "
                     f"{num(r['mean_steps'])} | {num(r['planner_makespan'])} | "
                     f"{num(r['steps_over_makespan'], '.2f')} | "
                     f"{num(r.get('sampled_steps_over_makespan'), '.2f')} | {exp} | "
                     f"{num(r.get('expert_steps_over_makespan'), '.2f')} |")
    lines += ["", "## Per spec", "", "| map | set | spec | nodes | robots | greedy | sampled | "
              "mean steps | planner makespan | steps / makespan |", "|---|---|---|---|---|---|---"
              "|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['map']} | {r['set']} | {r['spec']} | {r['nodes']} | {r['robots']} | "
                     f"{pct(r['greedy_success'])} | {pct(r['sampled_success'])} | "
                     f"{num(r['mean_steps'])} | {num(r['planner_makespan'])} | "
                     f"{num(r['steps_over_makespan'], '.2f')} |")
    for m, sk in skipped.items():
        if sk:
            lines += ["", f"## Skipped NL eval specs ({m})", ""] + [f"- {s}" for s in sk]
    write_text_atomic(docs / "multitask_results.md", "\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    import torch

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", help="MODEL.zip (with its .json), a .safetensors weights file, "
                                  "or pretrained:multitask")
    p.add_argument("--map", default="supermarket_regions")
    p.add_argument("--episodes", type=int, default=10, help="seeded starts per opp task")
    p.add_argument("--other-episodes", type=int, default=None,
                   help="seeded starts per NL eval / held-out spec (default: --episodes)")
    p.add_argument("--heldout", type=int, default=100)
    p.add_argument("--seed", type=int, default=0, help="(unused: the model's seed is reported)")
    p.add_argument("--eval-seed", type=int, default=10_000)
    p.add_argument("--only", nargs="*", default=None, help="spec names or sets to run")
    p.add_argument("--specs", default=None, metavar="GLOB",
                   help="also these spec files, as the set 'handwritten' (e.g. "
                        "'specs/handwritten/*.yaml'; --only handwritten runs them alone)")
    p.add_argument("--docs", default="docs", help="where docs/rl_results.csv (the experts) is")
    p.add_argument("--out", default=None,
                   help="directory for multitask_results.{csv,md} (default: --docs), e.g. "
                        "for a model of another seed")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    rows, skipped = eval_specs(args.model, args.map, args.episodes, args.heldout, args.seed,
                               args.eval_seed, args.only, args.other_episodes, args.specs)
    attach_experts(rows, Path(args.docs) / "rl_results.csv")
    docs = Path(args.out or args.docs)
    old, old_skipped = [], {}
    if (docs / "multitask_results.csv").exists():
        with open(docs / "multitask_results.csv") as f:
            for r in csv.DictReader(f):
                if r["map"] != args.map or r["spec"] not in {x["spec"] for x in rows}:
                    old.append({k: _parse(v) for k, v in r.items()})
    side = docs / "multitask_skipped.json"
    if side.exists():
        old_skipped = {k: v for k, v in json.loads(side.read_text()).items() if k != args.map}
    skipped_all = {**old_skipped, args.map: skipped}
    write_text_atomic(side, json.dumps(skipped_all, indent=1) + "\n")
    write(old + rows, skipped_all, docs)
    print(f"wrote {docs / 'multitask_results.md'} ({len(rows)} specs on {args.map}; "
          f"{len(skipped)} skipped)")
    return 0


def _parse(v: str) -> Any:
    for t in (int, float):
        try:
            return t(v)
        except ValueError:
            pass
    return math.nan if v == "" else v


if __name__ == "__main__":
    sys.exit(main())
