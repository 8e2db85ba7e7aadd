"""The embedded planner of a session: remembered, and optimal where it is cheap.

- :class:`MemoPlanner` answers a problem it has solved before from memory: the person waits,
  and undo, alternatives and replanning meet the same problems again (the PDDL text of a
  region's levels does not change between steps).
- :class:`FallbackPlanner` tries one planner within a budget and another one with the time
  left.
- :func:`make_planner`: a registry name, or ``fast-downward-optimal`` — Fast Downward with an
  optimal search (A* with LM-cut) for :data:`OPTIMAL_BUDGET` seconds, then the registry's greedy
  ``fast-downward``. On the shipped worlds the optimal search costs no more time than the
  greedy one, and "the next plan by cost" then means what it says.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import replace

from multihier.planning.planners import (
    FastDownwardPlanner,
    GuardedPlanner,
    Planner,
    PlannerResult,
    PlannerStatus,
    get_planner,
)

#: The planner a session uses unless told otherwise: Fast Downward with an optimal search, so
#: that "the next plan by cost" means what it says (on small problems it costs no more time
#: than the greedy search), falling back to the greedy search of the registry's
#: ``fast-downward`` when the optimal one finds nothing within :data:`OPTIMAL_BUDGET` seconds.
DEFAULT_PLANNER = "fast-downward-optimal"
OPTIMAL_SEARCH = "astar(lmcut())"
OPTIMAL_BUDGET = 2.0


class MemoPlanner:
    """An embedded planner that answers a problem it has solved before from memory (the
    person waits; undo, alternatives and replanning meet the same problems again)."""

    def __init__(self, planner: Planner, size: int = 512) -> None:
        self.name = planner.name
        self.planner = planner
        self.size = size
        self._memo: OrderedDict[tuple[str, str], PlannerResult] = OrderedDict()
        self.calls = 0
        self.hits = 0

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """The planner's result for the problem, from memory when it is known."""
        self.calls += 1
        key = (domain_pddl, problem_pddl)
        known = self._memo.get(key)
        if known is not None:
            self.hits += 1
            self._memo.move_to_end(key)
            return replace(known, seconds=0.0)
        result = self.planner.solve(domain_pddl, problem_pddl, timeout)
        if result.status in (PlannerStatus.SOLVED, PlannerStatus.UNSOLVABLE):
            self._memo[key] = result
            while len(self._memo) > self.size:
                self._memo.popitem(last=False)
        return result


class FallbackPlanner:
    """A planner tried first within a budget, another one with the time left if it fails."""

    def __init__(self, name: str, first: Planner, then: Planner, budget: float) -> None:
        self.name = name
        self.first = first
        self.then = then
        self.budget = budget

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """The first planner's result when it ends within its budget, else the second's."""
        start = time.perf_counter()
        result = self.first.solve(domain_pddl, problem_pddl, min(timeout, self.budget))
        if result.status is not PlannerStatus.TIMEOUT:
            return replace(result, planner=self.name)
        left = timeout - (time.perf_counter() - start)
        if left <= 0:
            return replace(result, planner=self.name)
        second = self.then.solve(domain_pddl, problem_pddl, left)
        return replace(second, seconds=time.perf_counter() - start, planner=self.name)


def make_planner(name: str) -> Planner:
    """The planner called ``name``: a registry name, or ``fast-downward-optimal`` (Fast
    Downward with the search :data:`OPTIMAL_SEARCH` for :data:`OPTIMAL_BUDGET` seconds, then
    the registry's ``fast-downward``)."""
    if name == DEFAULT_PLANNER:
        optimal = GuardedPlanner(name, FastDownwardPlanner(OPTIMAL_SEARCH, name=name))
        return FallbackPlanner(name, optimal, get_planner("fast-downward"), OPTIMAL_BUDGET)
    return get_planner(name)
