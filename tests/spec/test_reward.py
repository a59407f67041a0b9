"""The reward properties of docs/semantics.md, on the shipped specs and both maps with
five scripted policies -- the planner's, a random one, "stay", "fail fast" and "all but the last
node" -- and on hand-worked traces."""

from functools import cache

import numpy as np
import pytest

from hltl_env.planning import plan
from hltl_env.spec import FAILED, CompiledSpec, Monitor, load_spec
from hltl_env.world import load_map

SPECS = ("opp_task1", "opp_task2", "opp_task3", "opp_task2_veto")
MAPS = ("supermarket_regions", "supermarket")
GAMMAS = (0.9, 0.99, 0.995, 1.0)
HORIZON = 400  # steps of an unfinished episode (the planner needs at most ~115)


def spec_named(name, world):
    """A shipped spec, or ``opp_task2_veto``: opp_task2 whose furniture leaf must come before any
    grocery visit (``!grocery_r1 U furniture_r1``). Under activation the shipped specs cannot
    fail (see ``test_the_shipped_specs_cannot_fail``), so failing fast needs this variant."""
    if name != "opp_task2_veto":
        return load_spec(name, world)
    data = load_spec("opp_task2", world).to_dict()
    data["nodes"]["t1_1_1_1"] = "!grocery_r1 U furniture_r1"
    return load_spec(data, world)


def toward(world, p, region):
    """One step along a shortest path from ``p`` to ``region``."""
    cells = world.regions[region]
    if p in cells:
        return p
    d = world.dist[p, cells].min()
    return next(int(u) for u in world.neighbors[p] if u >= 0 and world.dist[u, cells].min() < d)


@cache
def policies(name, map_name):
    """Per policy, the positions of every step (index 0: the start); the planner's first."""
    world = load_map(map_name)
    spec = spec_named(name, world)
    p = plan(spec, world, planner="fast", seed=0)
    A = len(spec.agent_ids)
    planned = [[p.paths[a][t] for a in spec.agent_ids] for t in range(p.makespan + 1)]
    start = planned[0]
    rng = np.random.default_rng(0)
    walk = [start]
    for _ in range(HORIZON):
        walk.append([p if rng.random() < 0.2 else int(rng.choice(
            [u for u in world.neighbors[p] if u >= 0])) for p in walk[-1]])
    out = {"planner": planned, "random": walk, "stay": [start] * (HORIZON + 1),
           # the planner's run up to the step before its last completion, then stay
           "all but last": planned[:-1] + [planned[-2]] * (HORIZON + 2 - len(planned))}
    if name == "opp_task2_veto":
        fail = [start]
        while not set(world.regions_of(fail[-1][0])) & {"grocery"}:
            fail.append([toward(world, fail[-1][0], "grocery"), *fail[-1][1:A]])
        out["fail fast"] = fail
    return world, spec, out


def rollout(world, spec, path, reward, gamma=0.99):
    """Rewards of a run of ``path`` through a fresh monitor (until it terminates)."""
    m = Monitor(spec, world, reward=reward, gamma=gamma)
    m.reset(path[0])
    rewards = []
    for pos in path[1:]:
        rewards.append(m.step(pos))
        if m.terminated:
            break
    return np.array(rewards), m


def discounted(rewards, gamma):
    return float(np.sum(rewards * gamma ** np.arange(len(rewards))))


CASES = [(n, m) for n in SPECS for m in MAPS]


@pytest.mark.parametrize("name, map_name", CASES)
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
def test_nothing_earns_more_than_success_at_any_discount(name, map_name, reward):
    world, spec, paths = policies(name, map_name)
    for gamma in GAMMAS:
        returns = {}
        for who, path in paths.items():
            rewards, m = rollout(world, spec, path, reward, gamma)  # the env's gamma: the learner's
            returns[who] = discounted(rewards, gamma)
            if who == "planner":
                assert m.success
        best = returns.pop("planner")
        assert all(r <= best for r in returns.values()), (gamma, best, returns)


@pytest.mark.parametrize("name, map_name", CASES)
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
def test_a_failed_episode_earns_at_most_zero(name, map_name, reward):
    world, spec, paths = policies(name, map_name)
    for who, path in paths.items():
        rewards, m = rollout(world, spec, path, reward)
        if m.failed:
            assert rewards.sum() <= 0.0, who
    if "fail fast" in paths:
        rewards, m = rollout(world, spec, paths["fail fast"], reward)
        assert m.failed and rewards.sum() <= 0.0


@pytest.mark.parametrize("name, map_name", CASES)
def test_an_unfinished_episode_earns_visibly_less_than_success(name, map_name):
    world, spec, paths = policies(name, map_name)
    for reward in ("progress", "sparse"):  # undiscounted: by at least 1
        success = rollout(world, spec, paths["planner"], reward)[0].sum()
        for who in ("stay", "all but last", "random"):
            rewards, m = rollout(world, spec, paths[who], reward)
            if not m.terminated:
                assert rewards.sum() <= success - 1.0, (reward, who)
    # potential, at the env's discount: an unfinished episode earns gamma^H Phi <= gamma^H,
    # success gamma^(T-1)
    gamma = 0.99
    success = discounted(rollout(world, spec, paths["planner"], "potential", gamma)[0], gamma)
    for who in ("stay", "all but last", "random"):
        rewards, m = rollout(world, spec, paths[who], "potential", gamma)
        if not m.terminated:
            assert discounted(rewards, gamma) <= gamma ** HORIZON < success / 10


