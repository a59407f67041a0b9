"""Seeing what happened: Rerun recordings (``.rrd``), ``rgb_array`` frames and progress plots.

Importing this package registers two render modes with the environments (through
``hltl_env.envs.render.register_renderer``, since envs sit below viz and cannot import it):
``render_mode="rgb_array"`` (``RgbRenderer``) and ``render_mode="rerun"`` (``RerunRenderer``,
one ``.rrd`` per episode under ``recordings/`` unless you pass ``renderer=RerunRenderer(path)``).
Rerun and matplotlib load lazily, so ``import hltl_env.viz`` stays cheap.

viz never imports ``planning`` or ``nl``: planner paths reach it as plain per-agent node lists
(``replay``, ``record_paths``).
"""

from __future__ import annotations

import contextlib
import weakref
from typing import Any

from hltl_env.envs.render import register_renderer
from hltl_env.viz.render import FrameRenderer, MapRenderer, RgbRenderer

__all__ = ["FrameRenderer", "MapRenderer", "RgbRenderer", "register_render_modes"]

_LAZY = {
    "EpisodeRecorder": "hltl_env.viz.rerun", "RerunRecorder": "hltl_env.viz.rerun",
    "ParallelRerunRecorder": "hltl_env.viz.rerun", "RerunRenderer": "hltl_env.viz.rerun",
    "record_rollout": "hltl_env.viz.rerun", "record_paths": "hltl_env.viz.rerun",
    "Rollout": "hltl_env.viz.rollout", "replay": "hltl_env.viz.rollout",
    "plot_progress": "hltl_env.viz.plot",
}
__all__ += sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'hltl_env.viz' has no attribute {name!r}")


def _rgb_factory(env: Any) -> RgbRenderer:
    return RgbRenderer()


def _rerun_factory(env: Any) -> Any:
    from hltl_env.viz.rerun import RerunRenderer

    ref = weakref.ref(env)  # the env builds its renderer before its core: asked later

    def option_mode() -> bool:  # then a frame is a decision: both timelines
        return bool(getattr(getattr(ref(), "core", None), "options", False))

    return RerunRenderer(decisions=option_mode)


def register_render_modes() -> None:
    """Register ``rgb_array`` and ``rerun`` with the envs (done on import; idempotent)."""
    register_renderer("rgb_array", _rgb_factory)
    register_renderer("rerun", _rerun_factory)


with contextlib.suppress(ImportError):  # envs not importable: frames still work
    register_render_modes()
