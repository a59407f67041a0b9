"""BatchMonitor on a spec too big for one bitmask word: the same numbers as Monitor."""

import numpy as np
import pytest

from hltl_env.planning.generate import generate
from hltl_env.spec import BatchMonitor, Monitor, load_spec
from hltl_env.world import load_map


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
@pytest.mark.parametrize("reward", ["progress", "potential"])
def test_batch_monitor_matches_monitors_on_a_spec_of_more_than_64_nodes(reward):
    world = load_map("supermarket_regions")
    spec = load_spec(generate(40, 40, seed=0), world)
    n, A = 12, len(spec.agent_ids)
    batch = BatchMonitor(spec, world, n, reward=reward)
    assert len(spec.node_ids) > 64 and batch.pending.shape == (n, 2)
    singles = [Monitor(spec, world, reward=reward) for _ in range(n)]
    rng = np.random.default_rng(5)
    cells = np.concatenate([world.regions[r] for r in world.region_names])
    pos = rng.choice(cells, size=(n, A))
    batch.reset(pos)
    for i, m in enumerate(singles):
        m.reset(pos[i].tolist())
    events = 0
    for _ in range(80):
        # a few robots jump to region cells each step, the others stay: nodes finish in turn
        pos = pos.copy()
        movers = rng.random((n, A)) < 0.2
        pos[movers] = rng.choice(cells, size=movers.sum())
        rb = batch.step(pos)
        rs = [m.step(pos[i].tolist()) for i, m in enumerate(singles)]
        assert rb.tolist() == rs
        assert batch.state.tolist() == [m.state for m in singles]
        assert batch.status.tolist() == [m.status for m in singles]
        assert batch.distance.tolist() == [m.distance for m in singles]
        events += int((batch.event != 0).sum())
    assert events > 50  # leaves and their parents finished along the way
