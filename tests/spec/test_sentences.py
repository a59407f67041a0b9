"""The per-sentence checks of ``tests/spec/sentences.py`` on hand-written region traces, and the
activation monitor on the same traces: it accepts the ones that respect every sentence and
rejects each one that breaks a sentence."""

from __future__ import annotations

from functools import cache

import pytest

from hltl_env.spec import Monitor, load_spec
from hltl_env.world import load_map
from tests.spec.sentences import (
    CHECKS,
    failed_sentences,
    parse_trace,
    positions_of,
    region_trace,
    task1_meeting,
)

T = parse_trace

# Every sentence holds. Task 2 and 3 also pass a region early (grocery before furniture,
# packing before the last item): under the strict reading that does not count and does not harm.
GOOD = {
    "opp_task1": T(r1="dock - furniture*3 - outdoor - pet - packing - dock",
                   r2="dock - health - grocery - packing - dock",
                   r3="dock - - furniture*2 - packing - dock"),
    "opp_task2": T(r1="dock - grocery - outdoor - furniture - grocery - health - pet - "
                      "electronics - packing - dock"),
    "opp_task3": T(r1="dock - grocery - health - pet - packing - electronics - packing - dock",
                   r2="dock - outdoor - packing - dock",
                   r3="dock - outdoor - packing"),
}

# (task, the check whose sentence the trace breaks, trace, every check it fails: the broken one
# and the ones whose "after ..." it leaves without a start)
BAD = [
    ("opp_task1", "check_task1_r1_waits_for_r3",       # Robot_3 is there first and waits
     T(r1="dock - - furniture*2 - outdoor - pet - packing - dock",
       r2="dock - health - grocery - packing - dock",
       r3="dock - furniture*3 - packing - dock"),
     {"check_task1_r1_waits_for_r3", "check_task1_r3_packing_then_dock",
      "check_task1_r1_outdoor_then_pet", "check_task1_r1_packing_then_dock"}),
    ("opp_task1", "check_task1_r3_packing_then_dock",  # Robot_3 packs before the furniture
     T(r1="dock - furniture*5 - outdoor - pet - packing - dock",
       r2="dock - health - grocery - packing - dock",
       r3="dock - packing - - furniture*2 - dock"),
     {"check_task1_r3_packing_then_dock"}),
    ("opp_task1", "check_task1_r1_outdoor_then_pet",   # issue 12's plan: outdoor, pet, furniture
     T(r1="dock - outdoor - pet - furniture*3 - packing - dock",
       r2="dock - health - grocery - packing - dock",
       r3="dock - - - - - - furniture*2 - packing - dock"),
     {"check_task1_r1_outdoor_then_pet", "check_task1_r1_packing_then_dock"}),
    ("opp_task1", "check_task1_r1_packing_then_dock",  # Robot_1 packs before outdoor and pet
     T(r1="dock - furniture*3 - packing - outdoor - pet - dock",
       r2="dock - health - grocery - packing - dock",
       r3="dock - - furniture*2 - packing - dock"),
     {"check_task1_r1_packing_then_dock"}),
    ("opp_task1", "check_task1_r2_medicine_then_grocery",  # grocery first, never after medicine
     T(r1="dock - furniture*3 - outdoor - pet - packing - dock",
       r2="dock - grocery - health - packing - dock",
       r3="dock - - furniture*2 - packing - dock"),
     {"check_task1_r2_medicine_then_grocery", "check_task1_r2_packing_then_dock"}),
    ("opp_task1", "check_task1_r2_packing_then_dock",  # Robot_2 packs before the grocery
     T(r1="dock - furniture*3 - outdoor - pet - packing - dock",
       r2="dock - health - packing - grocery - dock",
       r3="dock - - furniture*2 - packing - dock"),
     {"check_task1_r2_packing_then_dock"}),
    ("opp_task2", "check_task2_furniture_and_outdoor_first",  # outdoor never visited
     T(r1="dock - furniture - health - grocery - pet - electronics - packing - dock"),
     {c.__name__ for c in CHECKS["opp_task2"]}),
    ("opp_task2", "check_task2_then_pharmaceutical_and_grocery",  # grocery only on the way
     T(r1="dock - grocery - outdoor - furniture - health - pet - electronics - packing - dock"),
     {"check_task2_then_pharmaceutical_and_grocery", "check_task2_lastly_electronics_and_pet",
      "check_task2_packing_then_dock"}),
    ("opp_task2", "check_task2_lastly_electronics_and_pet",  # pet before the second group only
     T(r1="dock - outdoor - pet - furniture - health - grocery - electronics - packing - dock"),
     {"check_task2_lastly_electronics_and_pet", "check_task2_packing_then_dock"}),
    ("opp_task2", "check_task2_packing_then_dock",     # packing before the last item
     T(r1="dock - outdoor - furniture - health - grocery - pet - packing - electronics - dock"),
     {"check_task2_packing_then_dock"}),
    ("opp_task3", "check_task3_r1_items_any_order",    # no electronics
     T(r1="dock - grocery - health - pet - packing - dock",
       r2="dock - outdoor - packing - dock", r3="dock - outdoor - packing"),
     {"check_task3_r1_items_any_order", "check_task3_r1_packing_then_dock"}),
    ("opp_task3", "check_task3_r1_packing_then_dock",  # packing only before the last item
     T(r1="dock - grocery - health - pet - packing - electronics - dock",
       r2="dock - outdoor - packing - dock", r3="dock - outdoor - packing"),
     {"check_task3_r1_packing_then_dock"}),
    ("opp_task3", "check_task3_r2_or_r3_finishes",     # both try, neither finishes in order
     T(r1="dock - grocery - health - pet - electronics - packing - dock",
       r2="dock - packing - outdoor - dock", r3="dock - outdoor - packing"),
     {"check_task3_r2_or_r3_finishes"}),
    ("opp_task3", "check_task3_both_attempt",          # Robot_3 never leaves the dock
     T(r1="dock - grocery - health - pet - electronics - packing - dock",
       r2="dock - outdoor - packing - dock", r3="dock"),
     {"check_task3_both_attempt"}),
]
BAD_IDS = [b[1].removeprefix("check_") for b in BAD]
MAPS = ("supermarket_regions", "supermarket")


