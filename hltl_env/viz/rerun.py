"""Rerun recordings (``.rrd``) of episodes: the map, the robots, the spec tree, every node's
automaton, rewards (docs/viewing.md).

**One recording per episode, one file per recording.** Each episode gets its own
``rr.RecordingStream`` (application id ``hltl_env``, recording id ``<spec>-ep<k>``) saved to its
own ``.rrd`` file with its layout (``blueprint``). Timelines: ``step``, the env's primitive step
count (0 = reset; what ``hltl run`` counts), and in option mode also ``decision``, one per
``env.step``. Open several at once (``rerun out/*.rrd``) and the viewer lists them side by side
under the same application. Nothing here touches Rerun's global recording: every call goes
through an explicit stream, so recorders can run in parallel and no viewer is needed.

Entities:

=================================  ============  ==============================================
entity                             archetype     what
=================================  ============  ==============================================
``world/map/cells``, ``.../shelves``  Boxes2D     grid maps: free cells, obstacles (static)
``world/map/edges``, ``.../nodes``    LineStrips2D, Points2D   graph maps (static)
``world/regions/<region>``         Boxes2D       the region's cells, tinted (static, grids)
``world/regions/<region>/label``   Points2D      the region's name at its centre, in a strong
                                                 shade of the tint (``style.label_color``)
``world/robots``                   Points2D      every robot, agent order, labelled ``r1``...
``world/trails/<agent>``           LineStrips2D  the robot's last ``trail`` (8) positions
``tree``                           GraphNodes,   the spec tree: nodes labelled with their words
                                   GraphEdges    (``viz.labels``), parent -> child edges, at
                                                 fixed places (``tree_layout``); node colours
                                                 are the statuses (``STATUS_RGB``), logged at
                                                 every step a status changed
``status/<node>``                  StateChange   the node's status at every change: one lane
                                                 per node (the progress Gantt)
``progress``                       Scalars       one series per node (``spec.node_ids`` order,
                                                 named by its label, ``style.node_colors``, all
                                                 distinct): 0..1, 1 = done; NaN (a gap) while
                                                 the node is inactive
``automaton/status``               Scalars       per node: status code, ``STATUS_NAMES`` order
                                                 (0 pending, 1 done, 2 failed, 3 inactive)
``automaton/state``                Scalars       per node: its DFA state
``automaton/distance``             Scalars       per node: effective distance to acceptance
                                                 (NaN once the node can no longer be done)
``reward/step``, ``reward/return``  Scalars      the step's reward, the running return
``events``                         TextLog       episode start, node done / failed, success,
                                                 violation, invalid move, truncation,
                                                 interruption; at DEBUG level the nodes that
                                                 became active or inactive (activation
                                                 semantics)
``__properties/episode``           AnyValues     ``outcome`` (success, violation, truncated,
                                                 interrupted, stopped), ``steps``, in option
                                                 mode ``decisions``
=================================  ============  ==============================================

Steps and events are buffered and sent with ``send_columns`` (one call per entity per flush),
and the static entities are built once per (world, spec) as chunks, which keeps recording
cheap: see ``scripts/bench_recording.py``.

**Files are written whole, at ``close()``.** A recording is kept in memory (Rerun's memory sink)
while its episode runs and written by ``hltl_env.files.write_bytes_atomic`` when it is closed:
a temporary file in the same directory, renamed over the target, so a reader never sees a
truncated recording, a full disk or a write error is an ``OutputError`` naming the file (Rerun's
own file sink only logs such errors and then blocks), and the file gets the user's umask.
``EpisodeRecorder(path=...)`` checks at once that ``path`` can be written; a name that is no
usable pattern (``None``, ``'{x}.rrd'``) is an ``OutputError`` in every recorder
(``check_pattern``). ``close(note=...)`` adds a last event (``hltl run`` writes "interrupted
(Ctrl-C) at step t" there); ``abandon(why)`` closes an episode that has not ended with
"interrupted: why at step t" (the wrappers on ``close()`` or a reset mid-episode, and a
recorder dropped without ``close()``). The file is then a complete recording of the steps so
far, marked interrupted.

Coordinates are map coordinates with ``y`` flipped (``y' = y_max - y``) so the store appears
with the dock at the bottom left, as in the ``rgb_array`` frames and the papers' figures
(``view_xy``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

from hltl_env.errors import missing_extra
from hltl_env.files import check_writable, write_bytes_atomic
from hltl_env.spec import INACTIVE, PENDING, STATUS_NAMES, Spec, load_spec
from hltl_env.viz.labels import node_labels
from hltl_env.viz.rollout import replay
from hltl_env.viz.rrd import check_pattern, episode_path
from hltl_env.viz.style import (
    FREE,
    OBSTACLE,
    STATUS_COLORS,
    agent_color,
    label_color,
    node_colors,
    region_color,
)

try:
    import rerun as rr
    import rerun.blueprint as rrb
    import rerun.blueprint.archetypes as rrba
    from rerun.chunk import Chunk
except ImportError as e:  # rerun-sdk comes with the viz extra
    raise (missing_extra(e) or e) from None

APPLICATION_ID = "hltl_env"
TREE_VIEW = "spec tree (blue pending, green done, red failed, grey inactive)"
# static map archetypes per (world, spec): built once, logged into every episode's file
_STATIC_CACHE: dict[tuple, tuple[Any, Any, list[Chunk]]] = {}
# node colours by status, in ``STATUS_NAMES`` order (the tree view)
STATUS_RGB = np.array([STATUS_COLORS[n] for n in STATUS_NAMES], dtype=np.uint8)
LABEL_RADIUS = 0.2  # the dot under a region's name
TREE_GAP = (170.0, 90.0)  # graph-view units between leaves, between levels
TIMELINE = "step"  # primitive env steps (what `hltl run` counts)
DECISIONS = "decision"  # option mode: one per env.step (a decision of the team)


def view_xy(world: Any) -> np.ndarray:
    """(N, 2) float32 coordinates of the map's nodes as logged (y flipped, dock bottom-left)."""
    pos = np.asarray(world.positions, dtype=np.float32).copy()
    pos[:, 1] = pos[:, 1].max() - pos[:, 1]
    return pos


