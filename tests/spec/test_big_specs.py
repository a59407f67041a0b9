"""Specs past what one machine word holds: more than 64 nodes, more than 63 atoms."""

from functools import cache

import numpy as np
import pytest

from hltl_env.planning.generate import generate
from hltl_env.spec import INACTIVE, PENDING, BatchMonitor, Monitor, load_spec
from hltl_env.world import load_map


def every_region_spec(robots: int, regions: tuple[str, ...]) -> dict:
    """Every robot visits every region, in order; the robots in any order: robots x regions
    atoms (8 x 8 = 64: the sign bit of the first word is an atom)."""
    nodes = {"t": " & ".join(f"F {r}" for r in (f"r{i + 1}" for i in range(robots)))}
    for i in range(robots):
        legs = [f"r{i + 1}_{j}" for j in range(len(regions))]
        chain = legs[-1]
        for leg in reversed(legs[:-1]):
            chain = f"F({leg} & {chain})" if chain.startswith("F") else f"F({leg} & F {chain})"
        nodes[f"r{i + 1}"] = chain
        nodes.update({leg: f"F {reg}_r{i + 1}" for leg, reg in zip(legs, regions, strict=True)})
    return {"name": f"every_region_{robots}", "map": "supermarket_regions",
            "agents": {f"r{i + 1}": {"start": "dock"} for i in range(robots)},
            "root": "t", "nodes": nodes}


@cache
def big(which: str):
    world = load_map("supermarket_regions")
    if which == "every_region":
        regions = ("dock", *(r for r in world.region_names if r != "dock"))  # dock first
        return world, load_spec(every_region_spec(8, regions), world)
    robots, leaves, precedence = {"40x40": (40, 40, 0.5), "30x90": (30, 90, 0.2)}[which]
    return world, load_spec(generate(robots, leaves, seed=0, precedence=precedence), world)


@pytest.mark.filterwarnings("ignore::hltl_env.errors.SpecWarning")
@pytest.mark.parametrize("reward", ["progress", "potential", "sparse"])
@pytest.mark.parametrize("semantics", ["activation", "event"])
@pytest.mark.parametrize("which, atom_words", [("40x40", 1), ("30x90", 2), ("every_region", 1)])
def test_batch_monitor_matches_monitors_on_specs_of_more_than_64_nodes_or_63_atoms(
        which, atom_words, reward, semantics):
    # 40x40: two words of node bitmasks, activation, reads and resets cross the word boundary;
    # 30x90: 78 atoms, a letter of two words (and three words of nodes); every_region: 64 atoms,
    # the last one the sign bit of the letter's one word
    world, spec = big(which)
    n, A = 12, len(spec.agent_ids)
    batch = BatchMonitor(spec, world, n, reward=reward, semantics=semantics)
    K, W = len(spec.node_ids), (len(spec.node_ids) + 63) // 64
    assert K > 64 and batch.pending.shape == (n, W) and batch.atoms.shape == (n, atom_words)
    assert len(spec.atomic_propositions) == {"40x40": 42, "30x90": 78, "every_region": 64}[which]
    singles = [Monitor(spec, world, reward=reward, semantics=semantics) for _ in range(n)]
    rng = np.random.default_rng(5)
    cells = np.concatenate([world.regions[r] for r in world.region_names])
    pos = rng.choice(cells, size=(n, A))
    if which == "every_region":  # from the dock, where every chain starts
        pos = rng.choice(world.regions["dock"], size=(n, A))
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
    batch = BatchMonitor(spec, world, 1)  # and BatchMonitor: a letter of two words
    assert batch.atoms.shape == (1, 2)
    rng = np.random.default_rng(0)
    cells = np.concatenate([world.regions[r] for r in world.region_names])
    pos = rng.choice(cells, size=len(spec.agent_ids)).tolist()
    by_pos.reset(pos)
    by_label.reset_label(label(pos))
    batch.reset(np.array([pos]))
    for _ in range(30):
        pos = [p if rng.random() > 0.3 else int(rng.choice(cells)) for p in pos]
        # (a monitor driven by labels counts travelling leaves with f = 1: its reward differs)
        by_label.step_label(label(pos))
        assert by_pos.step(pos) == batch.step(np.array([pos]))[0]
        assert by_pos.state == by_label.state == batch.state[0].tolist()
        assert by_pos.status == by_label.status == batch.status[0].tolist()
    assert sum(by_pos.status) > 10  # nodes got done along the way
