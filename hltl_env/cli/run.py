"""``hltl run SPEC --policy P``: run a policy in the env for N episodes, optionally recorded."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import gymnasium as gym
from rich.console import JustifyMethod
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from hltl_env import envs, planning
from hltl_env.argtypes import BUDGET, SEED, add_semantics, int_in
from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter
from hltl_env.errors import HLTLError
from hltl_env.files import check_writable
from hltl_env.rl.policies import is_model, make_policy, run_env_kwargs
from hltl_env.spec import DONE
from hltl_env.viz.rrd import PatternError, episode_path

MAX_EPISODES = 100_000
MAX_STEPS = 1_000_000


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "run", help="run a policy in the env for N episodes, optionally recording them",
        description="Run a policy in HLTLMarket-v0 and print one row per episode (steps, "
                    "return, nodes done, outcome). POLICY is 'planner' (plan from each "
                    "episode's start cells and follow the plan), 'random' (uniform over valid "
                    "moves), 'pretrained:multitask' (the multi-task policy shipped for the "
                    "spec's or --map's map), or the path of a Stable-Baselines3 checkpoint "
                    ".zip or a .safetensors weights file (needs the 'rl' extra; with its .json "
                    "the env is rebuilt as the model was trained, and a multi-task graph model "
                    "runs on any spec that fits its map, team and node bound). Checkpoints are "
                    "read without unpickling code (--trust-checkpoint to allow it); models "
                    "act greedily unless --sample. With --rrd every episode is written to its own Rerun "
                    "recording: with several episodes OUT gets -ep<k> before its suffix "
                    "(or put {episode} in the name).",
        epilog="examples:\n  hltl run opp_task2 --policy planner --rrd out/planner.rrd\n"
               "  hltl run opp_task1 --policy random --episodes 20 --seed 1\n"
               "  hltl run opp_task1 --policy pretrained:multitask --rrd out/mt.rrd\n"
               "  hltl run opp_task2 --policy planner -n 10 --seed 10000 --json out/plan.json\n"
               "  hltl run opp_task3 --policy models/ppo_task3.zip --episodes 5 "
               "--rrd 'out/ppo-{episode}.rrd'\n"
               "  hltl run specs/opp_task2.yaml --map supermarket_regions --max-steps 300\n"
               "  hltl run opp_task1 --policy random --semantics event",
        formatter_class=HelpFormatter)
    p.add_argument("spec", metavar="SPEC", help="spec name or file")
    p.add_argument("--policy", "-p", default="planner", metavar="POLICY",
                   help="planner | random | pretrained:multitask (the package's weights for "
                        "the spec's or --map's map) | PATH.zip | PATH.safetensors "
                        "(default: planner)")
    p.add_argument("--json", metavar="OUT",
                   help="write one row per episode: seed, success, steps (primitive env "
                        "steps), return, nodes_done, outcome")
    p.add_argument("--sample", action="store_true",
                   help="a model samples its actions (default: greedy, the most likely)")
    p.add_argument("--trust-checkpoint", action="store_true",
                   help="let Stable-Baselines3 unpickle what a checkpoint holds beyond plain "
                        "settings (this runs code from the file: only for files you trust)")
    p.add_argument("--episodes", "-n", type=int_in(1, MAX_EPISODES), default=1,
                   help=f"episodes, 1 to {MAX_EPISODES} (default: 1)")
    p.add_argument("--rrd", metavar="OUT", help="write Rerun recordings (.rrd)")
    p.add_argument("--seed", type=SEED, default=0,
                   help="seed >= 0; episode k resets with seed+k (default: 0)")
    p.add_argument("--map", help="map (default: the spec's)")
    p.add_argument("--max-steps", type=int_in(1, MAX_STEPS), metavar="N",
                   help=f"step limit per episode, 1 to {MAX_STEPS} (default: the env's)")
    p.add_argument("--reward", default="progress", choices=("progress", "potential", "sparse"),
                   help="reward mode (default: progress)")
    p.add_argument("--action-mode", choices=("neighbor", "region", "option"), default=None,
                   help="the env's action mode (default: the model's, else neighbor); a plain "
                        "SB3 model trained in option mode needs --action-mode option")
    p.add_argument("--planner", default="fast", choices=("fast", "exact"),
                   help="planner for --policy planner (default: fast)")
    p.add_argument("--budget", type=BUDGET, default=10.0, metavar="SECONDS",
                   help="planning budget per episode (default: 10)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    add_semantics(p, "of the env's monitor (and the planner's)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    envs.register_envs()
    if args.episodes < 1:
        raise HLTLError(f"--episodes must be >= 1, got {args.episodes}")
    rrd = _rrd_pattern(args.rrd, args.episodes) if args.rrd else None
    kwargs: dict[str, Any] = {"spec": args.spec, "reward": args.reward,
                              "semantics": args.semantics}
    if args.map:
        kwargs["map"] = args.map
    if args.max_steps is not None:
        kwargs["max_steps"] = args.max_steps
    if args.action_mode is not None:
        kwargs["action_mode"] = args.action_mode
    if args.json:
        check_writable(args.json)  # before the episodes, not after
    if args.policy not in ("planner", "random") and is_model(args.policy):
        kwargs = run_env_kwargs(args.policy, kwargs)  # e.g. an option-mode model's action mode
    env = gym.make(envs.ENV_ID, **kwargs)
    if rrd:
        from hltl_env.viz.rerun import RerunRecorder  # loads rerun-sdk: only when recording

        env = RerunRecorder(env, rrd)

    def plan(spec: Any, world: Any, starts: dict[str, Any]) -> Any:
        return planning.plan(spec, world, planner=args.planner, starts=starts, seed=args.seed,
                             budget=args.budget, semantics=args.semantics)

    policy = make_policy(args.policy, env, plan, args.seed, trust=args.trust_checkpoint,
                         deterministic=not args.sample)
    base: Any = env.unwrapped  # the market env (gym.make types it as a plain Env)
    spec = base.hltl_spec
    K = len(spec.node_ids)
    results = []
    interrupted = None  # (episode, steps) when Ctrl-C stopped the run
    cols = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[note]}"), TimeElapsedColumn())
    ep, steps, ret, info = 0, 0, 0.0, None
    with Progress(*cols, console=output.err_console, transient=False,
                  disable=args.quiet) as progress:
        bar = progress.add_task(f"{spec.name} / {args.policy}", total=args.episodes, note="")
        try:
            for ep in range(args.episodes):
                steps = shown = 0
                ret, info = 0.0, None
                obs, info = env.reset(seed=None if args.seed is None else args.seed + ep)
                policy.reset()
                done = False
                while not done:
                    obs, r, term, trunc, info = env.step(policy(obs))
                    ret += float(r)
                    steps = int(info["step"])  # primitive steps (an option counts its duration)
                    done = term or trunc
                    if steps // 50 > shown // 50:
                        shown = steps
                        progress.update(bar, note=f"episode {ep}: step {steps}")
                outcome = ("success" if info["success"] else
                           "violation" if info["violation"] else "truncated")
                results.append((ep, steps, ret, info["node_status"].count(DONE), outcome))
                progress.update(bar, advance=1, note=f"last: {outcome} in {steps} steps")
        except KeyboardInterrupt:
            interrupted = (ep, steps)
            if info is not None:
                results.append((ep, steps, ret, info["node_status"].count(DONE),
                                "interrupted"))
    saved: tuple[str, int] | None = None
    if interrupted is not None:
        # the interrupted episode's recording: closed (complete, with a last event), not lost
        rec = getattr(env, "recorder", None)
        if rec is not None and not rec.closed:
            saved = (str(rec.path), rec.steps)
            rec.close(note=f"interrupted (Ctrl-C) at step {rec.steps}")
    env.close()
    paths = [str(p) for p in getattr(env, "paths", []) if Path(p).is_file()]
    if args.json:
        _write_episodes(args, results)
    _run_summary(args, spec.name, K, results, paths, interrupted, saved)
    return 130 if interrupted is not None else 0


def _write_episodes(args: argparse.Namespace, results: list) -> None:
    """``--json OUT``: one row per episode, ``steps`` in primitive env steps (an option counts
    its duration), ``seed`` the episode's reset seed."""
    import json

    from hltl_env.files import write_text_atomic

    rows = [{"episode": ep, "seed": None if args.seed is None else args.seed + ep,
             "success": outcome == "success", "steps": steps, "return": ret,
             "nodes_done": done, "outcome": outcome}
            for ep, steps, ret, done, outcome in results]
    write_text_atomic(args.json, json.dumps(rows, indent=1) + "\n")


