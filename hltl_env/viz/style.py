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
# candidates for the first node series colours (``node_colors``), in order: tab10 without its
# grey (grey reads as "inactive" beside the status colours), then Kelly's colours of maximum
# contrast; a candidate too close to one already taken is skipped
NODE_COLORS = np.array([
    [31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
    [140, 86, 75], [227, 119, 194], [188, 189, 34], [23, 190, 207], [57, 59, 121],
    [243, 195, 0], [135, 86, 146], [161, 202, 241], [190, 0, 50], [194, 178, 128],
    [0, 136, 86], [230, 143, 172], [0, 103, 165], [249, 147, 121], [96, 78, 151],
    [246, 166, 0], [179, 68, 108], [220, 211, 0], [136, 45, 23], [141, 182, 0],
    [101, 69, 34], [226, 88, 34], [43, 61, 38],
], dtype=np.uint8)
GOLDEN = 0.6180339887498949  # hue step beyond the table: well spread for any count
FAR = 70  # the L1 distance (RGB) the first colours keep from each other and from grey,
FAR_TRIES = 300  # ... among this many candidates; after them only sameness is ruled out
_NODE_COLORS: list[tuple[int, int, int]] = []  # the colours built so far (a stable prefix)
_TRIED = [0]  # candidates looked at so far


def region_color(k: int) -> np.ndarray:
    """Colour of the k-th region of a map (in ``world.region_names`` order)."""
    return REGION_COLORS[k % len(REGION_COLORS)]


def agent_color(i: int) -> np.ndarray:
    """Colour of the i-th agent (in ``spec.agent_ids`` order)."""
    return AGENT_COLORS[i % len(AGENT_COLORS)]


def node_colors(count: int) -> np.ndarray:
    """(count, 3) uint8: one colour per spec node (``spec.node_ids`` order), all different.

    The first few dozen are at least ``FAR`` apart (and from the inactive grey): the table,
    then hues a golden-ratio step apart at three shades, each kept if it is far from those
    taken. After ``FAR_TRIES`` candidates the hues go on and only sameness is ruled out (a colour that rounds onto one in use is darkened a step), so a
    10,000-node spec still gets ``count`` distinct colours. ``node_colors(k)`` is a prefix of
    ``node_colors(k + 1)``: a node keeps its colour."""
    import colorsys

    out = _NODE_COLORS
    seen = set(out)
    grey = tuple(int(v) for v in STATUS_COLORS["inactive"])
    table = [tuple(int(v) for v in c) for c in NODE_COLORS]
    k = _TRIED[0]  # the candidates continue where the last call stopped
    while len(out) < count:
        if k < len(table):
            c = table[k]
        else:
            j = k - len(table)
            h, shade = (j * GOLDEN) % 1.0, j % 3
            c = tuple(int(round(255 * v)) for v in colorsys.hsv_to_rgb(
                h, (0.85, 0.6, 0.95)[shade], (0.85, 0.65, 0.5)[shade]))
        k = _TRIED[0] = k + 1
        if k <= FAR_TRIES and min(sum(abs(a - b) for a, b in zip(c, d, strict=True))
                                  for d in [*out, grey]) < FAR:
            continue
        while c in seen:  # rounding collision: one step darker (there is always room)
            c = (max(c[0] - 1, 0), max(c[1] - 1, 0), (c[2] - 1) % 256)
        seen.add(c)
        out.append(c)
    return np.array(out[:count], dtype=np.uint8).reshape(count, 3)


def node_color(k: int) -> np.ndarray:
    """Colour of the k-th spec node (in ``spec.node_ids`` order): ``node_colors(k + 1)[k]``."""
    return node_colors(k + 1)[k]


def label_color(rgb: np.ndarray) -> np.ndarray:
    """The text colour of a region's name in the recordings: the tint's hue, saturated, at
    the luminance that reads on both of Rerun's label chips.

    Rerun draws a label in its point's colour on a chip of the theme's colour: dark in the
    dark theme, light in the light one. The pale tints of ``REGION_COLORS`` vanish on the
    light chip. A luminance of ~0.22 gives a contrast of >= 3.3 on both (``LABEL_CHIPS``;
    no single colour does better on both)."""
    import colorsys

    r, g, b = (float(v) / 255.0 for v in np.asarray(rgb)[:3])
    h, sat, _ = colorsys.rgb_to_hsv(r, g, b)
    sat = 0.0 if sat < 0.05 else 0.9  # a grey tint stays grey
    while sat > 0 and luminance(np.array(colorsys.hsv_to_rgb(h, sat, 1.0)) * 255) < 0.22:
        sat -= 0.05  # a deep hue (violet) at full brightness is still too dark: paler
    lo, hi = 0.0, 1.0
    for _ in range(20):  # the value (brightness) at which the luminance is ~0.22
        v = (lo + hi) / 2
        c = np.array(colorsys.hsv_to_rgb(h, sat, v)) * 255
        lo, hi = (v, hi) if luminance(c) < 0.22 else (lo, v)
    return np.rint(np.array(colorsys.hsv_to_rgb(h, sat, lo)) * 255).astype(np.uint8)


# about the chips Rerun draws labels on (dark and light theme)
LABEL_CHIPS = (np.array([38, 40, 44], dtype=np.uint8), np.array([238, 238, 238], dtype=np.uint8))


def luminance(rgb: np.ndarray) -> float:
    """WCAG relative luminance of an sRGB colour (0 black .. 1 white)."""
    c = np.asarray(rgb, dtype=np.float64)[:3] / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(lin @ np.array([0.2126, 0.7152, 0.0722]))


def contrast(a: np.ndarray, b: np.ndarray) -> float:
    """WCAG contrast ratio of two colours (1 .. 21; text wants >= 4.5)."""
    la, lb = sorted((luminance(a), luminance(b)), reverse=True)
    return (la + 0.05) / (lb + 0.05)


def hex_color(rgb: np.ndarray) -> str:
    return "#" + "".join(f"{int(v):02x}" for v in rgb[:3])
