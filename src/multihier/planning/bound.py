"""Lower bounds on the cost of the ground plans of a task (what the alternatives' search needs).

The search for alternative plans (:mod:`multihier.planning.alternatives`) asks HPWA for plans
with more and more of the ground forbidden. An HPWA run costs planner calls, and most
candidates cannot win. :class:`CostBound` tells, without a planner, how cheap a plan of the task
could be at best within what is left of the ground, so that HPWA runs only on the candidates
that can still win. The cost is the one HPWA reports (:func:`~multihier.planning.hpwa.
plan_cost`): for every move the least weight of a weighted navigation edge, nothing for the
other actions.

- **Reachability.** When every operator that moves the robot needs a navigation relation
  (:func:`~multihier.planning.levels.moves_need_relation`), a goal place that the robot cannot
  reach on the navigation graph of what is left has no plan: the bound is ∞. The test searches
  from both ends, the smaller frontier first, so a cut near the goal is found as fast as one
  near the robot.
- **Search.** A* over the ground states (:mod:`multihier.planning.ground_task`: the
  operators' preconditions with negation and their effects, types ignored — a relaxation, so
  the cost found is a lower bound) with the distance to the goal place on the navigation graph
  of the whole ground as heuristic (consistent: every move costs its edge). It stops after
  ``expansions`` states: the least f-value left open is then the bound, else the optimal cost
  itself (∞ when the states run out).
- **Relaxed reachability**, when the search stopped short: every action that can ever apply
  applied, delete effects ignored (a negative precondition holds where its fact is false
  initially or an action applied deletes it); a goal not reached so has no plan (∞). So a task
  whose key lies in what is forbidden costs no planner call.
- A domain without compiled operators gets the distance on the navigation graph (or 0).

Every bound is admissible: no plan that uses only the vertices left costs less. Bounds are
remembered with the :class:`GroundTask` (keyed by the robot, the goal, ``keep``, what is
forbidden and the expansions), so the sessions that share a task compute each one once.
"""

from __future__ import annotations

import heapq
import itertools
from collections import deque
from collections.abc import Collection, Iterator, Mapping, Sequence
from typing import Any

from multihier.planning.domain import Domain, resolve_domain
from multihier.planning.ground_task import (
    INF,
    MEMO_KEPT,
    Action,
    Delta,
    GroundTask,
    ground_task,
)
from multihier.planning.levels import blocking_predicates
from multihier.planning.region import RegionCache
from multihier.planning.state import Fact

DEFAULT_EXPANSIONS = 4000
"""How many states :meth:`CostBound.bound` expands at most before it settles for the least
f-value left open."""


# -- the bound ------------------------------------------------------------------------------------


