"""Progress plots (matplotlib, Agg: no display needed): per-node progress over time.

One panel per rollout: nodes are rows (in spec tree order), steps are columns, the colour is the
node's progress toward acceptance; ticks mark the steps at which nodes were done. Under activation
semantics a node is inactive until its parent needs it (and again after a reset): those cells are
grey and hatched, so "not started" never looks like "started, no progress yet" (pale blue).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hltl_env.errors import missing_extra
from hltl_env.files import write_bytes_atomic
from hltl_env.viz.render import MapRenderer
from hltl_env.viz.style import STATUS_COLORS, hex_color

PENDING_LOW = np.array([226, 233, 245], dtype=np.uint8)  # pending, no progress yet
HATCH = "////"  # over inactive cells


def _cells(ro: Any) -> np.ndarray:
    """(K, T+1, 3) colours: pending progress from pale to full blue, done green, failed red,
    inactive grey (``STATUS_COLORS["inactive"]``)."""
    prog = ro.progress.T  # (K, T+1)
    status = np.array(ro.status).reshape(len(ro.status), -1).T
    lo = PENDING_LOW.astype(np.float64)
    hi = STATUS_COLORS["pending"].astype(np.float64)
    img = lo + (hi - lo) * np.clip(prog, 0.0, 1.0)[..., None] * 0.85
    for name in ("done", "failed", "inactive"):
        img[status == name] = STATUS_COLORS[name]
    return img.astype(np.uint8)


def inactive_runs(ro: Any) -> list[tuple[int, int, int]]:
    """(node row, first step, last step) of every maximal run of steps a node is inactive."""
    status = np.array(ro.status).reshape(len(ro.status), -1).T == "inactive"
    runs = []
    for k, row in enumerate(status):
        edges = np.flatnonzero(np.diff(np.concatenate(([0], row.astype(np.int8), [0]))))
        runs += [(k, int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return runs


def plot_progress(rollouts: Sequence[Any], path: str | Path, *, title: str | None = None,
                  dpi: int = 110) -> Path:
    """Write a PNG of per-node progress over time for each ``Rollout``; returns the path.

    One panel per rollout: a row per node (spec tree order, indented by level), one column per
    step; pale -> full blue is a pending node's progress toward acceptance, green = done,
    red = failed, hatched grey = inactive (not needed by its parent at that step). A black
    tick marks the step each node was done. ``progress_figure`` builds the same figure.
    """
    import io

    fig = progress_figure(rollouts, title=title, dpi=dpi)
    buf = io.BytesIO()  # rendered first, then written whole: no half-written image
    fig.savefig(buf, format=Path(path).suffix.lstrip(".").lower() or "png")
    return write_bytes_atomic(path, buf.getvalue())


def progress_figure(rollouts: Sequence[Any], *, title: str | None = None, dpi: int = 110) -> Any:
    """The matplotlib ``Figure`` that ``plot_progress`` saves (Agg canvas, no display)."""
    try:
        import matplotlib
    except ImportError as e:  # matplotlib comes with the viz extra
        raise (missing_extra(e) or e) from None
    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch, Rectangle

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
        for k, a, b in inactive_runs(ro):
            ax.add_patch(Rectangle((a - 0.5, k - 0.5), b - a + 1, 1.0, fill=False, lw=0,
                                   hatch=HATCH, edgecolor="white", gid="inactive"))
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
        sem = "" if getattr(ro, "semantics", "activation") == "activation" else \
            f" [{ro.semantics} semantics]"
        ax.set_title(f"{ro.name}{sem}: {end}, {done}", loc="left", fontsize=10)
        ax.tick_params(axis="x", labelsize=8)
    axes[-1, 0].set_xlabel("step")
    handles = [Patch(color=hex_color(STATUS_COLORS["pending"]), label="progress (pending)"),
               Patch(color=hex_color(STATUS_COLORS["done"]), label="done"),
               Patch(color=hex_color(STATUS_COLORS["failed"]), label="failed"),
               Patch(facecolor=hex_color(STATUS_COLORS["inactive"]), edgecolor="white",
                     hatch=HATCH, label="inactive")]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def snapshot(rollout: Any, path: str | Path, t: int | None = None, trail: int = 24) -> Path:
    """Write the ``rgb_array`` frame of a rollout at step ``t`` (default: half-way) as a PNG,
    with each robot's last ``trail`` positions."""
    import io

    try:
        from matplotlib.image import imsave
    except ImportError as e:  # matplotlib comes with the viz extra
        raise (missing_extra(e) or e) from None

    t = rollout.steps // 2 if t is None else max(0, min(t, rollout.steps))
    r = MapRenderer(rollout.world, rollout.spec)
    trails = [rollout.positions[max(0, t - trail):t, i] for i in range(rollout.positions.shape[1])]
    img = r.frame(rollout.positions[t], trails, rollout.status[t], rollout.progress[t])
    buf = io.BytesIO()
    imsave(buf, img, format=Path(path).suffix.lstrip(".").lower() or "png")
    return write_bytes_atomic(path, buf.getvalue())
