"""The hierarchy monitor on hand-written traces: every semantic rule of docs/semantics.md."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hltl_env.errors import HLTLError, SpecError, SpecWarning
from hltl_env.spec import DONE, FAILED, PENDING, BatchMonitor, Monitor, load_spec
from hltl_env.world import load_map

PROPS = {p: {"description": p} for p in ("a", "b", "c", "d")}


def monitor(nodes, reward="progress", **kw):
    return Monitor(load_spec({"name": "t", "propositions": PROPS, "root": "t1", "nodes": nodes}),
                   reward=reward, **kw)


def run(m, trace):
    """Reset on trace[0], step through the rest; returns the rewards."""
    m.reset_label(trace[0])
    return [m.step_label(x) for x in trace[1:]]


SEQ = {"t1": "F(t1_1 & F t1_2)", "t1_1": "F a", "t1_2": "F b"}


def test_child_event_fires_in_same_step_as_parent_sees_it():
    m = monitor(SEQ)
    run(m, [set(), {"a"}, {"b"}])
    assert m.done_step == {"t1_1": 1, "t1_2": 2, "t1": 2}
    assert m.success and m.terminated and not m.failed
    assert m.events == [("t1_2", "done"), ("t1", "done")]


def test_both_children_in_one_letter_complete_the_sequence_under_event_semantics():
    m = monitor(SEQ, semantics="event")
    run(m, [set(), {"a", "b"}])
    assert m.done_step == {"t1_1": 1, "t1_2": 1, "t1": 1} and m.success


def test_letter_zero_counts():
    m = monitor(SEQ)
    m.reset_label({"a"})
    assert m.done_step == {"t1_1": 0}
    m.step_label({"b"})
    assert m.success and m.done_step["t1"] == 1


def test_done_node_is_frozen_and_never_fires_again():
    m = monitor({"t1": "F(t1_1 & X t1_1)", "t1_1": "F a"})
    run(m, [set(), {"a"}, {"a"}, {"a"}])
    # t1_1 fired once (step 1); the parent needs it at two consecutive letters: impossible
    assert m.status[m.node_ids.index("t1_1")] == DONE
    assert m.failed and m.failed_step["t1"] == 1


def test_finishing_the_second_child_first_fails_the_parent_under_event_semantics():
    m = monitor(SEQ, semantics="event")
    run(m, [set(), {"b"}])
    assert m.done_step == {"t1_2": 1}
    assert m.failed and m.failed_step == {"t1": 1}
    assert m.events == [("t1_2", "done"), ("t1", "failed")]


def test_failure_propagates_through_a_failed_child():
    m = monitor({"t1": "F t1_1", "t1_1": "F t1_1_1 & F t1_1_2", "t1_1_1": "!b U a",
                 "t1_1_2": "F c"})
    run(m, [set(), {"b"}])
    assert m.failed_step == {"t1_1_1": 1, "t1_1": 1, "t1": 1}
    assert m.failed


def test_alternative_succeeds_with_one_branch_and_fails_when_both_fail():
    nodes = {"t1": "F t1_1 | F t1_2", "t1_1": "!c U a", "t1_2": "!d U b"}
    m = monitor(nodes)
    run(m, [set(), {"c"}, {"b"}])
    assert m.failed_step == {"t1_1": 1} and m.done_step == {"t1_2": 2, "t1": 2} and m.success
    m = monitor(nodes)
    run(m, [set(), {"c"}, {"d"}])
    assert m.failed_step == {"t1_1": 1, "t1_2": 2, "t1": 2} and m.failed


def test_pending_node_whose_sibling_event_passed_cannot_wait_forever():
    # t1 needs t1_1 and t1_2 at the same letter; once t1_1 is done alone, t1 fails
    with pytest.warns(SpecWarning, match="same instant"):
        m = monitor({"t1": "F(t1_1 & t1_2)", "t1_1": "F a", "t1_2": "F b"}, semantics="event")
    run(m, [set(), {"a"}])
    assert m.failed_step == {"t1": 1}


def test_distance_and_progress_track_the_automaton():
    m = monitor({"t1": "F(t1_1 & F(t1_2 & F t1_3))", "t1_1": "F a", "t1_2": "F b",
                 "t1_3": "F c"})
    m.reset_label(set())
    k = m.node_ids.index("t1")
    assert m.distance[k] == 1  # all three children may fire in the same letter
    m.step_label({"a"})
    assert m.status[k] == PENDING and m.distance[k] == 1
    m.step_label({"b"})
    assert m.progress[m.node_ids.index("t1_2")] == 1.0


def test_progress_reward_telescopes_to_one_per_done_node_plus_success():
    m = monitor({"t1": "F(t1_1 & F t1_2)", "t1_1": "F(a & F(b & F c))", "t1_2": "F d"})
    rewards = run(m, [set(), {"a"}, {"b"}, {"a"}, {"c"}, {"d"}])
    assert m.success
    assert math.isclose(sum(rewards), 3 + 1)


def test_failed_node_pays_back_what_it_earned():
    # t1_1 needs three letters (strong X): it earns 1/3 per letter, then d breaks its until
    m = monitor({"t1": "F t1_1 | F t1_2", "t1_1": "F(a & X F(b & X F c)) & (!d U c)",
                 "t1_2": "F(c & X d)"})
    rewards = run(m, [set(), {"a"}, {"b"}, {"d"}])
    assert m.status[m.node_ids.index("t1_1")] == FAILED and not m.terminated
    assert rewards == [pytest.approx(1 / 3), pytest.approx(1 / 3), pytest.approx(-2 / 3)]


def test_sparse_reward_pays_only_at_the_end():
    m = monitor(SEQ, reward="sparse")
    assert run(m, [set(), {"a"}, set(), {"b"}]) == [0.0, 0.0, 1.0]
    m = monitor({"t1": "!t1_2 U t1_1", "t1_1": "F a", "t1_2": "F b"}, reward="sparse")
    assert run(m, [set(), {"b"}]) == [-1.0]


def test_potential_reward_is_shaped_difference_of_remaining_fractions():
    m = monitor(SEQ, reward="potential", gamma=0.5)
    rewards = run(m, [set(), {"a"}, {"b"}])
    # (issue 13) Phi = max(0, sum rho(letter 0) - sum rho) / K: rho after letter 0 is (1, 1, 1),
    # after a (1, 0, 1), so Phi = 1/3; terminal Phi = 0, and success pays 1
    assert rewards == [pytest.approx(0.5 * 1 / 3), pytest.approx(1.0 + 0 - 1 / 3)]


def test_terminated_monitor_pays_nothing_more():
    m = monitor(SEQ)
    run(m, [set(), {"a", "b"}])
    assert m.step_label({"a"}) == 0.0 and m.events == []


def test_unknown_reward_mode_and_label_are_errors():
    with pytest.raises(HLTLError, match=r"unknown reward mode 'dense' \(allowed: progress"):
        monitor(SEQ, reward="dense")
    m = monitor(SEQ)
    with pytest.raises(HLTLError, match="unknown proposition"):
        m.reset_label({"zz"})


def test_unbound_roles_must_be_bound_first():
    spec = load_spec({"map": "supermarket", "agents": {"r1": {"type": "a"}},
                      "roles": {"p": {"type": "a"}}, "root": "t1", "nodes": {"t1": "F dock_p"}})
    with pytest.raises(SpecError, match="unbound roles"):
        Monitor(spec)


def test_positions_drive_the_monitor_on_the_map():
    world = load_map("supermarket")
    spec = load_spec("opp_task2")
    m = Monitor(spec, world)
    dock, furniture = world.regions["dock"][0], world.regions["furniture"][0]
    m.reset([dock])
    m.step([furniture])
    assert m.done_step == {"t1_1_1_1": 1}


@pytest.mark.parametrize("bad", [[0, 1], [0, 1, 2, 3], [0, 1, 540], ["dock", 0, 0], 5])
def test_positions_that_are_not_one_map_node_per_agent_are_a_clear_error(bad):
    m = Monitor("opp_task1")
    msg = r"one map node index in 0\.\.539 per agent \(r1, r2, r3\), got"
    with pytest.raises(HLTLError, match=msg):
        m.reset(bad)
    m.reset([0, 1, 2])
    with pytest.raises(HLTLError, match=msg):
        m.step(bad)
    assert m.t == 0 and m.step([0, 1, 2]) == 0.0  # a refused step changed nothing


@pytest.mark.parametrize("bad", [np.zeros((4, 2), int), np.zeros((4, 3)), np.full((4, 3), 540),
                                 np.full((4, 3), -1), np.zeros((3, 3), int)])
def test_batch_monitor_refuses_positions_its_compiled_loop_would_read_out_of_bounds(bad):
    b = BatchMonitor("opp_task1", load_map("supermarket"), 4)
    msg = r"int array of shape \(4, 3\) of map node indices in 0\.\.539 \(agents r1, r2, r3\)"
    with pytest.raises(HLTLError, match=msg):
        b.reset(bad)
    b.reset(np.zeros((4, 3), dtype=int))
    with pytest.raises(HLTLError, match=msg):
        b.step(bad)
    assert b.t.tolist() == [0] * 4 and b.step(np.zeros((4, 3), dtype=np.int32)).tolist() == [0] * 4


def test_info_carries_the_per_node_breakdown():
    m = monitor(SEQ)
    run(m, [set(), {"a"}])
    info = m.info()
    assert info["node_ids"] == m.node_ids
    assert info["node_status"] == tuple(m.status) and info["node_state"] == tuple(m.state)
    assert info["node_progress"] == tuple(m.progress)
    assert info["node_active"] == (1, 0, 1) and m.node_ids == ("t1", "t1_1", "t1_2")
    assert info["events"] == (("t1_1", "done"),)
    assert not info["success"] and not info["violation"]


def test_opp_task1_designed_plan_succeeds_in_region_order():
    world = load_map("supermarket_regions")
    spec = load_spec("opp_task1")
    m = Monitor(spec, world)
    node = {r: int(world.regions[r][0]) for r in world.region_names}
    corridor = next(n for n in range(world.num_nodes) if not world.regions_of(n))
    # r1 waits in furniture for r3 (1-2), they retrieve (3); outdoor and pet count only after
    r1 = ["dock", "furniture", "furniture", "furniture", "outdoor", "pet", "packing", "x", "dock"]
    r2 = ["dock", "health", "grocery", "packing", "x", "dock", "dock", "dock", "dock"]
    r3 = ["dock", "x", "furniture", "furniture", "packing", "x", "dock", "dock", "dock"]
    steps = [[node.get(r, corridor) for r in col] for col in zip(r1, r2, r3, strict=True)]
    m.reset(steps[0])
    for s in steps[1:]:
        m.step(s)
    assert m.success, m.summary()
    assert m.done_step["t1_1_1"] == 2 and m.done_step["t1_1"] == 3 and m.done_step["t1"] == 8


# ------------------------------------------------------------------ Monitor vs BatchMonitor

from hltl_env.spec import INACTIVE, CompiledSpec  # noqa: E402

EVENT_CODE = {"done": 1, "failed": 2}


def assert_batch_equals_monitors(batch, singles):
    """Every per-node number of the compiled loop equals the plain-Python monitors' (floats bit
    for bit: the same operations in the same order)."""
    assert batch.status.tolist() == [m.status for m in singles]
    assert batch.active.tolist() == [m.active for m in singles]
    assert batch.state.tolist() == [m.state for m in singles]
    assert batch.frozen.tolist() == [m.frozen for m in singles]
    assert batch.distance.tolist() == [m.distance for m in singles]
    assert batch.reset_distance.tolist() == [m.reset_distance for m in singles]
    assert batch.progress.tolist() == np.float32([m.progress for m in singles]).tolist()
    assert batch.event.tolist() == [[EVENT_CODE.get(dict(m.events).get(k), 0)
                                     for k in m.node_ids] for m in singles]
    assert batch.terminated.tolist() == [m.terminated for m in singles]
    assert batch.success.tolist() == [m.success for m in singles]
    assert batch.failed.tolist() == [m.failed for m in singles]


def walk_batch_and_monitors(spec, world, semantics, reward, n, steps, seed, stay=0.3,
                            reset_p=0.01, gamma=0.9, jump=False):
    """``n`` rows of robots walking the map (or jumping to region cells and corridor cells),
    staying with probability ``stay``, each row restarting when it ends and now and then at
    random; checks after every step and reset.
    Returns counts of what happened: episode ends, activations, deactivations (pending ->
    inactive) and done nodes lost to a subtree reset."""
    rng = np.random.default_rng(seed)
    A = len(spec.agent_ids)
    nbr = [list(world.graph.neighbors(v)) for v in range(world.num_nodes)]
    if jump:
        cells = [int(world.regions[r][0]) for r in world.region_names]
        cells += [v for v in range(world.num_nodes) if not world.regions_of(v)][:4]
        nbr = [cells] * world.num_nodes
    dock = world.regions["dock"]
    pos = np.array([[dock[(i + j) % len(dock)] for j in range(A)] for i in range(n)])
    batch = BatchMonitor(spec, world, n, reward=reward, gamma=gamma, semantics=semantics)
    singles = [Monitor(spec, world, reward=reward, gamma=gamma, semantics=semantics)
               for _ in range(n)]
    batch.reset(pos)
    for i, m in enumerate(singles):
        m.reset(pos[i].tolist())
    assert_batch_equals_monitors(batch, singles)
    seen = dict.fromkeys(("ends", "resets", "activated", "deactivated", "lost_done"), 0)
    for _ in range(steps):
        before = batch.status.copy()
        pos = np.array([[p if rng.random() < stay else rng.choice(nbr[p]) for p in row]
                        for row in pos])
        rb = batch.step(pos)
        assert rb.tolist() == [m.step(pos[i].tolist()) for i, m in enumerate(singles)]
        assert_batch_equals_monitors(batch, singles)
        now = batch.status
        seen["activated"] += int(((before == INACTIVE) & (now == PENDING)).sum())
        seen["deactivated"] += int(((before == PENDING) & (now == INACTIVE)).sum())
        seen["lost_done"] += int(((before == DONE) & (now == INACTIVE)).sum())
        seen["ends"] += int(batch.terminated.sum())
        restart = batch.terminated | (rng.random(n) < reset_p)
        if restart.any():
            seen["resets"] += int(restart.sum())
            batch.reset(pos, restart)
            for i in np.flatnonzero(restart):
                singles[i].reset(pos[i].tolist())
            assert_batch_equals_monitors(batch, singles)
    return seen


@pytest.mark.parametrize("name", ["opp_task1", "opp_task2", "opp_task3"])
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_matches_single_monitors(name, reward, semantics):
    # robots jumping between region cells: many letters flip many atoms at once
    world = load_map("supermarket_regions")
    spec = load_spec(name)
    rng = np.random.default_rng(7)
    n, horizon = 64, 60
    interesting = np.concatenate([world.regions[r] for r in world.region_names])
    trace = rng.choice(interesting, size=(horizon, n, len(spec.agent_ids)))
    batch = BatchMonitor(spec, world, n, reward=reward, gamma=0.9, semantics=semantics)
    singles = [Monitor(spec, world, reward=reward, gamma=0.9, semantics=semantics)
               for _ in range(n)]
    batch.reset(trace[0])
    for i, m in enumerate(singles):
        m.reset(trace[0, i].tolist())
    assert_batch_equals_monitors(batch, singles)
    for t in range(1, horizon):
        rb = batch.step(trace[t])
        rs = [m.step(trace[t, i].tolist()) for i, m in enumerate(singles)]
        assert rb.tolist() == rs  # the same float operations in the same order: bit for bit
        assert_batch_equals_monitors(batch, singles)


@pytest.mark.parametrize("name", ["opp_task1", "opp_task2", "opp_task3"])
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_matches_single_monitors_on_walks_across_resets(name, reward, semantics):
    """Robots walking the map (not jumping), rows restarting as they end: the skips of the
    compiled loop (quiet rows, unchanged nodes, cached resets) must change no number."""
    seen = walk_batch_and_monitors(load_spec(name), load_map("supermarket_regions"), semantics,
                                   reward, n=48, steps=300, seed=3, reset_p=0.02)
    assert seen["resets"] > 48  # rows restarted mid-run (ended, or at random)
    if semantics == "event":
        assert seen["activated"] == seen["deactivated"] == 0 and seen["ends"] > 48
    else:
        assert seen["activated"] > 0  # nodes started after letter 0


SECTIONS = ("grocery", "health", "outdoor", "pet", "furniture", "electronics", "dock",
            "packing")
# parent formulas over children a, b (, c) and an atom x; leaves over atoms x, y
PARENTS = {2: ("F(a & F b)", "F a & F b", "!b U a", "F a | F b", "F(x & F a) & F b",
               "F(a & x) | F b", "(!x U a) & F b", "F(a & F(x & F b))", "!a U (b | x)",
               "F(a & X F b)", "(F a | F x) & F b"),
           3: ("F(a & F(b & F c))", "F a & F b & F c", "(!c U a) & F b", "F a | (F b & F c)",
               "F(a & F b) | F c", "F(x & F a) & (!b U c)", "F(a & F(b | c))")}
LEAVES = ("F x", "F(x & F y)", "!y U x", "F x & F y", "F(x & X x)")


def random_hierarchy(rng, agents, depth=3):
    """A spec dict: a random tree (2-3 children per parent) of the formulas above."""
    nodes = {}

    def atom():
        return f"{SECTIONS[rng.integers(len(SECTIONS))]}_{agents[rng.integers(len(agents))]}"

    def fill(template, names):
        # (the templates' only lower-case letters are the variables)
        out = template.replace("x", "\0").replace("y", "\1")
        for var, name in zip("abc", names, strict=False):
            out = out.replace(var, name)
        return out.replace("\0", atom()).replace("\1", atom())

    def build(node, level):
        kids = 0 if level == depth or (level > 1 and rng.random() < 0.35) else rng.integers(2, 4)
        if not kids:
            nodes[node] = fill(LEAVES[rng.integers(len(LEAVES))], ())
            return
        names = [f"{node}_{j + 1}" for j in range(kids)]
        nodes[node] = fill(PARENTS[kids][rng.integers(len(PARENTS[kids]))], names)
        for name in names:
            build(name, level + 1)

    build("t1", 1)
    return {"name": "random", "map": "supermarket_regions",
            "agents": {a: {"start": "dock"} for a in agents}, "root": "t1", "nodes": nodes}


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_matches_monitors_on_random_hierarchies(reward, semantics):
    """Random trees of sequences, vetoes, alternatives and conjunctions under walking robots:
    activations, deactivations with subtree resets (done nodes included) and episode ends all
    happen, and the compiled loop agrees with ``Monitor`` on every number."""
    world = load_map("supermarket_regions")
    rng = np.random.default_rng(11)
    total = dict.fromkeys(("ends", "resets", "activated", "deactivated", "lost_done"), 0)
    for j in range(12):
        spec = load_spec(random_hierarchy(rng, ("r1",) if j % 2 else ("r1", "r2")), world)
        seen = walk_batch_and_monitors(spec, world, semantics, reward, n=16, steps=100, seed=j,
                                       stay=0.5, jump=True)
        for key, v in seen.items():
            total[key] += v
    assert total["ends"] > 100
    if semantics == "activation":
        assert total["activated"] > 100 and total["deactivated"] > 100 and total["lost_done"] > 10
    else:
        assert total["activated"] == total["deactivated"] == total["lost_done"] == 0


@pytest.mark.parametrize("reward", ["progress", "potential"])
def test_batch_monitor_counts_a_leaf_no_robot_can_move_as_monitor_does(reward):
    """A travelling leaf whose proposition no robot can make true (f = 0 wherever they are)
    beside one a robot walks to, both with travel tables: the compiled loop gives the first one
    a leg of constant fractions, and agrees with ``Monitor`` bit for bit."""
    world = load_map("supermarket_regions")
    spec = load_spec({"name": "t", "map": "supermarket_regions",
                      "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}},
                      "propositions": {"bell": {"region": "grocery", "agents": []}},
                      "root": "t1", "nodes": {"t1": "F t1_1 & F t1_2", "t1_1": "F bell",
                                              "t1_2": "F(grocery_r1 & F dock_r2)"}}, world)
    seen = walk_batch_and_monitors(spec, world, "activation", reward, n=8, steps=120, seed=1,
                                   stay=0.5, reset_p=0.05)
    assert seen["resets"] > 8


def _one_robot(nodes):
    return load_spec({"name": "t", "map": "supermarket_regions",
                      "agents": {"r1": {"start": "dock"}}, "root": "t1", "nodes": nodes})


def _drive(spec, world, semantics, regions, rows=1):
    """One robot through ``regions`` (a region's first cell, or a corridor cell for None) in
    ``rows`` BatchMonitor rows (resets after the first row copy the cached start) and one
    Monitor, compared at every letter; returns the Monitor and the statuses per letter."""
    corridor = next(v for v in range(world.num_nodes) if not world.regions_of(v))
    cells = [corridor if r is None else int(world.regions[r][0]) for r in regions]
    m = Monitor(spec, world, semantics=semantics)
    b = BatchMonitor(spec, world, rows, semantics=semantics)
    m.reset(cells[:1])
    b.reset(np.full((rows, 1), cells[0]))
    statuses = [m.status]
    assert_batch_equals_monitors(b, [m] * rows)
    for c in cells[1:]:
        r = m.step([c])
        assert b.step(np.full((rows, 1), c)).tolist() == [r] * rows
        assert_batch_equals_monitors(b, [m] * rows)
        statuses.append(m.status)
    return m, statuses


@pytest.mark.parametrize("first", ["dock", "grocery"])
def test_batch_monitor_reads_a_node_activated_late_from_the_next_letter(first):
    # t1_2 starts when t1_1 is done and reads from the next letter: the robot stays at grocery,
    # so no atom flips there; the compiled loop must read it all the same (also when it was
    # activated by letter 0, and in a row whose reset copied the cached start)
    world = load_map("supermarket_regions")
    spec = _one_robot({"t1": "F(t1_1 & F t1_2)", "t1_1": "F grocery_r1",
                       "t1_2": "F grocery_r1"})
    trace = [first, "grocery", "grocery"] if first == "dock" else ["grocery", "grocery"]
    m, statuses = _drive(spec, world, "activation", trace, rows=3)
    # letter where t1_1 gets done: t1_2 becomes active, is not done yet
    assert statuses[-2] == [PENDING, DONE, PENDING]
    assert m.success and m.done_step["t1_2"] == len(trace) - 1
    m, statuses = _drive(spec, world, "event", trace, rows=3)  # event: both done together
    assert statuses[-2] == [DONE, DONE, DONE]


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_resets_a_subtree_that_is_no_longer_relevant(semantics):
    # t1_1 is half done (t1_1_1) when outdoor makes it irrelevant: it and its subtree go back
    # to inactive (paying back t1_1_1's progress), and grocery counts for nothing afterwards
    world = load_map("supermarket_regions")
    spec = _one_robot({"t1": "(F t1_1 | F outdoor_r1) & F t1_2",
                       "t1_1": "F(t1_1_1 & F t1_1_2)", "t1_1_1": "F grocery_r1",
                       "t1_1_2": "F pet_r1", "t1_2": "F packing_r1"})
    trace = ["dock", "grocery", "outdoor", "grocery", None, "packing"]
    m, statuses = _drive(spec, world, semantics, trace, rows=2)
    assert m.success
    assert m.node_ids == ("t1", "t1_1", "t1_1_1", "t1_1_2", "t1_2")
    if semantics == "activation":
        assert statuses[1] == [PENDING, PENDING, DONE, PENDING, PENDING]
        assert statuses[2] == [PENDING, INACTIVE, INACTIVE, INACTIVE, PENDING]
        assert statuses[3] == statuses[2]
    else:
        assert statuses[2] == [PENDING, PENDING, DONE, PENDING, PENDING]


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_resets_the_pending_children_of_a_frozen_parent(semantics):
    # t1_1 done by t1_1_1 at furniture: its other child t1_1_2, half done, is reset, and the
    # root goes on to t1_2
    world = load_map("supermarket_regions")
    spec = _one_robot({"t1": "F(t1_1 & F t1_2)", "t1_1": "F t1_1_1 | F t1_1_2",
                       "t1_1_1": "F furniture_r1", "t1_1_2": "F(t1_1_2_1 & F t1_1_2_2)",
                       "t1_1_2_1": "F grocery_r1", "t1_1_2_2": "F pet_r1",
                       "t1_2": "F packing_r1"})
    m, statuses = _drive(spec, world, semantics,
                         ["dock", "grocery", "furniture", "grocery", "packing"], rows=2)
    assert m.success
    if semantics == "activation":
        k = {n: i for i, n in enumerate(m.node_ids)}
        at_furniture = statuses[2]
        assert at_furniture[k["t1_1"]] == DONE and at_furniture[k["t1_2"]] == PENDING
        assert {at_furniture[k[n]] for n in ("t1_1_2", "t1_1_2_1", "t1_1_2_2")} == {INACTIVE}


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_rereads_a_node_after_it_read_a_child_event(semantics):
    # t1 reads (grocery, t1_1 done) at step 1 and stays; at step 2 the same atoms without the
    # event accept it: a node that read an event must not be skipped at the next letter
    world = load_map("supermarket_regions")
    spec = _one_robot({"t1": "F(grocery_r1 & !t1_1)", "t1_1": "F grocery_r1"})
    m, _ = _drive(spec, world, semantics, ["dock", "grocery", "grocery"])
    assert m.success


@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_resets_only_the_given_rows(semantics):
    world = load_map("supermarket_regions")
    spec = load_spec("opp_task2")
    b = BatchMonitor(spec, world, 3, semantics=semantics)
    dock, furn = world.regions["dock"][0], world.regions["furniture"][0]
    b.reset(np.full((3, 1), dock))
    fresh = b.status[0].copy()
    b.step(np.full((3, 1), furn))
    before = b.state.copy()
    b.reset(np.full((3, 1), dock), rows=np.array([False, True, False]))
    assert (b.state[[0, 2]] == before[[0, 2]]).all()
    assert (b.status[1] == fresh).all() and b.t[1] == 0


def test_batch_monitor_semantics_must_be_known_and_match_the_compiled_spec():
    world = load_map("supermarket_regions")
    with pytest.raises(HLTLError, match="unknown semantics 'strict'"):
        BatchMonitor("opp_task1", world, 2, semantics="strict")
    c = CompiledSpec(load_spec("opp_task1", world), world, "event")
    assert BatchMonitor(None, world, 2, compiled=c).semantics == "event"
    with pytest.raises(HLTLError, match="compiled spec was built for 'event'"):
        BatchMonitor(None, world, 2, compiled=c, semantics="activation")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sets(st.sampled_from("abcd")), min_size=1, max_size=12))
def test_monitor_agrees_with_ltlf_semantics_on_leaves(trace):
    # a leaf's DFA accepts a prefix iff the LTLf evaluator accepts it; done at the first such
    from hltl_env.logic import evaluate, parse

    f = "(!d U a) & F(b & X c)"
    m = monitor({"t1": f})
    m.reset_label(trace[0])
    for x in trace[1:]:
        m.step_label(x)
    first = next((i for i in range(len(trace)) if evaluate(parse(f), trace[: i + 1])), None)
    assert m.done_step.get("t1") == first


# ------------------------------------------------------------------ the memoised product automaton


class ListMonitor:
    """The monitor before memoisation, as reference: ``advance_nodes`` on mutable lists at every
    letter, progress and the remaining fractions recomputed (the topmost frozen ancestor found
    by walking up), the quiet-letter shortcut."""

    def __init__(self, compiled, reward, gamma):
        self.c, self.mode, self.gamma = compiled, reward, gamma
        self.plan, self.activity = compiled.step_plan(), compiled.activity_plan()
        self.travel = compiled.travel()

    def _rho(self, pos):
        """Sum of the remaining fractions: the non-travelling nodes in node order, then the
        travelling leaves in walk order (the monitor's order, so the sums agree bit for bit)."""
        c, status = self.c, self.status
        rho, moving = [], []
        for k in range(c.num_nodes):
            top, x = PENDING, k
            while x >= 0:
                if status[x] in (DONE, FAILED):
                    top = status[x]
                x = c.parent[x]
            if top == PENDING and status[k] == PENDING and self.travel[k] is not None:
                rho.append(0.0)
                moving.append(k)
            elif top != PENDING or status[k] == INACTIVE:
                rho.append(0.0 if top == DONE else 1.0)
            else:
                rho.append(min(1.0, self.distance[k] / self.norm[k]))
        total = 0.0
        for k in range(c.num_nodes):
            if k not in moving:
                total += rho[k]
        for k in sorted(moving, key=c.order.index):
            f = max(0.0, *(self.travel[k][self.state[k], a, p] for a, p in enumerate(pos)))
            total += min(1.0, (self.distance[k] - 1.0 + float(f)) / self.norm[k])
        return total

    def _advance(self, g, reset_distance, norm, start=False):
        from hltl_env.spec.monitor import advance_nodes

        c = self.c
        progress, events, resets = advance_nodes(
            self.plan, c.letters_of(g), self.state, self.status, self.frozen, self.distance,
            reset_distance, norm, self.activity, c.initial_distance, start)
        return progress, events, resets

    def reset(self, g, pos):
        from hltl_env.spec.monitor import INF

        c, K = self.c, self.c.num_nodes
        self.state, self.status, self.frozen = [0] * K, c.initial_status(), [0] * K
        d0 = list(c.initial_distance)
        self.distance = list(d0)
        _, events, resets = self._advance(g, d0, [1.0] * K, start=True)
        self.reset_distance = list(self.distance)
        self.norm = [d if 0 < d < INF else 1.0 for d in self.distance]
        self.t, self.done_step, self.failed_step = -1, {}, {}
        self._events(events, resets)
        self.t, self.quiet = 0, -1 if events or resets else g
        self.rho = self.rho0 = self._rho(pos)
        self.phi = 0.0

    def _events(self, events, resets):
        self.progress = [1.0 if s == DONE else 0.0 if s or rd in (0, math.inf)
                         else max(0.0, min(1.0, 1.0 - d / rd))
                         for s, d, rd in zip(self.status, self.distance, self.reset_distance,
                                             strict=True)]
        ids = self.c.node_ids
        self.events = [(ids[k], "done" if s == DONE else "failed") for k, s in events]
        for node, what in self.events:
            (self.done_step if what == "done" else self.failed_step)[node] = self.t + 1
        for k in resets:
            for x in (k, *self.c.subtree[k]):
                self.done_step.pop(ids[x], None)
                self.failed_step.pop(ids[x], None)
        root = self.status[self.c.root]
        self.terminated, self.success, self.failed = root != PENDING, root == DONE, root == FAILED

    def step(self, g, pos):
        if self.terminated:
            self.events = []
            return 0.0
        if g == self.quiet:
            self.t += 1
            self.events = []
        else:
            before_state = (list(self.state), list(self.status))
            _, events, resets = self._advance(g, self.reset_distance, self.norm)
            self._events(events, resets)
            self.t += 1
            self.quiet = g if (list(self.state), list(self.status)) == before_state else -1
        win, lose = self.success, self.failed
        if self.mode == "sparse":
            return 1.0 if win else -1.0 if lose else 0.0
        before, self.rho = self.rho, self._rho(pos)
        if self.mode == "progress":
            return (before - self.rho) + (1.0 if win else -1.0 if lose else 0.0)
        phi, self.phi = self.phi, 0.0 if self.terminated else max(0.0, (self.rho0 - self.rho)
                                                                   / self.c.num_nodes)
        return (1.0 if win else 0.0) + self.gamma * self.phi - phi


def _walk(rng, nbr, pos, stay=0.4):
    return [p if rng.random() < stay else int(rng.choice(nbr[p])) for p in pos]


@pytest.mark.parametrize("name", ["opp_task1", "opp_task2", "opp_task3"])
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
def test_memoised_monitor_equals_list_stepping_on_long_walks(name, reward):
    """Every step of a long walk across resets: the memoised monitor, one that clears its tables
    every step and the list-stepping reference agree exactly (rewards bit for bit)."""
    from hltl_env.spec import CompiledSpec

    world = load_map("supermarket_regions")
    spec = load_spec(name, world)
    compiled = CompiledSpec(spec, world)
    cached = Monitor(spec, world, reward=reward, gamma=0.9, compiled=compiled)
    fresh = Monitor(spec, world, reward=reward, gamma=0.9, compiled=compiled, cache_limit=0)
    ref = ListMonitor(compiled, reward, 0.9)
    bits = compiled.agent_bits.tolist()
    rng = np.random.default_rng(11)
    nbr = [list(world.graph.neighbors(v)) for v in range(world.num_nodes)]
    A = len(spec.agent_ids)
    fields = ("state", "status", "frozen", "distance", "reset_distance", "norm", "progress",
              "events", "done_step", "failed_step", "terminated", "success", "failed", "t")
    episodes = hits = 0
    pos = None
    for step in range(3000):
        if pos is None or ref.terminated or rng.random() < 0.01:
            # starts anywhere: letters 0 differ, and so do the reset distances
            pos = [int(p) for p in rng.choice(world.num_nodes, A)]
            g = 0
            for i, p in enumerate(pos):
                g |= bits[i][p]
            for m in (cached, fresh):
                m.reset(pos)
            ref.reset(g, pos)
            episodes += 1
            rewards = [0.0, 0.0, 0.0]
        else:
            pos = _walk(rng, nbr, pos)
            g = 0
            for i, p in enumerate(pos):
                g |= bits[i][p]
            hits += g in cached.hstate.next
            rewards = [cached.step(pos), fresh.step(pos), ref.step(g, pos)]
        assert rewards[0] == rewards[1] == rewards[2], step
        for f in fields:
            assert getattr(cached, f) == getattr(fresh, f) == getattr(ref, f), (step, f)
    assert episodes > 20 and hits > 1000  # many episodes, and most steps were table look-ups
    assert len(fresh._states) == 1  # the uncached one kept only its current configuration
    assert cached.episode_reward == fresh.episode_reward


def test_configurations_are_interned_and_tables_stay_bounded():
    world = load_map("supermarket_regions")
    spec = load_spec("opp_task1", world)
    m = Monitor(spec, world, cache_limit=12)
    big = Monitor(spec, world)
    rng = np.random.default_rng(5)
    nbr = [list(world.graph.neighbors(v)) for v in range(world.num_nodes)]
    start = [int(p) for p in world.start_nodes("dock", 3, rng)]
    m.reset(start)
    first = m.hstate
    m.reset(start)
    assert m.hstate is first  # same letter 0: the same object, so caches may key on identity
    clears = 0
    for _ in range(40):
        pos = list(start)
        for mon in (m, big):
            mon.reset(pos)
        for _ in range(60):
            pos = _walk(rng, nbr, pos, stay=0.1)
            size = m._size
            assert m.step(pos) == big.step(pos)
            clears += m._size < size
            assert m._size <= m.cache_limit
            assert m.state == big.state and m.status == big.status and m.events == big.events
            if m.terminated:
                break
    assert clears > 0 and big._size > m.cache_limit  # the small one cleared, and kept going