def _static_chunk(entity: str, archetype: Any) -> Any:
    """One static row of ``archetype`` at ``entity`` as a Rerun chunk (what
    ``log(entity, archetype, static=True)`` sends)."""
    cols = [rr.ComponentColumn(b.component_descriptor(), b).partition(
        [len(b.as_arrow_array())]) for b in archetype.as_component_batches()]
    return Chunk.from_columns(entity, [], cols)


def tree_layout(spec: Spec) -> np.ndarray:
    """(K, 2) positions of the spec's nodes for the graph view (``spec.node_ids`` order): a
    tidy tree, levels top-down, leaves side by side in tree order and each parent centred
    over its children (iterative: a spec may be thousands of levels deep)."""
    x: dict[str, float] = {}
    leaf = 0
    todo: list[tuple[str, bool]] = [(spec.root, False)]
    while todo:
        n, seen = todo.pop()
        kids = spec.children[n]
        if not kids:
            x[n], leaf = float(leaf), leaf + 1
        elif seen:
            x[n] = (x[kids[0]] + x[kids[-1]]) / 2
        else:
            todo.append((n, True))
            todo += [(c, False) for c in reversed(kids)]
    gx, gy = TREE_GAP
    return np.array([[x[n] * gx, (spec.level[n] - 1) * gy] for n in spec.node_ids],
                    dtype=np.float32)


def blueprint() -> rrb.Blueprint:
    """The default layout: the store and the event log on the left; the spec tree (a live
    graph), node progress (beside the node status lanes) and reward on the right; the time
    panel on ``step`` (``decision`` is the other timeline in option mode)."""
    still = dict(force_link=rrba.ForceLink(enabled=False),
                 force_many_body=rrba.ForceManyBody(enabled=False),
                 force_position=rrba.ForcePosition(enabled=False),
                 force_center=rrba.ForceCenter(enabled=False),
                 force_collision_radius=rrba.ForceCollisionRadius(enabled=False))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(origin="world", name="store"),
                rrb.TextLogView(origin="events", name="events"),
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.GraphView(origin="tree", name=TREE_VIEW, **still),
                rrb.Tabs(
                    rrb.TimeSeriesView(origin="progress", name="node progress",
                                       plot_legend=rrb.PlotLegend(visible=True)),
                    rrb.StateTimelineView(origin="status", name="node status", defaults=[
                        rr.StateConfiguration(values=list(STATUS_NAMES), colors=STATUS_RGB)]),
                ),
                rrb.TimeSeriesView(origin="reward", name="reward"),
                row_shares=[3, 3, 1],
            ),
            column_shares=[1, 1],
        ),
        rrb.TimePanel(timeline=TIMELINE),
        collapse_panels=True,
    )


