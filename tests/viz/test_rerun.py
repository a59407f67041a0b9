"""Recordings read back with Rerun's own reader: what was logged is what the env and monitor did."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hltl_env.envs as envs
import hltl_env.viz  # noqa: F401 -- registers the render modes
from hltl_env.planning.plan import plan
from hltl_env.spec import INACTIVE
from hltl_env.viz.rerun import (
    EpisodeRecorder,
    ParallelRerunRecorder,
    RerunRecorder,
    RerunRenderer,
    episode_path,
    record_rollout,
    view_xy,
)
from hltl_env.viz.rollout import replay
from hltl_env.viz.style import node_colors
from hltl_env.world import load_map

envs.register_envs()


@pytest.fixture(scope="module")
def task2_plan(grid):
    return plan("opp_task2", grid, seed=0, budget=5)


def _planner_actions(world, path, t, v):
    """The action that moves from v to path[t+1] (0 = stay)."""
    nxt = path[min(t + 1, len(path) - 1)]
    hits = np.flatnonzero(world.neighbors[v] == nxt)
    return int(hits[0]) + 1 if nxt != v else 0


def _run_gym(env, steps, rng, plan_paths=None):
    """Step ``env`` (random valid moves, or a plan); returns positions, rewards, infos."""
    obs, info = env.reset(seed=3)
    base = env.unwrapped
    positions, rewards, infos = [base.positions], [0.0], [info]
    for t in range(steps):
        if plan_paths is not None:
            act = [_planner_actions(base.world, plan_paths[a], t, v)
                   for a, v in zip(base.agent_ids, base.positions, strict=True)]
        else:
            mask = obs["action_mask"].reshape(len(base.agent_ids), -1)
            act = [int(rng.choice(np.flatnonzero(m))) for m in mask]
        obs, r, term, trunc, info = env.step(np.array(act))
        positions.append(base.positions)
        rewards.append(float(r))
        infos.append(info)
        if term or trunc:
            break
    return positions, rewards, infos


def test_robot_positions_at_each_step_equal_the_envs(tmp_path, read_rrd, grid):
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task3", max_steps=40),
                        tmp_path / "run.rrd")
    positions, _, _ = _run_gym(env, 40, np.random.default_rng(0))
    env.close()
    rec = read_rrd(env.paths[0])
    logged = rec.series("/world/robots", "Points2D:positions")
    assert sorted(logged) == list(range(len(positions)))
    xy = view_xy(grid)
    for t in (0, 1, len(positions) // 2, len(positions) - 1):
        np.testing.assert_allclose(logged[t], xy[positions[t]])
    assert rec.static["/world/robots"]["Points2D:labels"] == ["r1", "r2", "r3"]
    trail = rec.series("/world/trails/r2", "LineStrips2D:strips")
    last = len(positions) - 1
    np.testing.assert_allclose(trail[last][0][-1], xy[positions[last][1]])
    assert len(trail[last][0]) == min(last + 1, 9)  # the short trail: 8 steps back


def test_node_done_events_appear_at_the_steps_the_monitor_reported(tmp_path, read_rrd, grid,
                                                                   task2_plan):
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task2",
                                 start={"r1": task2_plan.paths["r1"][0]}),
                        tmp_path / "plan.rrd")
    _, _, infos = _run_gym(env, 400, None, plan_paths=task2_plan.paths)
    env.close()
    monitor_done = {n: t for t, info in enumerate(infos) for n, k in info["events"]
                    if k == "done"}
    assert infos[-1]["success"]
    assert monitor_done == task2_plan.done_step
    texts = read_rrd(env.paths[0]).texts()
    logged_done = {txt.split()[1]: s for s, txt in texts if txt.endswith(" done")}
    assert logged_done == monitor_done
    success = [s for s, txt in texts if txt.startswith("success")]
    assert success == [task2_plan.makespan]


def test_reward_series_match_the_env(tmp_path, read_rrd):
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task1", max_steps=60),
                        tmp_path / "r.rrd")
    _, rewards, infos = _run_gym(env, 60, np.random.default_rng(5))
    env.close()
    rec = read_rrd(env.paths[0])
    step = rec.series("/reward/step", "Scalars:scalars")
    assert sorted(step) == list(range(1, len(rewards)))
    np.testing.assert_allclose([step[t][0] for t in sorted(step)], rewards[1:])
    ret = rec.series("/reward/return", "Scalars:scalars")
    np.testing.assert_allclose([ret[t][0] for t in sorted(ret)], np.cumsum(rewards))
    prog = rec.series("/progress", "Scalars:scalars")
    for t in (0, len(infos) - 1):  # a gap (NaN) while a node is inactive
        want = np.where(np.array(infos[t]["node_status"]) == INACTIVE, np.nan,
                        infos[t]["node_progress"])
        np.testing.assert_allclose(prog[t], want)
    state = rec.series("/automaton/state", "Scalars:scalars")
    np.testing.assert_allclose(state[len(infos) - 1], infos[-1]["node_state"])
    names = rec.static["/progress"]["SeriesLines:names"]  # "<id>: <words>"
    assert [n.split(": ")[0] for n in names] == list(infos[0]["node_ids"])


def test_violation_and_invalid_moves_are_logged(tmp_path, read_rrd, grid, hand_specs):
    import networkx as nx

    env = RerunRecorder(gym.make("HLTLMarket-v0", spec=str(hand_specs["veto"]), max_steps=200,
                                 start={"r1": "0,0"}), tmp_path / "v.rrd")
    obs, info = env.reset(seed=1)
    bad = int(np.flatnonzero(obs["action_mask"] == 0)[0])  # a move into a wall
    obs, *_, info = env.step(np.array([bad]))
    assert info["invalid_move"][0]
    # "no outdoor before furniture": walk straight to outdoor
    path = nx.shortest_path(grid.graph, grid.node("0,0"), int(grid.regions["outdoor"][0]))
    violation_at = None
    for t in range(len(path)):
        v = env.unwrapped.positions[0]
        obs, r, term, trunc, info = env.step(np.array([_planner_actions(grid, path, t, v)]))
        if term or trunc:
            violation_at = t + 2 if info["violation"] else None
            break
    env.close()
    assert violation_at is not None, "entering outdoor before furniture violates the veto"
    texts = read_rrd(env.paths[0]).texts()
    assert (1, "invalid move: r1 at 0,0") in texts
    assert any(s == violation_at and txt.startswith("violation") for s, txt in texts)
    assert any(s == violation_at and txt.endswith("failed") for s, txt in texts)
    assert texts[0][0] == 0 and texts[0][1].startswith("episode 0 start: r1 at")


def test_one_file_per_episode(tmp_path, read_rrd):
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task2", max_steps=5),
                        tmp_path / "ep.rrd")
    for _ in range(3):
        _run_gym(env, 5, np.random.default_rng(0))
    env.close()
    assert env.paths == [tmp_path / "ep.rrd", tmp_path / "ep-ep1.rrd", tmp_path / "ep-ep2.rrd"]
    ids = [read_rrd(p).recordings[0].recording_id for p in env.paths]
    assert ids == ["opp_task2-ep0", "opp_task2-ep1", "opp_task2-ep2"]
    assert episode_path("x/{spec}_{episode:02d}.rrd", 4, "t") == tmp_path.__class__("x/t_04.rrd")


def test_pettingzoo_recorder_matches_the_parallel_env(tmp_path, read_rrd, grid):
    env = ParallelRerunRecorder(envs.parallel_env(spec="opp_task3", max_steps=30),
                                tmp_path / "pz.rrd")
    obs, infos = env.reset(seed=4)
    rng = np.random.default_rng(4)
    positions, rewards = [env.unwrapped.positions], [0.0]
    while env.agents:
        actions = {a: int(rng.choice(np.flatnonzero(obs[a]["action_mask"]))) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(actions)
        positions.append(env.unwrapped.positions)
        rewards.append(float(next(iter(rew.values()))))
    env.close()
    rec = read_rrd(env.paths[0])
    logged = rec.series("/world/robots", "Points2D:positions")
    xy = view_xy(grid)
    for t in range(len(positions)):
        np.testing.assert_allclose(logged[t], xy[positions[t]])
    step = rec.series("/reward/step", "Scalars:scalars")
    np.testing.assert_allclose([v[0] for v in step.values()], rewards[1:])


def test_render_mode_rerun_writes_one_recording_per_episode(tmp_path, read_rrd, grid):
    renderer = RerunRenderer(tmp_path / "mode-{episode}.rrd")
    env = gym.make("HLTLMarket-v0", spec="opp_task2", max_steps=6, render_mode="rerun",
                   renderer=renderer)
    seen = []
    for ep in range(2):
        env.reset(seed=ep)
        env.render()
        pos = [env.unwrapped.positions]
        for _ in range(6):
            env.step(env.action_space.sample())
            env.render()
            pos.append(env.unwrapped.positions)
        seen.append(pos)
    env.close()
    assert renderer.paths == [tmp_path / "mode-0.rrd", tmp_path / "mode-1.rrd"]
    for path, pos in zip(renderer.paths, seen, strict=True):
        logged = read_rrd(path).series("/world/robots", "Points2D:positions")
        assert sorted(logged) == list(range(7))
        np.testing.assert_allclose(logged[6], view_xy(grid)[pos[6]])


def test_planner_rollout_recording_has_the_static_map(tmp_path, read_rrd, grid, task2_plan):
    ro = replay(task2_plan.spec, grid, task2_plan.paths)
    assert ro.success and ro.done_step == task2_plan.done_step
    rec = read_rrd(record_rollout(ro, tmp_path / "plan.rrd"))
    ents = rec.entities
    assert {"/world/map/cells", "/world/map/shelves", "/world/regions/dock",
            "/world/regions/packing/label"} <= ents
    assert rec.static["/world/regions/furniture/label"]["Points2D:labels"] == ["furniture"]
    n_cells = len(rec.static["/world/map/cells"]["Boxes2D:centers"])
    n_region = sum(len(rec.static[f"/world/regions/{r}"]["Boxes2D:centers"])
                   for r in grid.region_names)
    assert n_cells + n_region == grid.num_nodes
    done = {txt.split()[1]: s for s, txt in rec.texts() if txt.endswith(" done")}
    assert done == task2_plan.done_step


def test_graph_map_recording_has_nodes_and_edges(tmp_path, read_rrd):
    world = load_map("supermarket_regions")
    p = plan("opp_task2", world, seed=0, budget=5)
    ro = replay(p.spec, world, p.paths)
    rec = read_rrd(record_rollout(ro, tmp_path / "g.rrd"))
    assert len(rec.static["/world/map/edges"]["LineStrips2D:strips"]) == \
        world.graph.number_of_edges()
    assert len(rec.static["/world/map/nodes"]["Points2D:positions"]) == world.num_nodes
    logged = rec.series("/world/robots", "Points2D:positions")
    np.testing.assert_allclose(logged[ro.steps], view_xy(world)[ro.positions[-1]])


def test_replay_flags_jumps_as_invalid_moves(tmp_path, read_rrd, grid):
    a, b = grid.node("3,2"), grid.node("30,10")
    ro = replay("opp_task2", grid, {"r1": [a, a, b]}, stop_at_end=False)
    assert ro.invalid == [(2, "r1", a, b)]
    rec = read_rrd(record_rollout(ro, tmp_path / "j.rrd"))
    assert any(s == 2 and t.startswith("invalid move: r1") for s, t in rec.texts())


def test_recorder_writes_to_a_given_stream_without_a_file(tmp_path, read_rrd, grid):
    import rerun as rr

    stream = rr.RecordingStream("hltl_env_test", recording_id="mem")
    mem = stream.memory_recording()
    a, b = grid.node("3,2"), grid.node("4,2")
    with EpisodeRecorder(grid, "opp_task2", stream=stream) as rec:
        rec.reset([a], None)
        rec.step([b], 0.5, None)
    assert list(tmp_path.iterdir()) == []  # no file of its own
    (tmp_path / "mem.rrd").write_bytes(mem.drain_as_bytes())
    got = read_rrd(tmp_path / "mem.rrd")  # what went into the stream: this episode
    assert got.recordings[0].application_id == "hltl_env_test"
    assert got.recordings[0].recording_id == "mem"
    logged = got.series("/world/robots", "Points2D:positions")
    np.testing.assert_allclose(logged[0], view_xy(grid)[[a]])
    np.testing.assert_allclose(logged[1], view_xy(grid)[[b]])
    assert got.series("/reward/step", "Scalars:scalars") == {1: [0.5]}
    assert got.texts()[0] == (0, "episode 0 start: r1 at 3,2")


# -- files: written whole at close, never through Rerun's file sink --------------------------

def _start(grid, path, **kw):
    rec = EpisodeRecorder(grid, "opp_task2", path, **kw)
    rec.reset([grid.node("3,2")], None)
    rec.step([grid.node("4,2")], 0.25, None)
    return rec


def test_the_file_appears_whole_at_close(tmp_path, read_rrd, grid):
    from rerun.chunk import RrdReader

    path = tmp_path / "sub" / "ep.rrd"
    rec = _start(grid, path)
    assert list(path.parent.iterdir()) == []  # nothing half-written while the episode runs
    rec.close()
    assert list(path.parent.iterdir()) == [path]
    RrdReader(str(path)).store()  # a complete file: it has its footer
    blueprints = RrdReader(str(path)).blueprints()
    assert [b.application_id for b in blueprints] == ["hltl_env"]  # the default layout
    assert read_rrd(path).series("/reward/return", "Scalars:scalars") == {0: [0.0], 1: [0.25]}


def test_close_with_a_note_ends_the_log_with_it(tmp_path, read_rrd, grid):
    rec = _start(grid, tmp_path / "ep.rrd")
    rec.close(note="interrupted (Ctrl-C) at step 1")
    rec.close(note="ignored: already closed")
    assert read_rrd(tmp_path / "ep.rrd").texts()[-1] == (1, "interrupted (Ctrl-C) at step 1")


def test_a_step_cut_short_is_dropped_not_a_crash(tmp_path, read_rrd, grid):
    """Ctrl-C between two buffer appends: the half step is left out, the file is valid."""
    rec = _start(grid, tmp_path / "ep.rrd")
    rec._times.append(2)  # step 2 began, its positions never arrived
    rec.close()
    assert sorted(read_rrd(tmp_path / "ep.rrd").series("/world/robots",
                                                       "Points2D:positions")) == [0, 1]


def test_rerun_file_sink_is_never_used(tmp_path, grid, monkeypatch):
    """Rerun's file sink logs a write error (full disk) and then blocks: not used."""
    import rerun as rr

    def no_file_sink(*a, **k):
        raise AssertionError("RecordingStream.save called")

    monkeypatch.setattr(rr.RecordingStream, "save", no_file_sink)
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task2", max_steps=3),
                        tmp_path / "r.rrd")
    _run_gym(env, 3, np.random.default_rng(0))
    env.close()
    assert env.paths == [tmp_path / "r.rrd"] and env.paths[0].stat().st_size > 1000


