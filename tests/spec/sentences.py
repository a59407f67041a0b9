"""One small check per sentence of the order-picking tasks (seed paper, Appendix C, Tables II-IV
and the instructions), over a plan's *region trace*, independent of the monitor.

A region trace maps each robot (``"r1"``) to the region it is in at each step (``None`` between
regions); step 0 is the start. :func:`region_trace` builds one from map nodes (a plan, an env
rollout), :func:`parse_trace` from a short text (``"dock - furniture*3 - outdoor"``).

The checks follow the strict reading of the sentences (docs/semantics.md, activation): "after
X, Y" means a visit of Y *after* X counts, what happens before does not (and does not harm).
Each returns ``True`` when the trace respects its sentence. :data:`CHECKS` lists them per task.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

Trace = Mapping[str, Sequence[str | None]]


# -- traces ------------------------------------------------------------------------------------

def region_trace(world, steps: Sequence[Sequence[int]], agents: Sequence[str]) -> dict[str, list]:
    """The region trace of ``steps`` (per step, the map node of each agent, in ``agents`` order).
    A node in no region is ``None``; the maps' regions do not overlap."""
    out: dict[str, list] = {a: [] for a in agents}
    for pos in steps:
        for a, v in zip(agents, pos, strict=True):
            regions = world.regions_of(int(v))
            out[a].append(regions[0] if regions else None)
    return out


def parse_trace(**robots: str) -> dict[str, list]:
    """``parse_trace(r1="dock - furniture*3 -")``: ``-`` is a step between regions, ``x*n``
    repeats; robots are padded to one length by staying where they end."""
    out: dict[str, list] = {}
    for a, text in robots.items():
        seq: list = []
        for tok in text.split():
            name, _, n = tok.partition("*")
            seq += [None if name == "-" else name] * (int(n) if n else 1)
        out[a] = seq
    horizon = max(len(s) for s in out.values())
    return {a: s + [s[-1]] * (horizon - len(s)) for a, s in out.items()}


def positions_of(world, trace: Trace, agents: Sequence[str]) -> list[list[int]]:
    """Map nodes realising a region trace on ``world`` (one node per region, an unlabelled node
    for ``None``), per step in ``agents`` order: what a monitor reads."""
    free = next(v for v in range(world.num_nodes) if not world.regions_of(v))
    node = {r: int(world.regions[r][0]) for r in world.region_names}
    horizon = len(next(iter(trace.values())))
    return [[free if trace[a][t] is None else node[trace[a][t]] for a in agents]
            for t in range(horizon)]


def first(trace: Trace, robot: str, region: str, after: int | None = -1) -> int | None:
    """The first step later than ``after`` at which ``robot`` is in ``region`` (None if none, or
    if ``after`` is None: the step it should follow never came)."""
    if after is None:
        return None
    return next((t for t, r in enumerate(trace[robot]) if t > after and r == region), None)


def all_of(trace: Trace, robot: str, regions: Sequence[str], after: int | None = -1
           ) -> int | None:
    """The step by which ``robot`` has visited every region (any order) after ``after``."""
    steps = [first(trace, robot, r, after) for r in regions]
    return None if None in steps else max(steps)  # type: ignore[type-var]


def then(trace: Trace, robot: str, regions: Sequence[str], after: int | None = -1) -> int | None:
    """The step of the last of ``regions`` visited in this order after ``after`` (None if not)."""
    t = after
    for r in regions:
        t = first(trace, robot, r, t)
    return t


# -- task 1 (Table II) -----------------------------------------------------------------------

def task1_meeting(trace: Trace) -> int | None:
    """The first step at which Robot_3 joins Robot_1 in furniture, Robot_1 having been there
    first, without Robot_3, and stayed there since."""
    r1, r3 = trace["r1"], trace["r3"]
    waiting = False  # Robot_1 has been in furniture without Robot_3, and has not left
    for t in range(len(r1)):
        if r1[t] != "furniture":
            waiting = False
        elif r3[t] == "furniture":
            if waiting:
                return t
        else:
            waiting = True
    return None


def check_task1_r1_waits_for_r3(trace: Trace) -> bool:
    """"Robot_1 is assigned to the furniture area, where they will remain until Robot_3 arrives
    to assist in retrieving furniture together": Robot_1 is in furniture first, stays, and
    Robot_3 joins it there."""
    return task1_meeting(trace) is not None


def check_task1_r3_packing_then_dock(trace: Trace) -> bool:
    """"After successfully retrieving the furniture, Robot_3 will proceed to the packing area and
    then to the dock area": no packing visit of Robot_3 before the meeting counts."""
    return then(trace, "r3", ["packing", "dock"], task1_meeting(trace)) is not None


def check_task1_r1_outdoor_then_pet(trace: Trace) -> bool:
    """"Meanwhile, after successfully retrieving the furniture, Robot_1 is instructed to proceed
    to the outdoor area and then to the pet area": no outdoor visit of Robot_1 counts before the
    furniture meeting; pet follows the first outdoor visit after it."""
    return then(trace, "r1", ["outdoor", "pet"], task1_meeting(trace)) is not None


