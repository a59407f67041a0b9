"""Fixtures every test package uses: the two shipped maps, loaded once per module."""

import pytest

from hltl_env.world import load_map


@pytest.fixture(scope="module")
def grid():
    return load_map("supermarket")


@pytest.fixture(scope="module")
def regions():
    return load_map("supermarket_regions")