class EpisodeRecorder:
    """Writes one episode to one ``.rrd`` file (or to a stream you pass in).

    Drive it with ``reset(positions, info)`` then ``step(positions, reward, info, ...)`` per
    env step, where ``info`` is the monitor's per-node breakdown (``Monitor.info()``, which
    the envs' ``info`` carries); ``close()`` flushes and writes the file, atomically (also on
    ``with``). Until then the recording is in memory; nothing exists at ``path``. An
    unwritable ``path`` raises ``hltl_env.files.OutputError`` here, a failed write (a full
    disk) in ``close()``.

    Timelines: ``step`` is the env's step count (``info["step"]``: primitive steps, also in
    option mode, so the recording and ``hltl run`` agree); in option mode (an ``info`` with
    ``duration``, or ``decisions=True``) every row also carries ``decision``, the number of
    ``env.step`` calls. An episode closed before it ended (``abandon``, a recorder dropped
    without ``close()``) ends with an "interrupted: ..." event and the recording property
    ``episode.outcome = "interrupted"``.

    >>> import pathlib, tempfile
    >>> from hltl_env.spec import Monitor
    >>> from hltl_env.world import load_map
    >>> world = load_map("supermarket")
    >>> m, start = Monitor("opp_task2", world), [int(world.regions["dock"][0])]
    >>> m.reset(start)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "ep.rrd"
    >>> with EpisodeRecorder(world, "opp_task2", path) as rec:
    ...     rec.reset(start, m.info())
    ...     rec.step(start, m.step(start), m.info())
    >>> path.stat().st_size > 0
    True
    """

    def __init__(self, world: Any, spec: Any, path: str | Path | None = None, *,
                 episode: int = 0, trail: int = 8, recording_id: str | None = None,
                 stream: rr.RecordingStream | None = None, name: str | None = None,
                 decisions: bool | None = None):
        self.world = world
        self.spec = spec = spec if isinstance(spec, Spec) else load_spec(spec, world)
        self.episode, self.trail = int(episode), int(trail)
        self.path = Path(check_pattern(path)) if path is not None else None
        self.agents = spec.agent_ids
        self._xy = view_xy(world)
        self._colors = np.array([agent_color(i) for i in range(len(self.agents))],
                                dtype=np.uint8)
        self._node_colors = node_colors(len(spec.node_ids))
        self._decisions = decisions  # None: decided at reset (option mode: "duration")
        self._status: tuple[int, ...] | None = None  # the last logged node statuses
        self._drawn: tuple[int, ...] | None = None  # the statuses the graph shows
        self._lanes: np.ndarray | None = None  # the statuses the lanes show
        self._trails: list[list[int]] = [[] for _ in self.agents]
        self._return = 0.0
        self._t = self._d = -1
        self._outcome: str | None = None  # "success" / "violation" / "truncated" once ended
        self._closed = False
        self._owns_stream = stream is None
        self._memory: Any = None
        if stream is None:
            if self.path is not None:
                check_writable(self.path)
            rid = recording_id or f"{spec.name}-ep{self.episode}"
            stream = rr.RecordingStream(APPLICATION_ID, recording_id=rid)
            if self.path is not None:
                # not stream.save(): Rerun's file sink logs a write error and then blocks
                self._memory = stream.memory_recording()
                stream.send_blueprint(blueprint(), make_active=False, make_default=True)
            stream.send_recording_name(name or f"{spec.name} episode {self.episode}")
        self.rec = stream
        self._static_done = False
        self.flush_every = 512
        self._clear()

    # -- static --------------------------------------------------------------------------------

    def _static_items(self) -> list[tuple[str, Any]]:
        w, xy = self.world, self._xy
        items: list[tuple[str, Any]] = []
        tint = np.tile(FREE, (w.num_nodes, 1))
        for k, name in enumerate(w.region_names):
            tint[w.regions[name]] = region_color(k)
        if w.grid is not None:
            gw, gh = w.grid
            free = np.zeros((gw, gh), dtype=bool)
            cells = np.rint(w.positions).astype(int)
            free[cells[:, 0], cells[:, 1]] = True
            ox, oy = np.nonzero(~free)
            in_region = np.zeros(w.num_nodes, dtype=bool)
            for name in w.region_names:
                in_region[w.regions[name]] = True
            plain = ~in_region
            items.append(("world/map/cells", rr.Boxes2D(
                centers=xy[plain], sizes=np.full((int(plain.sum()), 2), 0.94, np.float32),
                colors=FREE, draw_order=0.0)))
            if len(ox):
                obs = np.stack([ox, (gh - 1) - oy], axis=1).astype(np.float32)
                items.append(("world/map/shelves", rr.Boxes2D(
                    centers=obs, sizes=np.ones((len(obs), 2), np.float32), colors=OBSTACLE,
                    draw_order=0.0)))
        else:
            edges = [[xy[a], xy[b]] for a, b in w.graph.edges]
            items.append(("world/map/edges", rr.LineStrips2D(edges, colors=[150, 150, 150],
                                                             radii=0.08, draw_order=0.0)))
            items.append(("world/map/nodes", rr.Points2D(
                xy, colors=tint, radii=np.where(w.corridor, 0.12, 0.4).astype(np.float32),
                draw_order=1.0)))
        for k, name in enumerate(w.region_names):
            nodes = w.regions[name]
            color = region_color(k)
            base = f"world/regions/{rr.escape_entity_path_part(name)}"
            if w.grid is not None:
                items.append((base, rr.Boxes2D(centers=xy[nodes],
                                               sizes=np.full((len(nodes), 2), 0.94, np.float32),
                                               colors=color, draw_order=0.5)))
            c = xy[nodes].mean(axis=0)
            # the name in a strong shade of the tint (the pale tint vanishes on a light chip)
            items.append((f"{base}/label", rr.Points2D(
                [c], radii=LABEL_RADIUS, colors=label_color(color), labels=[name],
                show_labels=True, draw_order=3.0)))
        items.append(("world/robots", rr.Points2D.from_fields(
            colors=self._colors, radii=0.38, labels=list(self.agents), show_labels=True,
            draw_order=5.0)))
        for i, a in enumerate(self.agents):
            items.append((f"world/trails/{rr.escape_entity_path_part(a)}",
                          rr.LineStrips2D.from_fields(colors=self._colors[i], radii=0.1,
                                                      draw_order=4.0)))
        spec = self.spec
        names = list(spec.node_ids)
        labels = node_labels(spec)
        widths = [max(1.0, 4.0 - spec.level[n]) for n in names]
        colors = self._node_colors
        # the spec tree: nodes at fixed places (levels top-down), labelled with their words;
        # their colours (status) are logged per step
        items.append(("tree", rr.GraphNodes(names, labels=[labels[n] for n in names],
                                            positions=tree_layout(spec), show_labels=True,
                                            radii=np.where([bool(spec.children[n])
                                                            for n in names], 9.0, 6.0))))
        items.append(("tree", rr.GraphEdges([(n, c) for n in names for c in spec.children[n]],
                                            graph_type=rr.GraphType.Directed)))
        # one series per node in its own colour, named by its words; a gap while inactive
        items.append(("progress", rr.SeriesLines(names=[labels[n] for n in names],
                                                 widths=widths, colors=colors)))
        for entity in ("automaton/status", "automaton/state", "automaton/distance"):
            items.append((entity, rr.SeriesLines(names=names, widths=widths, colors=colors)))
        items.append(("reward/step", rr.SeriesLines(names="reward", colors=[70, 130, 220])))
        items.append(("reward/return", rr.SeriesLines(names="return", colors=[40, 170, 70])))
        return items

    def _log_static(self) -> None:
        """Send the static map, tree and series styles: built once per (world, spec) as
        Rerun chunks and re-sent to every episode's stream (one call, ~10x cheaper than a
        ``log`` per entity)."""
        key = (id(self.world), id(self.spec), tuple(self.agents))
        hit = _STATIC_CACHE.get(key)
        if hit is None or hit[0] is not self.world or hit[1] is not self.spec:
            if len(_STATIC_CACHE) >= 8:
                _STATIC_CACHE.pop(next(iter(_STATIC_CACHE)))
            hit = _STATIC_CACHE[key] = (self.world, self.spec,
                                        [_static_chunk(e, a) for e, a in self._static_items()])
        self.rec.send_chunks(hit[2])
        self._static_done = True

    # -- per step ------------------------------------------------------------------------------
    # Steps are buffered and sent as columns (``send_columns``) on ``flush``: one call per
    # entity per flush instead of one ``log`` per entity per step, which is ~100x cheaper.
    # Events are buffered the same way (``_text``).

    def _clear(self) -> None:
        self._times: list[tuple[int, int]] = []  # (step, decision) of the world rows
        self._rows_xy: list[np.ndarray] = []
        self._rows_trail: list[list[np.ndarray]] = []
        self._rows_nodes: list[tuple[tuple[int, int], Any, Any, Any, Any]] = []
        self._rows_drawn: list[tuple[tuple[int, int], tuple[int, ...]]] = []  # status changes
        self._rows_reward: list[tuple[tuple[int, int], float]] = []
        self._rows_text: list[tuple[tuple[int, int], str, str, Any]] = []  # events
        self._rows_return: list[tuple[tuple[int, int], float]] = []

    def _index(self, when: Sequence[tuple[int, int]]) -> list[rr.TimeColumn]:
        """The time columns of rows logged at ``when`` ((step, decision) pairs)."""
        cols = [rr.TimeColumn(TIMELINE, sequence=[t for t, _ in when])]
        if self._decisions:
            cols.append(rr.TimeColumn(DECISIONS, sequence=[d for _, d in when]))
        return cols

    def _buffer_world(self, positions: Sequence[int]) -> None:
        pos = [int(p) for p in positions]
        self._times.append((self._t, self._d))
        self._rows_xy.append(self._xy[pos])
        strips = []
        for i, tr in enumerate(self._trails):
            tr.append(pos[i])
            del tr[:-self.trail - 1]
            strips.append(self._xy[tr])
        self._rows_trail.append(strips)

    def _buffer_nodes(self, info: dict[str, Any]) -> None:
        now = (self._t, self._d)
        status = info.get("node_status")
        self._rows_nodes.append((now, info.get("node_progress"), info.get("node_state"),
                                 info.get("node_distance"), status))
        if status is not None and status != self._drawn:
            self._drawn = tuple(int(s) for s in status)
            self._rows_drawn.append((now, self._drawn))

    def flush(self) -> None:
        """Send the buffered steps to the stream (``close`` calls it; so does every
        ``flush_every``-th step)."""
        rec = self.rec
        # a step cut short (Ctrl-C between two appends) may have filled some lists only
        n = min(len(self._times), len(self._rows_xy), len(self._rows_trail))
        if n:
            seq = self._index(self._times[:n])
            A = len(self.agents)
            rec.send_columns("world/robots", indexes=seq, columns=rr.Points2D.columns(
                positions=np.concatenate(self._rows_xy[:n])).partition([A] * n))
            for i, a in enumerate(self.agents):
                rec.send_columns(f"world/trails/{rr.escape_entity_path_part(a)}", indexes=seq,
                                 columns=rr.LineStrips2D.columns(
                                     strips=[row[i] for row in self._rows_trail[:n]]))
        K = len(self.spec.node_ids)
        rows = [r for r in self._rows_nodes if r[1] is not None]
        if rows:
            seq = self._index([r[0] for r in rows])
            for entity, j in (("progress", 1), ("automaton/state", 2),
                              ("automaton/distance", 3)):
                vals = np.array([r[j] for r in rows], dtype=np.float64)
                if j == 3:
                    vals[~np.isfinite(vals)] = np.nan  # a trap: a gap in the plot
                if j == 1 and rows[0][4] is not None:  # inactive: a gap, not a 0 line
                    vals[np.array([r[4] for r in rows]) == INACTIVE] = np.nan
                rec.send_columns(entity, indexes=seq, columns=rr.Scalars.columns(
                    scalars=vals.ravel()).partition([K] * len(rows)))
        rows = [r for r in self._rows_nodes if r[4] is not None]
        if rows:
            status = np.array([r[4] for r in rows], dtype=np.float64)
            rec.send_columns("automaton/status", indexes=self._index([r[0] for r in rows]),
                             columns=rr.Scalars.columns(scalars=status.ravel())
                             .partition([K] * len(rows)))
        if self._rows_drawn:
            self._send_status(self._rows_drawn)
        if self._rows_text:
            self._send_texts()
        for entity, buf in (("reward/step", self._rows_reward),
                            ("reward/return", self._rows_return)):
            if buf:
                rec.send_columns(entity, indexes=self._index([w for w, _ in buf]),
                                 columns=rr.Scalars.columns(scalars=np.array([v for _, v in buf])))
        self._clear()

    def _send_status(self, rows: list[tuple[tuple[int, int], tuple[int, ...]]]) -> None:
        """The statuses at the steps they changed: the tree's node colours, and one lane
        per node (``status/<node>``, a change per step the node's status changed)."""
        K = len(self.spec.node_ids)
        status = np.array([s for _, s in rows], dtype=np.int64)
        self.rec.send_columns("tree", indexes=self._index([w for w, _ in rows]),
                              columns=rr.GraphNodes.columns(
                                  colors=STATUS_RGB[status].reshape(-1, 3)).partition(
                                      [K] * len(rows)))
        prev = status[:1] * 0 - 1 if self._lanes is None else self._lanes[None]
        changed = np.diff(np.vstack([prev, status]), axis=0) != 0  # (rows, K)
        self._lanes = status[-1]
        for k in np.flatnonzero(changed.any(axis=0)):
            at = np.flatnonzero(changed[:, k])
            self.rec.send_columns(
                f"status/{rr.escape_entity_path_part(self.spec.node_ids[k])}",
                indexes=self._index([rows[i][0] for i in at]),
                columns=rr.StateChange.columns(state=[STATUS_NAMES[s] for s in status[at, k]]))

    def _text(self, text: str, level: str = rr.TextLogLevel.INFO, color: Any = None) -> None:
        """An event at the current step (buffered like the steps: sent on ``flush``)."""
        self._rows_text.append(((self._t, self._d), text, str(level), color))

    def _send_texts(self) -> None:
        """The buffered events as columns: one call for those with a colour of their own,
        one for the rest (Rerun colours those by level)."""
        for coloured in (True, False):
            rows = [r for r in self._rows_text if (r[3] is not None) == coloured]
            if not rows:
                continue
            cols = rr.TextLog.columns(text=[r[1] for r in rows], level=[r[2] for r in rows],
                                      **({"color": np.array([r[3][:3] for r in rows],
                                                            dtype=np.uint8)} if coloured else {}))
            self.rec.send_columns("events", indexes=self._index([r[0] for r in rows]),
                                  columns=cols)

    def _log_activity(self, status: Sequence[int] | None, start: bool) -> None:
        """DEBUG lines for the nodes whose activity changed (rule 6 of docs/semantics.md)."""
        if status is None or (not start and status == self._status):
            return  # the common case: nothing changed
        status, ids = tuple(int(s) for s in status), self.spec.node_ids
        prev, self._status = self._status, status
        if start:
            if INACTIVE in status:  # activation semantics: say what runs from letter 0
                self._text("active at start: " + ", ".join(
                    n for n, s in zip(ids, status, strict=True) if s == PENDING),
                    rr.TextLogLevel.DEBUG, STATUS_COLORS["pending"])
            return
        if prev is None or prev == status:
            return
        on = [n for n, a, b in zip(ids, prev, status, strict=True)
              if a == INACTIVE and b == PENDING]
        off = [n + ("" if a == PENDING else f" (reset, was {STATUS_NAMES[a]})")
               for n, a, b in zip(ids, prev, status, strict=True)
               if a != INACTIVE and b == INACTIVE]
        if on:
            self._text("activated: " + ", ".join(on), rr.TextLogLevel.DEBUG,
                       STATUS_COLORS["pending"])
        if off:
            self._text("deactivated: " + ", ".join(off), rr.TextLogLevel.DEBUG,
                       STATUS_COLORS["inactive"])

    def _log_events(self, info: dict[str, Any], start: bool = False) -> None:
        for node, kind in info.get("events", ()):
            if kind == "done":
                self._text(f"node {node} done", rr.TextLogLevel.INFO, STATUS_COLORS["done"])
            else:
                self._text(f"node {node} failed", rr.TextLogLevel.WARN, STATUS_COLORS["failed"])
        self._log_activity(info.get("node_status"), start)  # recomputed after the letter
        if info.get("success"):
            self._outcome = "success"
            self._text(f"success: root {self.spec.root} done at step {self._t}",
                       rr.TextLogLevel.INFO, STATUS_COLORS["done"])
        if info.get("violation"):
            self._outcome = "violation"
            self._text(f"violation: root {self.spec.root} can no longer be satisfied",
                       rr.TextLogLevel.ERROR, STATUS_COLORS["failed"])

    def reset(self, positions: Sequence[int], info: dict[str, Any] | None = None) -> None:
        """Log the static map (once) and letter 0: the start positions."""
        if not self._static_done:
            self._log_static()
        if self._t >= 0:
            self.flush()
        if self._decisions is None:  # option mode: the env's info says how long a step was
            self._decisions = info is not None and "duration" in info
        self._t = int(info["step"]) if info is not None and "step" in info else 0
        self._d, self._return, self._outcome = 0, 0.0, None
        self._trails = [[] for _ in self.agents]
        self._drawn = self._lanes = None
        self._buffer_world(positions)
        names = self.world.node_names
        self._text(f"episode {self.episode} start: " + ", ".join(
            f"{a} at {names[int(p)]}" for a, p in zip(self.agents, positions, strict=True)))
        self._status = None
        if info is not None:
            self._buffer_nodes(info)
            self._log_events(info, start=True)
        self._rows_return.append(((self._t, 0), 0.0))

    def step(self, positions: Sequence[int], reward: float, info: dict[str, Any] | None = None,
             *, invalid: Sequence[str] | dict[str, Any] = (), truncated: bool = False,
             t: int | None = None) -> None:
        """Log letter t (the positions after step t), its reward, node series and events.

        ``invalid`` lists the agents whose move this step was invalid (or maps agent -> the
        action it tried); ``t`` overrides the step number (default: ``info["step"]``, else
        previous + 1); the decision count goes up by one."""
        if self._t < 0:
            raise RuntimeError("EpisodeRecorder.step() before reset()")
        if t is None:
            t = int(info["step"]) if info is not None and "step" in info else self._t + 1
        self._t, self._d = int(t), self._d + 1
        self._buffer_world(positions)
        self._return += float(reward)
        now = (self._t, self._d)
        self._rows_reward.append((now, float(reward)))
        self._rows_return.append((now, self._return))
        for a in invalid:
            what = f" (action {invalid[a]})" if isinstance(invalid, dict) else ""
            where = self.world.node_names[int(positions[self.agents.index(a)])]
            self._text(f"invalid move: {a}{what} at {where}", rr.TextLogLevel.WARN)
        if info is not None:
            self._buffer_nodes(info)
            self._log_events(info)
        if truncated and self._outcome is None:
            self._outcome = "truncated"
            self._text(f"truncated at step {self._t}", rr.TextLogLevel.WARN)
        if len(self._times) >= self.flush_every:
            self.flush()

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def steps(self) -> int:
        """The last step logged (0 after ``reset``, -1 before)."""
        return self._t

    @property
    def ended(self) -> bool:
        """Whether the episode has ended (success, violation or truncation was logged)."""
        return self._outcome is not None

    def close(self, note: str | None = None) -> None:
        """Flush and write the file, atomically (idempotent). ``note``: a last WARN event at
        the current step (e.g. why the episode stopped early); a note that starts with
        "interrupted" marks the recording's outcome as interrupted."""
        if self._closed:
            return
        self._closed = True
        if note and self._t >= 0:
            self._text(note, rr.TextLogLevel.WARN)
            if note.startswith("interrupted"):
                self._outcome = "interrupted"
        self.flush()
        if self._t >= 0:
            self.rec.send_property("episode", rr.AnyValues(
                outcome=self._outcome or "stopped", steps=self._t,
                **({"decisions": self._d} if self._decisions else {})))
        if not self._owns_stream:
            self.rec.flush()
            return
        data = self._memory.drain_as_bytes() if self._memory is not None else None
        self.rec.disconnect()
        self._memory = None
        if data is not None and self.path is not None:
            write_bytes_atomic(self.path, data)

    def abandon(self, why: str) -> None:
        """Close an episode that has not ended as interrupted: a last event
        "interrupted: <why> at step t" (a normal ``close()`` once it has ended)."""
        if self._closed:
            return
        if self._t >= 0 and self._outcome is None:
            self.close(note=f"interrupted: {why} at step {self._t}, before the episode ended")
        else:
            self.close()

    def __enter__(self) -> EpisodeRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.abandon("the recorder was dropped without close()")


