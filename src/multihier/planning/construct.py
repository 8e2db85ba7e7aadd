"""An automatic planning hierarchy (Sec. II-B), built from the ground graph alone.

:func:`build_planning_hierarchy` clusters the ground graph level by level into connected groups
of a bounded number of symbols until the top level is small. The result is deterministic: it
depends only on the vertex and edge ids, types and annotations, never on the order in which
the graph was built, on dict/set iteration order or on hash seeds (every choice is made over
vertices sorted by id). It passes the CVAGraph* check whenever the ground graph is connected.

The rules, in the order they are applied:

1. **Navigation graph.** Vertices joined by an edge of a navigation type (``nav``) form the
   navigation graph; adjacency ignores direction.
2. **Objects go with their place.** A vertex with no navigation edge is an *object* (a person,
   a key, a key box...). It is anchored to the navigation vertex nearest to it along the edges
   that tie an object to where it is (``at``, ``in``, ``holds``, followed in either direction: a
   key *in* a key box *at* a place goes with that place; a key a person *holds* goes with the
   person's place). Ties go to the vertex with the smallest id. Only when no such path exists
   are the other non-navigation edges (``opens``...) followed. An object with no path at all
   stays a symbol on its own. Objects ride along with their anchor and do not count towards
   ``max_children``.
3. **Doors go with the room they close.** Removing a ``door`` from the navigation graph cuts
   it into parts; the smallest part (fewest vertices, ties by smallest id) is the room the door
   closes, the dead end behind it. When that room and its door have at most ``max_children``
   navigation vertices, they form one unit that is never split (rooms are kept whole). A door
   that cuts off nothing (a corridor door on a loop, a door between two adjoining rooms) or
   only parts larger than a group is clustered like a place.
4. **Dead ends** hanging from the rest of a level (trees attached at one symbol) are packed
   bottom-up: leaves are stripped one after the other and each joins the symbol it hangs from
   while the sum fits ``max_children`` (a greedy partition of trees).
5. **Greedy growth.** The rest is partitioned into connected groups of at most
   ``max_children`` symbols (at level 1: navigation vertices). Seeds are taken in the order of
   a breadth-first sweep that starts at a peripheral vertex of each component (the last vertex
   reached by a breadth-first search from the component's smallest id). A group grows from its
   seed by adding, among the neighbours that still fit, first one that would otherwise be
   stranded (all its neighbours taken), then the one with the most links into the group, then
   the nearest to the seed in hops, then (at level 1) one of the seed's kind (room unit or
   corridor place: corridors stay together), then the earliest in the sweep.
6. **Leftovers.** A group filled to at most half of ``max_children`` is merged into the
   neighbouring group with the fewest members that can take it (ties by creation order).
   Groups that still are dead ends of one same group (all their neighbours lie in it) are
   bundled, first fit by decreasing size: a bundle is not connected by itself, but it touches
   that one group only, so the abstract graph offers no route the ground lacks. Every other
   group is connected.
7. **Levels** are added until the top has at most ``top_size`` symbols. Should the navigation
   graph of a level not allow any further grouping (it falls apart into components), the
   grouping follows edges of every type; if even that does not reduce the level, it becomes
   the top.

Supervertices are of type ``region`` and are named like the paper's ``a1, a2, ...`` (level 1),
``b1, ...`` (level 2), ``c1, ...``; a prefix is lengthened with ``_`` should it collide with a
ground id.

Rules 1-3 (the level-1 units) are :mod:`multihier.planning.ground_units`, rules 4-6 (grouping
one level) :mod:`multihier.planning.clustering`, rule 7 this module.
:func:`~multihier.planning.tuning.tune_planning_hierarchy` is the option of the paper's
reference [25]: among a few parameterisations it picks the hierarchy with the least planning
cost on sample tasks.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Collection, Mapping

from multihier.errors import HierarchyError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.planning.clustering import cluster, project
from multihier.planning.ground_units import IndexedGround, level_one_units, project_all
from multihier.world.world import World

NAV_TYPES: tuple[str, ...] = ("nav",)
"""Edge types that make two vertices navigable one from the other."""

OBJECT_EDGE_TYPES: tuple[str, ...] = ("at", "in", "holds")
"""Edge types that tie an object to where it is."""

DOOR_TYPES: tuple[str, ...] = ("door",)
"""Vertex types that close a room."""


def build_planning_hierarchy(
    ground: AnnotatedGraph,
    *,
    name: str = "planning",
    max_children: int = 8,
    top_size: int = 8,
    nav_types: Collection[str] = NAV_TYPES,
    object_edge_types: Collection[str] = OBJECT_EDGE_TYPES,
    door_types: Collection[str] = DOOR_TYPES,
) -> Hierarchy:
    """A planning hierarchy over ``ground`` built by the rules of this module.

    Returns a :class:`Hierarchy` of kind planning with at least one abstraction whose levels
    are named ``ground, L1, ..., Ln``; every group of a level holds at most ``max_children``
    symbols (at level 1: navigation vertices, objects not counted) and the top level at most
    ``top_size`` symbols (unless the graph cannot be grouped further). Raises
    :class:`HierarchyError` for an empty ground graph or parameters below their minimum
    (``max_children >= 2``, ``top_size >= 1``).
    """
    if max_children < 2:
        raise HierarchyError(f"hierarchy {name!r}: max_children must be >= 2, got {max_children}")
    if top_size < 1:
        raise HierarchyError(f"hierarchy {name!r}: top_size must be >= 1, got {top_size}")
    if len(ground) == 0:
        raise HierarchyError(f"hierarchy {name!r}: the ground graph has no vertex")
    g = IndexedGround(ground, nav_types, object_edge_types, door_types)
    units, sizes, kinds = level_one_units(g, max_children)
    unit_of = [0] * g.n
    for u, members in enumerate(units):
        for i in members:
            unit_of[i] = u
    adj = project(g.nav, unit_of, len(units))

    abstractions: list[Abstraction] = []
    lower = ground
    # symbol_of[i]: the index, at the current level, of the symbol above ground vertex i.
    symbol_of = unit_of
    members_of: list[list[int]] = units  # level-1 candidates: ground members of each unit
    level = 1
    weights = sizes
    while True:
        groups = cluster(adj, weights, kinds, max_children)
        if level > 1 and len(groups) == len(adj):
            every = project_all(ground, g, symbol_of, len(adj))
            groups = cluster(every, weights, kinds, max_children)
            if len(groups) == len(adj):
                break
        prefix = _prefix(level, len(groups), ground)
        ids = [f"{prefix}{k}" for k in range(1, len(groups) + 1)]
        if level == 1:
            grouping = {
                sid: [g.ids[i] for i in sorted(i for u in grp for i in members_of[u])]
                for sid, grp in zip(ids, groups, strict=True)
            }
        else:
            lower_ids = list(lower.vertices)
            grouping = {
                sid: [lower_ids[s] for s in sorted(grp)]
                for sid, grp in zip(ids, groups, strict=True)
            }
        a = Abstraction.from_grouping(
            lower, grouping, types=dict.fromkeys(ids, "region"), name=f"{name}/L{level}"
        )
        abstractions.append(a)
        group_of = [0] * len(adj)
        for k, grp in enumerate(groups):
            for s in grp:
                group_of[s] = k
        symbol_of = [group_of[s] for s in symbol_of]
        adj = project(adj, group_of, len(groups))
        weights = [1] * len(groups)
        kinds = [0] * len(groups)
        lower = a.upper
        level += 1
        if len(groups) <= top_size:
            break
    names = ["ground", *(f"L{i}" for i in range(1, len(abstractions) + 1))]
    return Hierarchy(name, HierarchyKind.PLANNING, abstractions, level_names=names)


def with_planning_hierarchy(world: World, hierarchy: Hierarchy) -> World:
    """The world with ``hierarchy`` added, or replacing the hierarchy of the same name.

    Returns a new world (``dataclasses.replace``); ``world`` is unchanged. Raises
    :class:`HierarchyError` when ``hierarchy`` is not built on the world's ground level.
    """
    model = world.model.with_hierarchy(hierarchy)
    return dataclasses.replace(world, model=model)


def _prefix(level: int, count: int, ground: AnnotatedGraph) -> str:
    """The id prefix of ``level``'s symbols: a, b, ..., z, aa, ...; no ground id is taken."""
    letters = ""
    k = level
    while k > 0:
        k, r = divmod(k - 1, 26)
        letters = chr(ord("a") + r) + letters
    vertices: Mapping[str, object] = ground.vertices
    prefix = letters
    while any(f"{prefix}{i}" in vertices for i in range(1, count + 1)):
        prefix += "_"
    return prefix
