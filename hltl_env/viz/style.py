"""Colours shared by the Rerun recordings, the ``rgb_array`` frames and the plots.

One palette everywhere, so robot ``r2`` is the same blue in the viewer, in a video and in a PNG.
"""

from __future__ import annotations

import numpy as np

# soft tints for regions (tab10-like, lightened), saturated colours for robots
REGION_COLORS = np.array([
    [140, 200, 120], [240, 150, 150], [150, 190, 230], [245, 200, 120], [200, 165, 135],
    [190, 160, 225], [170, 170, 170], [235, 170, 215], [190, 215, 110], [120, 210, 210],
], dtype=np.uint8)
AGENT_COLORS = np.array([
    [214, 39, 40], [31, 90, 200], [44, 160, 44], [255, 127, 14], [148, 60, 190],
    [23, 170, 190], [140, 86, 75], [227, 80, 180], [90, 90, 90], [170, 170, 20],
], dtype=np.uint8)
FREE = np.array([236, 236, 236], dtype=np.uint8)
OBSTACLE = np.array([70, 70, 78], dtype=np.uint8)
EDGE = np.array([150, 150, 150], dtype=np.uint8)
BACKGROUND = np.array([255, 255, 255], dtype=np.uint8)
# per node status (``hltl_env.spec.STATUS_NAMES``): an inactive node (activation semantics: its
# parent does not need it yet, or any more) is a neutral grey everywhere, drawn hatched/striped
# where there is room, so it never reads as "pending with no progress" (a pale blue)
STATUS_COLORS = {"pending": np.array([70, 130, 220], dtype=np.uint8),
                 "done": np.array([40, 170, 70], dtype=np.uint8),
                 "failed": np.array([220, 50, 50], dtype=np.uint8),
                 "inactive": np.array([165, 165, 165], dtype=np.uint8)}
INACTIVE = STATUS_COLORS["inactive"]
# one colour per spec node (``spec.node_ids`` order) for the recordings' time series
NODE_COLORS = np.array([
    [31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
    [140, 86, 75], [227, 119, 194], [188, 189, 34], [23, 190, 207], [57, 59, 121],
    [173, 73, 74], [99, 121, 57], [206, 109, 189], [231, 186, 82], [82, 84, 163],
], dtype=np.uint8)


def region_color(k: int) -> np.ndarray:
    """Colour of the k-th region of a map (in ``world.region_names`` order)."""
    return REGION_COLORS[k % len(REGION_COLORS)]


def agent_color(i: int) -> np.ndarray:
    """Colour of the i-th agent (in ``spec.agent_ids`` order)."""
    return AGENT_COLORS[i % len(AGENT_COLORS)]


def node_color(k: int) -> np.ndarray:
    """Colour of the k-th spec node (in ``spec.node_ids`` order) in time-series plots."""
    return NODE_COLORS[k % len(NODE_COLORS)]


def hex_color(rgb: np.ndarray) -> str:
    return "#" + "".join(f"{int(v):02x}" for v in rgb[:3])
