"""HPWA: hierarchical planning through world abstraction (Sec. II-B).

An embedded classical planner plans at the top (or a chosen) level of a planning hierarchy;
each lower level is planned only over the refinements of the symbols the plan above mentions,
down to the ground (or a chosen stop level). :func:`hpwa` returns an :class:`HPWAResult`
with one :class:`LevelRecord` per level planned; :func:`flat_plan` plans the ground in one
go through the same pipeline.

**A level's problem.** The ground facts (Ψo of the ground, the robot's place, the world's extra
facts) are abstracted through κ and τ (:func:`~multihier.planning.state.abstract_state`); the
navigation facts and costs of a level are Ψo of the level graph (a superedge costs its cheapest
subedge). Door states: a vertex fact that blocks an operator (``closed``, ``locked``: a
predicate some operator requires to be false) is carried up to a symbol X only while X is
*sealed* for it: every navigation edge entering X from outside lands on a vertex of X with that
fact. A room with its closed door is sealed; a region with corridors is not, and there the fact
is dropped (optimistic).

**Going down.** The problem one level down holds the subsymbols of every symbol of the plan
(all action parameters), of the robot's and of the goal's symbols, and the objects they hold.
When it cannot be solved (unsolvable or out of time), HPWA backtracks, in this order:

1. *widen*: add the level's symbols adjacent to the kept ones and retry (up to 2 rings);
2. *isolate*: find, by relaxed reachability, the blocking vertices that kept the robot out
   (a locked door whose key lies outside the region), with the doors a relaxed plan of the
   ground task unlocks (:func:`~multihier.planning.levels.relaxed_unlocks`: the whole chain
   when a key lies behind another locked door), make them symbols of their own at every
   level (:func:`~multihier.planning.region.isolate`: the room behind becomes a symbol entered
   only through its door, so the door's state is carried up exactly) and plan again from the
   top (up to :data:`MAX_ISOLATION_ROUNDS` times);
3. *re-plan above*: when the level above was itself planned over part of its level, plan it
   again over that part widened around the failing region, and refine the union;
4. *whole level*: plan the whole level;
5. *flat*: as a last resort, plan the ground in one go.

**Key chains up front.** When the goal place cannot be reached without entering a vertex whose
blocking fact only something fetched removes (a locked door: ``unlock`` needs its key) and the
relaxed plan of the ground task unlocks more than one such door (a key behind another locked
door), those doors are isolated before the first pass, so the abstract plans fetch the keys
in order (tag ``isolate:<vertex ids>`` on the top level's record) instead of meeting one door
per round. One locked door is left to the sealed room that carries its state up.

So HPWA reports UNSOLVABLE only when flat planning does (or when the goal place cannot be
reached at all on the navigation graph, a planner-free proof). Every final ground plan is
simulated on the ground problem (:mod:`multihier.planning.validate`) before it is returned.

**Forbidden and allowed vertices** restrict the ground before anything and the hierarchy with
it (:mod:`multihier.planning.region`, cached); symbols of other hierarchies are turned into
ground vertices with :func:`~multihier.planning.region.ground_of`.
"""

from __future__ import annotations

import time
from collections.abc import Collection, Sequence
from typing import Any

from multihier.errors import HierarchyError
from multihier.model.graph import AnnotatedGraph
from multihier.planning.domain import Domain
from multihier.planning.hpwa_backtrack import Backtracking
from multihier.planning.hpwa_result import HPWAResult, HPWAStatus, LevelRecord
from multihier.planning.hpwa_run import _Attempt, _FlatError, _RestartError, _StopError
from multihier.planning.plan import Plan
from multihier.planning.planners import Planner
from multihier.planning.problem import build_problem
from multihier.planning.region import RegionCache, ground_of
from multihier.planning.state import Fact
from multihier.planning.validate import check_plan

__all__ = [
    "MAX_ISOLATION_ROUNDS",
    "HPWAResult",
    "HPWAStatus",
    "LevelRecord",
    "flat_plan",
    "ground_of",
    "hpwa",
    "plan_cost",
]

MAX_ISOLATION_ROUNDS = 4
"""How many times HPWA isolates blocking vertices and plans again from the top."""

WIDEN_RINGS = 2
"""How many rings of adjacent symbols a failing region is widened by."""


# -- the public functions -----------------------------------------------------------------------


