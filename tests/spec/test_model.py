"""Spec loading and validation: every rule of docs/semantics.md, each error message checked."""

import os
import warnings

import pytest

from hltl_env.errors import SpecError, SpecWarning
from hltl_env.spec import load_spec, save_spec

SHIPPED = ["opp_task1", "opp_task2", "opp_task3", "dishwasher"]


def mapless(nodes, root="t1", **extra):
    props = {p: {"description": p} for p in ("a", "b", "c", "d")}
    return {"name": "t", "propositions": props, "root": root, "nodes": nodes, **extra}


def write(tmp_path, text, name="bad.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_specs_load_by_name_from_any_directory(name, tmp_path):
    old = os.getcwd()
    os.chdir(tmp_path)
    try:
        spec = load_spec(name)
    finally:
        os.chdir(old)
    assert spec.name == name and spec.root == "t1"
    assert spec.level["t1"] == 1 and all(spec.level[c] == 2 for c in spec.children["t1"])


def test_opp_task2_tree_has_gpt4_levels():
    spec = load_spec("opp_task2")
    assert spec.depth == 4
    assert spec.children["t1"] == ("t1_1", "t1_2", "t1_3")
    assert spec.children["t1_1_1"] == ("t1_1_1_1", "t1_1_1_2")
    assert spec.leaves == ("t1_1_1_1", "t1_1_1_2", "t1_1_2_1", "t1_1_2_2", "t1_1_3_1",
                           "t1_1_3_2", "t1_2", "t1_3")
    assert spec.bottom_up[-1] == "t1"


def test_save_then_load_gives_the_same_spec(tmp_path):
    spec = load_spec("opp_task3")
    out = save_spec(spec, tmp_path / "sub" / "copy.yaml")
    again = load_spec(out)
    assert again.to_dict() == spec.to_dict()
    assert not list(out.parent.glob(".*tmp"))  # atomic write leaves no temporary file


def test_dict_spec_and_spec_object_are_accepted():
    spec = load_spec(mapless({"t1": "F(t1_1 & F t1_2)", "t1_1": "F a", "t1_2": "F b"}))
    assert load_spec(spec) is spec
    assert spec.children["t1"] == ("t1_1", "t1_2") and spec.parent["t1_2"] == "t1"


def test_unknown_spec_name_suggests_shipped_ones():
    with pytest.raises(SpecError, match=r"no spec file 'opp_tsk1' \(did you mean 'opp_task1'"):
        load_spec("opp_tsk1")


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    p = write(tmp_path, "root: t1\nnodes:\n  t1: [unclosed\n")
    with pytest.raises(SpecError, match=r"bad.yaml:\d+: not valid YAML \(line \d+, column \d+\)"):
        load_spec(p)


def test_unknown_top_level_key_lists_allowed_keys():
    with pytest.raises(SpecError, match=r"unknown key 'nodse' \(allowed: name, instruction"):
        load_spec({"root": "t1", "nodse": {}, "nodes": {"t1": "F a"}})


def test_missing_root_is_an_error():
    with pytest.raises(SpecError, match="missing required key 'root'"):
        load_spec({"nodes": {"t1": "true"}})


def test_parse_error_names_node_line_and_column(tmp_path):
    text = ("propositions: {a: {}}\nroot: t1\nnodes:\n  t1: \"F t1_1\"\n"
            "  t1_1: \"F (a &)\"\n")
    with pytest.raises(SpecError) as e:
        load_spec(write(tmp_path, text))
    msg = str(e.value)
    assert msg.startswith(f"{tmp_path / 'bad.yaml'}:5: node t1_1, column 7:"), msg
    assert e.value.node == "t1_1" and e.value.column == 7


def test_unknown_proposition_suggests_the_closest_name(tmp_path):
    text = ("map: supermarket\nagents: {r1: {start: dock}}\nroot: t1\nnodes:\n"
            "  t1: \"F t1_1\"\n  t1_1: \"F furnture_r1\"\n")
    with pytest.raises(SpecError) as e:
        load_spec(write(tmp_path, text))
    msg = str(e.value)
    assert ":6: node t1_1, column 3: unknown proposition 'furnture_r1'" in msg
    assert "unknown proposition 'furnture_r1': no region 'furnture' (did you mean 'furniture'?" in msg


def test_unknown_robot_is_named():
    spec = {"map": "supermarket", "agents": {"r1": {}}, "root": "t1", "nodes": {"t1": "F dock_r4"}}
    with pytest.raises(SpecError, match=r"node t1, column 3: unknown proposition 'dock_r4': "
                                        r"no robot 'r4' \(known: r1\)"):
        load_spec(spec)


def test_mapless_spec_must_declare_its_propositions():
    with pytest.raises(SpecError, match="unknown proposition 'e': declare it under 'propositions'"):
        load_spec(mapless({"t1": "F e"}))


def test_node_with_two_parents_is_rejected():
    with pytest.raises(SpecError, match="node t1_2, column 3: node t1_1 has two parents, t1 and t1_2"):
        load_spec(mapless({"t1": "F t1_1 & F t1_2", "t1_1": "F a", "t1_2": "F t1_1"}))


def test_cycle_is_reported():
    with pytest.raises(SpecError, match=r"cycle: t1_1 -> t1_2 -> t1_1|cycle: t1_2 -> t1_1 -> t1_2"):
        load_spec(mapless({"t1": "F a", "t1_1": "F t1_2", "t1_2": "F t1_1"}))


def test_unreachable_node_is_reported():
    with pytest.raises(SpecError, match="node t1_9: node t1_9 is not reachable from the root t1"):
        load_spec(mapless({"t1": "F a", "t1_9": "F b"}))


def test_root_must_be_a_node():
    with pytest.raises(SpecError, match=r"root 't2' is not a node \(known: t1\)"):
        load_spec(mapless({"t1": "F a"}, root="t2"))


def test_root_cannot_be_a_child():
    with pytest.raises(SpecError, match="the root t1 cannot be a child"):
        load_spec(mapless({"t1": "F t1_1", "t1_1": "F t1"}))


def test_non_cosafe_formula_is_rejected():
    with pytest.raises(SpecError, match="node t1: formula is not co-safe: G"):
        load_spec(mapless({"t1": "G a"}))


def test_composite_conjoined_at_same_instant_warns():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_spec(mapless({"t1": "F(t1_1 & a)", "t1_1": "F b"}))
    msgs = [str(w.message) for w in caught if w.category is SpecWarning]
    assert msgs and "t1_1 is conjoined with a at the same instant" in msgs[0]


def test_composite_with_negated_literals_does_not_warn():
    """``F(t1_1 & !a)`` (finish t1_1 away from a) and ``!t1_2`` hold at most instants."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", SpecWarning)
        load_spec(mapless({"t1": "F(t1_1 & !a & !t1_2) & F t1_2", "t1_1": "F b", "t1_2": "F c"}))


def test_bad_node_id_is_rejected():
    with pytest.raises(SpecError, match=r"node id 'T1' must match"):
        load_spec(mapless({"T1": "F a"}, root="T1"))


def test_unknown_start_region_is_named():
    spec = {"map": "supermarket", "agents": {"r1": {"start": "dok"}}, "root": "t1",
            "nodes": {"t1": "F dock_r1"}}
    with pytest.raises(SpecError, match=r"agent r1 starts in unknown region 'dok' \(did you mean"):
        load_spec(spec)


def test_unknown_map_is_named():
    with pytest.raises(SpecError, match="map 'supermarkt'"):
        load_spec({"map": "supermarkt", "root": "t1", "nodes": {"t1": "F a"}})


def test_declared_region_proposition_is_known():
    spec = load_spec({"map": "supermarket", "agents": {"r1": {}, "r2": {}},
                      "propositions": {"packed": {"region": "packing"}},
                      "root": "t1", "nodes": {"t1": "F packed"}})
    assert spec.atomic_propositions == ("packed",)


def test_bind_replaces_roles_with_robots():
    spec = load_spec({"map": "supermarket",
                      "agents": {"r1": {"type": "a"}, "r2": {"type": "b"}},
                      "roles": {"picker": {"type": "a"}},
                      "root": "t1", "nodes": {"t1": "F(furniture_picker & F dock_picker)"}})
    bound = spec.bind({"picker": "r1"})
    assert not bound.roles
    assert bound.atomic_propositions == ("dock_r1", "furniture_r1")
    with pytest.raises(SpecError, match="bound to unknown agent 'r9'"):
        spec.bind({"picker": "r9"})


# -- all errors at once ----------------------------------------------------------------------


def test_every_error_of_a_spec_is_reported_at_once_with_its_line(tmp_path):
    p = write(tmp_path, "name: many\nmap: supermarket\nagents: {r1: {start: dock}}\n"
                        "colour: red\n"
                        "root: t\nnodes:\n"
                        "  t: \"F t1 & F t2 & F t3\"\n"
                        "  t1: \"F furnture_r1\"\n"
                        "  t2: \"F (grocery_r1 &\"\n"
                        "  t3: \"G pet_r2\"\n")
    with pytest.raises(SpecError) as e:
        load_spec(p)
    # the top-level key first: the file cannot be read further before it is mended
    assert "unknown key 'colour'" in str(e.value) and f"{p}:4:" in str(e.value)
    fixed = write(tmp_path, p.read_text().replace("colour: red\n", ""), "fixed.yaml")
    with pytest.raises(SpecError) as e:
        load_spec(fixed)
    lines = str(e.value).splitlines()
    assert lines[-1] == "(3 errors)"
    assert lines[0].startswith(f"{fixed}:8: node t2, column ")  # the parse error
    assert any(ln.startswith(f"{fixed}:7: node t1, column 3: unknown proposition "
                             "'furnture_r1'") for ln in lines)
    assert any(ln.startswith(f"{fixed}:9: node t3") and "pet_r2" in ln for ln in lines)
    assert [x.node for x in e.value.errors] == ["t2", "t1", "t3"]
    assert e.value.node == "t2" and e.value.line == 8  # the first one's fields


def test_tree_errors_are_all_reported():
    d = mapless({"t1": "F t2 & F a", "t2": "F b", "t3": "F c", "t4": "F t5", "t5": "F t4",
                 "t6": "G a"})
    with pytest.raises(SpecError) as e:
        load_spec(d)
    text = str(e.value)
    assert "node t3 is not reachable from the root t1" in text
    assert "cycle: t4 -> t5 -> t4" in text or "cycle: t5 -> t4 -> t5" in text
    assert "not co-safe: G a" in text


def test_at_most_twenty_errors_are_listed_with_the_count():
    nodes = {"t1": "F t2 & F t3 & F t4"} | {
        f"t{n}": " & ".join(f"F x{n}{k}" for k in range(10)) for n in (2, 3, 4)}
    with pytest.raises(SpecError) as e:
        load_spec({"name": "t", "map": "supermarket", "root": "t1", "nodes": nodes})
    lines = str(e.value).splitlines()
    assert len(lines) == 21 and lines[-1] == "(30 errors, the first 20 shown)"


def test_one_error_reads_as_before():
    with pytest.raises(SpecError) as e:
        load_spec(mapless({"t1": "F zz"}))
    assert "\n" not in str(e.value) and e.value.errors == [e.value]


# -- the list form of agents -------------------------------------------------------------------


def test_agents_may_be_a_list_of_ids(tmp_path):
    p = write(tmp_path, "name: two\nmap: supermarket\nagents: [r1, r2]\nroot: t\nnodes:\n"
                        "  t: \"F grocery_r1 & F pet_r2\"\n")
    spec = load_spec(p)
    assert spec.agent_ids == ("r1", "r2") and spec.agents["r1"].start is None


def test_a_list_of_agents_with_a_repeat_is_refused():
    with pytest.raises(SpecError, match="lists 'r1' twice"):
        load_spec({"name": "t", "map": "supermarket", "agents": ["r1", "r1"], "root": "t",
                   "nodes": {"t": "F grocery_r1"}})
