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

:func:`tune_planning_hierarchy` is the option of the paper's reference [25]: among a few
parameterisations it picks the hierarchy with the least planning cost on sample tasks.
"""

from __future__ import annotations

import dataclasses
import statistics
from collections import deque
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

from multihier.errors import HierarchyError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.world.world import World

NAV_TYPES: tuple[str, ...] = ("nav",)
"""Edge types that make two vertices navigable one from the other."""

OBJECT_EDGE_TYPES: tuple[str, ...] = ("at", "in", "holds")
"""Edge types that tie an object to where it is."""

DOOR_TYPES: tuple[str, ...] = ("door",)
"""Vertex types that close a room."""

DEFAULT_CANDIDATES: tuple[tuple[int, int], ...] = ((4, 4), (8, 8), (16, 8), (32, 8))
"""The ``(max_children, top_size)`` pairs :func:`tune_planning_hierarchy` tries by default."""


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
    g = _Indexed(ground, nav_types, object_edge_types, door_types)
    units, sizes, kinds = _units(g, max_children)
    unit_of = [0] * g.n
    for u, members in enumerate(units):
        for i in members:
            unit_of[i] = u
    adj = _project(g.nav, unit_of, len(units))

    abstractions: list[Abstraction] = []
    lower = ground
    # symbol_of[i]: the index, at the current level, of the symbol above ground vertex i.
    symbol_of = unit_of
    members_of: list[list[int]] = units  # level-1 candidates: ground members of each unit
    level = 1
    weights = sizes
    while True:
        groups = _cluster(adj, weights, kinds, max_children)
        if level > 1 and len(groups) == len(adj):
            every = _project_all(ground, g, symbol_of, len(adj))
            groups = _cluster(every, weights, kinds, max_children)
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
        adj = _project(adj, group_of, len(groups))
        weights = [1] * len(groups)
        kinds = [0] * len(groups)
        lower = a.upper
        level += 1
        if len(groups) <= top_size:
            break
    names = ["ground", *(f"L{i}" for i in range(1, len(abstractions) + 1))]
    return Hierarchy(name, HierarchyKind.PLANNING, abstractions, level_names=names)


# -- tuning on sample tasks ----------------------------------------------------------------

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


# -- the world -----------------------------------------------------------------------------


def with_planning_hierarchy(world: World, hierarchy: Hierarchy) -> World:
    """The world with ``hierarchy`` added, or replacing the hierarchy of the same name.

    Returns a new world (``dataclasses.replace``); ``world`` is unchanged. Raises
    :class:`HierarchyError` when ``hierarchy`` is not built on the world's ground level.
    """
    model = world.model.with_hierarchy(hierarchy)
    return dataclasses.replace(world, model=model)


# -- internals -----------------------------------------------------------------------------


class _Indexed:
    """The ground graph over integer indices (ranks of the ids in sorted order)."""

    def __init__(
        self,
        ground: AnnotatedGraph,
        nav_types: Collection[str],
        object_edge_types: Collection[str],
        door_types: Collection[str],
    ) -> None:
        self.ids = sorted(ground.vertices)
        self.n = n = len(self.ids)
        index = {vid: i for i, vid in enumerate(self.ids)}
        self.index = index
        navs, objs = frozenset(nav_types), frozenset(object_edge_types)
        nav: list[int] = []
        obj: dict[int, set[int]] = {}
        other: dict[int, set[int]] = {}
        for e in ground.edges.values():
            a, b = index[e.ini], index[e.ter]
            if e.type in navs:
                nav.append(a * n + b)
                nav.append(b * n + a)
            else:
                target = obj if e.type in objs else other
                target.setdefault(a, set()).add(b)
                target.setdefault(b, set()).add(a)
        self.nav = _adjacency(nav, n)
        self.obj = {v: sorted(s) for v, s in obj.items()}
        self.other = {v: sorted(s) for v, s in other.items()}
        doors = frozenset(door_types)
        vertices = ground.vertices
        self.is_door = [vertices[vid].type in doors for vid in self.ids]


def _adjacency(codes: list[int], n: int) -> list[list[int]]:
    """Sorted, duplicate-free neighbour lists from pairs encoded as ``a * n + b``."""
    codes.sort()
    adj: list[list[int]] = [[] for _ in range(n)]
    previous = -1
    for code in codes:
        if code != previous:
            previous = code
            a, b = divmod(code, n)
            adj[a].append(b)
    return adj


def _units(g: _Indexed, max_children: int) -> tuple[list[list[int]], list[int], list[int]]:
    """The level-1 units: their ground members, navigation sizes and kinds (1 = room)."""
    n = g.n
    nav = g.nav
    is_nav = [bool(a) for a in nav]
    parent = list(range(n))
    size = [1 if x else 0 for x in is_nav]

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    def union(i: int, j: int, limit: int | None) -> bool:
        ri, rj = find(i), find(j)
        if ri == rj:
            return True
        if limit is not None and size[ri] + size[rj] > limit:
            return False
        if rj < ri:
            ri, rj = rj, ri
        parent[rj] = ri
        size[ri] += size[rj]
        return True

    # Doors: the small side a door cuts off is the room it closes; door and room form a unit.
    rooms = []
    for d in range(n):
        if g.is_door[d] and is_nav[d]:
            side = _small_side(nav, d, max_children - 1)
            if side is not None:
                rooms.append((len(side), d, side))
    room = [False] * n
    for _, d, side in sorted(rooms):
        ok = True
        for v in side:
            ok = union(d, v, max_children) and ok
        room[d] = ok

    # Objects: anchored to the nearest navigation vertex along object edges, then any edge.
    anchor = [i if is_nav[i] else -1 for i in range(n)]
    for adjacency in (g.obj, g.other):
        queue = deque(i for i in sorted(adjacency) if anchor[i] != -1)
        while queue:
            u = queue.popleft()
            for w in adjacency.get(u, ()):
                if anchor[w] == -1:
                    anchor[w] = anchor[u]
                    queue.append(w)
    for i in range(n):
        a = anchor[i]
        if a == -1:
            size[i] = 1  # an isolated object: a symbol on its own
        elif a != i:
            union(a, i, None)

    by_root: dict[int, list[int]] = {}
    for i in range(n):
        by_root.setdefault(find(i), []).append(i)
    units = sorted(by_root.values())  # by smallest member: independent of building order
    sizes = [size[find(members[0])] or 1 for members in units]
    kinds = [1 if any(room[i] for i in members) else 0 for members in units]
    return units, sizes, kinds


def _small_side(adj: list[list[int]], door: int, limit: int) -> list[int] | None:
    """The smallest part of the graph (at most ``limit`` vertices) that ``door`` cuts off.

    Each neighbour's part is explored without passing the door, giving up beyond ``limit``
    vertices. Returns the smallest part found (ties: the smallest least vertex), or None when
    every part is larger or the door cuts nothing off.
    """
    best: list[int] | None = None
    covered: set[int] = set()
    parts = 0
    for x in adj[door]:
        if x in covered:
            continue
        parts += 1
        seen = {x, door}
        order = [x]
        k = 0
        bound = limit if best is None else min(limit, len(best))
        while k < len(order) and len(order) <= bound:
            for w in adj[order[k]]:
                if w not in seen:
                    seen.add(w)
                    order.append(w)
            k += 1
        covered.update(seen)
        if len(order) <= bound and (
            best is None or (len(order), min(order)) < (len(best), min(best))
        ):
            best = order
    return best if parts >= 2 else None


def _bfs(adj: list[list[int]], start: int) -> list[int]:
    """The vertices of ``start``'s component in breadth-first order."""
    seen = {start}
    order = [start]
    k = 0
    while k < len(order):
        for w in adj[order[k]]:
            if w not in seen:
                seen.add(w)
                order.append(w)
        k += 1
    return order


