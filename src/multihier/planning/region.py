"""Regions of a world for HPWA: the ground a plan may use, and a hierarchy restricted to it.

A person may forbid symbols (of any hierarchy) or suggest an abstract plan; either way HPWA
plans over part of the ground. :func:`ground_of` turns symbols of any hierarchy into ground
vertices; :func:`restrict_hierarchy` keeps a hierarchy's structure over the remaining ground
(groups filtered, empty symbols dropped, superedges re-derived by
:meth:`~multihier.model.abstraction.Abstraction.from_grouping`); :func:`region` does both and
keeps the result in a small LRU cache (:class:`RegionCache`), since a person waits while the
same restriction is planned again.

:func:`isolate` makes given ground vertices (locked doors) symbols of their own at every level
of a hierarchy and splits the groups they leave into connected parts, so that the room behind
such a door becomes a symbol reached only through it. HPWA does this when a region could not be
refined because a door it abstracted away turned out to be locked.

*Objects* are vertices without a navigation edge (people, keys, key boxes); they go with the
vertices they are related to (:func:`object_closure`).
"""

from __future__ import annotations

import difflib
from collections.abc import Collection, Iterable
from typing import Any

from multihier.errors import UnknownSymbolError
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.model.multiah import MultiAHGraph
from multihier.planning.construct import OBJECT_EDGE_TYPES
from multihier.planning.domain import Domain
from multihier.planning.region_cache import DEFAULT_CACHE, SHARED_CACHE, Region, RegionCache
from multihier.planning.restriction import isolate, restrict_hierarchy
from multihier.planning.state import Fact


def navigation_types(graph: AnnotatedGraph, domain: Domain) -> frozenset[str]:
    """The edge types of ``graph`` whose Γe is defined and not local (``nav``)."""
    out = set()
    for t in {e.type for e in graph.edges.values()}:
        g = domain.edge_gamma(t)
        if g is not None and not g.local:
            out.add(t)
    return frozenset(out)


def navigable(graph: AnnotatedGraph, nav_types: Collection[str]) -> frozenset[str]:
    """The vertices of ``graph`` with an edge of a navigation type; the others are objects."""
    out: set[str] = set()
    for e in graph.edges.values():
        if e.type in nav_types:
            out.add(e.ini)
            out.add(e.ter)
    return frozenset(out)


def tie_types(graph: AnnotatedGraph, navigation: Collection[str]) -> frozenset[str]:
    """The edge types of ``graph`` that tie an object to where it is: those of
    :data:`~multihier.planning.construct.OBJECT_EDGE_TYPES` (``at``, ``in``, ``holds``; not
    ``opens``, which ties a key to a door far away) it has, else every non-navigation type."""
    present = {e.type for e in graph.edges.values()}
    ties = present & set(OBJECT_EDGE_TYPES)
    return frozenset(ties or present - set(navigation))


def object_closure(
    graph: AnnotatedGraph,
    vertices: Iterable[str],
    navigable_vertices: Collection[str],
    ties: Collection[str],
) -> frozenset[str]:
    """``vertices`` and every object reachable from them over edges of the ``ties`` types
    (either direction) through objects only: the key box at a kept place and the key in it,
    the person at a kept place and the key they hold."""
    out = set(vertices)
    stack = list(out)
    while stack:
        v = stack.pop()
        for e in (*graph.out_edges(v), *graph.in_edges(v)):
            if e.type not in ties:
                continue
            w = e.ter if e.ini == v else e.ini
            if w not in out and w not in navigable_vertices:
                out.add(w)
                stack.append(w)
    return frozenset(out)


def keep_of(
    model: MultiAHGraph,
    domain: Domain,
    *,
    robot: str,
    goal: Iterable[Fact],
    forbidden: Collection[str] = frozenset(),
    allowed: Collection[str] | None = None,
    cache: RegionCache | None = None,
) -> frozenset[str] | None:
    """The ground vertices HPWA plans over (None: the whole ground): all but ``forbidden``;
    with ``allowed``, only those, the robot's place and the goal's vertices, with the objects
    they hold (:func:`object_closure`), less what is forbidden."""
    gone = frozenset(forbidden)
    if not gone and allowed is None:
        return None
    ground = model.ground
    keep = frozenset(ground.vertices) - gone
    if allowed is not None:
        whole = region(model, domain, None, None, cache=cache)
        goal_vertices = {a for f in goal for a in f.args if a in ground.vertices}
        wanted = (frozenset(allowed) | {robot} | goal_vertices) - gone
        keep &= object_closure(ground, wanted, whole.navigable, whole.ties)
    return keep


