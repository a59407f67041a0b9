"""The spec sampler: seeded, validated, planner-checked, bounded, split without leaks."""

from __future__ import annotations

import re

import numpy as np
import pytest

from hltl_env.errors import HLTLError
from hltl_env.logic import parse
from hltl_env.planning import plan
from hltl_env.planning.sample import (
    DEFAULT_TEAM,
    EXCLUDED,
    LEVELS,
    Knobs,
    SpecSampler,
    build,
    canonical_key,
    split_of,
    structure_key,
)
from hltl_env.spec import Monitor, load_spec
from hltl_env.spec import sample as sample_mod  # where build and draw live

REGIONS = ("grocery", "health", "outdoor", "pet", "furniture", "electronics")
ATOM = re.compile(r"\b([a-z]+)_(r\d+)\b")


def _only(relation: str, **kw) -> Knobs:
    """Knobs whose root (and every composite) is of one relation kind, leaves right below."""
    base = dict(depth=(1, 1), leaves=(3, 3), branching=(3, 3), relations={relation: 1.0},
                leaf_kinds={"visit": 1.0}, returns=0.0, robots=(2, 3))
    base.update(kw)
    return Knobs(**base)


def _atoms(text: str) -> set[str]:
    return {m.group(0) for m in ATOM.finditer(text)}


def _run(spec, letters: list[set[str]]) -> Monitor:
    """The monitor after letter 0 = {} and then ``letters``."""
    m = Monitor(spec)
    m.reset_label(set())
    for letter in letters:
        if m.terminated:
            break
        m.step_label(letter)
    return m


def _status(m: Monitor, node: str) -> str:
    from hltl_env.spec import STATUS_NAMES

    return STATUS_NAMES[m.status[m.node_ids.index(node)]]


@pytest.fixture(scope="module")
def regions_sampler():
    return SpecSampler("supermarket_regions", knobs=Knobs.level(LEVELS - 1))


# -- determinism and validity -------------------------------------------------------------------


def test_same_rng_state_gives_the_same_spec():
    a = SpecSampler("supermarket_regions", knobs=Knobs.level(2))
    b = SpecSampler("supermarket_regions", knobs=Knobs.level(2))
    ra, rb = np.random.default_rng(7), np.random.default_rng(7)
    got_a = [a.sample(ra).to_dict() for _ in range(5)]
    got_b = [b.sample(rb).to_dict() for _ in range(5)]
    assert got_a == got_b
    assert len({str(d["nodes"]) for d in got_a}) == 5  # and not all the same spec
    # the name carries the seed that rebuilds it
    seed = int(got_a[0]["name"].split("_")[1])
    assert a.draw(seed).to_dict() == got_a[0]


def test_samples_validate_and_fit_team_map_and_bound(regions_sampler):
    s = regions_sampler
    rng = np.random.default_rng(0)
    regions = set(s.world.region_names)
    for _ in range(200):
        spec = s.sample(rng)
        assert spec.map == "supermarket_regions"
        assert len(spec.node_ids) <= s.max_nodes
        assert set(spec.agent_ids) <= set(DEFAULT_TEAM)
        for ap in spec.atomic_propositions:
            region, robot = ap.rsplit("_", 1)
            assert region in regions and robot in spec.agents
        assert split_of(spec) == "train"
        assert re.fullmatch(r"t1(_\d+)*", spec.root)
        assert all(re.fullmatch(r"t1(_\d+)*", n) for n in spec.node_ids)
    assert s.draws == 200 + s.redraws


def test_grid_samples_are_planned_on_the_grid(grid):
    s = SpecSampler("supermarket", knobs=Knobs.level(2))
    rng = np.random.default_rng(1)
    for _ in range(8):
        spec = s.sample(rng)
        assert spec.map == "supermarket"
        p = plan(spec, grid, planner="fast", seed=0, improve=False)
        assert p.done_step[spec.root] == p.makespan


def test_regions_check_of_a_grid_sampler_returns_grid_specs():
    s = SpecSampler("supermarket", knobs=Knobs.level(1), check_map="regions")
    assert s.check_world.name == "supermarket_regions" and s.world.name == "supermarket"
    spec = s.sample(np.random.default_rng(3))
    assert spec.map == "supermarket"
    assert load_spec(spec.to_dict()).map == "supermarket"  # valid on the grid map it names