def _cluster(
    adj: list[list[int]], sizes: Sequence[int], kinds: Sequence[int], capacity: int
) -> list[list[int]]:
    """A partition of the symbols into groups of total size <= capacity, in creation order.

    Dead ends are first absorbed into the symbol they hang from, then the rest is grown
    greedily, small leftovers are merged into neighbours and dead-end groups hanging from the
    same group are bundled.
    """
    unit_of, units = _absorb_pendants(adj, sizes, capacity)
    u_adj = _project(adj, unit_of, len(units))
    u_sizes = [sum(sizes[v] for v in members) for members in units]
    u_kinds = [max(kinds[v] for v in members) for members in units]
    groups = _bundle(u_adj, _grow(u_adj, u_sizes, u_kinds, capacity), u_sizes, capacity)
    return [[v for u in grp for v in units[u]] for grp in groups]


def _absorb_pendants(
    adj: list[list[int]], sizes: Sequence[int], capacity: int
) -> tuple[list[int], list[list[int]]]:
    """Units made by stripping leaves: a leaf joins its neighbour's unit when it fits.

    This packs every tree hanging from the rest of the graph bottom-up (a greedy tree
    partition). Returns the unit of each symbol and the units' members, numbered by their
    smallest member.
    """
    n = len(adj)
    degree = [len(a) for a in adj]
    removed = [False] * n
    owner = list(range(n))
    weight = list(sizes)
    queue = deque(v for v in range(n) if degree[v] == 1)
    while queue:
        v = queue.popleft()
        if removed[v] or degree[v] != 1:
            continue
        p = next(u for u in adj[v] if not removed[u])
        removed[v] = True
        degree[p] -= 1
        if weight[v] + weight[p] <= capacity:
            owner[v] = p
            weight[p] += weight[v]
        if degree[p] == 1:
            queue.append(p)
    root = list(range(n))
    for v in range(n):
        path = []
        r = v
        while owner[r] != r:
            path.append(r)
            r = owner[r]
        for x in path:
            owner[x] = r
        root[v] = r
    number: dict[int, int] = {}
    units: list[list[int]] = []
    unit_of = [0] * n
    for v in range(n):
        k = number.get(root[v])
        if k is None:
            k = number[root[v]] = len(units)
            units.append([])
        units[k].append(v)
        unit_of[v] = k
    return unit_of, units


