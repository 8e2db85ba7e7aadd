"""Goal translation (Sec. III-A, phase 1): the person's goal symbol refined to a ground vertex.

A person says where to go with a symbol of any level of their hierarchy ("Sam's Office",
"Room 9") or a ground symbol ("Desk"). The symbol stands for several ground vertices; the robot
should go to the one a person goes *to*, not to a doorway it passes. The rule, in order:

1. An object (a person, a key box) stands for the place it is ``at`` (``go to Mary`` is
   Mary's office); a ground symbol that is a place stands for itself.
2. Among the symbol's places (vertices of type ``place``; doors only if there is no place):
   first those with the annotation ``goal: true``; then those that are no door, entrance nor
   corridor (type door; a label or id with the word door, entrance or entry; a label, or a label
   of its symbol at level 1 of the person's hierarchy, with the word corridor): the desk, the
   inside of a room; then the other places; then doors.
3. Within each of these, the cheapest to reach from the robot first (nav weights, doors passable,
   forbidden vertices left out), so that the robot stays where it is when that place qualifies;
   places that cannot be reached at all are not candidates.

:func:`goal_candidates` gives every candidate in that order: the session plans for the first
and, when the planner finds it unreachable, tries the next.
"""

from __future__ import annotations

import heapq
import re
from collections.abc import Iterable, Mapping

from multihier.errors import MultihierError
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy

GOAL_ANNOTATION = "goal"
PLACE = "place"
DOOR = "door"

_TRANSIT = re.compile(r"\b(doors?|entrances?|entry)\b", re.IGNORECASE)
_CORRIDOR = re.compile(r"\bcorridors?\b", re.IGNORECASE)


class GoalError(MultihierError):
    """A goal that names no place the robot can reach."""


def distances(
    ground: AnnotatedGraph, source: str, *, without: frozenset[str] = frozenset(), nav: str = "nav"
) -> dict[str, float]:
    """The cheapest nav distance from ``source`` to every vertex it reaches (Dijkstra over
    edges of type ``nav``, the vertices ``without`` left out; door states ignored)."""
    best: dict[str, float] = {source: 0.0}
    queue = [(0.0, source)]
    while queue:
        d, v = heapq.heappop(queue)
        if d > best.get(v, float("inf")):
            continue
        for e in ground.out_edges(v):
            if e.type != nav or e.ter in without:
                continue
            nd = d + e.weight
            if nd < best.get(e.ter, float("inf")):
                best[e.ter] = nd
                heapq.heappush(queue, (nd, e.ter))
    return best


def _where(ground: AnnotatedGraph, vertex: str) -> list[str]:
    """The places an object is related to (its ``at`` edges, then any relation edge out)."""
    edges = ground.out_edges(vertex)
    out = [e.ter for e in edges if e.type == "at"]
    return out or [e.ter for e in edges if e.type != "nav"]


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
    vertices = ground.vertices
    places: set[str] = set()
    for v in members:
        if v in forbidden:
            continue
        if vertices[v].type in (PLACE, DOOR) or any(e.type == "nav" for e in ground.out_edges(v)):
            places.add(v)
        else:
            places.update(p for p in _where(ground, v) if p not in forbidden)
    if reach is None:
        reach = distances(ground, robot, without=forbidden)
    reachable = [v for v in places if v in reach]
    if not reachable:
        raise GoalError(
            "no place of the goal can be reached from the robot's place "
            f"{person.label(robot) if person is not None else robot!r}"
        )

    def rank(v: str) -> tuple[int, float, str]:
        vertex = vertices[v]
        words = f"{vertex.id.replace('_', ' ')} {vertex.label or ''}"
        upper = person.supervertex(v, 1) if person is not None and person.height >= 1 else None
        upper_label = person.label(upper) if person is not None and upper is not None else ""
        transit = vertex.type == DOOR or bool(_TRANSIT.search(words))
        corridor = bool(_CORRIDOR.search(words) or _CORRIDOR.search(upper_label))
        if vertex.annotations.get(GOAL_ANNOTATION) is True:
            tier = 0
        elif vertex.type == PLACE and not transit and not corridor:
            tier = 1
        elif vertex.type == PLACE:
            tier = 2
        else:
            tier = 3
        return (tier, reach[v], v)

    return sorted(reachable, key=rank)
