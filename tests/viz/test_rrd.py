"""Recording files: episode names, name patterns, and what counts as a recording."""

from __future__ import annotations

from pathlib import Path

import pytest

from hltl_env.errors import HLTLError
from hltl_env.files import OutputError
from hltl_env.viz.rerun import EpisodeRecorder
from hltl_env.viz.rrd import check_pattern, check_recording, episode_path


def test_episode_files_follow_the_pattern_or_the_name():
    assert episode_path("x/{spec}_{episode:02d}.rrd", 4, "t") == Path("x/t_04.rrd")
    assert episode_path("out/run.rrd", 0) == Path("out/run.rrd")
    assert episode_path("out/run.rrd", 2) == Path("out/run-ep2.rrd")
    assert episode_path(Path("out/run"), 1) == Path("out/run-ep1.rrd")


@pytest.mark.parametrize("bad", [None, "", "  ", 5, "{x}.rrd", "{0}.rrd", "a{.rrd", "a}.rrd",
                                 "{episode:q}.rrd"])
def test_names_that_are_no_pattern_are_an_output_error(bad):
    with pytest.raises(OutputError, match="recording path"):
        check_pattern(bad)
    with pytest.raises(OutputError, match="recording path"):
        episode_path(bad, 0)


def test_only_rerun_recordings_pass_the_recording_check(tmp_path, grid):
    good = tmp_path / "ep.rrd"
    with EpisodeRecorder(grid, "opp_task2", good) as rec:
        rec.reset([grid.node("3,2")], None)
    assert check_recording(good) == good
    (tmp_path / "notes.rrd").write_text("# not a recording\n")
    (tmp_path / "empty.rrd").write_bytes(b"")
    for bad, what in (("notes.rrd", r"not a Rerun recording \(it starts with b'# no'"),
                      ("empty.rrd", "not a Rerun recording"), ("missing.rrd", "no such"),
                      (".", "a directory")):
        with pytest.raises(HLTLError, match=what):
            check_recording(tmp_path / bad)