def test_an_unwritable_path_fails_at_once(tmp_path, grid):
    from hltl_env.files import OutputError

    (tmp_path / "file").write_text("")
    for bad in (tmp_path, tmp_path / "file" / "x.rrd"):
        with pytest.raises(OutputError, match="cannot"):
            EpisodeRecorder(grid, "opp_task2", bad)


def test_a_full_disk_at_close_is_an_output_error_and_leaves_nothing(tmp_path, grid,
                                                                     monkeypatch):
    import errno
    import os

    import hltl_env.files as files
    from hltl_env.files import OutputError

    rec = _start(grid, tmp_path / "ep.rrd")

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, "fsync", full)
    with pytest.raises(OutputError, match="No space left on device"):
        rec.close()
    assert list(tmp_path.iterdir()) == []
    rec.close()  # closed: nothing more to do, no second error


def test_recordings_get_the_users_umask(tmp_path, grid):
    import os

    old = os.umask(0o022)
    try:
        _start(grid, tmp_path / "ep.rrd").close()
    finally:
        os.umask(old)
    assert (tmp_path / "ep.rrd").stat().st_mode & 0o777 == 0o644


def test_render_mode_rerun_writes_nothing_for_an_episode_without_steps(tmp_path):
    renderer = RerunRenderer(tmp_path / "none-{episode}.rrd")
    env = gym.make("HLTLMarket-v0", spec="opp_task2", render_mode="rerun", renderer=renderer)
    env.reset(seed=0)
    env.render()
    env.close()
    assert renderer.paths == [] and not list(tmp_path.iterdir())