def check_task1_r1_packing_then_dock(trace: Trace) -> bool:
    """"After Robot_1 has collected the required items, it should head to the packing area and
    subsequently to the dock area": packing after the pet visit that follows outdoor."""
    items = then(trace, "r1", ["outdoor", "pet"], task1_meeting(trace))
    return then(trace, "r1", ["packing", "dock"], items) is not None


def check_task1_r2_medicine_then_grocery(trace: Trace) -> bool:
    """"Robot_2 is responsible for visiting both the medicine area and the grocery area ...
    Robot_2 must first locate the medicine area before moving on to the grocery area": a grocery
    visit after the first medicine (health) visit."""
    return then(trace, "r2", ["health", "grocery"]) is not None


def check_task1_r2_packing_then_dock(trace: Trace) -> bool:
    """"After fetching the necessary items, Robot_2 is directed to make his way to the packing
    area and then proceed to the dock area"."""
    return then(trace, "r2", ["packing", "dock"], then(trace, "r2", ["health", "grocery"])) \
        is not None


# -- task 2 (Table III) ------------------------------------------------------------------------

GROUPS2 = (("furniture", "outdoor"), ("health", "grocery"), ("electronics", "pet"))


def task2_groups(trace: Trace) -> list[int | None]:
    """The step by which each group is collected, each group counted only after the previous."""
    done: list[int | None] = []
    t: int | None = -1
    for g in GROUPS2:
        t = all_of(trace, "r1", g, t)
        done.append(t)
    return done


def check_task2_furniture_and_outdoor_first(trace: Trace) -> bool:
    """"The robot will prioritize collecting furniture and outdoor goods first" (either order)."""
    return task2_groups(trace)[0] is not None


def check_task2_then_pharmaceutical_and_grocery(trace: Trace) -> bool:
    """"Following this, it will focus on obtaining pharmaceutical and grocery items": both
    visited after furniture and outdoor are; a grocery visit on the way there does not count."""
    return task2_groups(trace)[1] is not None


def check_task2_lastly_electronics_and_pet(trace: Trace) -> bool:
    """"Lastly, it will gather electronics and pet supplies": both after the second group."""
    return task2_groups(trace)[2] is not None


def check_task2_packing_then_dock(trace: Trace) -> bool:
    """"After collecting all the necessary items, the robot will proceed to the packing zone and
    subsequently move to the docking area"."""
    return then(trace, "r1", ["packing", "dock"], task2_groups(trace)[2]) is not None


# -- task 3 (Table IV) -------------------------------------------------------------------------

ITEMS3 = ("health", "grocery", "electronics", "pet")


def check_task3_r1_items_any_order(trace: Trace) -> bool:
    """"Robot_1 is responsible for collecting medicine, groceries, electronics, and pet supplies.
    These items can be gathered in any sequence"."""
    return all_of(trace, "r1", ITEMS3) is not None


def check_task3_r1_packing_then_dock(trace: Trace) -> bool:
    """"Once Robot_1 has secured all the necessary items, it will proceed to the packing area
    before heading to the docking zone": no packing visit before the last item counts."""
    return then(trace, "r1", ["packing", "dock"], all_of(trace, "r1", ITEMS3)) is not None


def check_task3_r2_or_r3_finishes(trace: Trace) -> bool:
    """"The task is considered successfully completed if either Robot_2 or Robot_3 finishes all
    assigned tasks ... Their assignment is to first acquire outdoor products, then move to the
    packing area, and finally proceed to the docking area"."""
    return any(then(trace, r, ["outdoor", "packing", "dock"]) is not None for r in ("r2", "r3"))


def check_task3_both_attempt(trace: Trace) -> bool:
    """"However, both must actually attempt the task": each acquires outdoor products (the first
    step of the assignment)."""
    return all(first(trace, r, "outdoor") is not None for r in ("r2", "r3"))


CHECKS: dict[str, tuple[Callable[[Trace], bool], ...]] = {
    "opp_task1": (check_task1_r1_waits_for_r3, check_task1_r3_packing_then_dock,
                  check_task1_r1_outdoor_then_pet, check_task1_r1_packing_then_dock,
                  check_task1_r2_medicine_then_grocery, check_task1_r2_packing_then_dock),
    "opp_task2": (check_task2_furniture_and_outdoor_first,
                  check_task2_then_pharmaceutical_and_grocery,
                  check_task2_lastly_electronics_and_pet, check_task2_packing_then_dock),
    "opp_task3": (check_task3_r1_items_any_order, check_task3_r1_packing_then_dock,
                  check_task3_r2_or_r3_finishes, check_task3_both_attempt),
}


def failed_sentences(task: str, trace: Trace) -> list[str]:
    """Names of the checks of ``task`` that ``trace`` fails (empty: every sentence holds)."""
    return [c.__name__ for c in CHECKS[task] if not c(trace)]