@cache
def world(name: str):
    return load_map(name)


def run_monitor(task: str, trace, map_name: str = "supermarket_regions",
                semantics: str = "activation") -> Monitor:
    spec = load_spec(task)
    w = world(map_name)
    m = Monitor(spec, w, semantics=semantics)
    steps = positions_of(w, trace, list(spec.agents))
    m.reset(steps[0])
    for pos in steps[1:]:
        m.step(pos)
        if m.terminated:
            break
    return m


def test_every_check_is_exercised_by_exactly_one_bad_trace():
    names = [c.__name__ for cs in CHECKS.values() for c in cs]
    assert sorted(names) == sorted(b[1] for b in BAD)


@pytest.mark.parametrize("task", list(GOOD))
def test_good_trace_respects_every_sentence(task):
    assert failed_sentences(task, GOOD[task]) == []


@pytest.mark.parametrize("task, check, trace, fails", BAD, ids=BAD_IDS)
def test_bad_trace_breaks_its_sentence(task, check, trace, fails):
    assert set(failed_sentences(task, trace)) == fails
    assert check in fails


@pytest.mark.parametrize("map_name", MAPS)
@pytest.mark.parametrize("task", list(GOOD))
def test_monitor_accepts_the_good_traces(task, map_name):
    m = run_monitor(task, GOOD[task], map_name)
    assert m.success, m.info()


@pytest.mark.parametrize("map_name", MAPS)
@pytest.mark.parametrize("task, check, trace, fails", BAD, ids=BAD_IDS)
def test_monitor_rejects_each_bad_trace(task, check, trace, fails, map_name):
    m = run_monitor(task, trace, map_name)
    assert not m.success


def test_task1_steps_of_the_good_trace():
    """The meeting is at step 3 (Robot_3 steps in, Robot_1 is there); the joint retrieval comes
    after Robot_3's arrival (Table II "after which"), at step 4; Robot_1's outdoor at 6 counts."""
    trace = GOOD["opp_task1"]
    assert task1_meeting(trace) == 3
    m = run_monitor("opp_task1", trace)
    done = m.done_step
    assert (done["t1_1_1"], done["t1_1_2"], done["t1_1_3"], done["t1_1"]) == (3, 3, 4, 4)
    assert done["t1_3_1"] == 6 and done["t1_3_4"] == 12 and done["t1"] == 12


def test_task1_early_outdoor_does_not_count():
    """Issue 12's plan (outdoor and pet before the furniture meeting, then packing and dock):
    activation leaves t1_3 waiting for an outdoor visit after the meeting."""
    trace = next(b[2] for b in BAD if b[1] == "check_task1_r1_outdoor_then_pet")
    m = run_monitor("opp_task1", trace)
    assert not m.success and not m.failed
    assert m.done_step.get("t1_3_1") is None and m.done_step["t1_1"] == 8


def test_region_trace_of_map_nodes():
    w = world("supermarket_regions")
    steps = [[w.node("dock.n"), w.node("j5")], [w.node("grocery.w"), w.node("packing")]]
    assert region_trace(w, steps, ["r1", "r2"]) == {"r1": ["dock", "grocery"],
                                                   "r2": [None, "packing"]}
    assert region_trace(w, positions_of(w, GOOD["opp_task3"], ["r1", "r2", "r3"]),
                        ["r1", "r2", "r3"]) == GOOD["opp_task3"]