def record_rollout(rollout: Any, path: str | Path, *, episode: int = 0, trail: int = 8) -> Path:
    """Write a ``Rollout`` (``viz.replay`` of planner paths) to ``path``; returns the path."""
    path = Path(path)
    with EpisodeRecorder(rollout.world, rollout.spec, path, episode=episode, trail=trail,
                         name=f"{rollout.name} (plan)") as rec:
        rec.reset(rollout.positions[0], rollout.info(0))
        for t in range(1, rollout.steps + 1):
            bad = [a for s, a, _, _ in rollout.invalid if s == t]
            rec.step(rollout.positions[t], float(rollout.rewards[t]), rollout.info(t),
                     invalid=bad)
    return path


def record_paths(spec: Any, world: Any, paths: Any, path: str | Path, *,
                 reward: str = "progress", trail: int = 8, semantics: str = "activation") -> Any:
    """Planner paths -> monitor replay (under ``semantics``) -> ``.rrd`` file; returns the
    ``Rollout``."""
    rollout = replay(spec, world, paths, reward=reward, semantics=semantics)
    record_rollout(rollout, path, trail=trail)
    return rollout


# -- wrappers and the render hook --------------------------------------------------------------

DEFAULT_PATH = "recordings/{spec}-ep{episode}.rrd"