def test_max_nodes_is_a_true_bound_for_every_level():
    for lv in range(LEVELS):
        k = Knobs.level(lv)
        rng = np.random.default_rng(lv)
        most = 0
        for _ in range(600):
            d = build(int(rng.integers(2 ** 62)), k, DEFAULT_TEAM, "supermarket_regions",
                      REGIONS)
            if d is None:
                continue
            n = len(d["nodes"])
            leaves = sum(1 for x in d["nodes"] if not any(y.startswith(x + "_")
                                                           for y in d["nodes"]))
            assert n <= k.max_nodes(), (lv, d)
            assert k.leaves[0] <= leaves <= k.leaves[1] or (k.depth[0] == 0 and leaves == 1)
            most = max(most, n)
        assert most >= k.max_nodes() // 2  # the bound is not loose by orders of magnitude


def test_levels_grow_from_one_robot_to_the_opp_tasks_size():
    first, last = Knobs.level(0), Knobs.level(LEVELS - 1)
    assert first.robots == (1, 1) and first.leaves[1] <= 2 and first.depth[1] <= 1
    assert last.robots[1] == 3 and last.leaves[1] >= 13 and last.depth == (2, 3)
    assert set(last.relations) == set(sample_mod.RELATIONS)
    bounds = [Knobs.level(k).max_nodes() for k in range(LEVELS)]
    assert bounds == sorted(bounds)
    # the opp tasks fit the top level's bound
    for name in ("opp_task1", "opp_task2", "opp_task3"):
        assert len(load_spec(name).node_ids) <= last.max_nodes()
    with pytest.raises(HLTLError, match="levels are 0"):
        Knobs.level(LEVELS)


def test_bad_knobs_say_what_is_allowed():
    with pytest.raises(HLTLError, match="depth"):
        Knobs(depth=(1, 5))
    with pytest.raises(HLTLError, match="unknown kind.*allowed"):
        Knobs(relations={"sometimes": 1.0})
    with pytest.raises(HLTLError, match="coherence"):
        Knobs(coherence=1.5)
    with pytest.raises(HLTLError, match="split"):
        SpecSampler("supermarket_regions", split="validation")


# -- relation and leaf kinds, with their semantics -----------------------------------------------


def _leaf_letter(spec, leaf: str) -> set[str]:
    """A letter at which ``leaf`` (a visit, joint or wait-free leaf) is done at once."""
    return _atoms(spec.nodes[leaf])


def _sampled(knobs: Knobs, n: int = 3, seed: int = 0, **kw):
    s = SpecSampler("supermarket_regions", knobs=knobs, split="all", **kw)
    rng = np.random.default_rng(seed)
    return [s.sample(rng) for _ in range(n)]


def test_sequence_children_count_only_in_order():
    checked = 0
    for spec in _sampled(_only("sequence"), n=4):
        kids = spec.children[spec.root]
        assert spec.nodes[spec.root] == "F(t1_1 & F(t1_2 & F t1_3))"
        letters = [_leaf_letter(spec, c) for c in kids]
        assert _run(spec, letters).success
        if letters != letters[::-1]:  # (A, B, A read backwards is itself)
            backward = _run(spec, letters[::-1])
            assert not backward.success and not backward.failed  # early visits do not count
            checked += 1
    assert checked


def test_any_order_accepts_every_order():
    for spec in _sampled(_only("any")):
        kids = spec.children[spec.root]
        assert _run(spec, [_leaf_letter(spec, c) for c in reversed(kids)]).success
        assert _run(spec, [_leaf_letter(spec, c) for c in kids]).success


def test_partial_order_accepts_the_child_order_and_not_its_reverse():
    checked = 0
    for spec in _sampled(_only("partial", leaves=(4, 4), branching=(4, 4)), n=4):
        kids = spec.children[spec.root]
        assert "F(" in spec.nodes[spec.root]
        letters = [_leaf_letter(spec, c) for c in kids]
        assert _run(spec, letters).success
        if letters != letters[::-1]:
            assert not _run(spec, letters[::-1]).success
            checked += 1
    assert checked