# -- activation semantics: inactive nodes ------------------------------------------------------

def _packed(rgb) -> int:
    """A colour as Rerun stores it (0xRRGGBBAA)."""
    r, g, b = (int(v) for v in rgb[:3])
    return (r << 24) | (g << 16) | (b << 8) | 0xFF


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_inactive_nodes_are_grey_in_the_tree_and_a_gap_in_progress(tmp_path, read_rrd, regions,
                                                                   hand_specs, semantics):
    from hltl_env.spec import STATUS_NAMES
    from hltl_env.viz.style import STATUS_COLORS
    from tests.viz.hand import walk

    path = walk(regions, "dock", "outdoor", "furniture", "outdoor")
    ro = replay(hand_specs["seq"], regions, {"r1": path}, semantics=semantics)
    rec = read_rrd(record_rollout(ro, tmp_path / "seq.rrd"))
    status = rec.series("/automaton/status", "Scalars:scalars")
    progress = rec.series("/progress", "Scalars:scalars")
    colors = rec.latest("/tree", "GraphNodes:colors")  # logged where statuses change
    assert sorted(status) == sorted(progress) == list(range(ro.steps + 1))
    grey = _packed(STATUS_COLORS["inactive"])
    seen_inactive = 0
    for t in range(ro.steps + 1):
        assert status[t] == [STATUS_NAMES.index(s) for s in ro.status[t]]
        for k, s in enumerate(ro.status[t]):
            assert colors(t)[k] == _packed(STATUS_COLORS[s]), (t, k, s)
            assert np.isnan(progress[t][k]) == (s == "inactive")
            seen_inactive += s == "inactive"
    if semantics == "activation":  # "t1_1, then t1_2": t1_2 waits for t1_1
        k = ro.spec.node_ids.index("t1_2")
        assert ro.status[0][k] == "inactive" and colors(0)[k] == grey
        assert ro.success and seen_inactive > 0
    else:  # every node runs from letter 0: nothing grey, and the early outdoor visit fails t1
        assert seen_inactive == 0 and ro.violation
    # the series colours are the nodes' own, static: one legend colour per node
    assert rec.static["/progress"]["SeriesLines:colors"] == \
        [_packed(c) for c in node_colors(len(ro.spec.node_ids))]