def _invalid_agents(agents: Sequence[str], flags: Any) -> list[str]:
    if flags is None:
        return []
    return [a for a, bad in zip(agents, np.asarray(flags, dtype=bool).ravel(), strict=False)
            if bad]


class _EpisodeFiles:
    """One ``EpisodeRecorder`` per episode, file names from ``episode_path``: what both
    recording wrappers share."""

    def _init_files(self, env: Any, path: str | Path, trail: int) -> None:
        base = env.unwrapped
        self.world, self.hltl_spec = base.world, base.hltl_spec
        self.path, self.trail = check_pattern(path), int(trail)  # a bad name fails here
        self.episode = -1
        self.paths: list[Path] = []
        self.recorder: EpisodeRecorder | None = None

    def start(self, positions: Any, info: Any) -> None:
        """Close the running episode's file (interrupted if it had not ended) and open the
        next one at ``positions``."""
        self.finish("the env was reset")
        self.episode += 1
        p = episode_path(self.path, self.episode, self.hltl_spec.name)
        self.paths.append(p)
        self.recorder = EpisodeRecorder(self.world, self.hltl_spec, p, episode=self.episode,
                                        trail=self.trail)
        self.recorder.reset(positions, info)

    def finish(self, why: str = "the env was closed") -> None:
        """Close the running episode's file; one that has not ended is marked interrupted
        (``EpisodeRecorder.abandon``)."""
        if self.recorder is not None:
            self.recorder.abandon(why)


