"""Specs past what one machine word holds: more than 64 nodes, more than 63 atoms."""

import numpy as np
import pytest

from hltl_env.errors import SpecError
from hltl_env.planning.generate import generate
from hltl_env.spec import INACTIVE, PENDING, BatchMonitor, Monitor, load_spec
from hltl_env.world import load_map


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
@pytest.mark.parametrize("semantics", ["activation", "event"])
def test_batch_monitor_matches_monitors_on_a_spec_of_more_than_64_nodes(reward, semantics):
    # two words of node bitmasks: activation, reads and resets cross the word boundary
    world = load_map("supermarket_regions")
    spec = load_spec(generate(40, 40, seed=0, precedence=0.5), world)
    n, A = 12, len(spec.agent_ids)
    batch = BatchMonitor(spec, world, n, reward=reward, semantics=semantics)
    assert len(spec.node_ids) > 64 and batch.pending.shape == (n, 2)
    singles = [Monitor(spec, world, reward=reward, semantics=semantics) for _ in range(n)]
    rng = np.random.default_rng(5)
    cells = np.concatenate([world.regions[r] for r in world.region_names])
    pos = rng.choice(cells, size=(n, A))
    batch.reset(pos)
    for i, m in enumerate(singles):
        m.reset(pos[i].tolist())
    events = activated = 0
    code = {"done": 1, "failed": 2}
    for _ in range(120):
        # a few robots jump to region cells each step, the others stay: nodes finish in turn
        pos = pos.copy()
        movers = rng.random((n, A)) < 0.2
        pos[movers] = rng.choice(cells, size=movers.sum())
        before = batch.status.copy()
        rb = batch.step(pos)
        rs = [m.step(pos[i].tolist()) for i, m in enumerate(singles)]
        assert rb.tolist() == rs
        assert batch.state.tolist() == [m.state for m in singles]
        assert batch.status.tolist() == [m.status for m in singles]
        assert batch.active.tolist() == [m.active for m in singles]
        assert batch.distance.tolist() == [m.distance for m in singles]
        assert batch.progress.tolist() == np.float32([m.progress for m in singles]).tolist()
        assert batch.event.tolist() == [[code.get(dict(m.events).get(k), 0) for k in m.node_ids]
                                        for m in singles]
        events += int((batch.event != 0).sum())
        activated += int(((before == INACTIVE) & (batch.status == PENDING)).sum())
        ended = batch.terminated.copy()
        if ended.any():  # (event semantics: precedence violations end episodes early)
            batch.reset(pos, ended)
            for i in np.flatnonzero(ended):
                singles[i].reset(pos[i].tolist())
            assert batch.status.tolist() == [m.status for m in singles]
    assert events > 50  # leaves and their parents finished along the way
    assert activated > 20 if semantics == "activation" else activated == 0


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
def test_monitor_on_positions_equals_monitor_on_labels_past_63_atoms():
    # 70 robots: 74 agent-region atoms, more than an int64 letter holds
    world = load_map("supermarket_regions")
    spec = load_spec(generate(70, 70, seed=0), world)
    assert len(spec.atomic_propositions) > 63
    regions = {r: set(world.regions[r]) for r in world.region_names}

    def label(pos):
        return {f"{r}_{a}" for a, p in zip(spec.agent_ids, pos, strict=True)
                for r, cells in regions.items() if p in cells} & set(spec.atomic_propositions)

    by_pos, by_label = Monitor(spec, world), Monitor(spec, world)
    rng = np.random.default_rng(0)
    cells = np.concatenate([world.regions[r] for r in world.region_names])
    pos = rng.choice(cells, size=len(spec.agent_ids)).tolist()
    by_pos.reset(pos)
    by_label.reset_label(label(pos))
    for _ in range(30):
        pos = [p if rng.random() > 0.3 else int(rng.choice(cells)) for p in pos]
        assert by_pos.step(pos) == by_label.step_label(label(pos))
        assert by_pos.state == by_label.state and by_pos.status == by_label.status
    assert sum(by_pos.status) > 10  # nodes got done along the way
    with pytest.raises(SpecError, match="63 bits"):
        BatchMonitor(spec, world, 2)
