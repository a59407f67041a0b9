"""Spec sources: where an env that changes task at every reset gets its next spec.

A multi-task learner (one policy for any spec) needs a fresh spec per episode, drawn from a
distribution, with the observation shapes fixed in advance. A ``SpecSource`` is that
distribution: a team of robots (the same for every spec it gives), a map, a bound on the
number of spec nodes (the envs pad their per-node observations to it), and ``sample(rng)``.

- ``SpecList``: a fixed list of specs (shipped names, paths, dicts or ``Spec`` objects), drawn
  uniformly -- e.g. evaluation on ``opp_task1``-``3`` through one env;
- ``hltl_env.spec.sample.SpecSampler``: random hierarchical specs, each checked (by the fast
  planner in ``hltl_env.planning.sample.SpecSampler``).

A spec may use fewer robots than the team (``opp_task2`` has one robot): the envs then place
the others at their team start, where they stay part of the world.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hltl_env.errors import SpecError
from hltl_env.spec.model import Agent, Spec, load_spec


class SpecSource(ABC):
    """A distribution of specs over one map and one team, with at most ``max_nodes`` nodes."""

    #: team: robot id -> ``Agent`` (its start), the same for every spec drawn
    agents: Mapping[str, Agent]
    #: the map every spec is grounded in (a shipped map name or a path)
    map: str
    #: the largest number of spec nodes ``sample`` can return
    max_nodes: int

    @abstractmethod
    def sample(self, rng: np.random.Generator) -> Spec:
        """The next spec, validated, whose agents are a subset of ``self.agents``."""

    @property
    def agent_ids(self) -> tuple[str, ...]:
        return tuple(self.agents)

    def check(self, spec: Spec) -> Spec:
        """``spec``, if it fits this source's team and node bound; else a ``SpecError`` saying why."""
        extra = [a for a in spec.agent_ids if a not in self.agents]
        if extra:
            raise SpecError(f"spec {spec.name!r} has robot(s) {extra} outside the source's team "
                            f"{list(self.agents)}", file=spec.source)
        if len(spec.node_ids) > self.max_nodes:
            raise SpecError(f"spec {spec.name!r} has {len(spec.node_ids)} nodes; this source "
                            f"allows at most {self.max_nodes}", file=spec.source)
        return spec


class SpecList(SpecSource):
    """A fixed list of specs on one map, drawn uniformly; the team is the union of their robots.

    >>> source = SpecList(["opp_task1", "opp_task2", "opp_task3"])
    >>> source.agent_ids, source.max_nodes >= 5
    (('r1', 'r2', 'r3'), True)
    """

    def __init__(self, specs: Sequence[Any], map: str | None = None,
                 max_nodes: int | None = None):
        if isinstance(specs, str | bytes) or not isinstance(specs, Sequence) or not specs:
            raise SpecError(f"SpecList needs a non-empty list of specs, got {specs!r:.60}")
        loaded = [load_spec(s) for s in specs]
        maps = {map} if map is not None else {s.map for s in loaded}
        if len(maps) != 1 or None in maps:
            raise SpecError(f"SpecList specs must share one map (or pass map=); they name "
                            f"{sorted(str(m) for m in maps)}")
        self.map: str = maps.pop()  # type: ignore[assignment]  # None was refused above
        team: dict[str, Agent] = {}
        for s in loaded:
            for a, agent in s.agents.items():
                if team.setdefault(a, agent) != agent:
                    raise SpecError(f"robot {a!r} starts differently in spec {s.name!r} "
                                    f"({agent}) than in an earlier one ({team[a]})",
                                    file=s.source)
        self.agents = team
        most = max(len(s.node_ids) for s in loaded)
        self.max_nodes = most if max_nodes is None else int(max_nodes)
        self.specs = tuple(self.check(s) for s in loaded)

    def sample(self, rng: np.random.Generator) -> Spec:
        return self.specs[int(rng.integers(len(self.specs)))]

    def __repr__(self) -> str:
        return f"SpecList([{', '.join(s.name for s in self.specs)}], map={self.map!r})"
