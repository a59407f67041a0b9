"""Helpers for world tests: write a map file to a temporary directory and load it."""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

from hltl_env.world import WorldMap, load_map


@pytest.fixture
def write_map(tmp_path: Path) -> Callable[[str, str], Path]:
    def write(text: str, name: str = "m.yaml") -> Path:
        p = tmp_path / name
        p.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return p

    return write


@pytest.fixture
def map_from(write_map) -> Callable[[str], WorldMap]:
    return lambda text: load_map(write_map(text))
