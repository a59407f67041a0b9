"""The grammar-based reader: each construct of the grammar, the guarantee, and the pipeline route.

Every expected formula is compared by LTLf language equivalence, so a test fails when the
meaning changes, not when the printing does.
"""

from __future__ import annotations

import pytest

from hltl_env.errors import TranslationError
from hltl_env.logic import equivalent
from hltl_env.nl.reader import ReadError, read_text
from hltl_env.nl.reader.words import Vocabulary, correct, edit_distance, tokenize

ROOMS = Vocabulary({"red": ("red", "red room"), "blue": ("blue", "blue room"),
                    "green": ("green", "green room"), "yellow": ("yellow", "yellow room")},
                   ("r1",))


def reads(text: str, expected: str, vocab: Vocabulary = ROOMS) -> None:
    got = read_text(text, vocab)
    assert equivalent(got, expected), f"{text!r} -> {got}, expected {expected}"


@pytest.mark.parametrize("text, expected", [
    # path words: goal, waypoint, start
    ("go to the red room", "F red_r1"),
    ("move into the large red rectangular room", "F red_r1"),
    ("head toward the green one", "F green_r1"),
    ("enter the blue room", "F blue_r1"),
    ("go through the blue room to the green room", "F(blue_r1 & F green_r1)"),
    ("go to the green room via the blue room", "F(blue_r1 & F green_r1)"),
    ("go to the green room by way of the blue room", "F(blue_r1 & F green_r1)"),
    ("pass through the yellow room to reach the red room", "F(yellow_r1 & F red_r1)"),
    ("walk past the yellow room into the red room", "F(yellow_r1 & F red_r1)"),
    ("go from the blue room to the green room", "F green_r1"),
    ("visit the red room on the way to the green room", "F(red_r1 & F green_r1)"),
    # coordination scope
    ("go through the yellow or red room to the blue room",
     "F((yellow_r1 | red_r1) & F blue_r1)"),
    ("go through either the red or blue room to reach the green room",
     "F((red_r1 | blue_r1) & F green_r1)"),
    ("go to the red room and the blue room", "F red_r1 & F blue_r1"),
    ("go to the blue room and then to the green room", "F(blue_r1 & F green_r1)"),
    ("go through the blue room and enter the green room", "F(blue_r1 & F green_r1)"),
    ("enter the red room and then the green room", "F(red_r1 & F green_r1)"),
    # subordinate clauses
    ("walk through the red room until you reach the green room", "F(red_r1 & F green_r1)"),
    ("go to the green room before the blue room", "F(green_r1 & F blue_r1)"),
    ("go to the blue room after going through the red room", "F(red_r1 & F blue_r1)"),
    ("go to the red room after the blue room", "F(blue_r1 & F red_r1)"),
    ("go to the yellow room by first entering the green room", "F(green_r1 & F yellow_r1)"),
    ("to reach the blue room go through the green room", "F(green_r1 & F blue_r1)"),
    ("first enter the green room and then move to the blue room", "F(green_r1 & F blue_r1)"),
    ("go to the blue room but only via the green room", "F(green_r1 & F blue_r1)"),
    ("go to the yellow room keep going and stop when you reach the green room",
     "F(yellow_r1 & F green_r1)"),
    # negation with its scope: avoided until the goal is reached
    ("go to the blue room while avoiding the red room", "!red_r1 U blue_r1"),
    ("move to the large blue room while avoiding the small red room",
     "!red_r1 U blue_r1"),
    ("go to the green room without entering the yellow room",
     "!yellow_r1 U green_r1"),
    ("don't go through the red room towards the green room",
     "!red_r1 U green_r1"),
    ("go to blue but not through red", "!red_r1 U blue_r1"),
    ("never follow the red path to reach the yellow room", "!red_r1 U yellow_r1"),
    ("only go through rooms that are not green to get to the blue room",
     "!green_r1 U blue_r1"),
    ("walk through any room except the green room to enter the red room",
     "!green_r1 U red_r1"),
    ("stay out of the red room and go to the blue room", "!red_r1 U blue_r1"),
    ("keep away from the yellow room on your way to the green room",
     "!yellow_r1 U green_r1"),
    ("while avoiding the red room follow the shortest path to the green room",
     "!red_r1 U green_r1"),
    ("go to the blue room but do not use the green room to get there",
     "!green_r1 U blue_r1"),
    # counts
    ("go to the red room twice", "F(red_r1 & F(!red_r1 & F red_r1))"),
    # pronouns
    ("move into the yellow room then stop once you enter it", "F yellow_r1"),
    # typos and fillers
    ("please go thru the blu rom to the grene room", "F(blue_r1 & F green_r1)"),
    ("the robot must go to the yelow room", "F yellow_r1"),
    # several sentences: one after the other
    ("Go to the red room. Then go to the blue room.", "F(red_r1 & F blue_r1)"),
])
def test_constructs(text: str, expected: str) -> None:
    reads(text, expected)


@pytest.mark.parametrize("text, says", [
    ("go to the pink room", "unknown word 'pink'"),
    ("go to the kitchen and then to the red room", "unknown word 'kitchen'"),
    ("go through the red and blue room to the green room", "ambiguous"),
    ("avoid the yellow room and enter the yellow room through the red room",
     "both a place to go to and one to avoid"),
    ("avoid the red room", "no place to go to"),
    ("go to", "ends before"),
    ("go red red to", "cannot read"),
])
def test_refusals_name_the_problem(text: str, says: str) -> None:
    with pytest.raises(ReadError, match=says):
        read_text(text, ROOMS)


