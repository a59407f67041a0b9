"""The shared palette: node series colours for any spec size, readable region labels."""

from __future__ import annotations

import itertools

import numpy as np

from hltl_env.viz.style import (
    LABEL_CHIPS,
    REGION_COLORS,
    STATUS_COLORS,
    contrast,
    label_color,
    node_color,
    node_colors,
)


def test_node_colours_are_all_different_for_any_count():
    for k in (1, 18, 20, 21, 100, 3000):
        c = node_colors(k)
        assert c.shape == (k, 3) and c.dtype == np.uint8
        assert len({tuple(x) for x in c}) == k
    assert (node_colors(30)[:18] == node_colors(18)).all()  # a prefix: stable per node
    assert tuple(node_color(24)) == tuple(node_colors(30)[24])


def test_the_first_colours_are_far_apart_and_not_the_inactive_grey():
    c = node_colors(40).astype(int)  # opp_task1 has 18 nodes, the sampled specs up to ~30
    gaps = [np.abs(a - b).sum() for a, b in itertools.combinations(c, 2)]
    assert min(gaps) >= 60  # distinct to the eye, not one step apart
    grey = STATUS_COLORS["inactive"].astype(int)
    assert min(np.abs(c - grey).sum(axis=1)) >= 60


def test_region_label_colours_read_on_both_viewer_themes():
    for tint in REGION_COLORS:
        c = label_color(tint)
        assert min(contrast(c, chip) for chip in LABEL_CHIPS) >= 3.3, tint
    # the pale tints themselves do not (they were the faint labels)
    assert max(contrast(t, LABEL_CHIPS[1]) for t in REGION_COLORS) < 2.5
