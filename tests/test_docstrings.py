"""The examples in the docstrings run and print what they show (as Gymnasium tests its docs)."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

import hltl_env

ROOT = Path(hltl_env.__file__).parent


def modules_with_examples() -> list[str]:
    """Dotted names of the package's modules whose source holds a ``>>>`` example."""
    names = []
    for path in sorted(ROOT.rglob("*.py")):
        if ">>>" in path.read_text(encoding="utf-8"):
            parts = path.relative_to(ROOT.parent).with_suffix("").parts
            names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def test_the_package_has_examples():
    assert {"hltl_env.logic", "hltl_env.envs.market", "hltl_env.nl"} <= set(modules_with_examples())


@pytest.mark.parametrize("name", modules_with_examples())
def test_docstring_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0, f"{result.failed} example(s) failed"
