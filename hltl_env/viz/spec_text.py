"""A spec drawn as text: a rich tree of its nodes (``hltl check-spec``, ``show-spec``), a table
of one node's automaton with the children active per state, and Graphviz source of the tree
(``show-spec --dot``)."""

from __future__ import annotations

from rich.table import Table
from rich.tree import Tree

from hltl_env.logic import translate
from hltl_env.spec.activity import active_at_start
from hltl_env.spec.model import Spec

MAX_TREE_LEVELS = 12  # rich draws a tree recursively, and a terminal is only so wide


def spec_tree(spec: Spec, semantics: str | None = None) -> Tree:
    """A spec's tree for the terminal: per node its level, DFA size and formula; nodes not
    active at the start (under ``semantics``) marked; drawn down to ``MAX_TREE_LEVELS``."""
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


def _dot_quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def spec_dot(spec: Spec) -> str:
    """Graphviz source of a spec's tree: one box per node with its formula and DFA size."""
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


def automaton_table(spec: Spec, node: str, active: list[list[str]], semantics: str) -> Table:
    """One row per DFA state of ``node``: accepting, distance to acceptance, the children active
    there (``active[q]``, from ``active_children``) and the outgoing edges."""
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