# -- symbols of any hierarchy to ground vertices ------------------------------------------------


def ground_of(world: Any, symbols: Iterable[str], hierarchy: str | None = None) -> frozenset[str]:
    """The ground vertices the ``symbols`` stand for.

    ``world`` is a World or a MultiAHGraph. Each symbol is an id or a label; with
    ``hierarchy`` it is looked up in that hierarchy only (its levels, its ground labels, the
    ground), else as a ground vertex id, then in every hierarchy (communication ones first),
    then as a ground label. A word that names several symbols stands for all of them. Raises
    :class:`UnknownSymbolError` with close words as suggestions for an unknown word.
    """
    model: MultiAHGraph = world if isinstance(world, MultiAHGraph) else world.model
    ground = model.ground
    if hierarchy is not None:
        searched: tuple[Hierarchy, ...] = (model.hierarchy(hierarchy),)
    else:
        comm = [h for h in model.hierarchies.values() if h.kind is HierarchyKind.COMMUNICATION]
        rest = [h for h in model.hierarchies.values() if h.kind is not HierarchyKind.COMMUNICATION]
        searched = (*comm, *rest)
    out: set[str] = set()
    for word in symbols:
        found: set[str] = set()
        if hierarchy is None and word in ground.vertices:
            found.add(word)
        for h in searched:
            if found:
                break
            for s in h.find(word):
                found |= h.ground_vertices(s)
        if not found:
            found.update(ground.with_label(word))
        if not found:
            where = f"hierarchy {hierarchy!r}" if hierarchy is not None else "the world"
            raise UnknownSymbolError(word, where, _suggest(word, ground, searched))
        out |= found
    return frozenset(out)


def _suggest(word: str, ground: AnnotatedGraph, hierarchies: Iterable[Hierarchy]) -> list[str]:
    names: list[str] = [*ground.vertices, *(v.label for v in ground if v.label)]
    for h in hierarchies:
        names += list(h.ground_labels.values())
        for level in h.levels[1:]:
            names += [*level.vertices, *(v.label for v in level if v.label)]
    return difflib.get_close_matches(word, list(dict.fromkeys(names)), n=3, cutoff=0.6)


# -- the region of a planning run, cached --------------------------------------------------------


def _per_hierarchy(key: Any) -> bool:
    """Whether a memo entry depends on the hierarchy (its key names a level)."""
    return isinstance(key, tuple) and any(isinstance(k, int) for k in key)


def region(
    model: MultiAHGraph,
    domain: Domain,
    hierarchy: str | None,
    keep: frozenset[str] | None,
    *,
    isolated: frozenset[str] = frozenset(),
    cache: RegionCache | None = None,
) -> Region:
    """The region of ``model`` over the ground vertices ``keep`` (None: all), with the planning
    hierarchy ``hierarchy`` (None: none) restricted to it and ``isolated`` vertices made
    symbols of their own (:func:`isolate`). Cached per (model, hierarchy, keep, isolated)."""
    cache = DEFAULT_CACHE if cache is None else cache
    key = (hierarchy, keep, isolated, domain.name)
    found = cache.get(model, key)
    if found is not None:
        return found
    if isolated:
        base = region(model, domain, hierarchy, keep, cache=cache)
        h = base.hierarchy
        if h is not None:
            h = isolate(h, isolated, base.navigation)
        made = Region(base.ground, h, keep, base.navigation, base.navigable, base.ties)
        # what depends on the ground alone is shared (the local facts, the navigation edges)
        made.memo.update((k, v) for k, v in base.memo.items() if not _per_hierarchy(k))
    else:
        ground = model.ground if keep is None else model.ground.subgraph(keep)
        h = None
        if hierarchy is not None:
            full = model.hierarchy(hierarchy)
            h = full if keep is None else restrict_hierarchy(full, keep, ground=ground)
        nav_types = navigation_types(ground, domain)
        made = Region(
            ground,
            h,
            keep,
            nav_types,
            navigable(ground, nav_types),
            tie_types(ground, nav_types),
        )
    cache.put(model, key, made)
    return made


__all__ = [
    "DEFAULT_CACHE",
    "SHARED_CACHE",
    "Region",
    "RegionCache",
    "ground_of",
    "isolate",
    "keep_of",
    "navigable",
    "navigation_types",
    "object_closure",
    "region",
    "restrict_hierarchy",
    "tie_types",
]
