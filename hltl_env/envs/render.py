"""Rendering: ``"ansi"`` and ``"human"`` here; other modes plug in from above (``viz/``) through
a registry.

- ``"ansi"``: ``render()`` returns the text picture (``ansi(frame)``).
- ``"human"``: the same picture printed to stdout; the joint and parallel envs print it at every
  ``reset`` and ``step`` (Gymnasium's convention for ``"human"``), ``render()`` prints it again
  and returns None. There is no window: the package draws images only through ``viz/``.

Envs sit below ``viz/`` and must not import it, so the hook points up by registration instead:

- ``Frame``: a plain snapshot of one env at one step (world, agents, positions, per-node arrays).
  Every env has ``frame()``; a renderer needs nothing else.
- ``register_renderer(mode, factory)``: ``factory(env) -> renderer`` with ``renderer.render(frame)``
  (returning what Gymnasium expects for that mode: an RGB array for ``"rgb_array"``, ``None`` for
  a streaming mode such as ``"rerun"``) and optionally ``renderer.close()``. Registering adds the
  mode to ``RENDER_MODES``, the list every env class's ``metadata["render_modes"]`` is.
- ``renderer=``: any env also takes a renderer object directly (used for every mode but
  ``"ansi"``), for one-off renderers that are not registered.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from hltl_env.errors import HLTLError

BUILT_IN_MODES = ("ansi", "human")
RENDER_MODES: list[str] = list(BUILT_IN_MODES)
_FACTORIES: dict[str, Callable[[Any], Any]] = {}


@dataclass(frozen=True)
class Frame:
    """What a renderer sees of one env at one step (per-node tuples in ``node_ids`` order)."""

    world: Any
    spec: Any
    agent_ids: tuple[str, ...]
    positions: tuple[int, ...]
    node_ids: tuple[str, ...]
    node_state: tuple[int, ...]
    node_status: tuple[int, ...]
    node_distance: tuple[float, ...]
    node_progress: tuple[float, ...]
    events: tuple[tuple[str, str], ...]
    t: int
    max_steps: int
    reward: float
    success: bool
    violation: bool


class Renderer(Protocol):
    def render(self, frame: Frame) -> Any: ...


def register_renderer(mode: str, factory: Callable[[Any], Renderer]) -> None:
    """Make ``render_mode=mode`` available on every market env (``factory(env)`` per env)."""
    if mode in BUILT_IN_MODES:
        raise HLTLError(f"render mode {mode!r} is built in and cannot be replaced")
    _FACTORIES[mode] = factory
    if mode not in RENDER_MODES:
        RENDER_MODES.append(mode)


def make_renderer(env: Any, mode: str | None, renderer: Any = None) -> Any:
    """The renderer an env uses for ``mode`` (``None`` for the built-in modes and for no
    rendering); ``HLTLError`` for an unknown mode or a renderer without ``render(frame)``."""
    if renderer is not None and not callable(getattr(renderer, "render", None)):
        raise HLTLError(f"renderer {type(renderer).__name__} {renderer!r:.60} has no "
                        "render(frame) method")
    if mode is not None and not isinstance(mode, str):
        raise HLTLError(f"render_mode must be None or a string (available: "
                        f"{', '.join(RENDER_MODES)}), got {type(mode).__name__} {mode!r:.60}")
    if mode is None or (mode in BUILT_IN_MODES and renderer is None):
        return None
    if renderer is not None:
        return renderer
    if mode not in _FACTORIES:
        raise HLTLError(f"unknown render_mode {mode!r} (available: {', '.join(RENDER_MODES)}; "
                        "'rgb_array' and 'rerun' need hltl_env.viz imported)")
    return _FACTORIES[mode](env)


def render_frame(frame: Frame, mode: str | None, renderer: Any) -> Any:
    """Dispatch one render call."""
    if renderer is not None:
        return renderer.render(frame)
    if mode == "ansi":
        return ansi(frame)
    if mode == "human":
        sys.stdout.write(ansi(frame))
        sys.stdout.flush()
    return None


class RendererState:
    """Pickling and deep-copying of an env with a renderer.

    A renderer built from a registered factory may hold what cannot be copied (a Rerun
    recording stream, an open figure): the copy leaves it out and builds its own on load. A
    ``renderer=`` object passed in by the user is copied with the env.
    """

    render_mode: str | None
    _renderer: Any
    _renderer_given: bool

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        if not state.get("_renderer_given", True) and state.get("_renderer") is not None:
            state["_renderer"] = None
            state["_rebuild_renderer"] = True
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        rebuild = state.pop("_rebuild_renderer", False)
        self.__dict__.update(state)
        if rebuild:
            self._renderer = make_renderer(self, self.render_mode)


def close_renderer(renderer: Any) -> None:
    close = getattr(renderer, "close", None)
    if callable(close):
        close()


def _region_chars(names: tuple[str, ...]) -> dict[str, str]:
    """One distinct lower-case letter per region: its first free letter, else any free one."""
    used, out = {"x"}, {}
    for r in names:
        pick = next((c for c in r.lower() if c.isalpha() and c not in used), None)
        if pick is None:
            pick = next(c for c in "abcdefghijklmnopqrstuvwyz" if c not in used)
        used.add(pick)
        out[r] = pick
    return out


def _agent_char(i: int) -> str:
    return str(i + 1) if i < 9 else chr(ord("A") + i - 9)


def ansi(frame: Frame) -> str:
    """A text picture: the grid (or the agents' nodes on a graph map) and the node table."""
    w = frame.world
    lines = [f"{frame.spec.name} on {w.name}  step {frame.t}/{frame.max_steps}  "
             f"reward {frame.reward:+.3f}"
             + ("  SUCCESS" if frame.success else "") + ("  VIOLATION" if frame.violation else "")]
    chars = _region_chars(w.region_names)
    if w.grid is not None:
        W, H = w.grid
        canvas = [["#"] * W for _ in range(H)]
        for v in range(w.num_nodes):
            x, y = (int(round(c)) for c in w.positions[v])
            regs = w.regions_of(v)
            canvas[y][x] = chars[regs[0]] if regs else "."
        occupied: dict[int, list[int]] = {}
        for i, v in enumerate(frame.positions):
            occupied.setdefault(v, []).append(i)
        for v, who in occupied.items():
            x, y = (int(round(c)) for c in w.positions[v])
            canvas[y][x] = _agent_char(who[0]) if len(who) == 1 else "*"
        lines += ["".join(row) for row in reversed(canvas)]
        lines.append("legend: " + "  ".join(f"{c} {r}" for r, c in chars.items())
                     + "  # wall  1-9 robots  * several")
    lines.append("")
    for i, (a, v) in enumerate(zip(frame.agent_ids, frame.positions, strict=True)):
        regs = ",".join(w.regions_of(v)) or "-"
        lines.append(f"  {_agent_char(i)} {a:<6} at {w.node_names[v]:<14} region {regs}")
    lines.append("")
    width = max(len(n) + 2 * (frame.spec.level[n] - 1) for n in frame.node_ids)
    lines.append(f"  {'node':<{width}}  {'status':<8} {'state':>5} {'dist':>6} {'progress':>8}")
    # start-up: ``import hltl_env`` registers renderers through this module, without the spec
    # layer (numba, dd); a frame to draw means the spec layer is loaded already
    from hltl_env.spec.monitor import STATUS_NAMES as STATUS

    fired = dict(frame.events)
    for k, n in enumerate(frame.node_ids):
        name = "  " * (frame.spec.level[n] - 1) + n
        d = frame.node_distance[k]
        ds = "inf" if not np.isfinite(d) else f"{d:g}"
        mark = f"  <- {fired[n]}" if n in fired else ""
        lines.append(f"  {name:<{width}}  {STATUS[frame.node_status[k]]:<8} "
                     f"{frame.node_state[k]:>5} {ds:>6} {frame.node_progress[k]:>8.2f}{mark}")
    return "\n".join(lines) + "\n"
