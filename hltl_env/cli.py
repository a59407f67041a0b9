"""The ``hltl`` command line: the one place that wires the layers together.

Sub-commands: ``check-spec``, ``show-spec``, ``demo``, ``run``, ``view``, and -- when their
packages are present -- ``plan`` (``hltl_env.planning.command``) and ``translate``
(``hltl_env.nl.command``). Heavy imports (gymnasium, rerun, matplotlib, the planners) happen
inside the commands, so ``hltl --help`` is instant.

Errors and exit status (``main``): a bad option value is an argparse error (usage line, exit 2);
an ``HLTLError`` (bad spec, map, output file, ...) or an ``OSError`` is one ``error ...`` line
on stderr and exit 1; Ctrl-C exits 130 (``run`` first prints the episodes so far and closes
the recording of the interrupted one); a closed stdout (``hltl show-spec X | head -1``) ends
the command quietly with exit 141, as a Unix tool killed by SIGPIPE. Every file is written
through ``hltl_env.files`` (temporary file + rename, the user's umask), and outputs are checked
before long work starts, so a bad ``-o`` fails at once and nothing half-written is left.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table
from rich.tree import Tree

from hltl_env import __version__, data
from hltl_env.argtypes import BUDGET, SEED, add_semantics, int_in
from hltl_env.errors import HLTLError, SpecWarning
from hltl_env.files import check_writable, ensure_dir


class _Console(Console):
    """rich's Console, except that a closed stdout ends the command through ``main`` (quiet,
    exit 141) like the plain writes do, instead of rich's own ``SystemExit(1)``."""

    def on_broken_pipe(self) -> None:
        raise BrokenPipeError(32, "Broken pipe")


console = _Console(highlight=False)
err_console = _Console(stderr=True, highlight=False)

OPP_TASKS = ("opp_task1", "opp_task2", "opp_task3")
SB3_HINT = ("loading a checkpoint needs stable-baselines3 (and sb3-contrib for MaskablePPO); "
            "install a CPU torch first, pinned, then the extra:\n"
            "  pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu\n"
            "  pip install 'hltl_env[rl]'")


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Wraps prose paragraphs but keeps the examples' line breaks."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        import textwrap

        out = []
        for para in text.split("\n\n"):
            lines = para.splitlines()
            if len(lines) > 1 or para.startswith((" ", "examples:")):
                out.append("\n".join(indent + line for line in lines))
            else:
                out.append(textwrap.fill(para, width, initial_indent=indent,
                                         subsequent_indent=indent))
        return "\n\n".join(out)

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30)
        # argparse measures sub-command names one indent short, which wraps "check-spec"
        # onto its own line; start the help column past the longest command name
        self._action_max_length = 18


# -- option values -------------------------------------------------------------------------------

MAX_EPISODES = 100_000
MAX_STEPS = 1_000_000



def active_children(spec, semantics: str = "activation") -> dict[str, list[list[str]]]:
    """Per node: for every state of its DFA, the children active (relevant) there, in the
    order of the DFA's propositions -- ``CompiledSpec.relevant`` (docs/semantics.md, rule 5).
    Under ``"event"`` every child, always. Leaves map to lists of empty lists."""
    from hltl_env.logic import translate
    from hltl_env.spec.monitor import node_relevance

    relevant, kids = [], []
    for n in spec.node_ids:  # (not CompiledSpec: it refuses unbound roles)
        dfa = translate(spec.formulas[n])
        ks = [(1 << i, ap) for i, ap in enumerate(dfa.aps) if ap in spec.nodes]
        relevant.append(node_relevance(dfa, sum(b for b, _ in ks), semantics))
        kids.append(ks)
    return {n: [[c for b, c in kids[k] if r & b] for r in relevant[k]]
            for k, n in enumerate(spec.node_ids)}


def active_at_start(spec, semantics: str = "activation") -> set[str]:
    """The nodes active before letter 0 is read: the root, and down from it every child
    relevant in its active parent's initial DFA state (rule 2); every node under ``event``."""
    if semantics != "activation":
        return set(spec.node_ids)
    rel = active_children(spec, semantics)
    out, todo = set(), [spec.root]
    while todo:
        n = todo.pop()
        out.add(n)
        todo += rel[n][0] if rel[n] else []
    return out


