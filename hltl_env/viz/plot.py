"""Progress plots (matplotlib, Agg: no display needed): per-node progress over time.

One panel per rollout: nodes are rows (in spec tree order), steps are columns, the colour is the
node's progress toward acceptance; ticks mark the steps at which nodes were done.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np


def _cells(ro: Any) -> np.ndarray:
    """(K, T+1, 3) colours: pending progress from light grey to blue, done green, failed red."""
    from hltl_env.viz.style import STATUS_COLORS

    prog = ro.progress.T  # (K, T+1)
    status = np.array(ro.status).T
    lo = np.array([232, 232, 232], dtype=np.float64)
    hi = STATUS_COLORS["pending"].astype(np.float64)
    img = lo + (hi - lo) * prog[..., None] * 0.85
    img[status == "done"] = STATUS_COLORS["done"]
    img[status == "failed"] = STATUS_COLORS["failed"]
    return img.astype(np.uint8)


def plot_progress(rollouts: Sequence[Any], path: str | Path, *, title: str | None = None,
                  dpi: int = 110) -> Path:
    """Write a PNG of per-node progress over time for each ``Rollout``; returns the path.

    One panel per rollout: a row per node (spec tree order, indented by level), one column per
    step; grey -> blue is the node's progress toward acceptance, green = done, red = failed.
    A black tick marks the step each node was done.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from hltl_env.viz.style import STATUS_COLORS, hex_color

    rows = [len(ro.spec.node_ids) for ro in rollouts]
    height = sum(0.17 * k + 0.75 for k in rows) + 0.5
    fig = Figure(figsize=(9.0, height), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(rollouts), 1, squeeze=False, height_ratios=[k + 4 for k in rows])
    for ax, ro in zip(axes[:, 0], rollouts, strict=True):
        spec = ro.spec
        K, T1 = len(spec.node_ids), ro.progress.shape[0]
        ax.imshow(_cells(ro), aspect="auto", interpolation="nearest",
                  extent=(-0.5, T1 - 0.5, K - 0.5, -0.5))
        ax.set_yticks(range(K))
        ax.set_yticklabels(["  " * (spec.level[n] - 1) + n for n in spec.node_ids],
                           fontsize=7, family="monospace")
        for lab, n in zip(ax.get_yticklabels(), spec.node_ids, strict=True):
            if spec.level[n] <= 2:
                lab.set_fontweight("bold")
        for s, node, kind in ro.events:
            k = spec.node_ids.index(node)
            ax.plot([s, s], [k - 0.45, k + 0.45], color="black" if kind == "done" else "#700",
                    lw=1.2)
        done = f"{ro.nodes_done}/{K} nodes done"
        end = (f"makespan {ro.makespan}" if ro.makespan is not None
               else ("violation" if ro.violation else f"not done after {ro.steps} steps"))
        ax.set_title(f"{ro.name}: {end}, {done}", loc="left", fontsize=10)
        ax.tick_params(axis="x", labelsize=8)
    axes[-1, 0].set_xlabel("step")
    handles = [Patch(color=hex_color(STATUS_COLORS["pending"]), label="progress (pending)"),
               Patch(color=hex_color(STATUS_COLORS["done"]), label="done"),
               Patch(color=hex_color(STATUS_COLORS["failed"]), label="failed")]
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=11)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def snapshot(rollout: Any, path: str | Path, t: int | None = None, trail: int = 24) -> Path:
    """Write the ``rgb_array`` frame of a rollout at step ``t`` (default: half-way) as a PNG,
    with each robot's last ``trail`` positions."""
    from matplotlib.image import imsave

    from hltl_env.viz.render import MapRenderer

    t = rollout.steps // 2 if t is None else max(0, min(t, rollout.steps))
    r = MapRenderer(rollout.world, rollout.spec)
    trails = [rollout.positions[max(0, t - trail):t, i] for i in range(rollout.positions.shape[1])]
    img = r.frame(rollout.positions[t], trails, rollout.status[t], rollout.progress[t])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imsave(path, img)
    return path
