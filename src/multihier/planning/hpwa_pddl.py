"""HPWA on any PDDL problem: plan through an automatic abstraction of the problem's objects.

:func:`solve_pddl` takes a domain and a problem as PDDL text and returns a
:class:`SolveResult`. The method:

1. **Ψ read backwards.** The problem's objects and relations become an annotated graph
   (:func:`~multihier.planning.pddl_graph.pddl_graph`); the navigation predicates
   (``roomsconnected``) are the edges along which
   :func:`~multihier.planning.construct.build_planning_hierarchy` groups places, every other
   relation ties an object to where it is (a location goes with its place and room, an item
   with its location). Levels: ``ground, L1, ..., Ln``.
2. **Abstract problems.** At level k every object is mapped to its symbol (κ), every initial
   fact and the goal with it (duplicates merged, a numeric value the least of its sources),
   and the domain's types are relaxed to ``object``, each kept as a type predicate that holds
   for a symbol when one of its objects has the type (without them the planner would ground
   every action on every tuple of symbols); constants stay themselves. The *mobile* objects
   (those whose every relation may change: an item, the agent) that the goal names, and the
   agents, stay symbols of their own, so that the abstract plan names the items it moves. The
   embedded planner plans there. Restricted to a set of symbols, a level's problem keeps only
   the facts whose symbols are all kept.
3. **Going down.** From a plan at level k the symbols kept one planned level down are those
   under the plan's action arguments, the goal's objects, the agents and what their initial
   facts name, and the *global* objects (those in no relation, such as bag slots: kept
   everywhere). Other mobile objects are left out at first (at the first level planned, too).
   The ground problem keeps, under each kept symbol, the objects of the types the abstract
   plan used the symbol as (ActionDown refines a parameter within its type), with their full
   types, and is planned by the same planner.
4. **Segment by segment.** When the goal is a conjunction of ground atoms, the abstract plan
   just above the ground is cut where goal images first hold, and each segment is refined
   from the ground state the previous ones reached, over a narrow region: the rooms on
   shortest paths between the segment's objects, their gateways and the support of what is
   kept (:mod:`.pddl_segments`, :mod:`.pddl_support`). Should a segment fail, the whole
   abstract plan is refined at once (step 3).
5. **Backtracking.** When a level cannot be planned (unsolvable, out of time) the kept region
   keeps objects of every type (``all-types``), then is widened by the adjacent symbols of the
   level above with every mobile object in it (``widen:1``, ``widen:2``), then the whole level
   is planned, and as a last resort the ground problem is planned flat, so that a solvable
   problem is never called unsolvable. A ground plan of a restricted problem is replayed on
   the *full* problem (:meth:`PddlTask.replay`) before it is returned; one that fails there
   counts as a failure of the level.
6. **Shortening.** The final plan goes through a greedy action elimination on the full
   problem (:mod:`.pddl_shorten`) and is replayed there once more before it is returned.

Two variants (``variant``): ``"levels"`` plans every level from the top down (the paper's
HPWA); ``"region"`` plans one abstract level (``region_level``, by default L1, the finest)
over the whole level, only to select the region and order the work, and then the ground. The
second makes fewer planner calls; on the Taskography problems it is the faster
(docs/solve.md), so it is the default.

The run itself is :class:`~multihier.planning.pddl_descent.Descent`; the records it returns
are in :mod:`.pddl_result`, the symbols and regions in :mod:`.pddl_regions`.
"""

from __future__ import annotations

import time
from typing import Literal

from multihier.model.hierarchy import Hierarchy
from multihier.planning.construct import build_planning_hierarchy
from multihier.planning.pddl_descent import Descent
from multihier.planning.pddl_graph import PddlProblem, object_edge_types, pddl_graph, read_pddl
from multihier.planning.pddl_result import LevelRecord, SolveResult
from multihier.planning.planners import FastDownwardPlanner, GuardedPlanner, Planner, get_planner

