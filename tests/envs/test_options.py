"""``action_mode="option"`` (docs/envs.md) in the joint, parallel and vector envs: an
option step is the region-mode primitive steps it stands for, it ends where the rule says,
busy robots keep their option, and the vector env equals the single envs number for number."""

from __future__ import annotations

import copy
import pickle
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

from hltl_env.envs import HLTLMarketEnv, HLTLMarketVectorEnv, env, parallel_env
from hltl_env.envs.kernel import detour_row, detour_work
from hltl_env.errors import HLTLError
from hltl_env.spec import BatchMonitor
from tests.envs.scripted import COMBOS, UNLIMITED, assert_same, core

OPTION_KEYS = ("duration", "choosing", "ignored", "option", "invalid_move", "blocked", "step")
NODE_KEYS = ("node_state", "node_distance", "node_status", "node_active", "node_progress")


def option_core(spec="opp_task1", map="supermarket", **kwargs):
    return core(spec, map, action_mode="option", **kwargs)


def policy(rng, mask, A, n, p_any=0.2):
    """Mostly valid actions from the flat mask, sometimes any action (masked-out, ignored)."""
    m = mask.reshape(A, n)
    return np.array([rng.integers(0, n) if rng.random() < p_any
                     else rng.choice(np.flatnonzero(m[i])) for i in range(A)])


# -- what one option step is -------------------------------------------------------------------


def replay_actions(c, positions, option):
    """The primitive actions of one option sub-step: the region steps, or on a map with node
    capacity the neighbour steps ``kernel.detour_row`` chooses (around robots in the way)."""
    work = detour_work(c, 1)
    if work is None:
        return option
    pos = np.asarray(positions, dtype=np.int64)
    via = work[0][0]
    detour_row(pos, np.asarray(option, dtype=np.int64), via, c.move, *work[2:])
    nbr = work[2]
    out = []
    for p, w in zip(pos, work[1][pos, via], strict=True):
        out.append(0 if w == p else 1 + int(np.flatnonzero(nbr[p] == w)[0]))
    return np.array(out)


@pytest.mark.parametrize("spec, map", COMBOS)
def test_an_option_step_is_the_region_steps_it_stands_for_discounted(spec, map):
    """Replayed primitive step by primitive step in a region-mode env (on a map with node
    capacity: a neighbour-mode env, the steps routed around robots in the way as
    ``kernel.detour_row`` routes them): same positions, the SMDP-discounted reward, and it
    stops at the first primitive step where a robot arrived or was blocked (the grid's
    capacity), any node's state or status changed, or the episode ended, never earlier."""
    c = option_core(spec, map, max_steps=120)
    opt = HLTLMarketEnv(core=c)
    mode = "region" if detour_work(c, 1) is None else "neighbor"
    reg = HLTLMarketEnv(core=core(spec, map, action_mode=mode, max_steps=120))
    rng = np.random.default_rng(0)
    o, info = opt.reset(seed=3)
    reg.reset(seed=3)
    A, n = c.num_agents, c.num_actions
    for _ in range(300):
        before = info["choosing"]
        a = policy(rng, o["action_mask"], A, n)
        o, r, term, trunc, info = opt.step(a)
        assert (info["ignored"] == (~before & (a != 0))).all()
        ret, disc = 0.0, 1.0
        for k in range(info["duration"]):
            hs = reg.unwrapped.monitor.hstate
            ro, rr, rterm, rtrunc, rinfo = reg.step(
                replay_actions(c, reg.unwrapped.positions, info["option"]))
            ret += disc * rr
            disc *= c.gamma
            nxt = reg.unwrapped.monitor.hstate
            changed = (nxt.state, nxt.status) != (hs.state, hs.status)
            arrived = [c.arrived[p, q] == 1 or b for p, q, b in zip(
                reg.unwrapped.positions, info["option"], rinfo["blocked"], strict=True)]
            ends = changed or rterm or rtrunc or any(arrived)
            assert ends == (k == info["duration"] - 1), (k, info["duration"])
        assert r == ret and (term, trunc) == (rterm, rtrunc)
        assert_same(o["observation"], ro["observation"])
        expect = [True] * A if changed or rterm or rtrunc else arrived
        assert info["choosing"].tolist() == expect
        mask = o["action_mask"].reshape(A, n)
        assert (mask[~info["choosing"]] == c.busy).all()
        assert (mask[info["choosing"]] == c.mask[np.array(opt.positions)[info["choosing"]]]).all()
        if term or trunc:
            o, info = opt.reset()
            reg.reset()
            assert info["choosing"].all() and info["duration"] == 0


