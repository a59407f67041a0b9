"""``rgb_array`` frames: the map with regions, labels, robots, short trails and a progress strip.

The strip shows the root and its children: pending blue (growing with progress), done green,
failed red, inactive (activation semantics: not started yet, or no longer needed) grey stripes.

The static picture (cells or graph, region tints, region and node labels) is rasterised once, with
numpy for the geometry and matplotlib's Agg canvas for the text; a frame is then a copy of that
background plus a few numpy discs, so rendering costs well under a millisecond per step and
Gymnasium's ``RecordVideo`` can call it every step. Frame sizes are multiples of 16 pixels (what
video codecs want).

Layout: ``y`` grows upwards, as in the papers' drawings of the store (the dock bottom-left).

>>> from hltl_env.world import load_map
>>> r = MapRenderer(load_map("supermarket"))
>>> r.frame([r.world.node("3,2")]).shape
(256, 656, 3)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hltl_env.errors import missing_extra
from hltl_env.spec import STATUS_NAMES
from hltl_env.viz.style import (
    AGENT_COLORS,
    BACKGROUND,
    EDGE,
    FREE,
    INACTIVE,
    OBSTACLE,
    STATUS_COLORS,
    agent_color,
    region_color,
)

MARGIN = 8
GRID_LINE = np.array([200, 200, 200], dtype=np.uint8)
STRIP = 32  # height of the progress strip under the map
TRACK = np.array([215, 215, 215], dtype=np.uint8)  # an empty progress bar


def _pad16(n: int) -> int:
    return -(-n // 16) * 16


def _disc_mask(radius: float) -> tuple[np.ndarray, int]:
    r = int(np.ceil(radius))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return (yy * yy + xx * xx) <= radius * radius + 0.25, r


def _stamp(img: np.ndarray, row: int, col: int, mask: np.ndarray, half: int,
           color: np.ndarray) -> None:
    """Paint ``mask`` (centred at row, col) in ``color``, clipped to the image."""
    h, w = img.shape[:2]
    r0, c0 = row - half, col - half
    r1, c1 = r0 + mask.shape[0], c0 + mask.shape[1]
    mr0, mc0 = max(0, -r0), max(0, -c0)
    mr1, mc1 = mask.shape[0] - max(0, r1 - h), mask.shape[1] - max(0, c1 - w)
    if mr1 <= mr0 or mc1 <= mc0:
        return
    sub = img[r0 + mr0:r0 + mr1, c0 + mc0:c0 + mc1]
    sub[mask[mr0:mr1, mc0:mc1]] = color


def _line(img: np.ndarray, p: Sequence[float], q: Sequence[float], color: np.ndarray,
          width: int = 1) -> None:
    """A straight line (row, col) -> (row, col), ``width`` pixels thick."""
    n = int(max(abs(q[0] - p[0]), abs(q[1] - p[1])) * 2) + 2
    rows = np.rint(np.linspace(p[0], q[0], n)).astype(int)
    cols = np.rint(np.linspace(p[1], q[1], n)).astype(int)
    h, w = img.shape[:2]
    for dr in range(-(width // 2), width - width // 2):
        for dc in range(-(width // 2), width - width // 2):
            rr, cc = rows + dr, cols + dc
            ok = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
            img[rr[ok], cc[ok]] = color


def _text_layer(width: int, height: int, items: list[tuple[float, float, str, float, str, str]]
                ) -> np.ndarray:
    """RGBA text drawn by matplotlib's Agg canvas: items are (col, row, text, size, colour, ha)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patheffects import withStroke
    except ImportError as e:  # matplotlib comes with the viz extra
        raise (missing_extra(e) or e) from None

    fig = Figure(figsize=(width / 100, height / 100), dpi=100)
    canvas = FigureCanvasAgg(fig)
    fig.patch.set_alpha(0.0)
    for col, row, text, size, color, ha in items:
        fig.text(col / width, 1 - row / height, text, fontsize=size, color=color, ha=ha,
                 va="center", family="DejaVu Sans",
                 path_effects=[withStroke(linewidth=2.2, foreground="white")])
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    out = np.zeros((height, width, 4), dtype=np.uint8)
    h, w = min(height, rgba.shape[0]), min(width, rgba.shape[1])
    out[:h, :w] = rgba[:h, :w]
    return out