@pytest.mark.parametrize("name, map_name", CASES)
def test_stay_earns_less_than_success_and_no_more_than_failing_fast(name, map_name):
    world, spec, paths = policies(name, map_name)
    for gamma in GAMMAS:
        ret = {who: discounted(rollout(world, spec, paths[who], "potential", gamma)[0], gamma)
               for who in ("planner", "stay", "fail fast") if who in paths}
        assert ret["stay"] == 0.0 < ret["planner"]  # Phi stays 0 where nothing moves
        if "fail fast" in ret:  # both telescope to 0 (up to rounding): failing pays 0
            assert ret["stay"] <= ret["fail fast"] + 1e-12


@pytest.mark.parametrize("name, map_name", CASES)
def test_progress_shows_during_travel(name, map_name):
    world, spec, paths = policies(name, map_name)
    rewards, m = rollout(world, spec, paths["planner"], "progress")
    assert m.success and np.mean(rewards > 0) >= 0.8


@pytest.mark.parametrize("name", ["opp_task1", "opp_task2", "opp_task3"])
def test_the_shipped_specs_cannot_fail(name):
    """Every configuration reachable by any letters the map makes (robots may jump) is one that
    can still succeed: each formula is a chain of F and a child runs only when its parent needs
    it, so what happens early does not harm."""
    from hltl_env.rl.automata import AutomataStepper

    world = load_map("supermarket_regions")
    c = CompiledSpec(load_spec(name, world), world)
    per_agent = [sorted(set(row)) for row in c.agent_bits.tolist()]
    letters = {0}
    for options in per_agent:
        letters = {g | x for g in letters for x in options}
    stepper = AutomataStepper(c, reward="sparse")
    start = stepper.initial(int(np.bitwise_or.reduce(
        [c.agent_bits[a][world.regions["dock"][0]] for a in range(len(per_agent))])))
    seen, frontier, success = {start}, [start], False
    while frontier:
        nxt = []
        for config in frontier:
            for g in letters:
                new, _, _ = stepper.step(config, g)
                assert new[c.num_nodes + c.root] != FAILED
                success |= stepper.success(new)
                if new not in seen:
                    seen.add(new)
                    nxt.append(new)
        frontier = nxt
    assert success


# ------------------------------------------------------------------ hand-worked traces

PROPS = {p: {"description": p} for p in ("a", "b", "c", "d")}


def monitor(nodes, reward="progress"):
    return Monitor(load_spec({"name": "t", "propositions": PROPS, "root": "t1", "nodes": nodes}),
                   reward=reward)


def test_failure_pays_back_the_whole_subtree_including_done_descendants():
    # t1_1 needs a, then b, without d before b: a is done (pays 1), then d fails t1_1
    m = monitor({"t1": "F t1_1 | F t1_2", "t1_1": "F(t1_1_1 & F t1_1_2) & (!d U t1_1_2)",
                 "t1_1_1": "F a", "t1_1_2": "F b", "t1_2": "F c"})
    m.reset_label(set())
    ids = m.node_ids
    assert m.step_label({"a"}) > 0.9
    r = m.step_label({"d"})
    assert m.status[ids.index("t1_1")] == FAILED and not m.terminated
    assert [m.remaining[ids.index(n)] for n in ("t1_1", "t1_1_1", "t1_1_2")] == [1.0] * 3
    assert m.episode_reward == pytest.approx(0.0, abs=1e-12)  # everything earned is paid back
    assert r < -0.9
    m.step_label({"c"})
    assert m.success and m.episode_reward == pytest.approx(len(ids) + 1)  # Sum rho0 + 1


def test_a_completion_that_dooms_its_parent_pays_nothing():
    # b before a breaks t1_1's until: t1_1_2 gets done and t1_1 fails at the same letter
    m = monitor({"t1": "F t1_1 | F t1_2", "t1_1": "!t1_1_2 U t1_1_1", "t1_1_1": "F a",
                 "t1_1_2": "F b", "t1_2": "F c"})
    m.reset_label(set())
    assert m.step_label({"b"}) == 0.0
    assert m.status[m.node_ids.index("t1_1")] == FAILED and m.events[0] == ("t1_1_2", "done")


def test_a_failed_episode_pays_back_everything_and_one_more():
    m = monitor({"t1": "!t1_2 U t1_1", "t1_1": "F(a & F c)", "t1_2": "F b"})
    m.reset_label(set())
    m.step_label({"a"})
    m.step_label({"b"})
    assert m.failed and m.episode_reward == pytest.approx(-1.0)


def test_success_settles_the_discarded_alternative():
    # t1_2 is half done when t1_1 finishes the root: nothing remains of it
    m = monitor({"t1": "F t1_1 | F t1_2", "t1_1": "F a", "t1_2": "F(b & F c)"})
    m.reset_label(set())
    m.step_label({"b"})
    m.step_label({"a"})
    assert m.success and m.remaining == [0.0, 0.0, 0.0]
    assert m.episode_reward == pytest.approx(3 + 1)


def test_travel_pays_while_a_robot_walks_toward_its_region():
    world = load_map("supermarket_regions")
    spec = load_spec({"name": "t", "map": "supermarket_regions", "agents": {"r1": {"start": "dock"}},
                      "root": "t1", "nodes": {"t1": "F(t1_1 & F t1_2)",
                                              "t1_1": "F furniture_r1", "t1_2": "F dock_r1"}},
                     world)
    m = Monitor(spec, world)
    p = int(world.regions["dock"][0])
    m.reset([p])
    rewards = []
    while not set(world.regions_of(p)) & {"furniture"}:
        p = toward(world, p, "furniture")
        rewards.append(m.step([p]))
    assert all(r > 0 for r in rewards) and len(rewards) > 5
    assert m.done_step == {"t1_1": len(rewards)}
