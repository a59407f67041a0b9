"""The pretrained multi-task policies ship as weights only and drive ``hltl run`` on any map."""

import json

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")
pytest.importorskip("safetensors")

from hltl_env import cli  # noqa: E402
from hltl_env.errors import HLTLError  # noqa: E402
from hltl_env.rl import load_pretrained  # noqa: E402
from hltl_env.rl.pretrained import MODELS_DIR, pretrained_file, read_meta  # noqa: E402

MAPS = ("supermarket", "supermarket_regions")
ROW = {"episode", "seed", "success", "steps", "return", "nodes_done", "outcome"}


@pytest.mark.parametrize("map_", MAPS)
def test_each_map_ships_a_small_weights_only_policy(map_):
    path = pretrained_file("multitask", map_)
    assert path.parent == MODELS_DIR and path.stat().st_size < 2 * 1024 * 1024
    raw = path.read_bytes()
    n = int.from_bytes(raw[:8], "little")  # safetensors: header length, JSON header, tensors
    header = json.loads(raw[8:8 + n])
    assert all(v["dtype"] == "F32" for k, v in header.items() if k != "__metadata__")
    meta = read_meta(path)
    assert meta["env"]["map"] == map_ and meta["learner"] == "graph_ppo"
    assert isinstance(meta["seed"], int) and meta["steps"] > 0  # where the weights came from
    w = load_pretrained("multitask", map=map_)
    assert not w.net.training and w.observation_space["robots"].shape[0] == 3


def test_an_unknown_pretrained_policy_names_what_ships():
    with pytest.raises(HLTLError, match=r"no pretrained policy 'nope' .*pretrained:multitask"):
        load_pretrained("nope", map="supermarket")


@pytest.mark.parametrize("extra, map_", [([], "supermarket"),
                                         (["--map", "supermarket_regions"], "supermarket_regions")])
def test_run_drives_the_pretrained_policy_with_episode_rows(tmp_path, capsys, extra, map_):
    """The spec's map (or --map) picks the weights; --json has one row per episode, its steps
    the primitive env steps the table shows."""
    out = tmp_path / "mt.json"
    assert cli.main(["run", "opp_task2", "--policy", "pretrained:multitask", "-n", "2",
                     "--seed", "10000", "-q", "--json", str(out), *extra]) == 0
    table = capsys.readouterr().out
    rows = json.loads(out.read_text())
    assert [r["seed"] for r in rows] == [10000, 10001] and all(set(r) == ROW for r in rows)
    for r in rows:
        assert isinstance(r["steps"], int) and r["nodes_done"] <= 13
        assert f"│ {r['steps']:>5} │" in table
    assert f"success {sum(r['success'] for r in rows)}/2" in table


def test_greedy_repeats_and_sample_draws(tmp_path):
    runs = []
    for flag in ([], [], ["--sample"]):
        out = tmp_path / f"r{len(runs)}.json"
        assert cli.main(["run", "opp_task1", "--map", "supermarket_regions", "--policy",
                         "pretrained:multitask", "-n", "3", "-q", "--json", str(out),
                         *flag]) == 0
        runs.append([(r["steps"], r["return"]) for r in json.loads(out.read_text())])
    assert runs[0] == runs[1]  # greedy: the same episodes
    assert runs[2] != runs[0]  # sampled: others (a seeded sample, three starts)


def test_planner_rows_have_the_same_fields(tmp_path):
    out = tmp_path / "plan.json"
    assert cli.main(["run", "opp_task2", "--map", "supermarket_regions", "-n", "2", "-q",
                     "--json", str(out)]) == 0
    rows = json.loads(out.read_text())
    assert len(rows) == 2 and all(set(r) == ROW and r["success"] for r in rows)
    assert np.all([r["nodes_done"] == 13 for r in rows])
