"""The travel polish every planner ends with: fewer moves for a plan that meets the spec, never
a worse cost (``polish``)."""

from __future__ import annotations

import numpy as np

from hltl_env.planning.effort import Effort
from hltl_env.planning.mapf import repair, reroute
from hltl_env.planning.model import Model
from hltl_env.planning.scoring import plan_score
from hltl_env.planning.shorten import shortest_same_labels, trim


def polish(spec, world, paths: dict[str, list[int]], semantics: str, objective: str,
           deadline: float, rounds: int = 3, effort: Effort | None = None
           ) -> dict[str, list[int]]:
    """Fewer moves, never a worse cost, in rounds until one finds nothing (at most
    ``rounds``): each robot takes the fewest-moves path with the same labels
    (``shorten.shortest_same_labels``; it may arrive earlier); each robot, around the others,
    the fewest-moves path with the same timing in regions, passing through regions in transit
    if that does no harm (``mapf.reroute``); where a robot joins others in a region, everybody
    pauses a few steps before and then reroutes (time for a longer way in that saves more
    later, e.g. to the cell that leaves the other robot's way out free); then robots stop as
    early as the plan allows (``shorten.trim``). Every candidate is replayed through the model
    and checked for conflicts before it is kept; one that meets other robots is kept if
    ``mapf.repair`` re-routes everybody around it with the same labels. ``deadline`` (or
    ``effort``'s) is an outer stop only; ``effort`` records a cut."""
    model = Model(spec, world, semantics)
    agents = list(spec.agent_ids)
    bits = np.asarray(model.agent_bits)
    cap = world.capacity

    memo: dict = {}

    def score(ps: list[list[int]]):
        return plan_score(model, ps, objective, memo=memo)

    def fix(ps: list[list[int]]) -> list[list[int]] | None:
        if not cap.any() or plan_score(model, ps, objective, False, memo) is None:
            return None  # only collisions are fixed here
        H = max(len(p) for p in ps)
        out = repair([list(p) + [p[-1]] * (H - len(p)) for p in ps], bits, world, deadline)
        if out is None:
            in_time()  # None: no repair, or the budget ran out
        return out

    effort = effort or Effort(deadline)
    deadline = effort.deadline
    done = 0  # rounds finished, for the budget's message

    def in_time() -> bool:
        return not effort.over(lambda: f"in the travel polish after {done} of at most "
                                       f"{rounds} rounds")

    ps = [list(paths[a]) for a in agents]
    best = score(ps)
    if best is None:
        return paths
    for _ in range(rounds):
        effort.count("polish rounds")
        start = best
        H = max(len(p) for p in ps)
        ps = [list(p) + [p[-1]] * (H - len(p)) for p in ps]
        moves = [sum(1 for a, b in zip(p, p[1:], strict=False) if a != b) for p in ps]
        by_moves = sorted(range(len(ps)), key=lambda i: (-moves[i], i))
        for i in by_moves:
            if not in_time():
                break
            trial = list(ps)
            trial[i] = shortest_same_labels(world, ps[i], bits[i])
            if trial[i] == ps[i]:
                continue
            sc = score(trial)
            if sc is None and (fixed := fix(trial)) is not None:
                trial, sc = fixed, score(fixed)
            if sc is not None and sc < best:
                ps, best = trial, sc
        H = max(len(p) for p in ps)
        ps = [list(p) + [p[-1]] * (H - len(p)) for p in ps]
        # each robot's fewest moves around the others: first passing through regions in
        # transit (what the abstraction and the dispatch's routes avoid), else with the same
        # labels
        for i in by_moves:
            for through in (True, False):
                p = reroute(ps, i, bits, world, deadline, through)
                if p is None:
                    in_time()  # None: no such path, or the budget ran out
                    continue
                if (sc := score(ps[:i] + [p] + ps[i + 1:])) is not None and sc < best:
                    ps[i], best = p, sc
                    break
                if _moves(p) >= _moves(ps[i]):
                    break  # the same labels at every step cannot take fewer moves either
        # meetings: everybody pauses before a robot joins another in a region, so that it
        # has time for a longer way in (to a cell that keeps the other's way out free, or
        # nearer its next goal), then it and the robots it meets take their fewest moves
        # around the others
        if cap.any():
            for i, s_arr, d, partners in _meetings(world, ps, bits):
                if not in_time():
                    break
                trial = [p[:s_arr] + [p[s_arr - 1]] * d + p[s_arr:] for p in ps]
                for k in [i] + partners:
                    p = reroute(trial, k, bits, world, deadline, True)
                    if p is not None:
                        trial[k] = p
                    else:
                        in_time()
                sc = score(trial)
                if sc is not None and sc < best:
                    ps, best = trial, sc
        if len(agents) > 1:
            ps = trim(ps, bits, score, in_time, fix)
            best = score(ps)
        done += 1
        if best >= start or not in_time():
            break
    H = max(len(p) for p in ps)
    return {a: list(p) + [p[-1]] * (H - len(p)) for a, p in zip(agents, ps, strict=True)}


def _moves(path: list[int]) -> int:
    return sum(1 for a, b in zip(path, path[1:], strict=False) if a != b)


def _meetings(world, ps: list[list[int]], bits, pauses=(3,)):
    """(robot, step, pause, the others in the region) for every arrival of a robot in a region
    that another robot is in at that step and that it leaves later (not its final stay), one
    per pause length."""
    mask = world.region_mask
    code = (mask.astype(np.int64) << np.arange(mask.shape[0], dtype=np.int64)[:, None]).sum(0)
    at = code[np.asarray(ps)]  # (robots, steps): the regions each robot is in
    out = []
    for i, p in enumerate(ps):
        b = bits[i]
        last = max((t for t in range(1, len(p)) if b[p[t]] != b[p[t - 1]]), default=0)
        for t in range(1, last):
            if not b[p[t]] or b[p[t]] == b[p[t - 1]]:
                continue
            partners = [j for j in range(len(ps)) if j != i and at[j, t] & at[i, t]]
            if partners:
                out.extend((i, t, d, partners) for d in pauses)
    return out
