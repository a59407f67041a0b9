"""Shared helpers: strict Rerun logging, and reading ``.rrd`` files back with Rerun's reader."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import pytest
import rerun as rr
from rerun.chunk import RrdReader

from tests.viz.hand import HAND_SPECS, write_spec


@pytest.fixture(autouse=True)
def strict_rerun():
    """Logging mistakes raise instead of warning."""
    rr.set_strict_mode(True)
    yield
    rr.set_strict_mode(False)


class Recording:
    """The chunks of an ``.rrd`` file as plain Python: entity -> column -> {time: value} on
    ``timeline`` (``step`` unless told), ``static``, the recording ``properties`` and the
    blueprint's ``views`` ((class, origin, name) of each) and ``blueprint`` rows."""

    def __init__(self, path: str | Path, timeline: str = "step"):
        self.path = Path(path)
        reader = RrdReader(str(path))
        self.recordings = reader.recordings()
        self.temporal: dict[str, dict[str, dict[int, Any]]] = defaultdict(lambda: defaultdict(dict))
        self.static: dict[str, dict[str, Any]] = defaultdict(dict)
        self.properties: dict[str, dict[str, Any]] = defaultdict(dict)
        self.timelines: set[str] = set()
        for chunk in reader.stream().collect().stream():
            batch = chunk.to_record_batch()
            names = batch.schema.names
            entity = chunk.entity_path
            if entity.startswith("/__properties/"):
                for n in names:
                    if not n.startswith("rerun."):
                        self.properties[entity.rsplit("/", 1)[1]][n] = \
                            batch.column(n).to_pylist()[-1]
                continue
            if chunk.is_static:
                for n in names:
                    if ":" in n:
                        self.static[entity][n] = batch.column(n).to_pylist()[-1]
                continue
            self.timelines |= {n for n in names if ":" not in n and not n.startswith("rerun.")
                               and n != "log_time"}
            if timeline not in names:
                continue
            steps = batch.column(timeline).to_pylist()
            for n in names:
                if ":" not in n:
                    continue
                for s, v in zip(steps, batch.column(n).to_pylist(), strict=True):
                    if v is not None:
                        self.temporal[entity][n].setdefault(s, [])
                        self.temporal[entity][n][s] = (self.temporal[entity][n][s] + v
                                                       if n == "TextLog:text" else v)
        self.blueprint: dict[str, dict[str, Any]] = defaultdict(dict)
        for store in reader.blueprints():
            for chunk in reader.stream(store=store).collect().stream():
                batch = chunk.to_record_batch()
                for n in batch.schema.names:
                    if ":" in n:
                        self.blueprint[chunk.entity_path][n] = batch.column(n).to_pylist()[-1]
        self.views = sorted((b["ViewBlueprint:class_identifier"][0],
                             b["ViewBlueprint:space_origin"][0],
                             b["ViewBlueprint:display_name"][0])
                            for b in self.blueprint.values() if "ViewBlueprint:class_identifier" in b)

    @property
    def entities(self) -> set[str]:
        return set(self.temporal) | set(self.static)

    def series(self, entity: str, column: str) -> dict[int, Any]:
        return dict(sorted(self.temporal[entity][column].items()))

    def latest(self, entity: str, column: str):
        """``at(t)``: the value of a component logged only when it changes, at step ``t``
        (the last one logged at or before ``t``), as the viewer shows it."""
        rows = sorted(self.temporal[entity][column].items())

        def at(t: int) -> Any:
            before = [v for s, v in rows if s <= t]
            assert before, f"{entity} {column}: nothing logged at or before step {t}"
            return before[-1]
        return at

    def texts(self) -> list[tuple[int, str]]:
        """Every event text with its step, in step order."""
        out = [(s, t) for s, ts in self.series("/events", "TextLog:text").items() for t in ts]
        return sorted(out, key=lambda x: x[0])


@pytest.fixture
def read_rrd():
    return Recording



@pytest.fixture(scope="session")
def hand_specs(tmp_path_factory) -> dict[str, Path]:
    """name -> spec file of ``tests.viz.hand.HAND_SPECS`` (supermarket, r1 at the dock)."""
    d = tmp_path_factory.mktemp("specs")
    return {n: write_spec(d / f"{n}.yaml", n, nodes) for n, nodes in HAND_SPECS.items()}
