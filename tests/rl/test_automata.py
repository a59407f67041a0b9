import numpy as np
import pytest

from hltl_env.rl.automata import AutomataStepper
from hltl_env.spec import CompiledSpec, Monitor, load_spec
from hltl_env.world import load_map


@pytest.mark.parametrize("semantics", ["activation", "event"])
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
@pytest.mark.parametrize("name", ["opp_task1", "opp_task2"])
def test_stepper_matches_monitor_on_random_walks(name, reward, semantics):
    world = load_map("supermarket_regions")
    spec = load_spec(name, world)
    compiled = CompiledSpec(spec, world, semantics)
    monitor = Monitor(spec, world, reward=reward, compiled=compiled)
    stepper = AutomataStepper(compiled, reward=reward)
    bits = compiled.agent_bits
    rng = np.random.default_rng(0)
    nbr = world.neighbors
    for _ in range(20):
        pos = [int(v) for v in world.start_nodes("dock", len(spec.agent_ids), rng)]
        monitor.reset(pos)
        mask = int(np.bitwise_or.reduce([bits[i][p] for i, p in enumerate(pos)]))
        config = stepper.initial(mask, pos)
        assert config == tuple(monitor.state) + tuple(monitor.status)
        for _ in range(200):
            before = pos
            pos = [int(rng.choice([p, *[u for u in nbr[p] if u >= 0]])) for p in pos]
            r = monitor.step(pos)
            mask = int(np.bitwise_or.reduce([bits[i][p] for i, p in enumerate(pos)]))
            config, r2, terminal = stepper.step(config, mask, (before, pos))
            assert config == tuple(monitor.state) + tuple(monitor.status)
            assert r2 == pytest.approx(r, abs=1e-9)
            assert stepper.distances(config) == monitor.distance
            assert terminal == monitor.terminated
            if terminal:
                break


def test_without_positions_the_stepper_pays_as_a_monitor_driven_by_labels():
    world = load_map("supermarket_regions")
    spec = load_spec("opp_task2", world)
    compiled = CompiledSpec(spec, world)
    monitor = Monitor(spec, world, compiled=compiled)
    stepper = AutomataStepper(compiled)
    names = {r: set(world.regions[r]) for r in world.region_names}
    path = [int(world.regions["dock"][0])]
    for region in ("furniture", "outdoor"):
        while path[-1] not in names[region]:
            p = path[-1]
            d = world.dist[p, world.regions[region]].min()
            path.append(next(int(u) for u in world.neighbors[p]
                             if u >= 0 and world.dist[u, world.regions[region]].min() < d))
    label = [{f"{r}_r1" for r, cells in names.items() if p in cells} for p in path]
    monitor.reset_label(label[0])
    config = stepper.initial(int(compiled.agent_bits[0][path[0]]))
    for p, lab in zip(path[1:], label[1:], strict=True):
        config, r, _ = stepper.step(config, int(compiled.agent_bits[0][p]))
        assert r == monitor.step_label(lab)
    assert monitor.done_step.keys() == {"t1_1_1_1", "t1_1_1_2", "t1_1_1"}


def test_distances_follow_the_monitor():
    world = load_map("supermarket_regions")
    spec = load_spec("opp_task2", world)
    compiled = CompiledSpec(spec, world)
    monitor = Monitor(spec, world, compiled=compiled)
    stepper = AutomataStepper(compiled)
    start = [int(world.regions["dock"][0])]
    monitor.reset(start)
    config = stepper.initial(int(compiled.agent_bits[0][start[0]]), start)
    assert stepper.distances(config) == monitor.distance
    assert stepper.remaining(config, start) == pytest.approx(sum(monitor.remaining))
    assert stepper.potential(config, start) == 0.0