class RerunRecorder(_EpisodeFiles, gym.Wrapper):
    """Gymnasium wrapper: records every episode of a ``HLTLMarket-v0`` env to its own file.

    ``path`` may hold ``{episode}`` and ``{spec}``; without ``{episode}``, episode 0 writes
    ``path`` and episode k writes ``<stem>-ep<k>.rrd`` (``episode_path``). ``paths`` lists the
    files written so far.

    >>> import pathlib, tempfile
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "run.rrd"
    >>> env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task2"), out)
    >>> _ = env.reset(seed=0)
    >>> _ = env.step(env.action_space.sample())
    >>> env.close()
    >>> [p.name for p in env.paths]
    ['run.rrd']
    """

    def __init__(self, env: gym.Env, path: str | Path = DEFAULT_PATH, *, trail: int = 8):
        super().__init__(env)
        self._init_files(env, path, trail)

    def reset(self, **kwargs: Any):
        obs, info = self.env.reset(**kwargs)
        self.start(self.env.unwrapped.positions, info)
        return obs, info

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self.recorder is not None:
            self.recorder.step(self.env.unwrapped.positions, float(reward), info,
                               invalid=_invalid_agents(self.hltl_spec.agent_ids,
                                                       info.get("invalid_move")),
                               truncated=bool(truncated))
            if terminated or truncated:
                self.recorder.close()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self.finish()
        self.recorder = None
        super().close()