def hpwa(
    world: Any,
    goal: Sequence[Fact] | str,
    *,
    hierarchy: str = "planning",
    planner: str | Planner = "fast-downward",
    top_level: int | None = None,
    stop_level: int = 0,
    forbidden: Collection[str] = frozenset(),
    allowed: Collection[str] | None = None,
    timeout: float = 30.0,
    cache: RegionCache | None = None,
    isolated: Collection[str] = frozenset(),
) -> HPWAResult:
    """Plan ``goal`` in ``world`` with HPWA over the planning hierarchy ``hierarchy``.

    ``goal`` is ground goal facts (what :func:`~multihier.planning.problem.parse_goal` returns)
    or a text it reads. Planning starts at ``top_level`` (default: the top) and stops at
    ``stop_level`` (0: a ground plan, else an abstract plan of that level). ``forbidden`` are
    ground vertex ids the plan must not use; ``allowed``, when given, the only ground vertices
    it may use (with the robot's place, the goal's vertices and the objects they hold).
    ``timeout`` bounds the whole run (seconds). ``isolated`` are ground vertices made symbols
    of their own from the start (those an earlier run of the task had to isolate, so that this
    one need not find them again). Returns an :class:`HPWAResult`; raises
    :class:`~multihier.errors.UnknownSymbolError` for an unknown hierarchy, planner or vertex
    and :class:`~multihier.errors.HierarchyError` for levels outside the hierarchy.
    """
    start = time.perf_counter()
    run = _Run(
        world,
        goal,
        planner=planner,
        forbidden=forbidden,
        allowed=allowed,
        timeout=timeout,
        start=start,
        hierarchy=hierarchy,
        cache=cache,
    )
    run.isolated = frozenset(v for v in isolated if v in world.model.ground.vertices)
    h = world.model.hierarchy(hierarchy)
    top = h.height if top_level is None else h.level_index(top_level)
    stop = h.level_index(stop_level)
    if stop > top:
        raise HierarchyError(
            f"hierarchy {hierarchy!r}: the stop level {stop} lies above the top level {top}"
        )
    early = run.prepare()
    if early is not None:
        return early
    return run.hierarchical(top, stop)


def flat_plan(
    world: Any,
    goal: Sequence[Fact] | str,
    *,
    planner: str | Planner = "fast-downward",
    forbidden: Collection[str] = frozenset(),
    allowed: Collection[str] | None = None,
    timeout: float = 30.0,
    cache: RegionCache | None = None,
) -> HPWAResult:
    """Plan ``goal`` on the whole ground of ``world`` in one go (no hierarchy), through the same
    pipeline as :func:`hpwa`: one level record (level 0), the plan validated by simulation."""
    start = time.perf_counter()
    run = _Run(
        world,
        goal,
        planner=planner,
        forbidden=forbidden,
        allowed=allowed,
        timeout=timeout,
        start=start,
        hierarchy=None,
        cache=cache,
    )
    early = run.prepare()
    if early is not None:
        return early
    return run.flat()


def plan_cost(graph: AnnotatedGraph, plan: Plan, domain: Domain) -> float:
    """The navigation weight of ``plan``'s actions over ``graph``: for each action whose
    operator's cost depends on parameters (``go ?from ?to``), the least weight of an edge of a
    weighted, non-local type from the first to the second of them; 0 for the others."""
    weighted = {
        g.edge_type
        for g in domain.gamma.values()
        if g is not None and g.weight is not None and not g.local
    }
    total = 0.0
    for action in plan:
        op = domain.operators.get(action.name)
        if op is None or len(op.cost_parameters) < 2:
            continue
        names = [v for v, _ in op.parameters]
        try:
            ini = action.args[names.index(op.cost_parameters[0])]
            ter = action.args[names.index(op.cost_parameters[1])]
        except (ValueError, IndexError):
            continue
        if ini not in graph.vertices:
            continue
        weights = [e.weight for e in graph.out_edges(ini) if e.ter == ter and e.type in weighted]
        total += min(weights) if weights else 0.0
    return total


# -- one run ------------------------------------------------------------------------------------


