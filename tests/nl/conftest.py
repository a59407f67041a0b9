"""Fixtures of the nl tests (helpers live in nl_fakes.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from nl_fakes import FakeServer  # noqa: E402


@pytest.fixture
def fake_server():
    servers: list[FakeServer] = []

    def make(responder) -> FakeServer:
        s = FakeServer(responder).start()
        servers.append(s)
        return s

    yield make
    for s in servers:
        s.stop()