def test_either_is_done_by_one_alternative():
    for spec in _sampled(_only("either", leaves=(2, 2), branching=(2, 2), attempt=0.0)):
        assert spec.nodes[spec.root] == "F t1_1 | F t1_2"
        m = _run(spec, [_leaf_letter(spec, "t1_2")])
        assert m.success
        assert _status(m, "t1_1") == "inactive"


def test_avoid_until_fails_when_the_veto_finishes_first():
    specs = _sampled(_only("avoid", robots=(1, 1), branching=(2, 2)), n=4)
    for spec in specs:
        kids = spec.children[spec.root]
        goals, veto = kids[:-1], kids[-1]
        assert f"!{veto} U" in spec.nodes[spec.root]
        veto_letter = _leaf_letter(spec, veto)
        # the veto region is one its robot needs for none of the goals: the spec can be met
        assert not veto_letter & set().union(*(_leaf_letter(spec, g) for g in goals))
        first = _run(spec, [veto_letter] + [_leaf_letter(spec, g) for g in goals])
        assert first.failed and _status(first, spec.root) == "failed"
        last = _run(spec, [_leaf_letter(spec, g) for g in goals] + [veto_letter])
        assert last.success


def test_wait_for_needs_the_waiting_robot_there_first():
    for spec in _sampled(_only("wait", robots=(2, 2), robots_per_leaf=(2, 2))):
        w, arrive, joint = spec.children[spec.root]
        assert spec.nodes[spec.root] == f"F {w} & F({arrive} & F {joint})"
        (y_atom,) = _atoms(spec.nodes[arrive])
        x_atom = next(a for a in _atoms(spec.nodes[w]) if a != y_atom)
        together = _atoms(spec.nodes[joint])
        # X waits, Y arrives, then they do the joint part
        ok = _run(spec, [{x_atom}, {x_atom, y_atom}, together])
        assert ok.success
        # Y there first: the waiting leaf is not done, so neither is the group
        early = _run(spec, [{y_atom}, {x_atom, y_atom}, together])
        assert not early.success
        assert _status(early, w) == "pending"


def test_go_back_leaves_come_last():
    specs = _sampled(_only("sequence", leaves=(4, 4), branching=(2, 2), returns=1.0, nested_returns=0.0), n=4)
    for spec in specs:
        kids = spec.children[spec.root]
        r = _atoms(spec.nodes[kids[-2]]).pop().split("_")[1]
        assert spec.nodes[kids[-2]] == f"F packing_{r}"
        assert spec.nodes[kids[-1]] == f"F dock_{r}"


def test_nested_go_back_is_its_own_sequence_child():
    specs = _sampled(_only("any", depth=(2, 2), leaves=(4, 4), branching=(2, 2), returns=1.0,
                           nested_returns=1.0), n=3)
    seen = 0
    for spec in specs:
        for n, text in spec.nodes.items():
            if re.fullmatch(rf"F\({n}_1 & F {n}_2\)", text) and \
                    spec.nodes[f"{n}_1"].startswith("F packing_"):
                assert spec.nodes[f"{n}_2"].startswith("F dock_")
                seen += 1
    assert seen >= 1


@pytest.mark.parametrize("kind, pattern", [
    ("visit", r"F [a-z]+_r\d"),
    ("joint", r"F\(([a-z]+)_r\d & \1_r\d\)"),
    ("multi", r"F [a-z]+_r\d & F [a-z]+_r\d"),
])
def test_each_leaf_kind_occurs_when_asked(kind, pattern):
    knobs = Knobs(depth=(1, 1), leaves=(2, 3), relations={"any": 1.0}, leaf_kinds={kind: 1.0},
                  returns=0.0, robots=(2, 3))
    for spec in _sampled(knobs, n=3):
        for leaf in spec.leaves:
            assert re.fullmatch(pattern, spec.nodes[leaf]), spec.nodes[leaf]
        for leaf in spec.leaves:
            atoms = sorted(_atoms(spec.nodes[leaf]))
            # done at the letter of all its atoms; a joint leaf not by its robots one by one,
            # a multi leaf also so (any order), a visit has one atom
            assert _status(_run(spec, [set(atoms)]), leaf) == "done"
            apart = _status(_run(spec, [{a} for a in atoms]), leaf)
            assert apart == {"visit": "done", "joint": "pending", "multi": "done"}[kind]