def test_activity_changes_are_in_the_event_log(tmp_path, read_rrd, regions, hand_specs):
    from tests.viz.hand import walk

    ro = replay(hand_specs["seq"], regions, {"r1": walk(regions, "dock", "furniture",
                                                        "outdoor")})
    texts = read_rrd(record_rollout(ro, tmp_path / "a.rrd")).texts()
    assert (0, "active at start: t1, t1_1") in texts
    assert (ro.done_step["t1_1"], "activated: t1_2") in texts
    # "t1_1 or t1_2": t1_2 done first, so the root is done and t1_1's subtree is reset
    ro = replay(hand_specs["either"], regions, {"r1": walk(regions, "dock", "furniture",
                                                           "outdoor")})
    assert ro.success and "t1_1_1" not in ro.done_step
    texts = read_rrd(record_rollout(ro, tmp_path / "b.rrd")).texts()
    end = ro.done_step["t1"]
    off = [txt for s, txt in texts if s == end and txt.startswith("deactivated: ")]
    assert off == ["deactivated: t1_1, t1_1_1 (reset, was done), t1_1_2"]
    # the done events come first: activity is recomputed after the letter
    at_end = [txt for s, txt in texts if s == end]
    assert at_end.index("node t1_2 done") < at_end.index(off[0])


