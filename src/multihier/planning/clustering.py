"""Grouping one level of the automatic planning hierarchy (rules 4-6 of
:mod:`multihier.planning.construct`), deterministically.

The symbols of a level are integers ``0..n-1`` with sorted neighbour lists and a size each (at
level 1 the navigation vertices of a unit). :func:`cluster` partitions them into groups of total
size at most the capacity: dead ends are packed bottom-up into the symbol they hang from, the
rest grows greedily from seeds in a breadth-first sweep, small leftovers are merged into a
neighbour and dead-end groups hanging from the same group are bundled. :func:`project` is the
adjacency of the groups. Every choice is made over indices, never over set or dict order.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence


def adjacency(codes: list[int], n: int) -> list[list[int]]:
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


def cluster(
    adj: list[list[int]], sizes: Sequence[int], kinds: Sequence[int], capacity: int
) -> list[list[int]]:
    """A partition of the symbols into groups of total size <= capacity, in creation order.

    Dead ends are first absorbed into the symbol they hang from, then the rest is grown
    greedily, small leftovers are merged into neighbours and dead-end groups hanging from the
    same group are bundled.
    """
    unit_of, units = _absorb_pendants(adj, sizes, capacity)
    u_adj = project(adj, unit_of, len(units))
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


def project(adj: list[list[int]], group_of: Sequence[int], count: int) -> list[list[int]]:
    """The adjacency of the groups: two groups are adjacent when some members are."""
    codes: list[int] = []
    for u, nbrs in enumerate(adj):
        gu = group_of[u]
        base = gu * count
        for w in nbrs:
            gw = group_of[w]
            if gw != gu:
                codes.append(base + gw)
    return adjacency(codes, count)
