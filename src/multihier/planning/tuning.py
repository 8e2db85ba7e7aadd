"""Tuning the automatic planning hierarchy on sample tasks (the paper's reference [25]).

:func:`tune_planning_hierarchy` builds a hierarchy for each of a few ``(max_children,
top_size)`` parameterisations (:func:`~multihier.planning.construct.build_planning_hierarchy`)
and keeps the one with the least planning cost on sample tasks; the cost function is the
caller's, so that this module needs no planner.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

from multihier.errors import HierarchyError
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.construct import build_planning_hierarchy

DEFAULT_CANDIDATES: tuple[tuple[int, int], ...] = ((4, 4), (8, 8), (16, 8), (32, 8))
"""The ``(max_children, top_size)`` pairs :func:`tune_planning_hierarchy` tries by default."""

T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class CandidateScore:
    """The planning cost of one parameterisation on the sample tasks."""

    max_children: int
    top_size: int
    cost: float
    """The aggregate (by default the mean) of ``costs``."""
    costs: tuple[float, ...]
    """One cost per sample task, in the order of the tasks."""
    height: int
    """The number of abstractions of the hierarchy built with these parameters."""


@dataclass(frozen=True, slots=True)
class Tuning:
    """The outcome of :func:`tune_planning_hierarchy`."""

    hierarchy: Hierarchy
    """The hierarchy of the best parameterisation."""
    best: CandidateScore
    scores: tuple[CandidateScore, ...]
    """Every candidate's score, in the order the candidates were given."""

    def gain(self, reference: tuple[int, int] = (8, 8)) -> float | None:
        """How many times cheaper the best candidate is than ``reference`` (>= 1), or None.

        Returns the reference's cost divided by the best cost; None when the reference was
        not among the candidates or the best cost is not positive.
        """
        for s in self.scores:
            if (s.max_children, s.top_size) == reference and self.best.cost > 0:
                return s.cost / self.best.cost
        return None


def tune_planning_hierarchy(
    ground: AnnotatedGraph,
    tasks: Sequence[T],
    planner_cost_fn: Callable[[Hierarchy, T], float],
    *,
    candidates: Sequence[tuple[int, int]] = DEFAULT_CANDIDATES,
    name: str = "planning",
    aggregate: Callable[[Sequence[float]], float] = statistics.fmean,
    **options: Any,
) -> Tuning:
    """Pick, among ``candidates`` ``(max_children, top_size)``, the hierarchy cheapest to plan with.

    For each candidate a hierarchy is built with :func:`build_planning_hierarchy` (``name`` and
    ``options`` are passed on) and ``planner_cost_fn(hierarchy, task)`` is called for every
    sample task. The cost function is the caller's: typically the wall time (or planner time,
    or plan cost) of HPWA on that task, and ``math.inf`` for a task it failed, so that this
    module needs no planner. Costs are combined by ``aggregate`` (the mean by default). Returns
    a :class:`Tuning` with the hierarchy of the least aggregate cost (the first such candidate
    on ties) and every candidate's score. Raises :class:`HierarchyError` when there is no
    candidate or no task.
    """
    if not candidates:
        raise HierarchyError(f"hierarchy {name!r}: no candidate parameters to tune among")
    if not tasks:
        raise HierarchyError(f"hierarchy {name!r}: no sample task to tune on")
    best: tuple[Hierarchy, CandidateScore] | None = None
    scores: list[CandidateScore] = []
    for max_children, top_size in candidates:
        h = build_planning_hierarchy(
            ground, name=name, max_children=max_children, top_size=top_size, **options
        )
        costs = tuple(float(planner_cost_fn(h, task)) for task in tasks)
        score = CandidateScore(max_children, top_size, float(aggregate(costs)), costs, h.height)
        scores.append(score)
        if best is None or score.cost < best[1].cost:
            best = (h, score)
    assert best is not None
    return Tuning(best[0], best[1], tuple(scores))