class _Run(Backtracking):
    """The state of one HPWA (or flat) run."""

    # -- the descent ----------------------------------------------------------------------

    def hierarchical(self, top: int, stop: int) -> HPWAResult:
        """Plan from ``top`` down to ``stop``, isolating blockers and restarting as needed."""
        self.stop = stop
        if self.locked_out():
            upfront = self.key_doors() - self.isolated
            if len(upfront) > 1:  # a chain of keys: one round of isolation per door else
                self.isolate(upfront)
        while True:
            try:
                plan, records, level = self.descend(top, stop)
                return self.finish(plan, level, records)
            except _RestartError as restart:
                self.rounds += 1
                self.isolate(restart.vertices)
                if self.rounds > MAX_ISOLATION_ROUNDS:
                    return self.flat_fallback(self.partial)
            except _FlatError:
                return self.flat_fallback(self.partial)
            except _StopError as stop_:
                return self.result(stop_.status, stop_.message, levels=self.partial)

    def descend(self, top: int, stop: int) -> tuple[Plan, list[LevelRecord], int]:
        """One top-down pass; returns the plan of ``stop``, the records and ``stop``."""
        records: list[LevelRecord] = []
        self.partial = records
        first = self.attempt(top, None)
        if first.plan is None:
            raise _FlatError
        records.append(self.record(top, None, [first], first, tuple(self.notes)))
        plan, kept_here = first.plan, None
        for level in range(top, stop, -1):
            tried, kept, tags = self.refine(level, plan, kept_here, records)
            final = tried[-1]
            assert final.plan is not None
            records.append(self.record(level - 1, kept, tried, final, tags))
            plan, kept_here = final.plan, kept
        return plan, records, stop

    def refine(
        self,
        level: int,
        plan: Plan,
        kept_here: frozenset[str] | None,
        records: list[LevelRecord],
    ) -> tuple[list[_Attempt], frozenset[str] | None, tuple[str, ...]]:
        """Plan ``level - 1`` over the refinement of ``plan``, backtracking as the module
        notes say; returns the attempts (the last solved), the symbols kept and the tags."""
        below = level - 1
        kept = self.levels.kept_below(plan, level)
        tried = [self.attempt(below, kept)]
        tags: list[str] = []
        for ring in range(1, WIDEN_RINGS + 1):
            if tried[-1].plan is not None:
                return tried, kept, tuple(tags)
            wider = self.levels.widen(below, kept)
            if wider == kept:
                break
            kept = wider
            tags.append(f"widen:{ring}")
            if not self.levels.hopeless(below, kept):
                tried.append(self.attempt(below, kept))
        if tried[-1].plan is not None:
            return tried, kept, tuple(tags)
        found = self.levels.blockers(tried[-1].problem, below) - self.isolated
        if found and self.rounds < MAX_ISOLATION_ROUNDS:
            raise _RestartError(found | (self.key_doors() - self.isolated))
        if kept_here is not None:
            replanned = self.replan_above(level, kept_here, kept, plan)
            if replanned is not None:
                above, above_kept, kept = replanned
                records[-1] = self.record(level, above_kept, [above], above, ("replanned",))
                tags.append("replan-above")
                tried.append(self.attempt(below, kept))
                if tried[-1].plan is not None:
                    return tried, kept, tuple(tags)
        if below == 0:
            self.fell_back_flat = True
        tags.append("flat" if below == 0 else "whole-level")
        tried.append(self.attempt(below, None, last_resort=below == 0))
        if tried[-1].plan is None:
            if below == 0:
                self.partial = [*records, self.record(0, None, tried, tried[-1], tuple(tags))]
                raise _StopError(*self.failure(tried[-1]))
            raise _FlatError
        return tried, None, tuple(tags)

    def flat(self) -> HPWAResult:
        try:
            tried = self.attempt(0, None, last_resort=True)
        except _StopError as stop:
            return self.result(stop.status, stop.message)
        record = self.record(0, None, [tried], tried, ())
        if tried.plan is None:
            return self.result(*self.failure(tried), levels=[record])
        return self.finish(tried.plan, 0, [record])

    def flat_fallback(self, records: list[LevelRecord]) -> HPWAResult:
        """Plan the ground in one go after the hierarchy failed."""
        self.fell_back_flat = True
        kept = [r for r in records if r.level != 0]
        try:
            tried = self.attempt(0, None, last_resort=True)
        except _StopError as stop:
            return self.result(stop.status, stop.message, levels=kept)
        record = self.record(0, None, [tried], tried, ("flat",))
        if tried.plan is None:
            return self.result(*self.failure(tried), levels=[*kept, record])
        return self.finish(tried.plan, 0, [*kept, record], lift_to=self.stop)

    # -- results --------------------------------------------------------------------------

    def finish(
        self, plan: Plan, level: int, records: list[LevelRecord], *, lift_to: int = 0
    ) -> HPWAResult:
        """The result of a plan found at ``level``; a ground plan is simulated first."""
        if level > 0:
            cost = plan_cost(self.levels.h.level(level), plan, self.domain)
            return self.result(
                HPWAStatus.SOLVED, "", plan=plan, cost=cost, levels=records, level=level
            )
        used = plan.symbols()
        bad = sorted(used & self.forbidden)
        if self.keep is not None:
            bad += sorted(used - self.keep - set(self.domain.constants))
        if bad:
            return self.result(
                HPWAStatus.ERROR,
                f"the plan uses {bad[0]!r}, which lies outside the region allowed",
                levels=records,
            )
        ground = self.model.ground
        scope = (used | {self.robot} | self.goal_vertices()) & ground.vertices.keys()
        problem = build_problem(
            ground.subgraph(scope), self.domain, robot=self.robot, goal=self.goal, facts=self.facts
        )
        check = check_plan(problem, plan)
        if not check.valid:
            return self.result(
                HPWAStatus.ERROR, f"the plan fails its check: {check.message}", levels=records
            )
        if lift_to > 0:
            lifted = self.lift(plan, lift_to)
            cost = plan_cost(self.levels.h.level(lift_to), lifted, self.domain)
            return self.result(
                HPWAStatus.SOLVED,
                f"planned flat as a last resort; the ground plan abstracted to level {lift_to}",
                plan=lifted,
                cost=cost,
                levels=records,
                validated=True,
                level=lift_to,
            )
        cost = plan_cost(ground, plan, self.domain)
        return self.result(
            HPWAStatus.SOLVED, "", plan=plan, cost=cost, levels=records, validated=True
        )
