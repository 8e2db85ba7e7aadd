"""A hierarchy restricted to a region of the ground, and vertices isolated in a hierarchy.

:func:`restrict_hierarchy` keeps a hierarchy's structure over part of the ground (groups
filtered, empty symbols dropped, superedges re-derived by
:meth:`~multihier.model.abstraction.Abstraction.from_grouping`).

:func:`isolate` makes given ground vertices (locked doors) symbols of their own at every level
of a hierarchy and splits the groups they leave into connected parts, so that the room behind
such a door becomes a symbol reached only through it.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Collection, Iterable, Mapping

from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy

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