def _composite(img: np.ndarray, rgba: np.ndarray) -> None:
    a = rgba[..., 3:4].astype(np.float32) / 255.0
    img[:] = (img * (1 - a) + rgba[..., :3] * a).astype(np.uint8)


class MapRenderer:
    """Rasterises a ``WorldMap`` (grid or graph) and draws robots on it.

    ``cell`` is the pixel size of one map unit (a grid cell). ``spec`` (optional) names the
    agents in the legend and the nodes in the progress strip (the root and its children).
    """

    def __init__(self, world: Any, spec: Any = None, cell: int = 16, strip: bool = True):
        self.world, self.spec, self.cell = world, spec, int(cell)
        pos = np.asarray(world.positions, dtype=np.float64)
        self._lo = pos.min(axis=0)
        hi = pos.max(axis=0)
        span = hi - self._lo + 1
        map_w = int(span[0] * self.cell) + 2 * MARGIN
        map_h = int(span[1] * self.cell) + 2 * MARGIN
        self._hi_y = hi[1]
        if world.grid is None:  # room for the labels above the top row of nodes
            self._hi_y += 1
            map_h += self.cell
        self.strip_nodes: tuple[str, ...] = ()
        if strip and spec is not None:
            self.strip_nodes = (spec.root, *spec.children[spec.root])[:9]
        self.map_height = map_h
        height = _pad16(map_h + (STRIP if self.strip_nodes else 0))
        width = _pad16(map_w)
        self.shape = (height, width, 3)
        rows, cols = self._pixels_of(pos)
        self.node_rows, self.node_cols = rows, cols
        self._robot_mask = _disc_mask(0.42 * self.cell)
        self._small_mask = _disc_mask(0.3 * self.cell)
        self._outline_mask = _disc_mask(0.42 * self.cell + 1.2)
        self._small_outline = _disc_mask(0.3 * self.cell + 1.2)
        self._trail_mask = _disc_mask(max(1.5, 0.14 * self.cell))
        # per node: flat pixel indices of its robot disc / outline / trail dot, so a frame is a
        # few fancy-indexed assignments instead of a Python loop over discs
        self._idx_robot = self._index_table(*self._robot_mask)
        self._idx_ring = self._index_table(*self._outline_mask)
        self._idx_trail = self._index_table(*self._trail_mask)
        self._background = self._draw_background()

    # -- geometry ------------------------------------------------------------------------------

    def _pixels_of(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = self.cell
        cols = MARGIN + (xy[:, 0] - self._lo[0] + 0.5) * c
        rows = MARGIN + (self._hi_y - xy[:, 1] + 0.5) * c
        return np.floor(rows).astype(int), np.floor(cols).astype(int)

    def _index_table(self, mask: np.ndarray, half: int) -> np.ndarray:
        dr, dc = np.nonzero(mask)
        rows = np.clip(self.node_rows[:, None] + dr - half, 0, self.shape[0] - 1)
        cols = np.clip(self.node_cols[:, None] + dc - half, 0, self.shape[1] - 1)
        return rows * self.shape[1] + cols

    def pixel(self, node: int) -> tuple[int, int]:
        """(row, col) of the centre of a map node in the frame."""
        return int(self.node_rows[node]), int(self.node_cols[node])

    # -- background ----------------------------------------------------------------------------

    def _draw_background(self) -> np.ndarray:
        w, c = self.world, self.cell
        img = np.empty(self.shape, dtype=np.uint8)
        img[:] = BACKGROUND
        tint = np.full((w.num_nodes, 3), FREE, dtype=np.uint8)
        for k, name in enumerate(w.region_names):
            tint[w.regions[name]] = region_color(k)
        if w.grid is not None:
            gw, gh = w.grid
            x0, y0 = MARGIN, MARGIN
            img[y0:y0 + gh * c + 1, x0:x0 + gw * c + 1] = GRID_LINE
            free = np.zeros((gw, gh), dtype=bool)
            cells = np.rint(w.positions).astype(int)
            free[cells[:, 0], cells[:, 1]] = True
            for x, y in zip(*np.nonzero(~free), strict=True):
                r, col = MARGIN + (gh - 1 - y) * c, MARGIN + x * c
                img[r:r + c + 1, col:col + c + 1] = OBSTACLE
            for v in range(w.num_nodes):
                r, col = self.node_rows[v] - c // 2, self.node_cols[v] - c // 2
                img[r + 1:r + c, col + 1:col + c] = tint[v]
        else:
            for a, b in w.graph.edges:
                _line(img, self.pixel(a), self.pixel(b), EDGE, width=max(2, c // 6))
            dot = _disc_mask(max(1.5, 0.12 * c))
            big = _disc_mask(0.45 * c)
            for v in range(w.num_nodes):
                if w.corridor[v] or not w.regions_of(v):
                    _stamp(img, *self.pixel(v), *dot, EDGE)
                else:
                    _stamp(img, *self.pixel(v), *big, tint[v])
        items = []
        fs = max(6.0, c * 0.5)
        for name in w.region_names:
            nodes = w.regions[name]
            if not len(nodes):
                continue
            r, col = self.node_rows[nodes].mean(), self.node_cols[nodes].mean()
            if w.grid is None:
                r -= 0.75 * c
            items.append((col, r, name, fs, "#202020", "center"))
        legend = 0
        if self.spec is not None and self.strip_nodes:
            agents = self.spec.agent_ids
            legend = 44 * len(agents)
            for i, a in enumerate(agents):
                col = self.shape[1] - MARGIN - legend + 44 * i
                row = self.map_height + STRIP // 2
                _stamp(img, row, col + 5, *_disc_mask(5), agent_color(i))
                items.append((col + 13, row, a, fs, "#202020", "left"))
        if self.strip_nodes:
            slot = (self.shape[1] - 2 * MARGIN - legend) / len(self.strip_nodes)
            row = self.map_height + STRIP // 2 - 7
            for j, n in enumerate(self.strip_nodes):
                items.append((MARGIN + j * slot + 2, row, n, fs * 0.9, "#202020", "left"))
            self._bars = [(self.map_height + STRIP // 2, int(MARGIN + j * slot + 2),
                           int(MARGIN + (j + 1) * slot - 6)) for j in range(len(self.strip_nodes))]
            for r, c0, c1 in self._bars:
                img[r:r + 6, c0:c1] = TRACK
            self._stripes = (np.arange(self.shape[1]) // 3) % 2 == 0
        _composite(img, _text_layer(self.shape[1], self.shape[0], items))
        img.setflags(write=False)
        return img

    @property
    def background(self) -> np.ndarray:
        return self._background

    # -- frames --------------------------------------------------------------------------------

    def frame(self, positions: Sequence[int], trails: Sequence[Sequence[int]] | None = None,
              node_status: Sequence[str] | None = None,
              node_progress: Sequence[float] | None = None) -> np.ndarray:
        """A new HxWx3 uint8 frame: robots at ``positions`` (map nodes, agent order).

        ``trails`` holds each agent's recent nodes (oldest first); ``node_status`` (names or
        codes of ``hltl_env.spec.STATUS_NAMES``) and ``node_progress`` (in ``spec.node_ids``
        order) fill the progress strip: a blue bar grows with a pending node's progress, done
        is a full green bar, failed a full red one, and an inactive node (its parent does not
        need it now) is grey stripes over the whole bar.
        """
        img = self._background.copy()
        flat = img.reshape(-1, 3)
        if trails is not None:
            for i, trail in enumerate(trails):
                if len(trail):
                    color = (agent_color(i).astype(np.int32) * 2 + 255) // 3
                    flat[self._idx_trail[np.asarray(trail, dtype=np.int64)].ravel()] = color
        positions = [int(p) for p in positions]
        count: dict[int, int] = {}
        for p in positions:
            count[p] = count.get(p, 0) + 1
        seen: dict[int, int] = {}
        outline = np.array([20, 20, 20], dtype=np.uint8)
        for i, p in enumerate(positions):
            color = AGENT_COLORS[i % len(AGENT_COLORS)]
            if count[p] == 1:
                flat[self._idx_ring[p]] = outline
                flat[self._idx_robot[p]] = color
                continue
            # robots sharing a node: smaller discs on a small circle
            row, col = self.pixel(p)
            k = seen[p] = seen.get(p, -1) + 1
            ang = 2 * np.pi * k / count[p] - np.pi / 2
            row += int(round(0.22 * self.cell * np.sin(ang)))
            col += int(round(0.22 * self.cell * np.cos(ang)))
            _stamp(img, row, col, *self._small_outline, outline)
            _stamp(img, row, col, *self._small_mask, color)
        if self.strip_nodes and node_status is not None and self.spec is not None:
            index = {n: k for k, n in enumerate(self.spec.node_ids)}
            if any(not isinstance(x, str) for x in node_status):
                node_status = [x if isinstance(x, str) else STATUS_NAMES[int(x)]
                               for x in node_status]
            for (r, c0, c1), n in zip(self._bars, self.strip_nodes, strict=True):
                k = index[n]
                status = node_status[k]
                if status == "inactive":  # not running: grey stripes over the whole bar
                    img[r:r + 6, c0:c1][:, self._stripes[:c1 - c0]] = INACTIVE
                    continue
                frac = 1.0 if status == "done" else (
                    float(node_progress[k]) if node_progress is not None else 0.0)
                if status == "failed":
                    frac = 1.0
                end = c0 + int(round((c1 - c0) * max(0.0, min(1.0, frac))))
                img[r:r + 6, c0:end] = STATUS_COLORS.get(status, STATUS_COLORS["pending"])
        return img

    def bar(self, node: str) -> tuple[int, int, int]:
        """(row, first col, end col) of ``node``'s bar in the progress strip (6 rows high);
        ``KeyError`` for a node the strip does not show."""
        if node not in self.strip_nodes:
            raise KeyError(f"node {node!r} is not in the progress strip {self.strip_nodes}")
        return self._bars[self.strip_nodes.index(node)]

    def agent_color(self, i: int) -> np.ndarray:
        return agent_color(i)


class FrameRenderer:
    """Per-episode state for ``render_mode="rgb_array"``: keeps each robot's short trail."""

    def __init__(self, world: Any, spec: Any = None, trail: int = 8, cell: int = 16):
        self.map = MapRenderer(world, spec, cell=cell)
        self.trail = int(trail)
        self._trails: list[list[int]] = []

    def reset(self, positions: Sequence[int]) -> None:
        self._trails = [[int(p)] for p in positions]

    def observe(self, positions: Sequence[int]) -> None:
        """Record the positions after a step (call once per step)."""
        if len(self._trails) != len(positions):
            self.reset(positions)
            return
        for t, p in zip(self._trails, positions, strict=True):
            t.append(int(p))
            del t[:-self.trail - 1]

    def render(self, positions: Sequence[int], info: dict | None = None) -> np.ndarray:
        trails = [t[:-1] for t in self._trails] if self._trails else None
        status = progress = None
        if info is not None and "node_status" in info:
            status = [STATUS_NAMES[int(s)] for s in info["node_status"]]
            progress = info.get("node_progress")
        return self.map.frame(positions, trails, status, progress)


class RgbRenderer:
    """The ``render_mode="rgb_array"`` renderer: ``render(frame)`` returns an HxWx3 uint8 frame.

    Keeps each robot's last ``trail`` nodes between calls (reset when a frame has ``t == 0``),
    so Gymnasium's ``RecordVideo`` shows where the robots came from.
    """

    def __init__(self, trail: int = 8, cell: int = 16):
        self.trail, self.cell = int(trail), int(cell)
        self._frames: FrameRenderer | None = None
        self._key: tuple[int, int] | None = None
        self._last_t = -1

    def render(self, frame: Any) -> np.ndarray:
        key = (id(frame.world), id(frame.spec))
        if self._frames is None or key != self._key:
            self._frames = FrameRenderer(frame.world, frame.spec, trail=self.trail,
                                         cell=self.cell)
            self._key = key
            self._last_t = -1
        fr = self._frames
        if frame.t == 0 or frame.t < self._last_t or self._last_t < 0:
            fr.reset(frame.positions)
        elif frame.t > self._last_t:
            fr.observe(frame.positions)
        self._last_t = frame.t

        status = [STATUS_NAMES[int(s)] for s in frame.node_status]
        trails = [t[:-1] for t in fr._trails]
        return fr.map.frame(frame.positions, trails, status, frame.node_progress)

    @property
    def shape(self) -> tuple[int, int, int] | None:
        return self._frames.map.shape if self._frames else None