def test_a_busy_robot_keeps_its_option_and_its_action_is_ignored():
    c = option_core("opp_task1", "supermarket_regions")
    e = HLTLMarketEnv(core=c)
    e.reset(seed=0, options={"start": {"r1": "dock", "r2": "dock", "r3": "dock"}})
    dock = e.positions[0]
    far = int(np.argmax(c.world.region_dist[:, dock]))
    _, _, _, _, info = e.step(np.array([far + 1, 0, 0]))
    # 0 = stay is a one-step option: the others choose after one primitive step; r1 walks on
    assert info["duration"] == 1 and info["choosing"].tolist() == [False, True, True]
    assert info["option"].tolist() == [far + 1, 0, 0]
    steps, events = 1, False
    while not info["choosing"][0]:
        _, _, term, trunc, info = e.step(np.array([1, 0, 0]))  # r1's action is ignored
        assert info["ignored"].tolist() == [True, False, False] and info["option"][0] == far + 1
        steps += info["duration"]
        events |= bool(info["events"])
        assert not (term or trunc)
    if not events:
        assert steps == c.world.region_dist[far, dock] and c.arrived[e.positions[0], far + 1]


def test_unknown_action_mode_lists_the_modes():
    with pytest.raises(HLTLError, match="allowed: neighbor, region, option"):
        HLTLMarketEnv(spec="opp_task1", action_mode="options")


# -- the official checks -------------------------------------------------------------------------


@pytest.mark.parametrize("spec, map", COMBOS)
def test_option_mode_passes_the_gymnasium_and_pettingzoo_suites(spec, map):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        check_env(HLTLMarketEnv(spec=spec, map=map, action_mode="option"),
                  skip_render_check=True)
        parallel_api_test(parallel_env(spec=spec, map=map, action_mode="option"),
                          num_cycles=100)
        api_test(env(spec=spec, map=map, action_mode="option"), num_cycles=20)
        parallel_seed_test(lambda: parallel_env(core=option_core(spec, map)), num_cycles=50)


def test_the_parallel_env_equals_the_joint_env_in_option_mode():
    c = option_core("opp_task2", "supermarket", max_steps=80)
    joint, par = HLTLMarketEnv(core=c), parallel_env(core=c)
    o, info = joint.reset(seed=4)
    po, pinfo = par.reset(seed=4)
    rng = np.random.default_rng(5)
    A, n = c.num_agents, c.num_actions
    for _ in range(200):
        for i, a in enumerate(par.possible_agents):
            assert_same(po[a]["action_mask"], o["action_mask"].reshape(A, n)[i])
            for k in ("choosing", "ignored", "option"):
                assert pinfo[a][k] == info[k][i]
        act = policy(rng, o["action_mask"], A, n)
        o, r, term, trunc, info = joint.step(act)
        po, pr, pterm, ptrunc, pinfo = par.step(dict(zip(par.possible_agents, act.tolist(),
                                                         strict=True)))
        a0 = par.possible_agents[0]
        assert (pr[a0], pterm[a0], ptrunc[a0]) == (r, term, trunc)
        assert pinfo[a0]["duration"] == info["duration"]
        assert_same(po[a0]["observation"], o["observation"])
        if term or trunc:
            o, info = joint.reset()
            po, pinfo = par.reset()


