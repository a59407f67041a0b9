"""``rgb_array`` frames: shape, and robots drawn on the cells where they are."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hltl_env.envs as envs
import hltl_env.viz  # noqa: F401 -- registers the render modes
from hltl_env.spec import load_spec
from hltl_env.viz.render import MapRenderer
from hltl_env.viz.style import OBSTACLE, agent_color, region_color
from hltl_env.world import load_map

envs.register_envs()


@pytest.fixture(scope="module")
def renderer(grid):
    return MapRenderer(grid, load_spec("opp_task1", grid))


def test_frame_shape_is_video_friendly(renderer, grid):
    f = renderer.frame([grid.node("3,2"), grid.node("4,2"), grid.node("5,2")])
    assert f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3
    assert f.shape[0] % 16 == 0 and f.shape[1] % 16 == 0
    assert f.shape[1] >= 40 * 16 and f.shape[0] >= 15 * 16
    assert f.shape == renderer.shape


def test_robots_are_drawn_on_their_cells(renderer, grid):
    cells = ["3,2", "20,10", "37,1"]
    f = renderer.frame([grid.node(c) for c in cells])
    for i, c in enumerate(cells):
        row, col = renderer.pixel(grid.node(c))
        assert tuple(f[row, col]) == tuple(agent_color(i)), c
    # an empty cell of a region keeps its tint; a shelf stays dark
    row, col = renderer.pixel(grid.node("2,5"))
    assert tuple(f[row + 3, col + 3]) == tuple(region_color(grid.region_names.index("dock")))
    x0, y_top = 8 + 6 * 16 + 8, 8 + (14 - 8) * 16 + 8  # shelf cell (6, 8), below the label
    assert tuple(f[y_top, x0]) == tuple(OBSTACLE)


def test_robots_sharing_a_cell_are_all_visible(renderer, grid):
    v = grid.node("3,2")
    f = renderer.frame([v, v, v])
    row, col = renderer.pixel(v)
    patch = f[row - 8:row + 8, col - 8:col + 8].reshape(-1, 3)
    colours = {tuple(p) for p in patch}
    for i in range(3):
        assert tuple(agent_color(i)) in colours


def test_frame_does_not_modify_the_background(renderer, grid):
    before = renderer.background.copy()
    renderer.frame([grid.node("3,2")] * 3, trails=[[grid.node("4,2")]] * 3)
    np.testing.assert_array_equal(before, renderer.background)


def test_graph_map_frames_draw_robots_on_nodes():
    world = load_map("supermarket_regions")
    r = MapRenderer(world, load_spec("opp_task3", world))
    nodes = [world.node("packing"), world.node("furniture.w"), world.node("dock.s")]
    f = r.frame(nodes)
    for i, v in enumerate(nodes):
        assert tuple(f[r.pixel(v)]) == tuple(agent_color(i))


def test_env_rgb_array_shows_the_envs_robots(grid):
    env = gym.make("HLTLMarket-v0", spec="opp_task3", render_mode="rgb_array", max_steps=20)
    obs, _ = env.reset(seed=7)
    rng = np.random.default_rng(0)
    frames = [env.render()]
    for _ in range(5):
        mask = obs["action_mask"].reshape(3, -1)
        obs, *_ = env.step(np.array([rng.choice(np.flatnonzero(m)) for m in mask]))
        frames.append(env.render())
    base = env.unwrapped
    rend = MapRenderer(grid, base.hltl_spec)
    f = frames[-1]
    assert f.shape == rend.shape
    counts: dict[int, int] = {}
    for v in base.positions:
        counts[v] = counts.get(v, 0) + 1
    for i, v in enumerate(base.positions):
        if counts[v] == 1:
            assert tuple(f[rend.pixel(v)]) == tuple(agent_color(i))
    env.close()


def test_rgb_array_works_with_gymnasiums_frame_collector():
    from gymnasium.wrappers import RenderCollection

    env = RenderCollection(gym.make("HLTLMarket-v0", spec="opp_task2", render_mode="rgb_array",
                                    max_steps=4))
    env.reset(seed=0)
    for _ in range(4):
        env.step(env.action_space.sample())
    frames = env.render()
    assert len(frames) == 5 and all(f.shape == frames[0].shape for f in frames)
    env.close()


# -- activation semantics: inactive nodes in the progress strip --------------------------------

def _bar_colours(f, r, node):
    row, c0, c1 = r.bar(node)
    return {tuple(p) for p in f[row:row + 6, c0:c1].reshape(-1, 3)}


def test_inactive_nodes_are_grey_stripes_in_the_strip(grid, hand_specs):
    from hltl_env.viz.render import TRACK
    from hltl_env.viz.style import STATUS_COLORS

    r = MapRenderer(grid, load_spec(hand_specs["seq"], grid))
    assert r.strip_nodes == ("t1", "t1_1", "t1_2")
    grey, blue = tuple(STATUS_COLORS["inactive"]), tuple(STATUS_COLORS["pending"])
    for status in (["pending", "done", "inactive"], [0, 1, 3]):  # names or STATUS_NAMES codes
        f = r.frame([grid.node("3,2")], None, status, [0.5, 1.0, 0.0])
        assert _bar_colours(f, r, "t1_2") == {grey, tuple(TRACK)}  # stripes, no progress
        assert _bar_colours(f, r, "t1_1") == {tuple(STATUS_COLORS["done"])}
        assert blue in _bar_colours(f, r, "t1") and grey not in _bar_colours(f, r, "t1")
    # pending with no progress yet is an empty bar, not grey
    f = r.frame([grid.node("3,2")], None, ["pending", "pending", "pending"], [0.0] * 3)
    assert _bar_colours(f, r, "t1_2") == {tuple(TRACK)}


def test_env_rgb_array_greys_the_nodes_that_wait(grid, hand_specs):
    from hltl_env.viz.style import STATUS_COLORS

    env = gym.make("HLTLMarket-v0", spec=str(hand_specs["seq"]), render_mode="rgb_array")
    _, info = env.reset(seed=0)
    f = env.render()
    r = MapRenderer(grid, env.unwrapped.hltl_spec)
    waiting = [n for n, a in zip(info["node_ids"], info["node_active"], strict=True) if not a]
    assert waiting == ["t1_2"]  # "t1_1, then t1_2" under the default activation semantics
    assert tuple(STATUS_COLORS["inactive"]) in _bar_colours(f, r, "t1_2")
    assert tuple(STATUS_COLORS["inactive"]) not in _bar_colours(f, r, "t1_1")
    env.close()
