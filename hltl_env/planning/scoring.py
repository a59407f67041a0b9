"""The cost of a joint plan: (makespan, travel) in the objective's order, and the replay of
paths through a planning ``Model`` that gives it (None when the spec is not met or robots
collide). Shared by the planners and their polish."""

from __future__ import annotations

from hltl_env.planning.model import Model
from hltl_env.planning.st_search import conflict_free


def cost(T: int, paths, objective: str) -> tuple[int, int]:
    """The sort key of a plan of makespan ``T``: (makespan, travel) or (travel, makespan)."""
    travel = sum(sum(1 for t in range(1, min(len(p), T + 1)) if p[t] != p[t - 1])
                 for p in paths)
    return (T, travel) if objective == "makespan" else (travel, T)


def plan_score(model: Model, ps: list[list[int]], objective: str,
               conflicts: bool = True, memo: dict | None = None) -> tuple[int, int] | None:
    """The cost (``cost``) of joint paths replayed through ``model`` up to the root's done
    step, or None when they are not accepted or (with capacities, unless not ``conflicts``)
    not collision-free. ``memo``: replays already made (the polish asks twice for some)."""
    H = max(len(p) for p in ps)
    ps = [list(p) + [p[-1]] * (H - len(p)) for p in ps]
    key = tuple(tuple(p) for p in ps) if memo is not None else None
    T = memo.get(key, -1) if memo is not None else -1
    if T == -1:
        T = _done_step(model, ps)
        if memo is not None:
            memo[key] = T
    if T is None:
        return None
    cap = model.world.capacity
    if conflicts and cap.any() and not conflict_free(ps, cap, T):
        return None
    return cost(T, ps, objective)


def _done_step(model: Model, ps: list[list[int]]) -> int | None:
    """The step the root is done at when equal-length ``ps`` are replayed (None: never)."""
    H = len(ps[0])
    s = model.initial(model.label([p[0] for p in ps]))
    T = 0
    while not model.done(s):
        T += 1
        if T >= H or model.failed(s):
            return None
        s = model.step(s, model.label([p[T] for p in ps]))
    return T
