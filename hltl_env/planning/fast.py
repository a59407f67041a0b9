"""Fast planner: hierarchical dispatch on the real map, step by step, checked every step.

1. *Decompose*: independent root parts are planned separately (``decompose``).
2. *Which nodes matter* (top-down, every step): a child of a pending wanted node is wanted when
   it is active (pending: under activation an inactive node's region is no goal, visits before
   its activation do not count) and firing it now brings its parent closer to acceptance, or
   the parent cannot do without it.
3. *What each robot does next*: for every wanted node with atoms, the next letter on a shortest
   path of its automaton over letters the robots can produce; a robot's goal is its share of
   that letter (be in region R / be outside; when the letter already holds -- a node activated
   by the last letter reads the next one -- the robot holds). Goals that would complete a node
   its ancestors do not allow yet rank last (the robot pre-positions); cooperative letters make
   the first robot hold until its partners arrive. A robot with no goal on an active node
   pre-positions for an upcoming inactive one (the soonest to be activated first, then the
   nearest): it waits where that node's first letter needs it, which counts from the letter
   after the activation. A robot keeps its goal until it is met or void.
4. *Route* along distance fields that avoid every region the robot's atoms mention except the
   goal, and *repair timing* on the fly: each step's joint move is run through the hierarchy
   state first; robots whose move would make a node regress or fail hold still (they wait
   outside a region, or keep waiting inside it) -- this is how "r1 stays until r3 arrives" and
   "finish B only after A" come out.
5. *Improve*: a pilot search re-runs the dispatch with one decision changed to another option,
   keeping the shortest plan, for at most ``MAX_ROLLOUTS`` rollouts; a part that moves one robot
   only is a small search problem, so the exact search, bounded by the dispatch makespan and
   ``POLISH_EXPANSIONS``, gets a try at it too (the dispatch plan stands if it finds nothing).
   Both are bounded by work, not time, so plans do not depend on the machine's speed or load;
   the budget is only an outer stop, and ``Effort`` records what it cut (``effort``).
The result is replayed through the monitor by ``plan()`` like every plan.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from hltl_env.errors import PlanError
from hltl_env.planning import exact
from hltl_env.planning.decompose import agent_of_atom, join, split
from hltl_env.planning.effort import Effort
from hltl_env.planning.mapf import pibt_step, repair, repair_with_waits
from hltl_env.planning.model import DONE, FAILED, INACTIVE, INF, Budget, Model, State
from hltl_env.planning.polishing import polish
from hltl_env.planning.scoring import cost, plan_score
from hltl_env.world.occupancy import plan_conflicts

_OFF = 1 << 20
POLISH_EXPANSIONS = 25_000  # work bounds, not time: plans do not depend on the machine's speed
MAX_ROLLOUTS = 40


class _Dispatch:
    def __init__(self, model: Model, starts: list[int], effort: Effort | None = None):
        self.m = m = model
        self.effort = effort or Effort()  # the budget's end: checked every step of a rollout
        self.world = w = model.world
        self.starts = starts
        A = len(m.agents)
        self.A = A
        self.nl = m.node_letters  # (A, N, K)
        self.bits = np.asarray(m.agent_bits)  # (A, N)
        self.nbr = w.neighbors
        self.deg = w.degree
        self.fields: dict = {}
        self.capacity = w.capacity if w.capacity.any() else None
        self.activation = model.activation
        # per node: agent masks of its local atom bits and realizable-letter distances
        self.atom_nodes = [k for k in range(m.K) if m.node_atoms[k]]
        self.share_mask = {}
        self.shares = {}
        self.rdist = {}
        self.next_letters = {}
        for k in self.atom_nodes:
            per = []
            for i in range(A):
                vals = sorted(set(int(x) for x in self.nl[i, :, k].tolist()))
                per.append(vals)
                mk = 0
                for x in vals:
                    mk |= x
                self.share_mask[(i, k)] = mk
            self.shares[k] = per
            letters = {0}
            for vals in per:
                if len(vals) > 1:
                    letters = {a | b for a in letters for b in vals}
            self.shares_all = None
            dfa = m.compiled.dfas[k]
            allowed = np.zeros(1 << len(dfa.aps), dtype=bool)
            allowed[sorted(letters)] = True
            self.rdist[k] = dfa.distances(allowed).tolist()
            self.next_letters[k] = sorted(letters)

    # -- routing -------------------------------------------------------------------------------

    def field(self, i: int, k: int, share: int) -> np.ndarray:
        key = (i, k, share)
        f = self.fields.get(key)
        if f is not None:
            return f
        N = self.world.num_nodes
        goal = self.nl[i, :, k] == share
        if share == 0:
            goal &= self.bits[i] == 0
        passable = (self.bits[i] == 0) | goal
        f = np.full(N, 1 << 40, dtype=np.int64)
        q = deque()
        for v in np.nonzero(goal)[0]:
            f[v] = 0
            q.append(int(v))
        nbr, deg = self.nbr, self.deg
        rest = []
        while q:
            v = q.popleft()
            for j in range(deg[v]):
                x = int(nbr[v, j])
                if f[x] <= f[v] + 1:
                    continue
                if passable[x]:
                    f[x] = f[v] + 1
                    q.append(x)
                else:
                    rest.append(x)
        # continue through non-passable nodes (a robot deep inside a region must get out)
        # (their values are offset so that a route through a region is a last resort)
        q = deque(sorted(set(int(x) for x in rest if f[x] >= _OFF), key=lambda x: min(
            (f[int(nbr[x, j])] for j in range(deg[x])), default=1 << 30)))
        for x in q:
            f[x] = min(f[x], _OFF + 1 + min(f[int(nbr[x, j])] % _OFF for j in range(deg[x])))
        while q:
            v = q.popleft()
            for j in range(deg[v]):
                x = int(nbr[v, j])
                if f[x] > f[v] + 1:
                    f[x] = f[v] + 1
                    q.append(x)
        self.fields[key] = f
        return f

    # -- what matters --------------------------------------------------------------------------

    def wanted(self, s: State) -> list[bool]:
        m = self.m
        want = [False] * m.K
        if s[m.root] >= 0:
            want[m.root] = True
        for k in reversed(m.order):
            if not want[k] or s[k] < 0:
                continue
            q = s[k]
            fm = m.frozen_mask(s, k)
            d_now = m.dist[k][fm][q]
            for bit, ch in m.child_bits[k]:
                if s[ch] < 0:
                    continue
                q2 = m.tables[k][q][bit]
                d2 = 0.0 if m.accepting[k][q2] else m.dist[k][fm | bit][q2]
                if (q2 != q and d2 <= d_now) or m.dist[k][fm | bit][q] > d_now:
                    want[ch] = True
        return want

    def allowed(self, s: State, k: int) -> bool:
        """Would node ``k`` completing now be welcome all the way up?"""
        m = self.m
        while True:
            p = m.parent[k]
            if p < 0:
                return True
            if s[p] < 0:
                return True
            bit = m.bit_in_parent[k]
            fm = m.frozen_mask(s, p) | bit
            q2 = m.tables[p][s[p]][bit]
            if m.accepting[p][q2]:
                k = p
                continue
            return m.dist[p][fm][q2] < INF

    def options(self, s: State, want: list[bool], pos: list[int], i: int):
        """Candidate goals of robot ``i``: (gated, leave-only, cost, node, share), best first."""
        m = self.m
        out = []
        for k in self.atom_nodes:
            if not want[k] or s[k] < 0:
                continue
            mk = self.share_mask[(i, k)]
            if not mk:
                continue
            q = s[k]
            rd = self.rdist[k]
            dq = rd[q]
            if dq == INF or dq == 0:
                continue
            row = m.tables[k][q]
            cur = [int(self.nl[j, pos[j], k]) for j in range(self.A)]
            cur_letter = 0
            for c in cur:
                cur_letter |= c
            seen = set()
            for L in self.next_letters[k]:
                q2 = row[L]
                if rd[q2] != dq - 1 or q2 == q:
                    continue
                share = L & mk
                if (share, q2) in seen:
                    continue
                seen.add((share, q2))
                partners = any((L & self.share_mask[(j, k)]) != cur[j]
                               for j in range(self.A) if j != i)
                # share == cur[i]: the letter holds already; if nobody moves the node reads it
                # next (a node activated by the last letter reads from the next one): hold
                cost = 0 if share == cur[i] else int(self.field(i, k, share)[pos[i]])
                gated = m.accepting[k][q2] and not self.allowed(s, k)
                # "just leave" goals come last: leaving happens on the way to anything else
                out.append((gated, share == 0 and not partners and cost > 0, cost, k, share))
        out.sort()
        return out

    def upcoming(self, s: State, want: list[bool]) -> list[tuple[int, int]]:
        """Inactive nodes with atoms that the hierarchy will need, as (rank, node): the
        inactive children of wanted pending nodes without which their parent gets farther from
        acceptance, and, recursively, the children those need. The rank counts the activations
        still to come before the node starts (1 for a child its pending parent activates next)."""
        m = self.m
        out = []
        todo = []
        for k in range(m.K):
            if not want[k] or s[k] < 0:
                continue
            q, fm = s[k], m.frozen_mask(s, k)
            d_now = m.dist[k][fm][q]
            for bit, ch in m.child_bits[k]:
                if s[ch] == INACTIVE and m.dist[k][fm | bit][q] > d_now:
                    todo.append((1, ch))
        while todo:
            r, u = todo.pop()
            if m.node_atoms[u]:
                out.append((r, u))
            rel, d0 = m.relevant[u][0], m.dist[u][0][0]
            for bit, ch in m.child_bits[u]:
                if m.dist[u][bit][0] > d0:
                    todo.append((r if rel & bit else r + 1, ch))
        return out

    def prepositions(self, s: State, want: list[bool], pos: list[int], i: int):
        """Goals for an idle robot (no option on an active node): stand where an upcoming
        node's first letter needs it, the soonest to start first, then the nearest. What it
        does there does not count before the node is active (and does not harm it); the node
        reads it from the letter after its activation."""
        m = self.m
        out = []
        for rank, k in self.upcoming(s, want):
            mk = self.share_mask.get((i, k), 0)
            if not mk:
                continue
            rd = self.rdist[k]
            d0 = rd[0]
            if d0 == INF or d0 == 0:
                continue
            row = m.tables[k][0]
            for L in self.next_letters[k]:
                share = L & mk
                if not share or rd[row[L]] != d0 - 1:
                    continue
                cost = int(self.field(i, k, share)[pos[i]])
                out.append((True, rank, cost, k, share))
        out.sort()
        return out

    # -- one rollout ---------------------------------------------------------------------------

    def harmful(self, s: State, s2: State) -> bool:
        m = self.m
        if s2[m.root] == FAILED:
            return True
        for k in range(m.K):
            # done is progress; inactive again is its parent's doing (judged at the parent)
            if s[k] < 0 or s2[k] in (DONE, INACTIVE):
                continue
            p = m.parent[k]
            if p >= 0 and s2[p] < 0:
                continue
            if s2[k] == FAILED:
                if p < 0:
                    return True
                continue
            if m.distance(s2, k) > m.distance(s, k):
                return True
        return False

    def candidates(self, i: int, v: int, g) -> list[int]:
        """Robot ``i``'s next nodes, best first: toward its goal (staying before a sideways
        step), or, idle, staying, then where it keeps its label (when pushed). A robot at its
        goal holds and, pushed, steps only to nodes that meet the goal too: pushed out, a
        robot waiting for a partner would take turns with it leaving the region (a livelock)."""
        around = [int(self.nbr[v, j]) for j in range(self.deg[v])]
        if g is None:
            b = self.bits[i]
            return [v] + sorted(around, key=lambda x: (b[x] != b[v], x))
        _, _, _, k, share = g
        f = self.field(i, k, share)
        if f[v] == 0:  # there: hold
            return [v] + sorted(x for x in around if f[x] == 0)
        return sorted([v] + around, key=lambda x: (f[x], x != v, x))

    def joint_move(self, s: State, pos: list[int], cands: list[list[int]], goal: list,
                   age: list[int]) -> tuple[list[int], State]:
        """Everyone's next node and the hierarchy state it leads to. Robots whose label change
        would make a node regress or fail keep their label (they hold, or step aside within it)
        -- the timing repair; with capacities the moves come from PIBT (``mapf.pibt_step``)."""
        m, bits = self.m, self.bits
        keep: set[int] = set()
        while True:
            cs = [c if i not in keep else [x for x in c if bits[i][x] == bits[i][pos[i]]]
                  for i, c in enumerate(cands)]
            if self.capacity is None:
                nxt = [c[0] if c else pos[i] for i, c in enumerate(cs)]
            else:
                # robots on their way first (the longest on the way first), then holders
                order = sorted(range(self.A), key=lambda i: (not cs[i] or cs[i][0] == pos[i],
                                                             goal[i] is None, -age[i], i))
                nxt = pibt_step(pos, cs, self.capacity, order)
            s2 = m.step(s, m.label(nxt))
            if s2 == s or not self.harmful(s, s2):
                return nxt, s2
            # let label-changing moves in one at a time, keeping those that do no harm
            movers = [i for i in range(self.A) if i not in keep and nxt[i] != pos[i]
                      and bits[i][nxt[i]] != bits[i][pos[i]]]
            if not movers:
                return nxt, s2
            trial = list(nxt)
            for i in movers:
                trial[i] = pos[i]
            for i in movers:
                trial[i] = nxt[i]
                s3 = m.step(s, m.label(trial))
                if s3 != s and self.harmful(s, s3):
                    trial[i] = pos[i]
                    keep.add(i)
            if self.capacity is None:
                return trial, m.step(s, m.label(trial))

    def rollout(self, forced: dict[int, int], horizon: int, record: list | None = None):
        m = self.m
        pos = list(self.starts)
        s = m.initial(m.label(pos))
        paths = [[v] for v in pos]
        goal: list = [None] * self.A
        age = [0] * self.A
        decision = 0
        stall = 0
        s_prev = None
        for t in range(1, horizon + 1):
            if s[m.root] == DONE:
                return t - 1, paths
            if time.perf_counter() > self.effort.deadline:  # the caller records the cut
                raise Budget(f"no plan found within the budget (the dispatch was at step {t}, "
                             f"node {m.pending_path(s)} pending)", node=m.pending_path(s))
            changed = s != s_prev
            s_prev = s
            if changed:
                want = self.wanted(s)
            cands: list[list[int]] = []
            for i in range(self.A):
                g = goal[i]
                if g is not None and changed:
                    _, _, _, k, share = g
                    if s[k] >= 0:
                        valid = want[k] and any(o[3] == k and o[4] == share
                                                for o in self.options(s, want, pos, i))
                    else:  # a pre-position goal stands while the robot has nothing active
                        valid = (s[k] == INACTIVE and not self.options(s, want, pos, i)
                                 and any(o[3] == k and o[4] == share
                                         for o in self.prepositions(s, want, pos, i)))
                    if not valid:
                        goal[i] = g = None
                if g is None and changed:
                    opts = self.options(s, want, pos, i)
                    if not opts and self.activation:
                        opts = self.prepositions(s, want, pos, i)
                    if opts:
                        choice = forced.get(decision, 0) if len(opts) > 1 else 0
                        choice = min(choice, len(opts) - 1)
                        if record is not None and len(opts) > 1:
                            record.append((decision, len(opts)))
                        if len(opts) > 1:
                            decision += 1
                        goal[i] = g = opts[choice]
                        age[i] = 0
                cands.append(self.candidates(i, pos[i], g))
                age[i] += 1
            nxt, s2 = self.joint_move(s, pos, cands, goal, age)
            if s2[m.root] == FAILED:
                raise PlanError(f"no plan found: node {m.pending_path(s)} could not be "
                                "satisfied without breaking another", node=m.pending_path(s))
            if nxt == pos and s2 == s:
                stall += 1
                if stall > 2:
                    node = m.pending_path(s)
                    raise PlanError(f"no plan found: node {node} cannot be satisfied "
                                    "(the dispatcher is stuck)", node=node)
            else:
                stall = 0
            s, pos = s2, nxt
            for i in range(self.A):
                paths[i].append(pos[i])
        if s[m.root] == DONE:
            return horizon, paths
        node = m.pending_path(s)
        raise PlanError(f"no plan found within {horizon} steps: node {node} is not done",
                        node=node)


def solve_model(model: Model, starts: list[int], *, effort: Effort | None = None,
                width: int = 8, max_rollouts: int = MAX_ROLLOUTS,
                objective: str = "makespan") -> tuple[int, list[list[int]]]:
    """The dispatch plan of ``model``, improved by at most ``max_rollouts`` pilot rollouts
    (0: the first plan); ``effort``: the budget (an outer stop) and the work count."""
    effort = effort or Effort()
    d = _Dispatch(model, starts, effort)
    w = model.world
    horizon = int(4 * (w.dist.max() + 1) * max(4, len(d.atom_nodes))) + 10
    record: list = []
    T, paths = d.rollout({}, horizon, record)
    best = cost(T, paths, objective)
    forced: dict[int, int] = {}
    # pilot: change one decision (to each of its other options), keep the first improvement,
    # start over; stop when a full pass finds nothing or after ``max_rollouts`` rollouts (work,
    # so that the result does not depend on the machine's speed); the budget is a safety cap
    improved = True
    rollouts = 0

    def cut() -> str:
        return f"in the pilot search after {rollouts} of at most {max_rollouts} rollouts"

    while improved and rollouts < max_rollouts and effort.cut is None:
        improved = False
        for dec, n in record:
            for alt in range(min(n, width)):
                if alt == forced.get(dec, 0) or rollouts >= max_rollouts:
                    continue
                if effort.over(cut):
                    break
                rollouts += 1
                effort.count("rollouts")
                trial = {k: v for k, v in forced.items() if k < dec}
                trial[dec] = alt
                rec2: list = []
                try:
                    T2, p2 = d.rollout(trial, T - 1 if objective == "makespan" else horizon,
                                       rec2)
                except Budget:
                    effort.stop(cut)
                    break
                except PlanError:
                    continue
                c2 = cost(T2, p2, objective)
                if c2 >= best:
                    continue
                T, paths, forced, record, improved, best = T2, p2, trial, rec2, True, c2
                break
            if improved or effort.cut is not None:
                break
    return T, paths


def solve_spec(spec, world, starts: dict[str, int], *, deadline: float, max_expansions: int = 0,
               restrict: bool | None = None, pilot: bool = True, semantics: str = "activation",
               objective: str = "makespan", effort: Effort | None = None) -> dict[str, list[int]]:
    """Fast plan for a bound spec. Independent root parts are planned separately; with
    capacities their joined paths are made collision-free by ``mapf.repair`` (when that fails,
    the cheaper once polished of two: the joined paths with waits, ``mapf.repair_with_waits``,
    and the spec planned whole). Then the travel polish (``polish``). ``pilot``: False gives
    the first plan only (no pilot search, exact search on one-robot parts or polish).
    ``deadline``: the budget's end, an outer stop only (``effort`` records what it cut)."""
    effort = effort or Effort(deadline)
    deadline = effort.deadline

    def polished(ps: dict[str, list[int]]) -> dict[str, list[int]]:
        return polish(spec, world, ps, semantics, objective, deadline, effort=effort) \
            if pilot else ps

    parts = split(spec, world, agent_of_atom(spec))
    paths = _solve_parts(parts, spec, world, starts, effort, pilot, semantics, objective)
    if len(parts) == 1 or not world.capacity.any():
        return polished(paths)
    model = Model(spec, world, semantics)
    agents = spec.agent_ids
    bits = np.asarray(model.agent_bits)
    joined = [paths[a] for a in agents]
    fixed = repair(joined, bits, world, deadline + 0.5)
    if fixed is not None:
        return polished(dict(zip(agents, fixed, strict=True)))
    effort.over("in the collision repair of the parts' joined plan")
    # no repair with the same timing: the joined plan with waits, or the spec planned whole,
    # whichever is cheaper once polished
    tries = []
    waited = repair_with_waits(joined, bits, world, deadline + 0.5,
                               lambda ps: plan_score(model, ps, objective) is not None)
    if waited is not None:
        tries.append(polished(dict(zip(agents, waited, strict=True))))
    else:
        effort.over("in the collision repair (with waits) of the parts' joined plan")
    try:
        whole = _solve_parts([spec], spec, world, starts, effort, pilot, semantics, objective)
    except PlanError:
        if not tries:
            raise
    else:
        tries.append(polished(whole))
    big = (INF, INF)
    return min(tries, key=lambda ps: plan_score(model, [ps[a] for a in agents], objective)
               or big)


