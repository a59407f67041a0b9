"""Exact planner: A* on makespan over (hierarchy state, abstract robot positions).

The hierarchy state is ``Model``'s: per node its DFA state or status, activity included (under
activation an inactive node is part of the state), so the search plans under the semantics the
model was built for. Each robot is either *at* a key node or *in transit* to one on neutral
nodes with ``r`` steps to go (see ``abstraction``). From a search state either (a) one step is
taken in which at least one robot changes its label (departs or arrives; robots in transit
advance, loiterers may wait), or nobody's label changes but the repeated letter moves the
hierarchy (under activation a child activated by the last letter reads from the next one, so a
robot may have to stay where it is one more step), or (b) time jumps to the next moment a robot
in transit can arrive (nobody's label changes; the hierarchy takes the repeated letter until it
stops moving). With stutter-insensitive leaf formulas (``X`` only in entry patterns such as
``F(!R & X R)``; all shipped and generated specs) every plan can be shifted left into this
normal form without getting longer, so the first goal popped is a makespan-optimal plan on the
abstraction. The heuristic is admissible: per required node with atoms and per robot it
involves, the time that robot alone needs to drive the node's automaton to acceptance when
every other robot and child event may do anything (a backward Dijkstra over automaton state x
abstract position, computed once); an inactive node counts with one step more than its best
time from the initial state, wherever the robot is (it starts a letter after its activation).
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Sequence

import numpy as np

from hltl_env.errors import PlanError
from hltl_env.planning.abstraction import AgentGraph, agent_graph
from hltl_env.planning.decompose import agent_of_atom, join, split
from hltl_env.planning.effort import Effort
from hltl_env.planning.mapf import repair_with_waits
from hltl_env.planning.model import DONE, FAILED, INF, Budget, Model, State
from hltl_env.planning.polishing import polish
from hltl_env.planning.scoring import plan_score

__all__ = ["Budget", "solve", "solve_spec"]

Pos = tuple[int, int]  # (key node, r): r == 0 at the node, r >= 1 in transit with r steps to go


def _options(g: AgentGraph, p: Pos) -> list[tuple[Pos, bool]]:
    u, r = p
    if r == 0:
        out = [(p, False)]
        for w, d in g.dist[u].items():
            out.append(((w, 0) if d == 1 else (w, d - 1), True))
        return out
    if r > 1:
        return [((u, r - 1), False)]
    return [((u, 0), True), (p, False)]


class _Relaxed:
    """Admissible per-(node, robot) time-to-acceptance tables.

    A pending node needs at least its table entry (its run has to finish, unless it may be
    reset, ``Model.resettable``); an inactive one starts reading one letter after it is
    activated at the earliest, so it needs more than the best entry of its initial state.
    """

    def __init__(self, model: Model, graphs: dict[int, AgentGraph], moves: bool = False,
                 until: float = float("inf")):
        self.model, self.graphs, self.moves = model, graphs, moves
        self.pairs: list[tuple[int, int, dict, float, bool]] = []
        for k in range(model.K):
            if time.perf_counter() > until:
                raise Budget("no plan found within the budget (still building the exact "
                             "search's heuristic)", node=model.node_ids[model.root])
            if not model.required[k] or not model.node_atoms[k]:
                continue
            for i, g in graphs.items():
                if any(b & model.node_atoms[k] for b in set(g.bits)):
                    tab = self._table(k, i)
                    fresh = (not moves) + min((v for (q, _), v in tab.items() if q == 0),
                                              default=INF)
                    self.pairs.append((k, i, tab, fresh, model.resettable[k],
                                       _left_closed(model.tables[k], model.accepting[k])))

    def _table(self, k: int, i: int) -> dict:
        m, g = self.model, self.graphs[i]
        nl = m.node_letters
        share = {u: int(nl[i, u, k]) for u in g.keys}
        others = {0}
        for j in range(len(m.agents)):
            if j == i:
                continue
            sh = set(int(x) for x in set(nl[j, :, k].tolist()))
            if sh - {0}:
                others = {o | s for o in others for s in sh}
        for bit, _ in m.child_bits[k]:
            others |= {o | bit for o in others}
        positions: set[Pos] = {(u, 0) for u in g.keys}
        for u in g.keys:
            for w, d in g.dist[u].items():
                for r in range(1, d):
                    positions.add((w, r))
        table = m.tables[k]
        nq = len(table)
        acc = m.accepting[k]
        rev: dict[tuple[int, Pos], list[tuple[int, Pos, int]]] = {}
        for p in positions:
            nxt = [np for np, _ in _options(g, p)]
            for q in range(nq):
                if acc[q]:
                    continue
                row = table[q]
                for np_ in nxt:
                    s = share[np_[0]] if np_[1] == 0 else 0
                    w = 0 if self.moves and np_ == p else 1  # moves: staying is free
                    for q2 in {row[s | o] for o in others}:
                        rev.setdefault((q2, np_), []).append((q, p, w))
        dist: dict[tuple[int, Pos], int] = {}
        heap = [(0, q, p) for q in range(nq) if acc[q] for p in positions]
        for _, q, p in heap:
            dist[(q, p)] = 0
        heapq.heapify(heap)
        while heap:
            d, q, p = heapq.heappop(heap)
            if dist.get((q, p), INF) < d:
                continue
            for q0, p0, w in rev.get((q, p), ()):
                if d + w < dist.get((q0, p0), INF):
                    dist[(q0, p0)] = d + w
                    heapq.heappush(heap, (d + w, q0, p0))
        return dist

    def __call__(self, s: State, rho: dict[int, Pos]) -> float:
        """Makespan: the largest table value; travel (moves): per robot its largest, summed
        (the robots' moves add up)."""
        h = 0.0
        per: dict[int, float] = {}
        for k, i, tab, fresh, resettable, closed in self.pairs:
            q = s[k]
            if q < 0:
                if q == FAILED:
                    return INF
                if q == DONE:
                    continue
                v = fresh  # inactive
                if closed:  # whatever the robot does until then cannot make it faster
                    v = max(v, tab.get((0, rho[i]), INF))
            else:
                v = tab.get((q, rho[i]), INF)
                if resettable:
                    f = max(fresh, tab.get((0, rho[i]), INF)) if closed else fresh
                    v = min(v, f)
            if v == INF:
                return INF
            if v > per.get(i, 0.0):
                per[i] = v
            if v > h:
                h = v
        return sum(per.values()) if self.moves else h


def _left_closed(table: list[list[int]], accepting: list[bool]) -> bool:
    """Is the language of state 0 closed under prefixing (``u w`` accepted whenever ``w`` is,
    as for ``F phi``)? Then the time to acceptance of a fresh run started now is a lower bound
    for one started later: the letters read in between could only have been skipped. Checked
    as ``L(0) <= L(q)`` for every state ``q`` reachable from 0 (a search over state pairs)."""
    reach, todo = {0}, [0]
    while todo:
        q = todo.pop()
        for q2 in table[q]:
            if q2 not in reach:
                reach.add(q2)
                todo.append(q2)
    for q in reach:
        seen, todo = {(0, q)}, [(0, q)]
        while todo:
            x, y = todo.pop()
            if accepting[x] and not accepting[y]:
                return False
            if accepting[x]:
                continue
            for a in range(len(table[x])):
                pair = (table[x][a], table[y][a])
                if pair not in seen:
                    seen.add(pair)
                    todo.append(pair)
    return True


def solve(model: Model, starts: Sequence[int], *, restrict: bool | None = None,
          max_expansions: int = 400_000, time_limit: float = 60.0,
          upper_bound: int | None = None, objective: str = "makespan",
          effort: Effort | None = None) -> tuple[int, list[list[int]]]:
    """Joint paths optimal for ``objective`` on the abstraction (one list of nodes per agent,
    equal lengths): ``"makespan"`` (steps) or ``"travel"`` (every robot's moves; waiting is
    free). ``upper_bound`` bounds that cost. The search is bounded by ``max_expansions``
    (work: the result does not depend on the machine); ``time_limit`` in seconds (or
    ``effort``'s deadline, which records the cut) is an outer stop only. The clock is read
    inside expansions too (a joint move of many robots is a large product), so it holds
    within a few percent."""
    t0 = time.perf_counter()
    if effort is not None:
        time_limit = effort.deadline - t0
    travel = objective == "travel"
    A = len(model.agents)
    active = [i for i in range(A) if any(model.agent_bits[i])]
    graphs = {i: agent_graph(model.world, model.agent_bits[i], starts[i], restrict)
              for i in active}
    bits = model.agent_bits
    static = 0
    for i in range(A):
        if i not in graphs:
            static |= bits[i][starts[i]]
    s0 = model.initial(model.label(starts))
    if model.done(s0):
        return 0, [[v] for v in starts]
    if model.failed(s0):
        raise PlanError(f"no plan: node {model.pending_path(s0)} fails at the start positions",
                        node=model.pending_path(s0))
    try:
        h = _Relaxed(model, graphs, moves=travel, until=t0 + time_limit)
    except Budget:
        if effort is not None:
            effort.stop("while building the exact search's heuristic")
        raise
    rho0 = tuple((starts[i], 0) for i in active)
    idx = {i: n for n, i in enumerate(active)}

    def label(rho: tuple[Pos, ...]) -> int:
        g = static
        for i, (u, r) in zip(active, rho, strict=True):
            if r == 0:
                g |= bits[i][u]
        return g

    def heur(s: State, rho: tuple[Pos, ...]) -> float:
        return h(s, {i: rho[idx[i]] for i in active})

    start = (s0, rho0)
    h0 = heur(s0, rho0)
    if h0 == INF:
        node = _unreachable_node(model, h, s0, {i: rho0[idx[i]] for i in active})
        raise PlanError(f"no plan: node {node} cannot be satisfied from the start positions "
                        "(a region it needs is unreachable)", node=node)
    def out_of_budget(expansions: int, s: State) -> Budget:
        node = model.pending_path(s)
        if expansions > max_expansions:  # work: the same on every machine
            return Budget(f"no plan found within the budget ({max_expansions} expansions; "
                          f"node {node} was pending)", node=node)
        where = f"in the exact search after {expansions - 1:,} of at most {max_expansions:,} " \
                "expansions"
        if effort is not None:
            effort.stop(where)
        return Budget(f"no plan found within the budget ({time_limit:.3g} s, {where}; node "
                      f"{node} was pending)", node=node)

    best = {start: 0}
    came: dict = {start: None}
    counter = itertools.count()
    heap = [(h0, 0, next(counter), start)]
    expansions = 0
    goal = None
    deepest: tuple[int, State] = (0, s0)
    while heap:
        _, neg_g, _, st = heapq.heappop(heap)
        g = -neg_g
        if best.get(st, INF) < g:
            continue
        s, rho = st
        if model.done(s):
            goal = st
            break
        expansions += 1
        if expansions > max_expansions or time.perf_counter() - t0 > time_limit:
            raise out_of_budget(expansions, deepest[1])
        ndone = sum(1 for x in s if x == -1)
        if ndone > deepest[0]:
            deepest = (ndone, s)
        succ = []
        opts = [_options(graphs[i], p) for i, p in zip(active, rho, strict=True)]
        for n_combo, combo in enumerate(itertools.product(*opts)):
            if n_combo & 1023 == 1023 and time.perf_counter() - t0 > time_limit:
                raise out_of_budget(expansions, deepest[1])
            nrho = tuple(p for p, _ in combo)
            ns = model.step(s, label(nrho))
            # nobody's label changes: worth a step only when the repeated letter moves the
            # hierarchy (a child activated by the last letter reads this one)
            if ns == s and not any(c for _, c in combo):
                continue
            cost = sum(1 for a, b in zip(rho, nrho, strict=True) if a != b) if travel else 1
            succ.append((ns, nrho, 1, cost))
        jumps = [r - 1 for _, r in rho if r > 1]
        if jumps:
            k = min(jumps)
            nrho = tuple((u, r - k) if r > 1 else (u, r) for u, r in rho)
            gl = label(rho)
            ns = s
            for _ in range(k):
                n2 = model.step(ns, gl)
                if n2 == ns:
                    break
                ns = n2
            succ.append((ns, nrho, k, k * len([r for _, r in rho if r > 1]) if travel else k))
        for n_succ, (ns, nrho, c, cost) in enumerate(succ):
            if n_succ & 255 == 255 and time.perf_counter() - t0 > time_limit:
                raise out_of_budget(expansions, deepest[1])
            if model.failed(ns):
                continue
            ng = g + cost
            if upper_bound is not None and ng > upper_bound:
                continue
            nst = (ns, nrho)
            if ng >= best.get(nst, INF):
                continue
            hv = heur(ns, nrho)
            if hv == INF or (upper_bound is not None and ng + hv > upper_bound):
                continue
            best[nst] = ng
            came[nst] = (st, c)
            heapq.heappush(heap, (ng + hv, -ng, next(counter), nst))
    if goal is None:
        node = model.pending_path(deepest[1])
        if upper_bound is not None:
            raise Budget(f"no plan with {objective} at most {upper_bound} on the abstraction "
                         f"(node {node} was pending)", node=node)
        raise PlanError(f"no plan: node {node} cannot be satisfied (searched all "
                        f"{expansions} reachable states)", node=node)
    chain = []
    st = goal
    while came[st] is not None:
        prev, c = came[st]
        chain.append((prev, st, c))
        st = prev
    chain.reverse()
    return _materialise(model, graphs, active, starts, chain)


def _unreachable_node(model: Model, h: _Relaxed, s: State, rho: dict[int, Pos]) -> str:
    """The deepest node whose automaton the robots cannot drive to acceptance at all."""
    level = model.compiled.spec.level
    bad = [k for k, i, tab, *_ in h.pairs
           if s[k] >= 0 and tab.get((s[k], rho[i]), INF) == INF]
    if not bad:
        return model.node_ids[model.root]
    return model.node_ids[max(bad, key=lambda k: level[model.node_ids[k]])]


def _materialise(model: Model, graphs, active, starts, chain) -> tuple[int, list[list[int]]]:
    A = len(model.agents)
    paths = [[starts[i]] for i in range(A)]
    seg: dict[int, tuple[int, int, list[int]]] = {}  # agent -> (origin, total d, path)
    T = 0
    for (_, rho_a), (_, rho_b), c in chain:
        for n, i in enumerate(active):
            (u, r), (w, r2) = rho_a[n], rho_b[n]
            if r == 0 and (w, r2) != (u, 0):
                p = graphs[i].path(u, w)
                seg[i] = (u, len(p), p)
        for step in range(1, c + 1):
            for n, i in enumerate(active):
                (u, r), (w, r2) = rho_a[n], rho_b[n]
                # in a jump transit robots advance and everyone else keeps still
                rr = (r - step if r > 1 else r) if c > 1 else r2
                if rr == 0:
                    paths[i].append(w)
                else:
                    _, d, p = seg[i]
                    paths[i].append(p[d - rr - 1])
            for i in range(A):
                if i not in active:
                    paths[i].append(starts[i])
            T += 1
    return T, paths


def solve_spec(spec, world, starts: dict[str, int], *, deadline: float, max_expansions: int,
               restrict: bool | None = None, upper_bound: int | None = None,
               semantics: str = "activation", objective: str = "makespan",
               effort: Effort | None = None) -> dict[str, list[int]]:
    """Exact plan for a bound spec: independent root parts are solved separately, then joined;
    with capacities the joined paths are made collision-free keeping every robot's labels
    (``mapf.repair_with_waits``: the letters, with some repeated where everybody waits while
    one robot gets past another; without the waits the abstraction's optimum often has no
    collision-free version), then the travel polish. ``deadline`` (or ``effort``'s): an outer
    stop only; the searches are bounded by ``max_expansions``."""
    effort = effort or Effort(deadline)
    deadline = effort.deadline
    parts = split(spec, world, agent_of_atom(spec))
    results = []
    for part in parts:
        model = Model(part, world, semantics)
        st = [starts[a] for a in part.agent_ids]
        _, paths = solve(model, st, restrict=restrict, max_expansions=max_expansions,
                         effort=effort, upper_bound=upper_bound, objective=objective)
        results.append(dict(zip(part.agent_ids, paths, strict=True)))
    joined = join(results, spec.agent_ids, starts)
    if world.capacity.any():
        agents = spec.agent_ids
        whole = Model(spec, world, semantics)
        fixed = repair_with_waits([joined[a] for a in agents], np.asarray(whole.agent_bits),
                                  world, deadline,
                                  lambda ps: plan_score(whole, ps, objective) is not None)
        if fixed is None:
            effort.over("in the collision repair of the exact plan")
            raise Budget("the exact plan has collisions and no collision-free version with the "
                         "same labels (waits allowed) was found within the budget", node=spec.root)
        joined = dict(zip(agents, fixed, strict=True))
    return polish(spec, world, joined, semantics, objective, deadline, effort=effort)
