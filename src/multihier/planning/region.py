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
import threading
from collections import OrderedDict, defaultdict
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from multihier.errors import UnknownSymbolError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.model.multiah import MultiAHGraph
from multihier.planning.construct import OBJECT_EDGE_TYPES
from multihier.planning.domain import Domain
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


# -- restricting a hierarchy ---------------------------------------------------------------------


def restrict_hierarchy(
    hierarchy: Hierarchy, keep: Collection[str], *, ground: AnnotatedGraph | None = None
) -> Hierarchy:
    """``hierarchy`` over the ground vertices ``keep`` only.

    Each level's groups lose the members that are gone; a group left empty is dropped;
    superedges are derived again from the remaining edges (their weights are the least of the
    remaining subedges). Symbol ids, labels and types are kept. The result may fall outside
    CVAGraph* (a level may be disconnected), which planning does not need. Returns the
    hierarchy itself when ``keep`` holds every ground vertex. ``ground``, when given, is the
    hierarchy's ground restricted to ``keep`` already (it is used as the new ground).
    """
    whole = hierarchy.ground
    kept = frozenset(v for v in keep if v in whole.vertices)
    if len(kept) == len(whole):
        return hierarchy
    lower = whole.subgraph(kept) if ground is None else ground
    first = lower
    abstractions = []
    for a in hierarchy.abstractions:
        upper = a.upper
        present = lower.vertices
        groups = {x: sorted(m for m in a.subvertices(x) if m in present) for x in upper.vertices}
        groups = {x: members for x, members in groups.items() if members}
        new = _grouped(lower, groups, upper)
        abstractions.append(new)
        lower = new.upper
    return Hierarchy(
        hierarchy.name,
        hierarchy.kind,
        abstractions,
        ground=first if not abstractions else None,
        owner=hierarchy.owner,
        level_names=hierarchy.level_names,
        ground_labels={v: w for v, w in hierarchy.ground_labels.items() if v in kept},
    )


def _grouped(
    lower: AnnotatedGraph,
    groups: Mapping[str, list[str]],
    like: AnnotatedGraph,
    *,
    labels: Mapping[str, str] | None = None,
    types: Mapping[str, str] | None = None,
) -> Abstraction:
    """from_grouping, with the labels, types and annotations of the symbols of ``like``."""
    lab = {x: v.label for x in groups if x in like.vertices and (v := like.vertices[x]).label}
    typ = {x: like.vertices[x].type for x in groups if x in like.vertices}
    ann = {x: like.vertices[x].annotations for x in groups if x in like.vertices}
    lab.update(labels or {})
    typ.update(types or {})
    return Abstraction.from_grouping(
        lower,
        groups,
        labels={x: s for x, s in lab.items() if s is not None},
        types=typ,
        annotations=ann,
        name=like.name,
    )


# -- isolating vertices --------------------------------------------------------------------------


def isolate(hierarchy: Hierarchy, vertices: Iterable[str], nav_types: Collection[str]) -> Hierarchy:
    """``hierarchy`` with each of ``vertices`` a symbol of its own at every level.

    The group an isolated vertex leaves is split into its parts connected by edges of
    ``nav_types`` (at each level, over the symbols of the level below); objects (symbols
    without such an edge) join a part they are related to. The largest part keeps the group's
    id, label and type; the other parts and the isolated symbols get new ids ``<group>.<n>``.
    So a room behind a locked door becomes a symbol entered only through the door's symbol.
    Returns the hierarchy itself when none of ``vertices`` is a ground vertex.
    """
    ground = hierarchy.ground
    singles = {v for v in vertices if v in ground.vertices}
    if not singles:
        return hierarchy
    taken = {s for g in hierarchy.levels for s in g.vertices}
    lower = ground
    origin = {v: v for v in ground.vertices}  # new lower symbol -> old lower symbol
    abstractions = []
    for a in hierarchy.abstractions:
        by_old: dict[str, list[str]] = defaultdict(list)
        for s in lower.vertices:
            up = a.supervertex(origin[s])
            if up is not None:
                by_old[up].append(s)
        groups: dict[str, list[str]] = {}
        labels: dict[str, str] = {}
        types: dict[str, str] = {}
        new_origin: dict[str, str] = {}
        new_singles: set[str] = set()
        for x in a.upper.vertices:
            members = sorted(by_old.get(x, ()))
            if not members:
                continue
            alone = [m for m in members if m in singles]
            if not alone or members == alone[:1]:
                groups[x] = members
                new_origin[x] = x
                if alone:
                    new_singles.add(x)
                continue
            rest = [m for m in members if m not in singles]
            parts = _parts(lower, rest, nav_types)
            for k, part in enumerate(parts):
                pid = x if k == 0 else _fresh(f"{x}.", taken)
                groups[pid] = part
                new_origin[pid] = x
            for m in alone:
                sid = _fresh(f"{x}.", taken)
                groups[sid] = [m]
                new_origin[sid] = x
                new_singles.add(sid)
                vertex = lower.vertices[m]
                types[sid] = vertex.type
                if vertex.label:
                    labels[sid] = vertex.label
        new = _grouped(lower, groups, a.upper, labels=labels, types=types)
        abstractions.append(new)
        lower, origin, singles = new.upper, new_origin, new_singles
    return Hierarchy(
        hierarchy.name,
        hierarchy.kind,
        abstractions,
        owner=hierarchy.owner,
        level_names=hierarchy.level_names,
        ground_labels=hierarchy.ground_labels,
    )