def test_env_recording_statuses_match_the_envs_info(tmp_path, read_rrd, grid, hand_specs):
    from hltl_env.spec import INACTIVE

    env = RerunRecorder(gym.make("HLTLMarket-v0", spec=str(hand_specs["seq"]), max_steps=25),
                        tmp_path / "env.rrd")
    _, _, infos = _run_gym(env, 25, np.random.default_rng(1))
    env.close()
    status = read_rrd(env.paths[0]).series("/automaton/status", "Scalars:scalars")
    assert [status[t] for t in sorted(status)] == [list(i["node_status"]) for i in infos]
    assert INACTIVE in infos[0]["node_status"]  # the default semantics is activation


# -- the viewer: the spec tree, the layout, colours, timelines, interrupted episodes ----------

def test_the_spec_tree_is_a_live_graph_of_labelled_nodes(tmp_path, read_rrd, grid):
    from hltl_env.viz.labels import node_labels
    from hltl_env.viz.style import STATUS_COLORS

    p = plan("opp_task1", grid, seed=0, budget=5)
    ro = replay(p.spec, grid, p.paths)
    rec = read_rrd(record_rollout(ro, tmp_path / "t1.rrd"))
    spec = ro.spec
    nodes = rec.static["/tree"]
    assert nodes["GraphNodes:node_ids"] == list(spec.node_ids)
    labels = dict(zip(nodes["GraphNodes:node_ids"], nodes["GraphNodes:labels"], strict=True))
    assert labels == node_labels(spec)
    assert labels["t1_3_2"] == "t1_3_2: r1 to pet"  # words, not only the id
    assert labels["t1_1_1"] == "t1_1_1: r1 waits at furniture for r3"
    assert len(nodes["GraphNodes:positions"]) == len(spec.node_ids)
    edges = {(e["first"], e["second"]) for e in nodes["GraphEdges:edges"]}
    assert edges == {(n, c) for n in spec.node_ids for c in spec.children[n]}
    assert nodes["GraphEdges:graph_type"] == [2]  # directed: parent -> child
    # colours by status, logged at the steps statuses change; they follow the monitor
    colors = rec.latest("/tree", "GraphNodes:colors")
    changes = sorted(rec.series("/tree", "GraphNodes:colors"))
    assert changes[0] == 0 and len(changes) > 3
    for t in range(ro.steps + 1):
        assert colors(t) == [_packed(STATUS_COLORS[s]) for s in ro.status[t]], t
    root = spec.node_ids.index(spec.root)
    assert colors(0)[root] == _packed(STATUS_COLORS["pending"])
    assert colors(ro.steps)[root] == _packed(STATUS_COLORS["done"])
    # and one lane per node in the status timeline: a state at every change
    for k, n in enumerate(spec.node_ids):
        lane = rec.series(f"/status/{n}", "StateChange:state")
        want = {t: [ro.status[t][k]] for t in range(ro.steps + 1)
                if t == 0 or ro.status[t][k] != ro.status[t - 1][k]}
        assert lane == want, n