def _solve_parts(parts, spec, world, starts, effort: Effort, pilot, semantics, objective):
    results = []
    for part in parts:
        model = Model(part, world, semantics)
        st = [starts[a] for a in part.agent_ids]
        single = sum(1 for b in model.agent_bits if any(b)) == 1
        # one robot: its first plan, then the bounded exact search; several: pilot rounds
        T, paths = solve_model(model, st, effort=effort, objective=objective,
                               max_rollouts=MAX_ROLLOUTS if pilot and not single else 0)
        if single and pilot:
            paths = _polish_single(model, st, T, paths, effort, objective, len(parts) > 1)
        # robots a part does not involve may have been pushed aside in it: their paths come
        # from their own part (``join``), and collisions between parts from ``mapf.repair``
        results.append({a: p for a, p, b in zip(part.agent_ids, paths, model.agent_bits,
                                                strict=True) if any(b) or len(parts) == 1})
    return join(results, spec.agent_ids, starts)


def _polish_single(model: Model, starts: list[int], T: int, paths, effort: Effort,
                   objective: str = "makespan", alone: bool = False):
    """A one-robot part is a small search problem: try to beat the dispatch plan exactly for
    ``objective``, bounded by its cost and by ``POLISH_EXPANSIONS`` (the dispatch plan stands
    if the search finds nothing better; the budget is an outer stop). ``alone``: only the
    moving robot's path is kept (a part of a split spec; the joined plan is repaired), so the
    robots standing still cannot be in its way."""
    if effort.over("before the exact search of a one-robot part"):
        return paths
    best = cost(T, paths, objective)
    try:
        T2, p2 = exact.solve(model, starts, upper_bound=best[0] - 1, effort=effort,
                             max_expansions=POLISH_EXPANSIONS, objective=objective)
    except PlanError:
        return paths
    if cost(T2, p2, objective) >= best or \
            (not alone and plan_conflicts(p2, model.world.capacity, limit=1)):
        return paths  # the exact search does not see robots standing in the way
    return p2


solve_spec.anytime = True  # type: ignore[attr-defined]  # allocate: first plans, then improve
