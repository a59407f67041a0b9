"""Planner paths -> monitor replay -> a ``Rollout`` value that recordings and plots read.

viz does not import the planners: a plan reaches it as plain per-agent node lists (``paths``),
and ``replay`` runs them through the same ``Monitor`` the environments use, so what the viewer
shows is exactly what an env would have reported.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hltl_env.errors import HLTLError
from hltl_env.spec import STATUS_NAMES, Monitor, Spec, load_spec


@dataclass
class Rollout:
    """One episode as arrays: letter ``t`` = after step ``t`` (``t = 0`` is the reset).

    ``positions`` (T+1, A) map nodes; ``rewards`` (T+1,) with 0 at reset; ``progress``,
    ``state``, ``distance`` (T+1, K) per node in ``spec.node_ids`` order; ``status`` (T+1, K)
    status names (``hltl_env.spec.STATUS_NAMES``: pending, done, failed, inactive); ``events``
    (t, node, "done"|"failed"); ``invalid`` (t, agent, from, to); ``semantics`` the monitor's
    (``"activation"`` or ``"event"``).
    """

    spec: Any
    world: Any
    positions: np.ndarray
    rewards: np.ndarray
    progress: np.ndarray
    state: np.ndarray
    distance: np.ndarray
    status: list[list[str]]
    events: list[tuple[int, str, str]]
    success: bool
    violation: bool
    done_step: dict[str, int]
    invalid: list[tuple[int, str, int, int]] = field(default_factory=list)
    name: str = ""
    semantics: str = "activation"

    @property
    def steps(self) -> int:
        return len(self.positions) - 1

    @property
    def makespan(self) -> int | None:
        """Step at which the root was done (None if it never was)."""
        return self.done_step.get(self.spec.root)

    @property
    def nodes_done(self) -> int:
        return len(self.done_step)

    @property
    def active(self) -> np.ndarray:
        """(T+1, K) 1 where the node's automaton runs (pending), as ``info["node_active"]``."""
        return (np.array(self.status) == "pending").astype(np.int8).reshape(len(self.status), -1)

    @property
    def episode_return(self) -> float:
        return float(self.rewards.sum())

    def info(self, t: int) -> dict[str, Any]:
        """The monitor's ``info()`` at letter ``t`` (what an env's info would carry)."""
        ev = tuple((n, k) for s, n, k in self.events if s == t)
        last = t == self.steps
        return {"node_ids": self.spec.node_ids,
                "node_state": tuple(self.state[t].tolist()),
                "node_distance": tuple(self.distance[t].tolist()),
                "node_status": tuple(STATUS_NAMES.index(s) for s in self.status[t]),
                "node_active": tuple(int(s == "pending") for s in self.status[t]),
                "node_progress": tuple(self.progress[t].tolist()), "events": ev,
                "success": self.success and last, "violation": self.violation and last}


def _as_paths(spec: Any, paths: Mapping[str, Sequence[int]] | Sequence[Sequence[int]]
              ) -> list[list[int]]:
    agents = spec.agent_ids
    if isinstance(paths, Mapping):
        missing = [a for a in agents if a not in paths]
        if missing:
            raise HLTLError(f"paths given for {sorted(paths)} but the spec's agents are "
                            f"{list(agents)} (missing {missing})")
        rows = [list(paths[a]) for a in agents]
    else:
        rows = [list(p) for p in paths]
        if len(rows) != len(agents):
            raise HLTLError(f"{len(rows)} paths for {len(agents)} agents {list(agents)}")
    if any(not r for r in rows):
        raise HLTLError("every path needs at least its start node")
    return rows


def replay(spec: Any, world: Any, paths: Mapping[str, Sequence[int]] | Sequence[Sequence[int]],
           reward: str = "progress", stop_at_end: bool = True, name: str = "",
           semantics: str = "activation") -> Rollout:
    """Run per-agent node paths (``path[0]`` = start) through the spec's monitor.

    Shorter paths wait at their last node. With ``stop_at_end`` the rollout stops when the root
    is done or failed, as an episode would. ``semantics`` is the monitor's (docs/semantics.md):
    ``"activation"`` (default) or ``"event"``.
    """
    spec = spec if isinstance(spec, Spec) else load_spec(spec, world)
    rows = _as_paths(spec, paths)
    horizon = max(len(r) for r in rows)
    pos = np.array([r + [r[-1]] * (horizon - len(r)) for r in rows], dtype=np.int64).T
    m = Monitor(spec, world, reward=reward, semantics=semantics)
    agents = spec.agent_ids
    m.reset(pos[0].tolist())
    rewards, prog, state, dist, status, events, invalid = [0.0], [], [], [], [], [], []

    def snap(t: int) -> None:  # the monitor's readers return fresh lists
        prog.append(m.progress)
        state.append(m.state)
        dist.append(m.distance)
        status.append([STATUS_NAMES[s] for s in m.status])
        events.extend((t, n, k) for n, k in m.events)

    snap(0)
    end = 0
    for t in range(1, horizon):
        if stop_at_end and m.terminated:
            break
        for i, a in enumerate(agents):
            u, v = int(pos[t - 1, i]), int(pos[t, i])
            if u != v and not world.graph.has_edge(u, v):
                invalid.append((t, a, u, v))
        rewards.append(m.step(pos[t].tolist()))
        snap(t)
        end = t
    return Rollout(spec=spec, world=world, positions=pos[:end + 1], rewards=np.array(rewards),
                   progress=np.array(prog, dtype=np.float64),
                   state=np.array(state, dtype=np.int64),
                   distance=np.array(dist, dtype=np.float64), status=status, events=events,
                   success=bool(m.success), violation=bool(m.failed),
                   done_step=dict(m.done_step), invalid=invalid, name=name or spec.name,
                   semantics=m.semantics)