MAX_TREE_LEVELS = 12  # rich draws a tree recursively, and a terminal is only so wide


def _spec_tree(spec, automata: bool = False, semantics: str | None = None) -> Tree:
    from hltl_env.logic import translate

    start = active_at_start(spec, semantics) if semantics else set(spec.node_ids)

    def label(n: str) -> str:
        dfa = translate(spec.formulas[n])
        off = "" if n in start else "  [dim italic](inactive at start)[/]"
        return (f"[bold]{n}[/] [dim](level {spec.level[n]}, {dfa.num_states} states, "
                f"{len(dfa.edges)} edges)[/]  {spec.formulas[n]}{off}")

    tree = Tree(label(spec.root))
    todo = [(tree, spec.root)]  # (iterative: a spec may be thousands of levels deep)
    while todo:
        node, n = todo.pop()
        for c in spec.children[n]:
            if spec.level[c] > MAX_TREE_LEVELS:
                below, stack = 0, [c]
                while stack:
                    below += 1
                    stack += spec.children[stack.pop()]
                node.add(f"[dim]... {c} and {below - 1} more nodes below it (drawn down to "
                         f"level {MAX_TREE_LEVELS}; show-spec --dot draws them all)[/]")
                continue
            todo.append((node.add(label(c)), c))
    return tree


# -- check-spec / show-spec ----------------------------------------------------------------------

def cmd_check_spec(args: argparse.Namespace) -> int:
    from hltl_env.spec import CompiledSpec, load_spec

    names = args.specs or data.shipped("specs")
    failures = 0
    for name in names:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", SpecWarning)
            try:
                spec = load_spec(name)
                if not spec.roles:  # what only the compiled spec checks (activation: rule 4)
                    CompiledSpec(spec, None, args.semantics)
            except HLTLError as e:
                err_console.print(f"[red]error[/] {e}")
                failures += 1
                continue
        where = spec.source or name
        agents = ", ".join(f"{a} (start {g.start})" if g.start else a
                           for a, g in spec.agents.items()) or "none"
        console.print(f"[green]ok[/] {where}: {spec.name}, {len(spec.node_ids)} nodes, "
                      f"{spec.depth} levels, map {spec.map or '-'}, agents {agents}")
        for w in caught:
            err_console.print(f"[yellow]warning[/] {w.message}")
        console.print(_spec_tree(spec, semantics=args.semantics))
    return 1 if failures else 0


