"""Progress plots and planner-path replay."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.errors import HLTLError
from hltl_env.spec import Monitor
from hltl_env.viz.plot import plot_progress
from hltl_env.viz.rollout import replay
from hltl_env.world import load_map


@pytest.fixture(scope="module")
def world():
    return load_map("supermarket_regions")


def _walk(world, *regions):
    """A path through the given regions' first nodes along shortest paths."""
    import networkx as nx

    nodes = [world.regions[r][0] for r in regions]
    path = [int(nodes[0])]
    for a, b in zip(nodes, nodes[1:], strict=False):
        path += [int(v) for v in nx.shortest_path(world.graph, int(a), int(b))[1:]]
    return path


def test_replay_matches_a_monitor_driven_by_hand(world):
    path = _walk(world, "dock", "furniture", "outdoor", "health", "grocery", "electronics",
                 "pet", "packing", "dock")
    ro = replay("opp_task2", world, {"r1": path})
    m = Monitor("opp_task2", world)
    m.reset([path[0]])
    rewards = [0.0] + [m.step([v]) for v in path[1:ro.steps + 1]]
    assert ro.success == m.success and ro.done_step == m.done_step
    np.testing.assert_allclose(ro.rewards, rewards)
    np.testing.assert_allclose(ro.progress[-1], m.progress)
    assert ro.makespan == m.done_step["t1"] == ro.steps
    assert ro.info(ro.steps)["success"] and not ro.info(0)["success"]


def test_replay_needs_a_path_for_every_agent(world):
    with pytest.raises(HLTLError, match="missing"):
        replay("opp_task1", world, {"r1": [0]})


def test_plot_progress_writes_a_png(tmp_path, world):
    path = _walk(world, "dock", "furniture", "outdoor", "packing")
    ro = replay("opp_task2", world, {"r1": path}, stop_at_end=False)
    out = plot_progress([ro, ro], tmp_path / "sub" / "p.png", title="t")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


# -- activation semantics: inactive nodes are hatched grey --------------------------------------

def test_plot_shows_inactive_nodes_grey_and_hatched(world, hand_specs):
    from hltl_env.viz.plot import _cells, inactive_runs, progress_figure
    from hltl_env.viz.style import STATUS_COLORS
    from tests.viz.hand import walk

    path = walk(world, "dock", "furniture", "outdoor")
    ro = replay(hand_specs["seq"], world, {"r1": path})
    k = ro.spec.node_ids.index("t1_2")
    waited = ro.done_step["t1_1"]  # t1_2 is inactive until t1_1 is done, then runs
    assert inactive_runs(ro) == [(k, 0, waited - 1)]
    cells = _cells(ro)
    np.testing.assert_array_equal(cells[k, :waited], np.tile(STATUS_COLORS["inactive"],
                                                             (waited, 1)))
    assert not (cells[:, waited:] == STATUS_COLORS["inactive"]).all(axis=-1).any()
    fig = progress_figure([ro, replay(hand_specs["seq"], world, {"r1": path},
                                      semantics="event")])
    act, ev = fig.axes[:2]
    hatched = [p for p in act.patches if p.get_gid() == "inactive"]
    assert len(hatched) == 1 and hatched[0].get_hatch()
    assert hatched[0].get_x() == -0.5 and hatched[0].get_width() == waited
    assert hatched[0].get_y() == k - 0.5
    assert not [p for p in ev.patches if p.get_gid() == "inactive"]  # event: nothing waits
    assert "event semantics" in ev.get_title(loc="left")
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "inactive" in labels


def test_inactive_runs_split_at_every_reactivation():
    from types import SimpleNamespace

    from hltl_env.viz.plot import inactive_runs

    status = [["pending", "inactive"], ["inactive", "inactive"], ["pending", "pending"],
              ["inactive", "done"], ["inactive", "done"]]
    assert inactive_runs(SimpleNamespace(status=status)) == [(0, 1, 1), (0, 3, 4), (1, 0, 1)]
