"""Rendering: the built-in ansi text, and the hook other render modes plug into."""

from __future__ import annotations

import numpy as np
import pytest

from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv, parallel_env, register_renderer
from hltl_env.envs import render as render_module
from hltl_env.errors import HLTLError
from tests.envs.scripted import UNLIMITED, core, run_phases


def test_ansi_shows_the_grid_the_robots_and_the_node_table():
    # (two robots on one cell: the grid without capacities)
    env = HLTLMarketEnv(core=core("opp_task1", UNLIMITED), render_mode="ansi")
    env.reset(seed=0, options={"start": {"r1": "3,2", "r2": "4,2", "r3": "3,2"}})
    text = env.render()
    lines = text.splitlines()
    assert lines[0].startswith("opp_task1 on supermarket  step 0/500")
    grid = lines[1:16]
    assert all(len(row) == 40 for row in grid)
    assert grid[14 - 2][3] == "*" and grid[14 - 2][4] == "2"  # y grows upward
    assert grid[14 - 10][6] == "#"  # a shelf
    assert all(n in text for n in env.hltl_spec.node_ids) and "pending" in text


def test_ansi_names_every_status_inactive_included():
    env = HLTLMarketEnv(core=core("seq"), render_mode="ansi")
    env.reset(seed=0)
    row = {line.split()[0]: line.split()[1] for line in env.render().splitlines()
           if line.strip().startswith("t1")}
    assert row["t1_1"] == "pending" and row["t1_2"] == "inactive"
    run_phases(env, [{"r1": "grocery"}])
    row = {line.split()[0]: line.split()[1] for line in env.render().splitlines()
           if line.strip().startswith("t1")}
    assert row["t1_1"] == "done" and row["t1_2"] == "pending"


def test_ansi_on_a_graph_map_lists_the_robots():
    e = parallel_env(core=core("opp_task2", "supermarket_regions"), render_mode="ansi")
    e.reset(seed=0)
    text = e.render()
    assert "r1" in text and "region dock" in text and "t1_1_1_1" in text


def test_vector_env_renders_every_sub_env():
    vec = HLTLMarketVectorEnv(num_envs=3, core=core("opp_task2"), render_mode="ansi")
    vec.reset(seed=0)
    frames = vec.render()
    assert len(frames) == 3 and all(f.startswith("opp_task2") for f in frames)


class Recorder:
    def __init__(self, env=None):
        self.frames, self.closed = [], False

    def render(self, frame):
        self.frames.append(frame)
        return np.zeros((2, 2, 3), dtype=np.uint8)

    def close(self):
        self.closed = True


def test_a_renderer_object_receives_frames():
    rec = Recorder()
    env = HLTLMarketEnv(core=core("opp_task1"), render_mode="rgb_array", renderer=rec)
    env.reset(seed=0)
    env.step(np.array([1, 0, 0]))
    assert env.render().shape == (2, 2, 3)
    f = rec.frames[-1]
    assert f.t == 1 and f.positions == tuple(env.positions) and f.node_ids[0] == "t1"
    env.close()
    env.close()
    assert rec.closed


def test_registered_render_modes_become_available_to_every_env(monkeypatch):
    monkeypatch.setattr(render_module, "_FACTORIES", {})
    modes_before = list(render_module.RENDER_MODES)
    try:
        register_renderer("test_mode", Recorder)
        assert "test_mode" in HLTLMarketEnv.metadata["render_modes"]
        env = HLTLMarketEnv(core=core("opp_task1"), render_mode="test_mode")
        env.reset(seed=0)
        assert env.render().shape == (2, 2, 3)
    finally:
        render_module.RENDER_MODES[:] = modes_before
    with pytest.raises(HLTLError, match="unknown render_mode 'movie'"):
        HLTLMarketEnv(core=core("opp_task1"), render_mode="movie")
    with pytest.raises(HLTLError, match="built in"):
        register_renderer("ansi", Recorder)
