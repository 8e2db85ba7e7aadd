"""Goal translation (Sec. III-A, phase 1): the person's goal symbol refined to a ground vertex.

A person says where to go with a symbol of any level of their hierarchy ("Sam's Office",
"Room 9") or a ground symbol ("Desk"). The symbol stands for several ground vertices; the robot
should go to the one a person goes *to*, not to a doorway it passes. The rule is the one of
``multihier plan --goal``: :func:`multihier.planning.goal.rank_goal_places` (its module notes),
here with the person's hierarchy for the corridor test and the robot's place and distances, so
that the robot stays where it is when its place qualifies and places it cannot reach are no
candidates.

:func:`goal_candidates` gives every candidate in that order: the session plans for the first
and, when the planner finds it unreachable, tries the next.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.goal import (
    DOOR,
    GOAL_ANNOTATION,
    PLACE,
    GoalError,
    rank_goal_places,
    robot_distances,
)

__all__ = ["DOOR", "GOAL_ANNOTATION", "PLACE", "GoalError", "distances", "goal_candidates"]


def distances(
    ground: AnnotatedGraph, source: str, *, without: frozenset[str] = frozenset(), nav: str = "nav"
) -> dict[str, float]:
    """The cheapest nav distance from ``source`` to every vertex it reaches (Dijkstra over
    edges of type ``nav``, the vertices ``without`` left out; door states ignored)."""
    return robot_distances(ground, source, without=without, nav_types=(nav,))


def goal_candidates(
    ground: AnnotatedGraph,
    members: Iterable[str],
    *,
    robot: str,
    person: Hierarchy | None = None,
    forbidden: frozenset[str] = frozenset(),
    reach: Mapping[str, float] | None = None,
) -> list[str]:
    """The ground vertices the robot may go to for a symbol whose ground vertices are
    ``members``, best first (module notes). ``reach`` gives distances from the robot when
    known (else computed). Raises :class:`GoalError` when no member can be reached."""
    if reach is None:
        reach = distances(ground, robot, without=forbidden)
    ranked = rank_goal_places(
        ground,
        frozenset(members),
        people=(person,) if person is not None else (),
        robot=robot,
        reach=reach,
        forbidden=forbidden,
    )
    if not ranked:
        raise GoalError(
            "no place of the goal can be reached from the robot's place "
            f"{person.label(robot) if person is not None else robot!r}"
        )
    return ranked