class ParallelRerunRecorder(_EpisodeFiles, BaseParallelWrapper):
    """PettingZoo wrapper (parallel API): the same recordings as ``RerunRecorder``.

    The team reward is logged once per step (every agent receives the same value);
    ``infos[agent]["invalid_move"]`` marks invalid moves.
    """

    def __init__(self, env: Any, path: str | Path = DEFAULT_PATH, *, trail: int = 8):
        super().__init__(env)
        self._init_files(env, path, trail)

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, infos = self.env.reset(seed=seed, options=options)
        self.start(self.env.unwrapped.positions, next(iter(infos.values()), None))
        return obs, infos

    def step(self, actions: dict):
        obs, rewards, terms, truncs, infos = self.env.step(actions)
        if self.recorder is not None:
            agents = self.hltl_spec.agent_ids
            info = next(iter(infos.values()), {})
            reward = float(next(iter(rewards.values()), 0.0))
            bad = [a for a in agents if infos.get(a, {}).get("invalid_move")]
            truncated = any(truncs.values()) and not any(terms.values())
            self.recorder.step(self.env.unwrapped.positions, reward, info, invalid=bad,
                               truncated=truncated)
            if any(terms.values()) or any(truncs.values()):
                self.recorder.close()
        return obs, rewards, terms, truncs, infos

    def close(self) -> None:
        self.finish()
        self.recorder = None
        self.env.close()