def test_the_blueprint_lays_out_store_tree_progress_reward_events(tmp_path, read_rrd, grid):
    from hltl_env.spec import STATUS_NAMES
    from hltl_env.viz.rerun import STATUS_RGB

    rec = read_rrd(_start(grid, tmp_path / "ep.rrd").close() or tmp_path / "ep.rrd")
    views = {(cls, origin) for cls, origin, _ in rec.views}
    assert views == {("2D", "world"), ("Graph", "tree"), ("TimeSeries", "progress"),
                     ("StateTimeline", "status"), ("TimeSeries", "reward"),
                     ("TextLog", "events")}
    assert rec.blueprint["/time_panel"]["TimePanelBlueprint:timeline"] == ["step"]
    defaults = [b for e, b in rec.blueprint.items() if e.endswith("/defaults")]
    assert defaults == [{"StateConfiguration:values": list(STATUS_NAMES),
                         "StateConfiguration:colors": [_packed(c) for c in STATUS_RGB]}]
    # the tree keeps its layout: the graph view's forces are off
    forces = [b for e, b in rec.blueprint.items() if "/Force" in e]
    assert len(forces) == 5 and all(list(b.values()) == [[False]] for b in forces)


def test_every_node_series_has_a_colour_of_its_own(tmp_path, read_rrd, regions):
    """30 nodes (more than the colour table): every series is named and has its own colour."""
    from tests.viz.hand import write_spec

    names = regions.region_names
    nodes = {"t1": " & ".join(f"F t1_{i}" for i in range(1, 5))}
    for i in range(1, 5):  # 4 x 6 leaves
        leaves = {f"t1_{i}_{j}": f"F {names[(i + j) % len(names)]}_r1" for j in range(1, 7)}
        nodes[f"t1_{i}"] = " & ".join(f"F {n}" for n in leaves)
        nodes.update(leaves)
    spec = write_spec(tmp_path / "wide.yaml", "wide", nodes).as_posix()
    ro = replay(spec, regions, {"r1": [int(regions.regions["dock"][0])] * 3})
    rec = read_rrd(record_rollout(ro, tmp_path / "w.rrd"))
    style = rec.static["/progress"]
    K = len(ro.spec.node_ids)
    assert K > 20 and len(style["SeriesLines:names"]) == K
    assert len(set(style["SeriesLines:colors"])) == K
    leaf = ro.spec.node_ids.index("t1_2_3")
    assert style["SeriesLines:names"][leaf] == f"t1_2_3: r1 to {names[5 % len(names)]}"
    assert all(len(v) == K for v in rec.series("/progress", "Scalars:scalars").values())


