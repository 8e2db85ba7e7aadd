"""Alternative plans that differ at a given level of a given hierarchy (issue 4, part 2).

A person shown a plan may ask for another one "that goes another way", in their own words: at a
level of their communication hierarchy ("not through Room 7"). The *signature* of a ground plan
at level ``l`` of hierarchy ``h`` is the set of symbols of that level the plan passes through
(the places the robot stands at, abstracted up ``h``), without the symbols of the robot's start
and of the goal, which every plan shares. Two plans differ at that level when their signatures
differ.

:func:`alternatives` finds the next plans by forbidding what earlier plans used, a Lawler/Yen
style search over signatures: the first plan is HPWA's; a *candidate* is HPWA with some of the
level's symbols forbidden; the candidates of a plan forbid, in addition to what it forbade, one
symbol of its signature; the next plan is the cheapest candidate whose signature is new, and
every candidate whose signature is no longer new spawns candidates in turn. The search is
bounded (``max_searches`` HPWA runs, a total ``timeout``), so fewer than ``k`` plans may come
back; plans are returned ordered by cost, each with a message naming what it avoids.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Collection, Sequence
from typing import Any

from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import HPWAResult, hpwa
from multihier.planning.plan import Plan
from multihier.planning.planners import Planner
from multihier.planning.problem import parse_goal
from multihier.planning.region import RegionCache, navigable, navigation_types
from multihier.planning.state import Fact

DEFAULT_SEARCHES = 20
"""How many HPWA runs :func:`alternatives` makes at most, unless told otherwise."""


def visited(world: Any, plan: Plan, start: str) -> frozenset[str]:
    """The navigable ground vertices ``plan`` touches, with the robot's ``start``: where the
    robot stands or goes (objects such as keys and people are left out)."""
    ground = world.model.ground
    nav = navigable(ground, navigation_types(ground, resolve_domain(world)))
    out = {start}
    for action in plan:
        out.update(a for a in action.args if a in nav)
    return frozenset(out)


def signature(
    world: Any,
    plan: Plan,
    level_of: tuple[str, int],
    *,
    goal: Sequence[Fact] = (),
) -> frozenset[str]:
    """The symbols at ``level_of = (hierarchy, level)`` that the ground ``plan`` passes
    through, without those of the robot's start and of the goal's vertices."""
    name, level = level_of
    h: Hierarchy = world.model.hierarchy(name)
    ground = world.model.ground
    shared = {world.robot} | {a for f in goal for a in f.args if a in ground.vertices}
    return h.cover(visited(world, plan, world.robot), level) - h.cover(shared, level)


def alternatives(
    world: Any,
    goal: Sequence[Fact] | str,
    k: int,
    *,
    level_of: tuple[str, int],
    hierarchy: str = "planning",
    planner: str | Planner = "fast-downward",
    forbidden: Collection[str] = frozenset(),
    allowed: Collection[str] | None = None,
    timeout: float = 120.0,
    max_searches: int = DEFAULT_SEARCHES,
    cache: RegionCache | None = None,
) -> list[HPWAResult]:
    """Up to ``k`` solved HPWA results whose plans differ pairwise at ``level_of`` =
    (hierarchy name, level index), cheapest first (the first is HPWA's own plan when nothing
    cheaper turns up).

    ``hierarchy``, ``planner``, ``forbidden`` and ``allowed`` are passed to :func:`hpwa`.
    At most ``max_searches`` HPWA runs are made within ``timeout`` seconds in all: the list
    may be shorter than ``k`` when the search runs out, or empty when not even a first plan
    exists. Each result's message says which symbols of ``level_of`` its search forbade.
    """
    if k <= 0:
        return []
    goal_facts = parse_goal(world, goal) if isinstance(goal, str) else tuple(goal)
    sig_name, sig_level = level_of
    sig_h: Hierarchy = world.model.hierarchy(sig_name)
    sig_h.level_index(sig_level)
    base = frozenset(forbidden)
    deadline = time.perf_counter() + timeout
    found: dict[frozenset[str], tuple[HPWAResult, frozenset[str] | None]] = {}
    searches = 0

    def search(avoid: frozenset[str]) -> None:
        nonlocal searches
        left = deadline - time.perf_counter()
        if avoid in found or searches >= max_searches or left <= 0:
            return
        searches += 1
        extra = frozenset().union(*(sig_h.ground_vertices(s) for s in avoid))
        r = hpwa(
            world,
            goal_facts,
            hierarchy=hierarchy,
            planner=planner,
            forbidden=base | extra,
            allowed=allowed,
            timeout=left,
            cache=cache,
        )
        sig = None
        if r.solved and r.plan is not None and r.level == 0:
            sig = signature(world, r.plan, level_of, goal=goal_facts)
        found[avoid] = (r, sig)

    search(frozenset())
    chosen: list[tuple[frozenset[str], HPWAResult, frozenset[str]]] = []
    taken: set[frozenset[str]] = set()
    spawned: set[frozenset[str]] = set()
    while len(chosen) < k:
        fresh = [
            (r.cost if r.cost is not None else float("inf"), sorted(sig), sorted(avoid), avoid)
            for avoid, (r, sig) in found.items()
            if sig is not None and sig not in taken
        ]
        if not fresh:
            break
        *_, avoid = min(fresh)
        r, sig = found[avoid]
        assert sig is not None
        chosen.append((avoid, r, sig))
        taken.add(sig)
        for other, (_, other_sig) in list(found.items()):
            if other_sig is not None and other_sig in taken and other not in spawned:
                spawned.add(other)
                for s in sorted(other_sig):
                    search(other | {s})
    chosen.sort(key=lambda c: c[1].cost if c[1].cost is not None else float("inf"))
    out = []
    for avoid, r, _ in chosen:
        words = ", ".join(sig_h.label(s) for s in sorted(avoid))
        note = f"avoiding {words} ({sig_name}, level {sig_level})" if avoid else "HPWA's own plan"
        out.append(dataclasses.replace(r, message="; ".join(m for m in (r.message, note) if m)))
    return out