@pytest.mark.parametrize("how", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_a_copy_made_in_the_middle_of_options_steps_as_the_original(how):
    c = option_core("opp_task1", "supermarket", max_steps=60)
    for e in (HLTLMarketEnv(core=c), HLTLMarketVectorEnv(num_envs=3, core=c)):
        e.reset(seed=1)
        rng = np.random.default_rng(0)
        shape = (3, 3) if isinstance(e, HLTLMarketVectorEnv) else (3,)
        for _ in range(3):
            e.step(rng.integers(0, c.num_actions, shape))
        twin = how(e)
        for _ in range(40):
            a = rng.integers(0, c.num_actions, shape)
            x, y = e.step(a), twin.step(a)
            assert_same(list(x[:4]), list(y[:4]))
            if not isinstance(e, HLTLMarketVectorEnv) and (x[2] or x[3]):
                assert_same(list(e.reset()), list(twin.reset()))


# -- the vector env ------------------------------------------------------------------------------


@pytest.mark.parametrize("spec, map", COMBOS)
def test_the_batch_monitors_quiet_flag_means_no_node_changed_state_or_status(spec, map):
    """``kernel.option_rows`` ends options on ``not BatchMonitor.quiet``: pin that meaning."""
    c = option_core(spec, map)
    N = 64
    mon = BatchMonitor(c.spec, c.world, N, reward=c.reward, gamma=c.gamma, compiled=c.compiled)
    rng = np.random.default_rng(3)
    pos = rng.integers(0, c.world.num_nodes, (N, c.num_agents))
    mon.reset(pos)
    changes = 0
    for _ in range(150):
        live = ~mon.terminated
        state, status = mon.state.copy(), mon.status.copy()
        step = rng.integers(0, c.num_actions, pos.shape)
        pos = c.move[pos, step]
        mon.step(pos)
        same = (mon.state == state).all(1) & (mon.status == status).all(1)
        assert (mon.quiet[live] == same[live]).all()
        changes += int((~same[live]).sum())
    assert changes > 10


@pytest.mark.parametrize("spec, map, semantics", [
    *[(s, m, "activation") for s, m in COMBOS],
    ("seq", UNLIMITED, "event"), ("seq", "supermarket", "event"),
    ("veto", "supermarket", "activation")])
@pytest.mark.parametrize("reward", ["progress", "potential"])
def test_vector_env_equals_single_envs_in_option_mode_across_auto_resets(spec, map, semantics,
                                                                         reward):
    c = option_core(spec, map, max_steps=60, reward=reward, semantics=semantics)
    N, A, n = 6, c.num_agents, c.num_actions
    vec = HLTLMarketVectorEnv(num_envs=N, core=c)
    singles = [HLTLMarketEnv(core=c) for _ in range(N)]
    vo, vi = vec.reset(seed=20)
    out = [singles[i].reset(seed=20 + i) for i in range(N)]
    rng = np.random.default_rng(2)

    def compare(i, o, r, term, trunc, info, vo, vr, vterm, vtrunc, vi):
        assert_same(o, {k: v[i] for k, v in vo.items()}, f"env {i} obs")
        assert r == vr[i]
        assert (term, trunc) == (vterm[i], vtrunc[i])
        for k in NODE_KEYS:
            assert_same(np.array(info[k], dtype=vi[k].dtype), vi[k][i], f"env {i} {k}")
        for k in OPTION_KEYS:
            assert_same(np.asarray(info[k]), np.asarray(vi[k][i]), f"env {i} {k}")
        assert vec.action_masks()[i].tolist() == singles[i].action_masks().tolist()

    for i, (o, info) in enumerate(out):
        compare(i, o, 0.0, False, False, info, vo, np.zeros(N), ~vi['_step'], ~vi['_step'], vi)
    prev, resets, long = [False] * N, 0, 0
    for _ in range(250):
        a = np.stack([policy(rng, vo["action_mask"][i], A, n) for i in range(N)])
        vo, vr, vterm, vtrunc, vi = vec.step(a)
        for i in range(N):
            if prev[i]:  # NextStep auto-reset
                o, info = singles[i].reset()
                r, term, trunc = 0.0, False, False
                resets += 1
            else:
                o, r, term, trunc, info = singles[i].step(a[i])
            compare(i, o, r, term, trunc, info, vo, vr, vterm, vtrunc, vi)
            prev[i] = term or trunc
        long += int((vi["duration"] > 1).sum())
    assert resets >= N and long > 50  # auto-resets and multi-step options were exercised


def test_a_partial_vector_reset_restarts_only_the_masked_rows_options():
    c = option_core("opp_task1", "supermarket", max_steps=200)
    vec = HLTLMarketVectorEnv(num_envs=4, core=c)
    vec.reset(seed=0)
    far = np.full((4, 3), int(np.argmax(c.world.region_dist[:, 0])) + 1)
    _, _, _, _, info = vec.step(far)
    while info["choosing"].all():  # until some robot is on its way
        _, _, _, _, info = vec.step(far)
    option, choosing = info["option"].copy(), info["choosing"].copy()
    rows = np.array([True, False, False, False])
    obs, info = vec.reset(options={"reset_mask": rows})
    assert info["choosing"][0].all() and not info["option"][0].any() and info["duration"][0] == 0
    assert (info["choosing"][1:] == choosing[1:]).all() and (info["option"][1:] == option[1:]).all()
    mask = obs["action_mask"].reshape(4, 3, c.num_actions)
    assert (mask[1:][~choosing[1:]] == c.busy).all()


# -- option moves around robots in the way (node capacity) --------------------------------------

TWO = {"root": "t", "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}},
       "nodes": {"t": "F t_1 & F t_2", "t_1": "F furniture_r1", "t_2": "F pet_r2"}}


@pytest.mark.parametrize("vector", [False, True])
def test_an_option_goes_around_a_robot_standing_in_the_way(vector):
    """r1 stands on furniture's first aisle cell (25,8), r2 right behind it (25,7) goes to
    furniture: the shortest step is into r1, which stays, so r2 walks around it (through the
    free aisle column x = 24) into another furniture cell, instead of being blocked forever
    (the single and the vector env alike)."""
    kw = dict(spec=TWO, map="supermarket", action_mode="option", max_steps=40)
    start = {"r1": "25,8", "r2": "25,7"}
    if vector:
        e = HLTLMarketVectorEnv(num_envs=2, **kw)
        e.reset(seed=0, options={"start": start})
    else:
        e = HLTLMarketEnv(**kw)
        e.reset(seed=0, options={"start": start})
    w = e.unwrapped.world if not vector else e.core.world
    furniture = w.region_names.index("furniture") + 1
    names = []
    for _ in range(8):
        a = np.array([[0, furniture]] * 2) if vector else np.array([0, furniture])
        _, _, _, _, info = e.step(a)
        pos = (e.positions[0] if vector else np.asarray(e.unwrapped.positions)).tolist()
        names.append([w.node_names[p] for p in pos])
        assert not np.asarray(info["blocked"]).any()
        if w.region_mask[furniture - 1, pos[1]]:
            break
    assert names == [["25,8", "24,7"], ["25,8", "24,8"], ["25,8", "24,9"], ["25,8", "25,9"]]


def test_an_option_follows_a_robot_that_moves_on():
    """Two robots in a column heading the same way: the one behind follows (no detour)."""
    work = detour_work(option_core("opp_task1", "supermarket"), 1)
    c = option_core("opp_task1", "supermarket")
    w = c.world
    g = w.region_names.index("furniture") + 1
    a, b = w.node_names.index("25,6"), w.node_names.index("25,5")
    pos = np.array([a, b, w.node_names.index("2,0")], dtype=np.int64)
    via = work[0][0]
    detour_row(pos, np.array([g, g, 0]), via, c.move, *work[2:])
    assert via.tolist() == [g, g, 0]  # r2 follows r1 (r1 moves on to 25,7, toward 25,8)
    detour_row(pos, np.array([0, g, 0]), via, c.move, *work[2:])
    assert via[1] > c.move.shape[1] - 1  # r1 stays: r2 goes around it


def test_two_robots_head_to_head_pass_each_other():
    """r1 goes west to the dock, r2 east to packing, face to face in the corridor: only r2
    (the later one) steps aside, so they pass (when both did, to the same side, they met
    again one row over, for ever)."""
    spec = {"root": "t", "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}},
            "nodes": {"t": "F t_1 & F t_2", "t_1": "F dock_r1", "t_2": "F packing_r2"}}
    e = HLTLMarketEnv(spec=spec, map="supermarket", action_mode="option", max_steps=60)
    e.reset(seed=0, options={"start": {"r1": "27,1", "r2": "26,1"}})
    w = e.unwrapped.world
    dock, packing = w.region_names.index("dock") + 1, w.region_names.index("packing") + 1
    _, _, _, _, info = e.step(np.array([dock, packing]))  # runs until one arrives
    x = [int(w.node_names[p].split(",")[0]) for p in e.unwrapped.positions]
    assert x[0] < 26 and x[1] > 27 and info["duration"] > 5