def test_region_names_are_drawn_in_a_strong_shade(tmp_path, read_rrd, grid):
    from hltl_env.viz.rerun import LABEL_RADIUS
    from hltl_env.viz.style import LABEL_CHIPS, contrast, label_color, region_color

    rec = read_rrd(_start(grid, tmp_path / "ep.rrd").close() or tmp_path / "ep.rrd")
    for k, name in enumerate(grid.region_names):
        label = rec.static[f"/world/regions/{name}/label"]
        assert label["Points2D:labels"] == [name]
        assert label["Points2D:colors"] == [_packed(label_color(region_color(k)))]
        assert label["Points2D:radii"] == [pytest.approx(LABEL_RADIUS)]
    # the tint itself is faint on the light chip; the label colour reads on both
    tint = region_color(grid.region_names.index("packing"))
    assert contrast(tint, LABEL_CHIPS[1]) < 2
    assert min(contrast(label_color(tint), chip) for chip in LABEL_CHIPS) > 3


def _option_run(env, rng, steps):
    """Random valid option steps; the infos (reset's first)."""
    obs, info = env.reset(seed=2)
    infos = [info]
    for _ in range(steps):
        A = len(env.unwrapped.agent_ids)
        mask = obs["action_mask"].reshape(A, -1)
        obs, _, term, trunc, info = env.step(np.array(
            [int(rng.choice(np.flatnonzero(m))) for m in mask]))
        infos.append(info)
        if term or trunc:
            break
    return infos


