"""The level-1 units of the automatic planning hierarchy (rules 1-3 of
:mod:`multihier.planning.construct`): the navigation graph, objects with their place, rooms with
the door that closes them.

:class:`IndexedGround` is the ground graph over integer indices (the ranks of the ids in sorted
order, so that every choice is independent of the order the graph was built in);
:func:`level_one_units` groups its vertices into the units that level 1 clusters and never
splits; :func:`project_all` is the adjacency of a level's symbols along edges of every type.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection, Sequence

from multihier.model.graph import AnnotatedGraph
from multihier.planning.clustering import adjacency


class IndexedGround:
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
        self.nav = adjacency(nav, n)
        self.obj = {v: sorted(s) for v, s in obj.items()}
        self.other = {v: sorted(s) for v, s in other.items()}
        doors = frozenset(door_types)
        vertices = ground.vertices
        self.is_door = [vertices[vid].type in doors for vid in self.ids]


def level_one_units(
    g: IndexedGround, max_children: int
) -> tuple[list[list[int]], list[int], list[int]]:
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
    for ties in (g.obj, g.other):
        queue = deque(i for i in sorted(ties) if anchor[i] != -1)
        while queue:
            u = queue.popleft()
            for w in ties.get(u, ()):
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


def project_all(
    ground: AnnotatedGraph, g: IndexedGround, symbol_of: Sequence[int], count: int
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