def _rrd_pattern(rrd: str, episodes: int) -> str:
    """The ``--rrd`` name as a pattern for ``episode_path``: ``{episode}`` added before the
    suffix when several episodes would otherwise share one file; checked now, so a bad name
    or directory fails before the run."""
    try:
        first = episode_path(rrd, 0, "spec")
        if episodes > 1 and "{episode" not in rrd:
            p = Path(rrd)
            rrd = str(p.with_name(f"{p.stem}-ep{{episode}}{p.suffix or '.rrd'}"))
            first = episode_path(rrd, 0, "spec")
        if episodes > 1 and episode_path(rrd, 1, "spec") == first:
            raise ValueError("every episode would write the same file")
    except PatternError as e:
        raise HLTLError(f"--rrd: {e}") from None
    except ValueError as e:
        raise HLTLError(f"--rrd {rrd!r}: not a usable file name pattern ({e})") from None
    check_writable(first)
    return rrd


def _run_summary(args: argparse.Namespace, name: str, K: int, results: list, paths: list[str],
                 interrupted: tuple[int, int] | None, saved: tuple[str, int] | None) -> None:
    n = args.episodes
    t = Table(title=f"hltl run {name}: policy {args.policy}, {n} episode(s), "
                    f"{args.semantics} semantics", title_justify="left")
    columns: tuple[tuple[str, JustifyMethod], ...] = (
        ("episode", "right"), ("steps", "right"), ("return", "right"), ("nodes done", "right"),
        ("outcome", "left"))
    for col, just in columns:
        t.add_column(col, justify=just)
    style = {"success": "green", "violation": "red", "truncated": "yellow",
             "interrupted": "magenta"}
    for ep, steps, ret, nd, outcome in results:
        t.add_row(str(ep), str(steps), f"{ret:+.3f}", f"{nd}/{K}",
                  f"[{style[outcome]}]{outcome}[/]")
    if results:
        output.console.print(t)
    full = [r for r in results if r[4] != "interrupted"]
    wins = sum(1 for r in full if r[4] == "success")
    mean = f"{sum(r[2] for r in full) / len(full):+.3f}" if full else "-"
    output.console.print(f"success {wins}/{len(full)}, mean return {mean}")
    if interrupted is not None:
        ep, steps = interrupted
        what = (f"the recording of episode {ep} was closed at step {saved[1]}: {saved[0]}"
                if saved
                else "no recording of it was written" if args.rrd else "")
        output.err_console.print(f"interrupted (Ctrl-C) in episode {ep} at step {steps}, after "
                          f"{len(full)} of {n} episode(s)" + (f"; {what}" if what else ""))
    if paths:
        output.console.print("recordings: " + ", ".join(paths))
        output.console.print(f"open them: [bold]hltl view {paths[0]}[/]")