def test_option_mode_records_primitive_steps_and_decisions(tmp_path, read_rrd, grid):
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task1", action_mode="option",
                                 max_steps=120), tmp_path / "opt.rrd")
    infos = _option_run(env, np.random.default_rng(3), 60)
    env.close()
    steps = [int(i["step"]) for i in infos]
    assert steps[-1] > len(steps)  # options last several primitive steps
    by_step = read_rrd(env.paths[0])
    by_decision = read_rrd(env.paths[0], timeline="decision")
    assert {"step", "decision"} <= by_step.timelines
    assert sorted(by_step.series("/world/robots", "Points2D:positions")) == steps
    assert sorted(by_decision.series("/world/robots", "Points2D:positions")) == \
        list(range(len(infos)))
    assert sorted(by_step.series("/reward/step", "Scalars:scalars")) == steps[1:]
    done = {n: int(i["step"]) for i in infos for n, k in i["events"] if k == "done"}
    logged = {txt.split()[1]: s for s, txt in by_step.texts() if txt.endswith(" done")}
    assert logged == done and done  # events at primitive steps, as `hltl run` counts
    assert by_step.properties["episode"]["steps"] == [steps[-1]]
    assert by_step.properties["episode"]["decisions"] == [len(infos) - 1]


def test_primitive_mode_has_the_step_timeline_only(tmp_path, read_rrd):
    env = RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task2", max_steps=5),
                        tmp_path / "p.rrd")
    _run_gym(env, 5, np.random.default_rng(0))
    env.close()
    rec = read_rrd(env.paths[0])
    assert rec.timelines == {"step"}
    assert rec.properties["episode"]["outcome"] == ["truncated"]
    assert not any(t.startswith("interrupted") for _, t in rec.texts())


def test_render_mode_rerun_in_option_mode_has_both_timelines(tmp_path, read_rrd):
    env = gym.make("HLTLMarket-v0", spec="opp_task2", action_mode="option", max_steps=60,
                   render_mode="rerun")
    renderer = env.unwrapped._renderer  # the built-in one, which asks the env for its mode
    renderer.path = str(tmp_path / "r-{episode}.rrd")
    obs, info = env.reset(seed=0)
    env.render()
    steps = [0]
    for _ in range(4):
        mask = obs["action_mask"].reshape(1, -1)
        obs, _, term, trunc, info = env.step(np.array([int(np.flatnonzero(mask[0])[-1])]))
        env.render()
        steps.append(int(info["step"]))
        if term or trunc:
            break
    env.close()
    path = renderer.paths[0]
    rec = read_rrd(path, timeline="decision")
    assert sorted(rec.series("/world/robots", "Points2D:positions")) == list(range(len(steps)))
    assert sorted(read_rrd(path).series("/world/robots", "Points2D:positions")) == steps


def test_an_abandoned_episode_is_marked_interrupted(tmp_path, read_rrd):
    import gc

    def make(name):
        return RerunRecorder(gym.make("HLTLMarket-v0", spec="opp_task2"), tmp_path / name)

    env = make("gc.rrd")  # dropped mid-episode
    env.reset(seed=0)
    env.step(env.action_space.sample())
    del env
    gc.collect()
    env = make("closed.rrd")  # closed mid-episode
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()
    env = make("reset.rrd")  # reset mid-episode: the first file is interrupted
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.reset(seed=1)
    env.close()
    for name, why in (("gc.rrd", "dropped without close()"), ("closed.rrd", "env was closed"),
                      ("reset.rrd", "env was reset"), ("reset-ep1.rrd", "env was closed")):
        rec = read_rrd(tmp_path / name)
        step, text = rec.texts()[-1]
        assert text.startswith("interrupted: ") and why in text, (name, text)
        assert rec.properties["episode"]["outcome"] == ["interrupted"]


def test_recording_paths_that_cannot_name_a_file_fail_at_once(tmp_path):
    from hltl_env.files import OutputError
    from hltl_env.viz.rrd import check_pattern

    env = gym.make("HLTLMarket-v0", spec="opp_task2")
    for bad, what in ((None, "give a file name"), ("", "give a file name"), (3, "give a file"),
                      (str(tmp_path / "{x}.rrd"), "only {episode}"),
                      (str(tmp_path / "{episode"), "not a usable")):
        with pytest.raises(OutputError, match=what):
            RerunRecorder(env, bad)
        with pytest.raises(OutputError, match=what):
            RerunRenderer(bad)
    assert check_pattern(tmp_path / "ep-{episode:02d}.rrd").endswith("ep-{episode:02d}.rrd")
    assert list(tmp_path.iterdir()) == []