def test_two_readings_of_different_meaning_are_refused_showing_both() -> None:
    from hltl_env.nl.reader.compose import Reading, Step, Target
    from hltl_env.nl.reader.read import _one_meaning

    red, blue = Step(Target(("red",)), ("r1",)), Step(Target(("blue",)), ("r1",))
    same = [Reading((red, blue)), Reading((red, blue, blue))]     # F(r & F(b & F b)) = F(r & F b)
    assert _one_meaning("x", same, ("r1",)) in same
    with pytest.raises(ReadError, match="two readings of different meaning") as e:
        _one_meaning("red then blue", [Reading((red, blue)), Reading((blue, red))], ("r1",))
    assert "F(red_r1 & F blue_r1)" in str(e.value) and "F(blue_r1 & F red_r1)" in str(e.value)


def test_a_refusal_is_a_translation_error_with_the_word_position() -> None:
    with pytest.raises(TranslationError) as e:
        read_text("go to the mauve room", ROOMS)
    assert "column 11" in str(e.value)
    assert e.value.span == (10, 15)


def test_typos_are_fixed_only_when_one_word_is_nearest() -> None:
    assert correct("rom", ROOMS) == "room"
    assert [t.kind for t in tokenize("thru", ROOMS)] == ["VIA"]   # a word of the table
    assert correct("yelow", ROOMS) == "yellow"
    assert correct("bed", ROOMS) is None            # short words are never guessed into "red"
    assert correct("zzzzzz", ROOMS) is None
    assert edit_distance("throught", "through") == 1
    assert edit_distance("ab", "ba") == 1           # an adjacent swap is one edit


def test_places_come_from_the_vocabulary_only() -> None:
    store = Vocabulary({"health": ("health", "pharmacy", "medicine"), "packing": ("packing",
                                                                                   "checkout")},
                       ("r1",))
    reads("take the medicine to the checkout", "F(health_r1 & F packing_r1)", store)
    kinds = [t.kind for t in tokenize("go to the red room", store)]
    assert "PLACE" not in kinds and "UNKNOWN" in kinds


def test_the_pipeline_reads_a_one_robot_command_into_one_node() -> None:
    from hltl_env.nl.pipeline import infer_agents, translate
    from hltl_env.world import load_map

    world = load_map("supermarket")
    text = "go through the pharmacy to the checkout while avoiding the pet shop"
    agents = infer_agents(text, world)
    assert agents == {"r1": "dock"}
    tr = translate(text, world=world, agents=agents)
    assert list(tr.formulas) == ["t1"]
    assert equivalent(tr.formulas["t1"], "!pet_r1 U (health_r1 & (!pet_r1 U packing_r1))")
    assert infer_agents("Robot_3 waits for Robot_1", world) == {"r1": "dock", "r3": "dock"}


def test_inputs_too_long_for_the_offline_readers_are_refused_before_reading() -> None:
    from hltl_env.nl.pipeline import translate
    from hltl_env.nl.tree import OutlineError
    from hltl_env.world import load_map

    world = load_map("supermarket")
    with pytest.raises(TranslationError, match=r"about 1001 sentences \(at most 200"):
        translate("Robot_1 goes to the pharmacy. " * 1000, world=world, agents={"r1": "dock"})
    with pytest.raises(TranslationError, match=r"a sentence has \d+ characters"):
        translate("go to the pharmacy and then " * 200, world=world, agents={"r1": "dock"})
    with pytest.raises(OutlineError, match=r"outline line 2: the line has \d+ characters"):
        translate(outline="1. Do all\n  1.1 Robot_1 goes to the pharmacy " + "and then " * 500,
                  world=world, agents={"r1": "dock"})


@pytest.mark.parametrize("text, expected", [
    ("fly to the second floor", "F floor_2_r1"),
    ("fly over the lake to the tower", "F(lake_r1 & F tower_r1)"),
    ("land at the tower after flying through floor 2", "F(floor_2_r1 & F tower_r1)"),
    ("go up to the second floor while avoiding the lake", "!lake_r1 U floor_2_r1"),
])
def test_another_map_brings_its_own_words(text: str, expected: str) -> None:
    aerial = Vocabulary({"floor_2": ("floor 2", "second floor"), "tower": ("tower",),
                         "lake": ("lake",)}, ("r1",))
    reads(text, expected, aerial)


def test_translate_command_inputs_end_in_one_error_line(tmp_path, capsys) -> None:
    from hltl_env.nl.command import main

    props = tmp_path / "props.yaml"
    props.write_text("a: " + "9" * 5000 + "\n")
    outline = tmp_path / "o.txt"
    outline.write_text("1. Do all\n  - 1.1234567. Robot_1 goes to the pharmacy\n")
    for argv, says in ((["translate", "go to the dock", "--agents", "\u00b2"], "not a robot name"),
                       (["translate", "do a", "--propositions", str(props), "--no-plan"],
                        "an integer of 5000 digits"),
                       (["translate", "--outline", str(outline), "--agents", "r1", "--no-plan"],
                        "more than 6 digits")):
        assert main(argv) == 1
        assert says in capsys.readouterr().err