def _grow(
    adj: list[list[int]], sizes: Sequence[int], kinds: Sequence[int], capacity: int
) -> list[list[int]]:
    """Connected groups grown greedily from seeds in sweep order, leftovers merged."""
    n = len(adj)
    group_of = [-1] * n
    pos = [0] * n
    groups: list[list[int]] = []
    totals: list[int] = []
    sweep = _sweep(adj)
    for k, v in enumerate(sweep):
        pos[v] = k
    for seed in sweep:
        if group_of[seed] != -1:
            continue
        gid = len(groups)
        members = [seed]
        group_of[seed] = gid
        total = sizes[seed]
        kind = kinds[seed]
        links: dict[int, int] = {}
        dist: dict[int, int] = {}
        for w in adj[seed]:
            if group_of[w] == -1:
                links[w] = 1
                dist[w] = 1
        while links:
            best = -1
            best_key: tuple[bool, int, int, bool, int] | None = None
            for w, count in links.items():
                if total + sizes[w] > capacity:
                    continue
                # a neighbour with no other free neighbour would be stranded: take it first
                stranded = all(group_of[x] != -1 for x in adj[w])
                key = (stranded, count, -dist[w], kinds[w] == kind, -pos[w])
                if best_key is None or key > best_key:
                    best, best_key = w, key
            if best_key is None:
                break
            del links[best]
            group_of[best] = gid
            members.append(best)
            total += sizes[best]
            d = dist[best] + 1
            for w in adj[best]:
                if group_of[w] == -1:
                    links[w] = links.get(w, 0) + 1
                    if w not in dist:
                        dist[w] = d
        groups.append(members)
        totals.append(total)
    return _merge_leftovers(adj, groups, totals, group_of, capacity)