def _dot_quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def spec_dot(spec) -> str:
    """Graphviz source of a spec's tree: one box per node with its formula and DFA size."""
    from hltl_env.logic import translate

    lines = [f"digraph {_dot_quote(spec.name)} {{", "  rankdir=TB;",
             '  node [shape=box, style="rounded,filled", fillcolor="#f4f4f4", '
             'fontname="Helvetica", fontsize=10];']
    for n in spec.node_ids:
        dfa = translate(spec.formulas[n])
        lab = "\\n".join(_dot_quote(x)[1:-1] for x in
                          (n, str(spec.formulas[n]), f"({dfa.num_states} states)"))
        fill = ', fillcolor="#dde8f7"' if spec.children[n] else ""
        lines.append(f'  {_dot_quote(n)} [label="{lab}"{fill}];')
    for n in spec.node_ids:
        for c in spec.children[n]:
            lines.append(f"  {_dot_quote(n)} -> {_dot_quote(c)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def cmd_show_spec(args: argparse.Namespace) -> int:
    from hltl_env.errors import SpecError, did_you_mean
    from hltl_env.logic import translate
    from hltl_env.spec import load_spec

    spec = load_spec(args.spec)
    nodes = list(spec.node_ids)
    if args.node:
        unknown = [n for n in args.node if n not in spec.nodes]
        if unknown:
            raise SpecError(f"no node {unknown[0]!r} in spec {spec.name} "
                            f"{did_you_mean(unknown[0], spec.node_ids)}", file=spec.source)
        nodes = list(args.node)
    if args.hoa:
        for n in nodes:
            sys.stdout.write(translate(spec.formulas[n]).to_hoa().rstrip("\n") + "\n")
        return 0
    if args.dot:
        if args.node:
            for n in nodes:
                sys.stdout.write(translate(spec.formulas[n]).to_dot().rstrip("\n") + "\n")
        else:
            sys.stdout.write(spec_dot(spec))
        return 0
    agents = ", ".join(f"{a} (start {g.start})" if g.start else a
                       for a, g in spec.agents.items()) or "none"
    console.print(f"[bold]{spec.name}[/]  {spec.source or ''}")
    if spec.instruction:
        console.print(f"[dim]{spec.instruction}[/]")
    console.print(f"map {spec.map or '-'}, agents {agents}, {len(spec.node_ids)} nodes, "
                  f"{spec.depth} levels, {args.semantics} semantics")
    console.print(_spec_tree(spec, semantics=args.semantics))
    active = active_children(spec, args.semantics)
    for n in nodes:
        console.print(automaton_table(spec, n, active[n], args.semantics))
    return 0


def automaton_table(spec, node: str, active: list[list[str]], semantics: str) -> Table:
    """One row per DFA state of ``node``: accepting, distance to acceptance, the children active
    there (``active[q]``, from ``active_children``) and the outgoing edges."""
    from hltl_env.logic import translate

    dfa = translate(spec.formulas[node])
    kids = list(spec.children[node])
    caption = None
    if kids:
        caption = (f"active: the children that run in that state, whose completion counts "
                   f"({semantics} semantics); inactive ones are ignored, and reset if they "
                   "had started. In an accepting or trap state the node is done or failed "
                   "and frozen: none of its children runs.")
    t = Table(title=f"{node}: {spec.formulas[node]}", title_justify="left", caption=caption,
              caption_justify="left", show_edge=False, pad_edge=False, show_lines=True)
    t.add_column("state", justify="right")
    t.add_column("accepting", justify="center")
    t.add_column("distance", justify="right")
    if kids:
        t.add_column("active", style="bold")
        t.add_column("inactive", style="dim")
    t.add_column("guard -> to", overflow="fold")
    out: dict[int, list[str]] = {q: [] for q in range(dfa.num_states)}
    for src, dst, guard in dfa.edges:
        out[src].append(f"{guard} -> {dst}")
    for q in range(dfa.num_states):
        d = dfa.distance[q]
        trap = d == float("inf")
        row = [str(q), "[green]yes[/]" if dfa.accepting[q] else "no",
               "inf (trap)" if trap else str(int(d))]
        if kids:
            if dfa.accepting[q] or trap:
                row += [f"- (node {'done' if dfa.accepting[q] else 'failed'})", ""]
            else:
                on = active[q] if q < len(active) else []
                row += [", ".join(on) or "-",
                        ", ".join(c for c in kids if c not in on) or "-"]
        row.append("\n".join(out[q]) or "-")
        t.add_row(*row)
    return t


# -- demo ----------------------------------------------------------------------------------------

def cmd_demo(args: argparse.Namespace) -> int:
    """Plan the OPP tasks offline, replay them through the monitor, record and plot."""
    from hltl_env.planning import plan
    from hltl_env.viz.plot import plot_progress, snapshot
    from hltl_env.viz.rerun import record_rollout
    from hltl_env.viz.rollout import replay
    from hltl_env.world import load_map

    out = ensure_dir(args.out)
    for f in [*(f"{t}.rrd" for t in args.tasks), "progress.png", "store.png"]:
        check_writable(out / Path(f).name)  # before planning, not after
    world = load_map(args.map)
    rows, rollouts = [], []
    with console.status("planning") as status:
        for task in args.tasks:
            status.update(f"planning {task} ({args.planner}, budget {args.budget:g} s)")
            p = plan(task, world, planner=args.planner, seed=args.seed, budget=args.budget,
                     semantics=args.semantics)
            ro = replay(p.spec, world, p.paths, name=task, semantics=args.semantics)
            rrd = record_rollout(ro, out / f"{task}.rrd")
            rollouts.append(ro)
            rows.append((task, len(p.spec.agent_ids), ro, p, rrd))
    png = plot_progress(rollouts, out / "progress.png",
                        title=f"per-node progress of the planned tasks ({world.name} map)")
    frame = snapshot(rollouts[0], out / "store.png")
    t = Table(title=f"hltl demo: {args.planner} planner on {world.name}, seed {args.seed}, "
                    f"{args.semantics} semantics", title_justify="left")
    for col, just in (("task", "left"), ("robots", "right"), ("makespan", "right"),
                      ("travel", "right"), ("nodes done", "right"), ("success", "center"),
                      ("plan s", "right")):
        t.add_column(col, justify=just)
    ok = True
    for task, n_agents, ro, p, _rrd in rows:
        ok &= ro.success
        t.add_row(task, str(n_agents), str(ro.makespan if ro.makespan is not None else "-"),
                  str(p.total_travel), f"{ro.nodes_done}/{len(ro.spec.node_ids)}",
                  "[green]yes[/]" if ro.success else "[red]no[/]", f"{p.runtime_s:.2f}")
    console.print(t)
    console.print("recordings: " + ", ".join(str(r[4]) for r in rows))
    console.print(f"progress plot: {png}; a frame of {rows[0][0]} half-way: {frame}")
    console.print(f"open the recordings: [bold]hltl view {rows[0][4]}[/]  (or: rerun "
                  f"{out}/*.rrd)")
    return 0 if ok else 1


# -- run -----------------------------------------------------------------------------------------

class _PlannerPolicy:
    """Plans once per episode from the env's start positions, then follows the paths."""

    def __init__(self, env: Any, planner: str, budget: float, seed: int | None,
                 semantics: str = "activation"):
        self.env, self.planner, self.budget = env, planner, budget
        self.seed, self.semantics = seed, semantics

    def reset(self) -> None:
        base = self.env.unwrapped
        starts = dict(zip(base.agent_ids, base.positions, strict=True))
        from hltl_env.planning import plan

        p = plan(base.hltl_spec, base.world, planner=self.planner, starts=starts,
                 seed=self.seed, budget=self.budget, semantics=self.semantics)
        self.paths = [p.paths[a] for a in base.agent_ids]
        self.t = 0
        self.makespan = p.makespan

    def __call__(self, obs: Any) -> Any:
        import numpy as np

        base = self.env.unwrapped
        nbr = base.world.neighbors
        acts = []
        for path, v in zip(self.paths, base.positions, strict=True):
            nxt = path[min(self.t + 1, len(path) - 1)]
            hits = np.flatnonzero(nbr[v] == nxt)
            acts.append(int(hits[0]) + 1 if nxt != v and hits.size else 0)
        self.t += 1
        return np.array(acts, dtype=np.int64)


class _RandomPolicy:
    """Uniform over each robot's valid actions (the action mask), seeded."""

    def __init__(self, env: Any, seed: int | None):
        import numpy as np

        self.env = env
        self.rng = np.random.default_rng(seed)
        self.nvec = env.action_space.nvec

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        import numpy as np

        mask = np.asarray(obs["action_mask"]).reshape(len(self.nvec), -1)
        return np.array([self.rng.choice(np.flatnonzero(m)) for m in mask], dtype=np.int64)


class _SB3Policy:
    """A Stable-Baselines3 checkpoint (``.zip``): MaskablePPO when sb3-contrib has it, else PPO."""

    def __init__(self, env: Any, path: Path):
        try:
            import stable_baselines3 as sb3
        except ImportError:
            raise HLTLError(f"cannot load {path}: {SB3_HINT}") from None
        self.env, self.masked = env, False
        errors = []
        loaders = []
        try:
            from sb3_contrib import MaskablePPO

            loaders.append((MaskablePPO, True))
        except ImportError:
            pass
        loaders += [(sb3.PPO, False), (sb3.A2C, False), (sb3.DQN, False)]
        for cls, masked in loaders:
            try:
                self.model = cls.load(str(path), device="cpu")
                self.masked = masked
                break
            except Exception as e:  # noqa: BLE001 -- try the next algorithm
                errors.append(f"{cls.__name__}: {e}")
        else:
            raise HLTLError(f"cannot load {path} as a Stable-Baselines3 checkpoint:\n  "
                            + "\n  ".join(errors))
        want, got = env.observation_space, self.model.observation_space
        if want != got or env.action_space != self.model.action_space:
            raise HLTLError(f"{path} was trained on other spaces than this env's "
                            f"(observation {got} vs {want}; action {self.model.action_space} "
                            f"vs {env.action_space}); use the same spec, map and action mode")

    def reset(self) -> None:
        pass

    def __call__(self, obs: Any) -> Any:
        kw = {"action_masks": self.env.unwrapped.action_masks()} if self.masked else {}
        action, _ = self.model.predict(obs, deterministic=True, **kw)
        return action


def _make_policy(args: argparse.Namespace, env: Any) -> Any:
    if args.policy == "planner":
        return _PlannerPolicy(env, args.planner, args.budget, args.seed, args.semantics)
    if args.policy == "random":
        return _RandomPolicy(env, args.seed)
    path = Path(args.policy)
    if not path.exists():
        raise HLTLError(f"--policy {args.policy!r}: not 'planner' or 'random', and no such "
                        "file (give a Stable-Baselines3 checkpoint .zip)")
    from hltl_env.rl.policies import load_policy

    saved = load_policy(path, env)  # a model of scripts/train_*.py (it has a .json)
    return saved if saved is not None else _SB3Policy(env, path)


def cmd_run(args: argparse.Namespace) -> int:
    import gymnasium as gym
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    import hltl_env.envs as envs
    from hltl_env.spec import DONE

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
    if args.policy not in ("planner", "random") and Path(args.policy).is_file():
        from hltl_env.rl.policies import run_env_kwargs

        kwargs = run_env_kwargs(args.policy, kwargs)  # e.g. an option-mode model's action mode
    env = gym.make(envs.ENV_ID, **kwargs)
    if rrd:
        from hltl_env.viz.rerun import RerunRecorder

        env = RerunRecorder(env, rrd)
    policy = _make_policy(args, env)
    spec = env.unwrapped.hltl_spec
    K = len(spec.node_ids)
    results = []
    interrupted = None  # (episode, steps) when Ctrl-C stopped the run
    cols = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[note]}"), TimeElapsedColumn())
    ep, steps, ret, info = 0, 0, 0.0, None
    with Progress(*cols, console=err_console, transient=False,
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
    _run_summary(args, spec.name, K, results, paths, interrupted, saved)
    return 130 if interrupted is not None else 0


def _rrd_pattern(rrd: str, episodes: int) -> str:
    """The ``--rrd`` name as a pattern for ``episode_path``: ``{episode}`` added before the
    suffix when several episodes would otherwise share one file; checked now, so a bad name
    or directory fails before the run."""
    from hltl_env.viz.rerun import episode_path

    try:
        first = episode_path(rrd, 0, "spec")
        if episodes > 1 and "{episode" not in rrd:
            p = Path(rrd)
            rrd = str(p.with_name(f"{p.stem}-ep{{episode}}{p.suffix or '.rrd'}"))
            first = episode_path(rrd, 0, "spec")
        if episodes > 1 and episode_path(rrd, 1, "spec") == first:
            raise ValueError("every episode would write the same file")
    except (KeyError, ValueError, IndexError, AttributeError) as e:
        raise HLTLError(f"--rrd {rrd!r}: not a usable file name pattern ({e}); only "
                        "{episode} (e.g. {episode:03d}) and {spec} may be in braces") from None
    check_writable(first)
    return rrd


def _run_summary(args: argparse.Namespace, name: str, K: int, results: list, paths: list[str],
                 interrupted: tuple[int, int] | None, saved: tuple[str, int] | None) -> None:
    n = args.episodes
    t = Table(title=f"hltl run {name}: policy {args.policy}, {n} episode(s), "
                    f"{args.semantics} semantics", title_justify="left")
    for col, just in (("episode", "right"), ("steps", "right"), ("return", "right"),
                      ("nodes done", "right"), ("outcome", "left")):
        t.add_column(col, justify=just)
    style = {"success": "green", "violation": "red", "truncated": "yellow",
             "interrupted": "magenta"}
    for ep, steps, ret, nd, outcome in results:
        t.add_row(str(ep), str(steps), f"{ret:+.3f}", f"{nd}/{K}",
                  f"[{style[outcome]}]{outcome}[/]")
    if results:
        console.print(t)
    full = [r for r in results if r[4] != "interrupted"]
    wins = sum(1 for r in full if r[4] == "success")
    mean = f"{sum(r[2] for r in full) / len(full):+.3f}" if full else "-"
    console.print(f"success {wins}/{len(full)}, mean return {mean}")
    if interrupted is not None:
        ep, steps = interrupted
        what = (f"the recording of episode {ep} was closed at step {saved[1]}: {saved[0]}"
                if saved
                else "no recording of it was written" if args.rrd else "")
        err_console.print(f"interrupted (Ctrl-C) in episode {ep} at step {steps}, after "
                          f"{len(full)} of {n} episode(s)" + (f"; {what}" if what else ""))
    if paths:
        console.print("recordings: " + ", ".join(paths))
        console.print(f"open them: [bold]hltl view {paths[0]}[/]")


# -- view ----------------------------------------------------------------------------------------

def rerun_binary() -> str | None:
    """The ``rerun`` viewer executable that ships with rerun-sdk (next to python, or on PATH)."""
    here = Path(sys.executable).parent / ("rerun.exe" if os.name == "nt" else "rerun")
    if here.exists():
        return str(here)
    return shutil.which("rerun")


def _rerun_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f", {version('rerun-sdk')}"
    except PackageNotFoundError:
        return ""


def _has_display() -> bool:
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def cmd_view(args: argparse.Namespace) -> int:
    files = [Path(f) for f in args.files]
    missing = [str(f) for f in files if not f.exists()]
    if missing:
        raise HLTLError(f"no such recording: {', '.join(missing)} "
                        "(write one with 'hltl demo' or 'hltl run SPEC --rrd FILE.rrd')")
    dirs = [str(f) for f in files if f.is_dir()]
    if dirs:
        raise HLTLError(f"{', '.join(dirs)}: a directory, not a recording (give the .rrd "
                        "files, e.g. out/*.rrd)")
    binary = rerun_binary()
    names = " ".join(str(f) for f in files)
    if binary is None:
        err_console.print("the Rerun viewer is not installed here. Install it with "
                          "[bold]pip install rerun-sdk[/] (the version that wrote the "
                          f"recording{_rerun_version()}), then run [bold]rerun {names}[/]; or "
                          "drag the files into the web viewer at https://rerun.io/viewer")
        return 1
    cmd = [binary, *map(str, files)]
    if args.web:
        cmd.append("--web-viewer")
    elif not _has_display():
        err_console.print(
            "no display here (DISPLAY/WAYLAND_DISPLAY unset), so the native viewer cannot "
            "start. Either\n"
            f"  - serve the web viewer:  [bold]hltl view --web {names}[/]  "
            "(then open the URL it prints; over ssh forward the ports first:\n"
            "    ssh -L 9090:localhost:9090 -L 9876:localhost:9876 HOST), or\n"
            f"  - copy the files to a machine with a display and run  [bold]rerun {names}[/]")
        return 1
    if args.print_command:
        console.print(" ".join(cmd))
        return 0
    console.print(f"starting the Rerun viewer: {' '.join(cmd)}")
    if args.web:
        return subprocess.call(cmd)
    subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)
    return 0