def _fresh(prefix: str, taken: set[str]) -> str:
    n = 2
    while f"{prefix}{n}" in taken:
        n += 1
    sid = f"{prefix}{n}"
    taken.add(sid)
    return sid


def _parts(
    graph: AnnotatedGraph, members: list[str], nav_types: Collection[str]
) -> list[list[str]]:
    """``members`` split into parts connected by edges of ``nav_types`` (either direction);
    members without such an edge join the first part an edge of any type leads to, else the
    largest part. Largest part first, then by least member."""
    inside = set(members)
    nav: dict[str, set[str]] = {m: set() for m in members}
    other: dict[str, set[str]] = {m: set() for m in members}
    objects = set(members)
    for m in members:
        for e in (*graph.out_edges(m), *graph.in_edges(m)):
            w = e.ter if e.ini == m else e.ini
            if e.type in nav_types:
                objects.discard(m)
            if w in inside:
                (nav if e.type in nav_types else other)[m].add(w)
    part_of: dict[str, int] = {}
    parts: list[list[str]] = []
    for m in members:
        if m in part_of or m in objects:
            continue
        part_of[m] = len(parts)
        stack, part = [m], [m]
        while stack:
            u = stack.pop()
            for w in nav[u]:
                if w not in part_of:
                    part_of[w] = len(parts)
                    part.append(w)
                    stack.append(w)
        parts.append(part)
    loose = [m for m in members if m not in part_of]
    changed = True
    while loose and changed:  # objects follow what they are related to, through other objects
        changed = False
        for m in list(loose):
            near = sorted(part_of[w] for w in other[m] if w in part_of)
            if near:
                part_of[m] = near[0]
                parts[near[0]].append(m)
                loose.remove(m)
                changed = True
    if loose:
        if not parts:
            parts.append([])
        largest = max(range(len(parts)), key=lambda k: (len(parts[k]), -k))
        parts[largest].extend(loose)
    for part in parts:
        part.sort()
    parts.sort(key=lambda p: (-len(p), p[0]))
    return parts


# -- the region of a planning run, cached --------------------------------------------------------


@dataclass(eq=False)
class Region:
    """The ground a planning run may use and the planning hierarchy over it.

    ``ground`` is the world's ground restricted to ``keep`` (all of it when ``keep`` is None);
    ``hierarchy`` the planning hierarchy restricted likewise (None when planning flat).
    ``navigation`` are the navigation edge types, ``navigable`` the vertices with such an edge,
    ``ties`` the edge types that tie objects to where they are (:func:`tie_types`).
    ``memo`` holds what planners derive from the region once (state abstractions, lifted facts).
    """

    ground: AnnotatedGraph
    hierarchy: Hierarchy | None
    keep: frozenset[str] | None
    navigation: frozenset[str]
    navigable: frozenset[str]
    ties: frozenset[str]
    memo: dict[Any, Any] = field(default_factory=dict)


class RegionCache:
    """A small LRU cache of regions, keyed by the world's model and the restriction.

    With a ``parent`` (a cache shared by the sessions of a process, :data:`SHARED_CACHE`), a
    region not kept here is looked for there, and a region made is kept in both: a region
    depends only on the model and the restriction, so the sessions of one world make each
    once. Safe to use from several threads."""

    def __init__(self, size: int = 8, *, parent: RegionCache | None = None) -> None:
        self.size = size
        self.parent = parent
        self._entries: OrderedDict[tuple[Any, ...], tuple[MultiAHGraph, Region]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, model: MultiAHGraph, key: tuple[Any, ...]) -> Region | None:
        """The cached region of ``model`` for ``key`` (here, else in the parent), or None."""
        full = (id(model), *key)
        with self._lock:
            entry = self._entries.get(full)
            if entry is not None and entry[0] is model:
                self._entries.move_to_end(full)
                return entry[1]
        if self.parent is None:
            return None
        found = self.parent.get(model, key)
        if found is not None:
            self._keep(full, model, found)
        return found

    def put(self, model: MultiAHGraph, key: tuple[Any, ...], region: Region) -> None:
        """Keep ``region`` (and in the parent), forgetting the least recently used one beyond
        the size."""
        self._keep((id(model), *key), model, region)
        if self.parent is not None:
            self.parent.put(model, key, region)

    def _keep(self, full: tuple[Any, ...], model: MultiAHGraph, region: Region) -> None:
        with self._lock:
            self._entries[full] = (model, region)
            self._entries.move_to_end(full)
            while len(self._entries) > self.size:
                self._entries.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)


SHARED_CACHE = RegionCache(size=64)
"""The regions the sessions of a process share (the parent of each session's cache)."""

DEFAULT_CACHE = RegionCache()
"""The cache :func:`region` uses unless given another."""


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