def _bundle(
    adj: list[list[int]], groups: list[list[int]], sizes: Sequence[int], capacity: int
) -> list[list[int]]:
    """The groups after dead-end groups hanging from the same group were bundled.

    A group whose every neighbour lies in one other group ``h`` is a dead end of ``h``; the
    dead ends of ``h`` that are not full are packed together, first fit by decreasing size.
    Such a bundle is not connected by itself, but it touches ``h`` only, so no abstract route
    passes through it that the ground does not have.
    """
    group_of = [0] * len(adj)
    for k, grp in enumerate(groups):
        for v in grp:
            group_of[v] = k
    totals = [sum(sizes[v] for v in grp) for grp in groups]
    hanging: dict[int, list[int]] = {}
    for k, grp in enumerate(groups):
        if totals[k] >= capacity:
            continue
        near = {group_of[w] for v in grp for w in adj[v]}
        near.discard(k)
        if len(near) == 1:
            hanging.setdefault(near.pop(), []).append(k)
    merged_into: dict[int, int] = {}
    for h in sorted(hanging):
        ends = sorted(hanging[h], key=lambda k: (-totals[k], k))
        if len(ends) < 2:
            continue
        bins: list[tuple[int, int]] = []  # (first group of the bundle, its total)
        for k in ends:
            for b, (first, total) in enumerate(bins):
                if total + totals[k] <= capacity:
                    bins[b] = (first, total + totals[k])
                    merged_into[k] = first
                    break
            else:
                bins.append((k, totals[k]))
    out: dict[int, list[int]] = {}
    for k, grp in enumerate(groups):
        out.setdefault(merged_into.get(k, k), []).extend(grp)
    return [out[k] for k in sorted(out)]


def _sweep(adj: list[list[int]]) -> list[int]:
    """All symbols, component by component, breadth-first from a peripheral symbol of each."""
    done = [False] * len(adj)
    sweep: list[int] = []
    for first in range(len(adj)):
        if done[first]:
            continue
        order = _bfs(adj, _bfs(adj, first)[-1])
        for v in order:
            done[v] = True
        sweep.extend(order)
    return sweep


def _merge_leftovers(
    adj: list[list[int]],
    groups: list[list[int]],
    totals: list[int],
    group_of: list[int],
    capacity: int,
) -> list[list[int]]:
    """The groups after each small one joined the smallest neighbour that can take it."""
    alive = [True] * len(groups)
    small = sorted(
        (k for k in range(len(groups)) if totals[k] <= capacity // 2), key=lambda k: (totals[k], k)
    )
    for k in small:
        if not alive[k]:
            continue
        near = {group_of[w] for v in groups[k] for w in adj[v]}
        near.discard(k)
        fits = [j for j in near if totals[j] + totals[k] <= capacity]
        if not fits:
            continue
        j = min(fits, key=lambda j: (totals[j], j))
        for v in groups[k]:
            group_of[v] = j
        groups[j].extend(groups[k])
        totals[j] += totals[k]
        alive[k] = False
    return [grp for k, grp in enumerate(groups) if alive[k]]


def _project(adj: list[list[int]], group_of: Sequence[int], count: int) -> list[list[int]]:
    """The adjacency of the groups: two groups are adjacent when some members are."""
    codes: list[int] = []
    for u, nbrs in enumerate(adj):
        gu = group_of[u]
        base = gu * count
        for w in nbrs:
            gw = group_of[w]
            if gw != gu:
                codes.append(base + gw)
    return _adjacency(codes, count)


def _project_all(
    ground: AnnotatedGraph, g: _Indexed, symbol_of: Sequence[int], count: int
) -> list[list[int]]:
    """The adjacency of the current level's symbols along ground edges of every type."""
    out: list[set[int]] = [set() for _ in range(count)]
    index = g.index
    for e in ground.edges.values():
        a, b = symbol_of[index[e.ini]], symbol_of[index[e.ter]]
        if a != b:
            out[a].add(b)
            out[b].add(a)
    return [sorted(s) for s in out]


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
