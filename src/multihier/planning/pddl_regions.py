"""Symbols and regions of HPWA on PDDL: κ at a level, the objects that stay symbols of their
own, and the regions (sets of symbols of one level) that a problem is restricted to.

- :func:`mobile_objects`: the ground vertices whose every relation is dynamic (an item, the
  agent); :func:`isolated_objects`: those in no relation at all (a bag slot), *global*
  objects that every level's problem keeps;
- :func:`kappa_at`: κ at level k, each object's symbol, the objects given staying themselves;
- :func:`connected_region`: a region made connected by shortest paths in the level's graph;
- :func:`objects_under`: the problem objects under the symbols of a region.

>>> from multihier.model.graph import AnnotatedGraph, Edge, Vertex
>>> g = AnnotatedGraph([Vertex(v, "room") for v in "abcd"],
...     [Edge("ab", "a", "b", "conn"), Edge("bc", "b", "c", "conn"), Edge("cd", "c", "d", "conn")])
>>> sorted(connected_region(g, frozenset({"a", "d"}), frozenset({"a"})))
['a', 'b', 'c', 'd']
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.pddl_graph import PddlProblem

__all__ = [
    "connected_region",
    "isolated_objects",
    "kappa_at",
    "mobile_objects",
    "objects_under",
]


def kappa_at(h: Hierarchy, k: int, problem: PddlProblem, own: Iterable[str] = ()) -> dict[str, str]:
    """Return κ at level ``k``: each problem object's symbol; an object of ``own`` stays
    itself (at the ground every object does)."""
    if k == 0:
        return {o: o for o in problem.objects}
    keep = frozenset(own)
    nu = h.abstraction(0, k).nu
    return {o: (o if o in keep else nu[o]) for o in problem.objects if o in nu}


def mobile_objects(h: Hierarchy) -> frozenset[str]:
    """Return the ground vertices whose every relation is dynamic (an item, the agent): those
    the goal names stay symbols of their own in abstract problems, so that an abstract plan
    names them."""
    g = h.ground
    found = []
    for v in g:
        edges = g.out_edges(v.id) + g.in_edges(v.id)
        if edges and all(e.annotations.get("dynamic") for e in edges):
            found.append(v.id)
    return frozenset(found)


def isolated_objects(h: Hierarchy) -> frozenset[str]:
    """Return the ground vertices in no relation: global objects, kept at every level."""
    return frozenset(v.id for v in h.ground if v.annotations.get("isolated"))


def connected_region(
    graph: AnnotatedGraph, region: frozenset[str], start: Iterable[str | None]
) -> frozenset[str]:
    """Return ``region`` with the symbols of a shortest path (in ``graph``, either direction)
    from each of its parts to the part holding ``start`` (the agents' symbols) added."""
    if not region:
        return region
    seeds = sorted(s for s in start if s is not None and s in region) or [min(region)]
    joined = set(_component(graph, seeds[0], region))
    for s in sorted(region):
        if s in joined:
            continue
        parent: dict[str, str | None] = {s: None}
        queue = [s]
        reached: str | None = None
        while queue and reached is None:
            nxt = []
            for u in queue:
                for w in sorted(graph.neighbours(u)):
                    if w not in parent:
                        parent[w] = u
                        if w in joined:
                            reached = w
                            break
                        nxt.append(w)
                if reached is not None:
                    break
            queue = nxt
        node = reached
        while node is not None:
            joined.add(node)
            node = parent[node]
        joined |= _component(graph, s, region)
    return frozenset(joined | region)


def objects_under(
    kept: frozenset[str], kappa: Mapping[str, str] | None, problem: PddlProblem
) -> list[str]:
    """Return the problem objects whose symbol (``kappa``; None: the ground) is in ``kept``."""
    if kappa is None:
        return [o for o in problem.objects if o in kept]
    return [o for o in problem.objects if kappa.get(o) in kept]


def _component(graph: AnnotatedGraph, start: str, region: frozenset[str]) -> set[str]:
    """The symbols of ``region`` reachable from ``start`` inside ``region``."""
    seen = {start}
    stack = [start]
    while stack:
        for w in graph.neighbours(stack.pop()):
            if w in region and w not in seen:
                seen.add(w)
                stack.append(w)
    return seen
