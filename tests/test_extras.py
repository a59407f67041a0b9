"""A missing optional library is one ``HLTLError`` that names the extra bringing it in."""

from __future__ import annotations

import subprocess
import sys

import pytest

from hltl_env.errors import HLTLError, MissingExtraError, missing_extra

BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == {lib!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
sys.meta_path.insert(0, Block())
"""


def run_without(lib: str, code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCK.format(lib=lib) + code],
                          capture_output=True, text=True, timeout=300)


def test_recording_without_rerun_names_the_viz_extra():
    r = run_without("rerun", "import hltl_env.viz.rerun")
    assert r.returncode != 0 and "MissingExtraError" in r.stderr
    assert "pip install 'hltl_env[viz]'" in r.stderr and "rerun-sdk" in r.stderr


def test_the_env_and_its_frames_need_no_rerun():
    r = run_without("rerun", "import gymnasium as gym, hltl_env\n"
                             "env = gym.make('HLTLMarket-v0', spec='opp_task1', "
                             "map='supermarket_regions')\nenv.reset(seed=0); print('ok')")
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr


def test_the_command_line_says_which_extra_in_one_line(tmp_path):
    r = run_without("matplotlib", "from hltl_env.cli import main\n"
                                  f"sys.exit(main(['demo', '--out', {str(tmp_path)!r}, "
                                  "'--tasks', 'opp_task2', '--map', 'supermarket_regions']))")
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert "matplotlib is not installed" in r.stderr and "hltl_env[viz]" in r.stderr


@pytest.mark.parametrize("lib, extra", [("openai", "nl"), ("stable_baselines3", "rl"),
                                        ("rerun.blueprint", "viz")])
def test_an_import_error_of_an_optional_library_maps_to_its_extra(lib, extra):
    e = missing_extra(ModuleNotFoundError(f"No module named {lib!r}", name=lib))
    assert isinstance(e, HLTLError) and isinstance(e, ImportError) and e.extra == extra
    assert f"hltl_env[{extra}]" in str(e)


def test_other_import_errors_are_not_dressed_up():
    assert missing_extra(ModuleNotFoundError("No module named 'numpyy'", name="numpyy")) is None
    assert isinstance(missing_extra(MissingExtraError("x", "viz")), MissingExtraError)
