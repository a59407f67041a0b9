"""Node words for the viewer: each node's formula read as a short phrase."""

from __future__ import annotations

from hltl_env.spec import load_spec
from hltl_env.viz.labels import node_labels, node_words
from tests.viz.hand import HAND_SPECS, write_spec


def test_leaves_say_who_goes_where():
    w = node_words(load_spec("opp_task1"))
    assert w["t1_3_2"] == "r1 to pet"
    assert w["t1_1_3"] == "r1+r3 to furniture"  # together
    assert w["t1_1_1"] == "r1 waits at furniture for r3"  # the waiting idiom


def test_parents_read_their_childrens_words_in_order():
    w = node_words(load_spec("opp_task1"))
    assert w["t1_2"] == "r3 to packing, then dock"  # one robot named once
    assert w["t1_3"] == "r1 to outdoor, then pet, then packing, then dock"
    w2 = node_words(load_spec("opp_task2"))
    assert w2["t1_1_2"] == "r1 to health and grocery"


def test_vetoes_and_declared_propositions(tmp_path):
    veto = load_spec(str(write_spec(tmp_path / "v.yaml", "veto", HAND_SPECS["veto"])))
    assert node_words(veto)["t1"] == "no r1 to outdoor before r1 to furniture"
    dish = node_words(load_spec("dishwasher"))  # descriptions of declared propositions
    assert dish["t1_1_1"] == "plates are put into the lower rack"


def test_labels_keep_the_id_and_are_cut_to_width():
    labels = node_labels(load_spec("opp_task1"), width=20)
    assert labels["t1_3_2"] == "t1_3_2: r1 to pet"
    assert labels["t1_3"].startswith("t1_3: r1 to outdoor")
    assert labels["t1_3"].endswith("…") and len(labels["t1_3"]) == len("t1_3: ") + 20