class RerunRenderer:
    """The ``render_mode="rerun"`` renderer: each ``env.render()`` logs the current step.

    A frame with ``t == 0`` starts a new episode, written to a new file (``episode_path``)
    once its first step is rendered -- an episode that never steps (such as the one Gymnasium's
    ``check_env`` renders) writes nothing. Call ``render()`` after ``reset()`` and after every
    ``step()``; a skipped call leaves a gap, the next one logs at its own step. Invalid moves
    appear in the log when the frame carries them (``frame.invalid``); ``RerunRecorder`` always
    sees them. Pass your own instance to choose the file: ``gym.make("HLTLMarket-v0",
    render_mode="rerun", renderer=RerunRenderer("out/ep{episode}.rrd"))``.
    """

    def __init__(self, path: str | Path = DEFAULT_PATH, *, trail: int = 8,
                 decisions: bool | Callable[[], bool] = False):
        self.path, self.trail = check_pattern(path), int(trail)
        # option mode (a frame per decision): a ``decision`` timeline too; a callable is
        # asked when an episode's file opens (the built-in mode asks its env)
        self.decisions = decisions
        self.episode = -1
        self.paths: list[Path] = []
        self.recorder: EpisodeRecorder | None = None
        self._pending: tuple[Any, dict[str, Any]] | None = None  # reset frame, not yet written
        self._last_t = -1

    @staticmethod
    def _info(frame: Any) -> dict[str, Any]:
        return {"node_state": frame.node_state, "node_distance": frame.node_distance,
                "node_status": frame.node_status, "node_progress": frame.node_progress,
                "events": frame.events, "success": frame.success,
                "violation": frame.violation}

    def render(self, frame: Any) -> None:
        if frame.t == 0:
            if self._last_t == 0:
                return  # render() twice after the same reset
            if self.recorder is not None:
                self.recorder.abandon("the env was reset")
                self.recorder = None
            self._pending, self._last_t = (frame, self._info(frame)), 0
            return
        if frame.t <= self._last_t:
            return
        if self.recorder is None:
            self.episode += 1
            p = episode_path(self.path, self.episode, frame.spec.name)
            self.paths.append(p)
            self.recorder = EpisodeRecorder(frame.world, frame.spec, p, episode=self.episode,
                                            trail=self.trail,
                                            decisions=bool(self.decisions() if callable(
                                                self.decisions) else self.decisions))
            if self._pending is not None:
                first, info = self._pending
                self.recorder.reset(first.positions, info)
            else:  # first render() mid-episode: start the file here
                self.recorder.reset(frame.positions, None)
            self._pending = None
        self._last_t = frame.t
        bad = _invalid_agents(frame.agent_ids, getattr(frame, "invalid", None))
        truncated = frame.t >= frame.max_steps and not (frame.success or frame.violation)
        self.recorder.step(frame.positions, float(frame.reward), self._info(frame),
                           invalid=bad, truncated=truncated, t=frame.t)

    def close(self) -> None:
        if self.recorder is not None:
            self.recorder.abandon("the env was closed")
            self.recorder = None
