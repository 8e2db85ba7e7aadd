"""The optimal cost of a task of the Fig. 3 benchmark, where it is known.

The **optimal cost** of a task is known when a plain Dijkstra over the navigation graph that
avoids locked doors costs as much as one that passes every door: the plan needs no key and no
plan can be cheaper. Otherwise it is None (n/a).
"""

from __future__ import annotations

import heapq
import math

from multihier.world.world import World


def _dijkstra(world: World, goal: str, *, avoid_locked: bool) -> float | None:
    ground = world.model.ground
    locked: set[str] = set()
    if avoid_locked:
        locked = {v.id for v in ground if v.annotations.get("state") == "locked"}
    best = {world.robot: 0.0}
    queue = [(0.0, world.robot)]
    while queue:
        d, u = heapq.heappop(queue)
        if u == goal:
            return d
        if d > best.get(u, math.inf):
            continue
        for e in ground.out_edges(u):
            if e.type != "nav" or e.ter in locked:
                continue
            nd = d + e.weight
            if nd < best.get(e.ter, math.inf):
                best[e.ter] = nd
                heapq.heappush(queue, (nd, e.ter))
    return None


def optimal_cost(world: World, goal: str) -> tuple[bool, float | None]:
    """Whether reaching ``goal`` needs a key, and the optimal navigation cost (None: n/a).

    The optimum is known when the cheapest route avoiding locked doors costs as much as the
    cheapest route through every door (a lower bound for any plan)."""
    free = _dijkstra(world, goal, avoid_locked=False)
    keyless = _dijkstra(world, goal, avoid_locked=True)
    needs_key = keyless is None
    if keyless is None or free is None or not math.isclose(keyless, free, abs_tol=1e-9):
        return needs_key, None
    return needs_key, keyless