def test_every_relation_kind_occurs_at_the_top_level():
    s = SpecSampler("supermarket_regions", knobs=Knobs.level(LEVELS - 1), split="all")
    rng = np.random.default_rng(5)
    text = " ".join(" ".join(s.sample(rng).nodes.values()) for _ in range(40))
    assert " U t1" in text                   # avoid-until
    assert " | F t1" in text                 # either
    assert re.search(r"F\(t1[_\d]* & F\(t1", text)   # sequences / chains
    assert re.search(r"& !\w+_r\d & \(", text)        # a wait-for leaf
    assert "F packing_r" in text and "F dock_r" in text


# -- planner check and re-draws ------------------------------------------------------------------


def test_redraws_are_counted_and_infeasible_specs_never_returned(regions):
    # one robot and a veto among many leaves: the veto often names a region the goals need
    knobs = Knobs(depth=(1, 2), leaves=(9, 12), branching=(3, 4), robots=(1, 1),
                  relations={"avoid": 1.0, "any": 1.0}, leaf_kinds={"multi": 1.0},
                  returns=0.0)
    s = SpecSampler("supermarket_regions", knobs=knobs, split="all")
    rng = np.random.default_rng(0)
    got = [s.sample(rng) for _ in range(6)]
    assert s.redraw_reasons["planner"] >= 1
    assert s.redraws == sum(s.redraw_reasons.values()) == s.draws - len(got)
    for spec in got:  # what is returned does have a plan
        p = plan(spec, regions, planner="fast", seed=0, improve=False)
        assert p.done_step[spec.root] == p.makespan


def test_pool_gives_distinct_specs_and_is_seeded():
    s = SpecSampler("supermarket_regions", knobs=Knobs.level(1))
    a = s.pool(12, seed=3, progress=False)
    assert len({canonical_key(x) for x in a}) == 12
    assert [x.to_dict() for x in a] == [x.to_dict() for x in s.pool(12, seed=3, progress=False)]


# -- the held-out split and the excluded tasks ---------------------------------------------------


def test_canonical_key_ignores_node_ids_and_sibling_order():
    spec = load_spec("opp_task1")
    renamed = {}
    ids = {n: f"n{i}" for i, n in enumerate(reversed(spec.node_ids))}
    for n, f in spec.formulas.items():
        renamed[ids[n]] = str(f.substitute({c: ids[c] for c in spec.children[n]}))
    other = load_spec(dict(spec.to_dict(), root=ids[spec.root], nodes=renamed))
    assert canonical_key(other) == canonical_key(spec)
    swapped = dict(spec.to_dict()["nodes"], t1_4_2="F pet_r2")
    changed = load_spec(dict(spec.to_dict(), nodes=swapped))
    assert canonical_key(changed) != canonical_key(spec)
    # a region swap keeps the structure when the new region is otherwise unused by the spec
    moved = load_spec(dict(spec.to_dict(), nodes=dict(spec.to_dict()["nodes"],
                                                       t1_4_2="F electronics_r2")))
    assert structure_key(moved) == structure_key(spec)


def test_train_and_test_splits_are_disjoint():
    knobs = Knobs.level(1)
    train = SpecSampler("supermarket_regions", knobs=knobs, split="train")
    test = SpecSampler("supermarket_regions", knobs=knobs, split="test")
    a = {canonical_key(train.sample(np.random.default_rng(i))) for i in range(40)}
    b = {canonical_key(test.sample(np.random.default_rng(i))) for i in range(15)}
    assert a and b and not a & b
    assert test.redraw_reasons["split"] > train.redraw_reasons["split"]


def test_excluded_tasks_are_never_returned(monkeypatch):
    s = SpecSampler("supermarket", knobs=Knobs.level(LEVELS - 1), split="all")
    for name in EXCLUDED:
        data = load_spec(name).to_dict()
        monkeypatch.setattr(sample_mod, "build", lambda *a, data=data, **k: dict(data))
        assert s.draw(0) is None
    assert s.redraw_reasons["excluded"] == len(EXCLUDED)