# -- the parser ----------------------------------------------------------------------------------

def _add_layer_commands(sub: Any) -> None:
    """``plan`` and ``translate`` live with their layers; the planner is the translator's
    semantic verifier (a spec with no plan is sent back to the LLM)."""
    from hltl_env.nl.command import add_translate_command
    from hltl_env.planning.command import add_plan_command

    def verify_plan(spec: Any) -> Any:
        from hltl_env.planning import plan

        return plan(spec)

    add_plan_command(sub)
    add_translate_command(sub, verify_plan=verify_plan)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hltl",
        description="Hierarchical LTL for multi-robot tasks: check and show specs, plan, run "
                    "policies in the supermarket, record runs for the Rerun viewer, and "
                    "translate instructions into specs.",
        epilog="Shipped specs: " + ", ".join(data.shipped("specs")) +
               "; maps: " + ", ".join(data.shipped("maps")) + ".\n\n"
               "examples:\n"
               "  hltl demo                              # plan, record and plot the OPP tasks\n"
               "  hltl show-spec opp_task1\n"
               "  hltl run opp_task2 --policy planner --rrd out/run.rrd\n"
               "  hltl view out/opp_task1.rrd\n\n"
               "Run 'hltl COMMAND --help' for a command's options and examples.",
        formatter_class=_Formatter,
    )
    parser.add_argument("--version", action="version", version=f"hltl_env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "check-spec", help="validate specs and print their trees with automaton sizes",
        description="Validate hierarchical LTL spec files and print each tree: node, level, "
                    "formula, DFA states and edges; under activation semantics the nodes that "
                    "do not run from the start are marked inactive, and a parent that needs two "
                    "children done at the same step is an error. Exit status 1 if any spec is "
                    "invalid.",
        epilog="examples:\n  hltl check-spec opp_task1\n  hltl check-spec specs/*.yaml\n"
               "  hltl check-spec            # every shipped spec\n"
               "  hltl check-spec mine.yaml --semantics event",
        formatter_class=_Formatter)
    p.add_argument("specs", nargs="*", metavar="SPEC", help="spec name or file (default: all)")
    add_semantics(p, "to check under")
    p.set_defaults(func=cmd_check_spec)

    p = sub.add_parser(
        "show-spec", help="a spec's tree and every node's automaton (text, DOT or HOA)",
        description="Print a spec: instruction, agents, the tree of nodes with formulas (nodes "
                    "that do not run from the start marked inactive), and each node's minimal "
                    "DFA as one row per state: accepting, distance to acceptance, the children "
                    "active in that state (the ones whose completion counts there; the others "
                    "are inactive: what they do is ignored and a started one is reset), and "
                    "the outgoing edges (guard -> to). Activity depends on --semantics: under "
                    "event every child is always active. --dot prints Graphviz source "
                    "instead: the tree, or with --node the nodes' automata; --hoa prints the "
                    "automata in HOA v1 (Spot's autfilt reads it).",
        epilog="examples:\n  hltl show-spec opp_task1\n"
               "  hltl show-spec opp_task1 --node t1          # t1's states, active children\n"
               "  hltl show-spec opp_task1 --node t1 --semantics event\n"
               "  hltl show-spec opp_task1 --dot | dot -Tsvg > tree.svg\n"
               "  hltl show-spec opp_task1 --node t1 --dot | dot -Tpng > t1.png\n"
               "  hltl show-spec specs/opp_task2.yaml --node t1 --hoa | autfilt --stats=%s",
        formatter_class=_Formatter)
    p.add_argument("spec", metavar="SPEC", help="spec name or file")
    p.add_argument("--node", "-n", action="append", metavar="ID",
                   help="only this node's automaton and active children (repeatable)")
    add_semantics(p, "for the active children")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--dot", action="store_true", help="Graphviz source (tree, or --node DFAs)")
    fmt.add_argument("--hoa", action="store_true", help="HOA v1 of the automata")
    p.set_defaults(func=cmd_show_spec)

    p = sub.add_parser(
        "demo", help="plan, record and plot the three order-picking tasks (offline)",
        description="The offline demo: plan the three order-picking tasks of the paper on the "
                    "supermarket map, replay each plan through the hierarchy monitor, write one "
                    "Rerun recording per task (OUT/<task>.rrd), a plot of every node's "
                    "progress over time (OUT/progress.png) and a frame of the store half-way "
                    "through the first task (OUT/store.png), and print a summary table. No "
                    "network, no viewer needed.",
        epilog="examples:\n  hltl demo\n  hltl demo --out /tmp/demo --seed 3\n"
               "  hltl demo --tasks opp_task2 --budget 2\n"
               "  hltl demo --map supermarket_regions --planner exact\n"
               "  hltl demo --semantics event      # the completion-event reading, to compare",
        formatter_class=_Formatter)
    p.add_argument("--out", "-o", default="out", metavar="DIR",
                   help="output directory (default: out/)")
    p.add_argument("--tasks", nargs="+", default=list(OPP_TASKS), metavar="SPEC",
                   help="specs to run (default: the three OPP tasks)")
    p.add_argument("--map", default="supermarket", help="map (default: supermarket)")
    p.add_argument("--planner", default="fast", choices=("fast", "exact"),
                   help="planner (default: fast)")
    p.add_argument("--budget", type=BUDGET, default=10.0, metavar="SECONDS",
                   help="planning time budget per task (default: 10)")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the start cells (default: 0)")
    add_semantics(p, "to plan and replay under")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser(
        "run", help="run a policy in the env for N episodes, optionally recording them",
        description="Run a policy in HLTLMarket-v0 and print one row per episode (steps, "
                    "return, nodes done, outcome). POLICY is 'planner' (plan from each "
                    "episode's start cells and follow the plan), 'random' (uniform over valid "
                    "moves), or the path of a Stable-Baselines3 checkpoint .zip (needs the "
                    "'rl' extra; with its .json the env is rebuilt as the model was trained, "
                    "and a multi-task graph model runs on any spec that fits its map, team "
                    "and node bound). With --rrd every episode is written to its own Rerun "
                    "recording: with several episodes OUT gets -ep<k> before its suffix "
                    "(or put {episode} in the name).",
        epilog="examples:\n  hltl run opp_task2 --policy planner --rrd out/planner.rrd\n"
               "  hltl run opp_task1 --policy random --episodes 20 --seed 1\n"
               "  hltl run opp_task3 --policy models/ppo_task3.zip --episodes 5 "
               "--rrd 'out/ppo-{episode}.rrd'\n"
               "  hltl run specs/opp_task2.yaml --map supermarket_regions --max-steps 300\n"
               "  hltl run opp_task1 --policy random --semantics event",
        formatter_class=_Formatter)
    p.add_argument("spec", metavar="SPEC", help="spec name or file")
    p.add_argument("--policy", "-p", default="planner", metavar="POLICY",
                   help="planner | random | PATH.zip (default: planner)")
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
    p.add_argument("--planner", default="fast", choices=("fast", "exact"),
                   help="planner for --policy planner (default: fast)")
    p.add_argument("--budget", type=BUDGET, default=10.0, metavar="SECONDS",
                   help="planning budget per episode (default: 10)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    add_semantics(p, "of the env's monitor (and the planner's)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "view", help="open recordings in the Rerun viewer",
        description="Open .rrd recordings in the Rerun viewer (the 'rerun' program that "
                    "rerun-sdk installs). Without a display, says how to view them: the web "
                    "viewer (--web) or another machine.",
        epilog="examples:\n  hltl view out/opp_task1.rrd\n  hltl view out/*.rrd"
               "                 # several recordings side by side\n"
               "  hltl view --web out/opp_task2.rrd     # serve the web viewer on :9090",
        formatter_class=_Formatter)
    p.add_argument("files", nargs="+", metavar="FILE.rrd", help="recordings")
    p.add_argument("--web", action="store_true", help="serve the web viewer instead")
    p.add_argument("--print-command", action="store_true",
                   help="print the viewer command instead of running it")
    p.set_defaults(func=cmd_view)

    _add_layer_commands(sub)
    return parser