__all__ = [
    "DEFAULT_MAX_CHILDREN",
    "DEFAULT_SOLVE_PLANNER",
    "DEFAULT_TOP_SIZE",
    "LevelRecord",
    "SolveResult",
    "Variant",
    "pddl_hierarchy",
    "resolve_planner",
    "solve_pddl",
]

Variant = Literal["region", "levels"]

DEFAULT_MAX_CHILDREN = 4
"""Rooms (navigation vertices) per symbol of the automatic hierarchy."""

DEFAULT_TOP_SIZE = 4
"""The top level of the automatic hierarchy has at most this many symbols."""

DEFAULT_SOLVE_PLANNER = "fast-downward:lama-first"
"""The embedded planner of ``solve``: the project's default search stalls on the ten-item
Taskography problems (no plan in 120 s where ``lama-first`` takes 33 s, flat)."""


def pddl_hierarchy(
    problem: PddlProblem,
    *,
    max_children: int = DEFAULT_MAX_CHILDREN,
    top_size: int = DEFAULT_TOP_SIZE,
) -> Hierarchy:
    """Return the automatic planning hierarchy over ``problem``'s graph (Ψ read backwards).

    Navigation types are ``problem.navigation``; every other predicate of the initial state
    ties an object to where it is; no vertex type closes a room.
    """
    return build_planning_hierarchy(
        pddl_graph(problem),
        name="planning",
        max_children=max_children,
        top_size=top_size,
        nav_types=problem.navigation,
        object_edge_types=object_edge_types(problem),
        door_types=(),
    )


def solve_pddl(
    domain_text: str,
    problem_text: str,
    *,
    planner: str | Planner = DEFAULT_SOLVE_PLANNER,
    flat: bool = False,
    timeout: float = 300.0,
    variant: Variant = "region",
    region_level: int = 1,
    max_children: int = DEFAULT_MAX_CHILDREN,
    top_size: int = DEFAULT_TOP_SIZE,
    serialize: bool = True,
    shorten: bool = True,
    domain_source: str = "domain",
    problem_source: str = "problem",
) -> SolveResult:
    """Return the HPWA plan (or, with ``flat``, the flat plan) of a PDDL problem.

    ``planner`` is a registry name or a planner; ``timeout`` bounds the whole run (seconds);
    ``variant`` and ``region_level`` as the module notes say; ``max_children`` and
    ``top_size`` shape the automatic hierarchy; ``serialize`` refines a conjunctive goal
    segment by segment, ``shorten`` eliminates redundant steps of the final plan. Raises a
    :class:`~multihier.errors.MultihierError` for malformed PDDL (naming ``domain_source`` or
    ``problem_source``) or an unknown planner; every other outcome is a status of the result.
    """
    start = time.perf_counter()
    problem = read_pddl(
        domain_text, problem_text, domain_source=domain_source, problem_source=problem_source
    )
    chosen = resolve_planner(planner) if isinstance(planner, str) else planner
    run = Descent(problem, chosen, start, timeout, serialize=serialize, shorten=shorten)
    if flat:
        return run.flat([])
    hierarchy = pddl_hierarchy(problem, max_children=max_children, top_size=top_size)
    top = hierarchy.height
    if variant == "levels":
        order = list(range(top, -1, -1))
    else:
        order = [min(max(region_level, 1), top), 0] if top else [0]
    return run.hierarchical(hierarchy, order)


def resolve_planner(name: str) -> Planner:
    """Return the planner registered as ``name``, or for ``fast-downward:<search>`` Fast
    Downward with that search (an alias such as ``lama-first`` or a search expression).

    Raises what :func:`get_planner` raises for an unknown or missing planner.
    """
    base, _, search = name.partition(":")
    if base == "fast-downward" and search:
        get_planner(base)  # fails here, naming the package, when Fast Downward is missing
        return GuardedPlanner(name, FastDownwardPlanner(search, name=name))
    return get_planner(name)