def test_excluded_keys_are_the_opp_tasks():
    s = SpecSampler("supermarket_regions", knobs=Knobs.level(0))
    for name in ("opp_task1", "opp_task2", "opp_task3"):
        assert canonical_key(load_spec(name)) in s.excluded


def test_redundant_either_is_one_subtree_for_two_robots_and_both_attempt():
    knobs = Knobs(depth=(2, 2), leaves=(4, 4), branching=(2, 2), robots=(2, 2),
                  relations={"either": 1.0, "sequence": 1.0}, leaf_kinds={"visit": 1.0},
                  returns=0.0, redundant=1.0, attempt=1.0)
    seen = 0
    for spec in _sampled(knobs, n=12, seed=2):
        root = spec.nodes[spec.root]
        if "|" not in root or not _atoms(root):
            continue
        seen += 1
        a, b = spec.children[spec.root][-2:]
        x, y = spec.agent_ids
        swap = {x: y, y: x}

        def swapped(text: str, swap=swap) -> str:
            return ATOM.sub(lambda m: f"{m.group(1)}_{swap[m.group(2)]}", text)

        sub_a = sorted(n for n in spec.node_ids if n == a or n.startswith(a + "_"))
        for n in sub_a:
            assert spec.nodes[b + n[len(a):]] == swapped(spec.nodes[n]).replace(a, b)
        # the parent asks for each alternative's first visit too: one alternative is not enough
        firsts = _atoms(root)
        assert len(firsts) == 2
        leaves_a = [n for n in sub_a if not spec.children[n]]
        only_a = _run(spec, [_leaf_letter(spec, n) for n in leaves_a])
        assert not only_a.success
        both = _run(spec, [_leaf_letter(spec, n) for n in leaves_a] + [firsts])
        assert both.success
    assert seen


# -- flatten: visits written inline, as people write them ---------------------------------------

def test_flatten_writes_a_node_over_single_visits_as_one_node():
    from hltl_env.planning.sample import flatten_nodes

    nodes = {"t1": "F(t1_1 & F(t1_2 & F t1_3))", "t1_1": "F grocery_r1",
             "t1_2": "F(health_r1 & health_r2)", "t1_3": "F packing_r1"}
    flat = flatten_nodes(nodes, "t1", np.random.default_rng(0), 1.0)
    assert list(flat) == ["t1"]
    assert parse(flat["t1"]) == parse("F(grocery_r1 & F(health_r1 & health_r2 & F packing_r1))")
    assert flatten_nodes(nodes, "t1", np.random.default_rng(0), 0.0) == nodes


def test_flatten_goes_bottom_up_and_keeps_nodes_over_other_children():
    from hltl_env.planning.sample import flatten_nodes

    nodes = {"t1": "F t1_1 | F t1_2", "t1_1": "!t1_1_2 U t1_1_1", "t1_1_1": "F pet_r1",
             "t1_1_2": "F dock_r2", "t1_2": "F grocery_r1 & F pet_r1"}
    flat = flatten_nodes(nodes, "t1", np.random.default_rng(0), 1.0)
    # the avoid-until over two visits becomes one node; the root keeps its children (one is
    # that new node, the other a two-visit leaf: neither is a single visit)
    assert flat == {"t1": "F t1_1 | F t1_2", "t1_1": str(parse("!dock_r2 U pet_r1")),
                    "t1_2": "F grocery_r1 & F pet_r1"}


def test_a_flattening_sampler_draws_valid_specs_with_flat_nodes():
    from dataclasses import replace

    s = SpecSampler("supermarket_regions", knobs=replace(Knobs.level(1), flatten=1.0))
    rng = np.random.default_rng(3)
    specs = [s.sample(rng) for _ in range(6)]
    # every node over single visits was written inline: no composite has only visit children
    for spec in specs:
        for n in spec.node_ids:
            kids = spec.children[n]
            assert not kids or not all(
                str(spec.formulas[c]).startswith("F ") and len(spec.formulas[c].aps) == 1
                and not spec.children[c] for c in kids), (n, spec.formulas)
    assert any(len(spec.node_ids) == 1 for spec in specs)