EXIT_BROKEN_PIPE = 141  # what a shell reports for a tool killed by SIGPIPE (128 + 13)


def _stdout_gone() -> int:
    """stdout was closed under us (``| head``): stop quietly, and keep Python's exit-time
    flush of stdout from failing again (the recipe of the ``signal`` module's docs)."""
    import contextlib

    with contextlib.suppress(Exception):  # no real stdout (tests capture it): nothing to do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    return EXIT_BROKEN_PIPE


def main(argv: Sequence[str] | None = None) -> int:
    """The ``hltl`` entry point: returns the exit status (see the module docstring)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        try:
            return int(args.func(args) or 0)
        except BrokenPipeError:
            raise
        except HLTLError as e:
            _error_line(str(e))
            return 1
        except OSError as e:  # a file the user named, outside the layers' own checks
            where = f"{e.filename}: " if e.filename else ""
            _error_line(f"{where}{e.strerror or e}")
            return 1
        except RecursionError:
            _error_line("the input is nested too deeply to process")
            return 1
        except KeyboardInterrupt:
            err_console.print("interrupted")
            return 130
        finally:
            sys.stdout.flush()
    except BrokenPipeError:
        return _stdout_gone()


def _error_line(message: str) -> None:
    from rich.markup import escape

    err_console.print(f"[red]error[/] {escape(message)}", soft_wrap=True)


if __name__ == "__main__":
    sys.exit(main())