class CostBound:
    """Lower bounds on the cost of the plans of ``goal`` in ``world`` over parts of its ground.

    ``keep`` (None: the whole ground) is the ground the plans may use, as HPWA restricts it
    (:func:`~multihier.planning.region.keep_of`); :meth:`bound` forbids more of it. ``task``
    is the world's :class:`GroundTask` (by default the one kept in ``cache``).
    """

    def __init__(
        self,
        world: Any,
        goal: Sequence[Fact],
        *,
        keep: Collection[str] | None = None,
        domain: Domain | None = None,
        expansions: int = DEFAULT_EXPANSIONS,
        cache: RegionCache | None = None,
        task: GroundTask | None = None,
    ) -> None:
        self.domain = resolve_domain(world) if domain is None else domain
        self.task = ground_task(world, self.domain, cache) if task is None else task
        self.robot: str = world.robot
        self.goal = tuple(goal)
        self.keep = None if keep is None else frozenset(keep)
        self.expansions = expansions
        self.constants = frozenset(self.domain.constants)
        targets = {f.args[0] for f in self.goal if f.predicate == self.domain.robot_at}
        self.target: str | None = next(iter(targets)) if len(targets) == 1 else None
        self.h: Mapping[str, float] = {}
        if self.target is not None and self.task.follows_graph and self.task.moves_cost_distance:
            self.h = self.task.distances_to(self.target)
        self.blocking = blocking_predicates(self.domain)
        self.opened: frozenset[str] = frozenset()

    def bound(self, forbidden: Collection[str] = frozenset()) -> float:
        """A lower bound on the cost of any plan of the task that uses only vertices of
        ``keep`` outside ``forbidden`` (∞ when there is none).

        :attr:`opened` then holds the vertices whose blocking fact (``locked``) the cheapest
        plan found removes with something it fetched first (a key): the doors HPWA would have
        to isolate (:func:`~multihier.planning.region.isolate`); empty when the search found
        no plan."""
        gone = frozenset(forbidden)
        key = ("bound", self.robot, self.goal, self.keep, gone, self.expansions)
        memo = self.task.memo
        known = memo.get(key)
        if known is None:
            known = (self._bound(gone), self.opened)
            if len(memo) >= MEMO_KEPT:
                memo.clear()
            memo[key] = known
        value, self.opened = known
        return value

    def _bound(self, gone: frozenset[str]) -> float:
        """:meth:`bound`, worked out (it sets :attr:`opened`)."""
        self.opened = frozenset()
        if any(not self._allowed(a, gone) for a in (self.robot, *self._goal_args())):
            return INF
        if self.target is not None and self.task.follows_graph and not self._reachable(gone):
            return INF
        if self.task.operators is None:
            return self._distance(gone)
        usable: dict[str, list[Action]] = {}
        found, complete = self._search(gone, usable)
        if not complete and not self._relaxed_reachable(gone, usable):
            return INF
        return found

    def _usable(
        self, place: str, gone: frozenset[str], usable: dict[str, list[Action]]
    ) -> list[Action]:
        """The ground actions at ``place`` that use only allowed vertices (kept in ``usable``)."""
        found = usable.get(place)
        if found is None:
            found = usable[place] = [
                a
                for a in self.task.actions_at(place)
                if all(self._allowed(v, gone) for v in a.vertices)
            ]
        return found

    def _relaxed_reachable(self, gone: frozenset[str], usable: dict[str, list[Action]]) -> bool:
        """Whether the goal holds once every action that can ever apply has, delete effects
        ignored (a negative precondition holds where its fact is false initially or some
        action applied deletes it): when not, no plan exists."""
        init = self.task.init
        robot_at = self.domain.robot_at
        reached: set[Fact] = set()
        deleted: set[Fact] = set()
        pending: list[Action] = []
        places = deque(self.task.places)
        seen = set(places)

        def holds(f: Fact) -> bool:
            return f in init or f in reached

        def fire(a: Action) -> None:
            deleted.update(a.deletes)
            for f in a.adds:
                if f not in reached:
                    reached.add(f)
                    if f.predicate == robot_at and f.args[0] not in seen:
                        seen.add(f.args[0])
                        places.append(f.args[0])

        changed = True
        while changed and not all(holds(f) for f in self.goal):
            changed = False
            while places:
                for a in self._usable(places.popleft(), gone, usable):
                    if all(holds(f) for f in a.needs) and all(
                        f not in init or f in deleted for f in a.forbids
                    ):
                        fire(a)
                        changed = True
                    else:
                        pending.append(a)
            waiting = pending
            pending = []
            for a in waiting:
                if all(holds(f) for f in a.needs) and all(
                    f not in init or f in deleted for f in a.forbids
                ):
                    fire(a)
                    changed = True
                else:
                    pending.append(a)
        return all(holds(f) for f in self.goal)

    def _goal_args(self) -> Iterator[str]:
        for f in self.goal:
            yield from f.args

    def _allowed(self, v: str, gone: frozenset[str]) -> bool:
        if v in self.constants:
            return True
        return v not in gone and (self.keep is None or v in self.keep)

    def _reachable(self, gone: frozenset[str]) -> bool:
        """Whether the goal place can be reached on the navigation graph of what is left."""
        target = self.target
        assert target is not None
        if target == self.robot:
            return True
        seen = ({self.robot}, {target})
        frontier = (deque([self.robot]), deque([target]))
        sides = (self.task.succ, self.task.pred)
        while frontier[0] and frontier[1]:
            k = 0 if len(frontier[0]) <= len(frontier[1]) else 1
            for _ in range(len(frontier[k])):
                u = frontier[k].popleft()
                for v, _w in sides[k].get(u, ()):
                    if v in seen[1 - k]:
                        return True
                    if v not in seen[k] and self._allowed(v, gone):
                        seen[k].add(v)
                        frontier[k].append(v)
        return False

    def _distance(self, gone: frozenset[str]) -> float:
        """The least cost of moving from the robot to the goal place (0 when moves need not
        cost their edges or there is no one goal place)."""
        if self.target is None or not self.task.follows_graph or not self.task.moves_cost_distance:
            return 0.0
        best = {self.robot: 0.0}
        heap = [(0.0, self.robot)]
        while heap:
            d, u = heapq.heappop(heap)
            if u == self.target:
                return d
            if d > best.get(u, INF):
                continue
            for v, w in self.task.succ.get(u, ()):
                if self._allowed(v, gone) and d + w < best.get(v, INF):
                    best[v] = d + w
                    heapq.heappush(heap, (d + w, v))
        return INF

    def _search(self, gone: frozenset[str], usable: dict[str, list[Action]]) -> tuple[float, bool]:
        """A* over the ground states (module notes): the bound, and whether the search ended
        (the bound is then the optimal cost, or ∞) rather than ran out of expansions."""
        init = self.task.init
        start: Delta = (frozenset(), frozenset())
        h0 = self._h(start)
        if h0 == INF:
            return INF, True
        counter = itertools.count()
        heap: list[tuple[float, float, int, float, Delta]] = [(h0, h0, next(counter), 0.0, start)]
        best: dict[Delta, float] = {start: 0.0}
        came: dict[Delta, tuple[Delta, Action]] = {}
        expanded = 0
        while heap:
            f, _, _, g, state = heapq.heappop(heap)
            if g > best.get(state, INF):
                continue
            if self._goal(state):
                self.opened = self._opened(state, came)
                return g, True
            expanded += 1
            if expanded > self.expansions:
                return f, False
            for place in self._positions(state):
                for action in self._usable(place, gone, usable):
                    if not action.applicable(state, init):
                        continue
                    nxt = action.apply(state, init)
                    g2 = g + action.cost
                    if g2 >= best.get(nxt, INF):
                        continue
                    h2 = self._h(nxt)
                    if h2 == INF:
                        continue
                    best[nxt] = g2
                    came[nxt] = (state, action)
                    heapq.heappush(heap, (g2 + h2, h2, next(counter), g2, nxt))
        return INF, True

    def _opened(self, state: Delta, came: Mapping[Delta, tuple[Delta, Action]]) -> frozenset[str]:
        """The vertices whose blocking fact the plan that reached ``state`` removes with an
        action that needs a fact the plan made (other than the robot's place)."""
        init = self.task.init
        robot_at = self.domain.robot_at
        out: set[str] = set()
        while state in came:
            state, action = came[state]
            fetched = any(f not in init and f.predicate != robot_at for f in action.needs)
            if fetched:
                out.update(
                    f.args[0]
                    for f in action.deletes
                    if f.predicate in self.blocking and len(f.args) == 1
                )
        return frozenset(out)

    def _h(self, state: Delta) -> float:
        if not self.h:
            return 0.0
        return min((self.h.get(p, INF) for p in self._positions(state)), default=0.0)

    def _positions(self, state: Delta) -> list[str]:
        robot_at = self.domain.robot_at
        added, removed = state
        out = [f.args[0] for f in added if f.predicate == robot_at]
        out += [p for p in self.task.places if Fact(robot_at, (p,)) not in removed]
        return out

    def _goal(self, state: Delta) -> bool:
        added, removed = state
        init = self.task.init
        return all(f in added or (f in init and f not in removed) for f in self.goal)


__all__ = ["DEFAULT_EXPANSIONS", "INF", "CostBound", "GroundTask", "ground_task"]
