"""Going down the hierarchy: HPWA's levels on a PDDL problem, with backtracking.

:class:`Descent` is one run of :func:`~multihier.planning.hpwa_pddl.solve_pddl`: it plans
the levels of ``order`` from the top down (:meth:`Descent.hierarchical`), each over the
region the plan above names (:meth:`Descent.regions`), widening a region that cannot be
planned and falling back to flat planning (:meth:`Descent.flat`) as a last resort. When the
next level is the ground and the goal is a conjunction, the abstract plan is refined segment
by segment (:func:`~multihier.planning.pddl_segments.refine_segments`) first. Every plan
returned is shortened (:func:`~multihier.planning.pddl_shorten.shorten`) and replayed on the
full ground problem (:meth:`Descent.finish`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence

from multihier.model.hierarchy import Hierarchy
from multihier.planning.pddl_abstract import abstract_domain, level_problem
from multihier.planning.pddl_graph import PddlProblem
from multihier.planning.pddl_regions import (
    connected_region,
    isolated_objects,
    kappa_at,
    mobile_objects,
    objects_under,
)
from multihier.planning.pddl_result import LevelOutcome, LevelRecord, SolveResult
from multihier.planning.pddl_segments import refine_segments
from multihier.planning.pddl_shorten import shorten as eliminate_actions
from multihier.planning.pddl_support import Support
from multihier.planning.planners import (
    GroundAction,
    PddlTask,
    Planner,
    PlannerResult,
    PlannerStatus,
)
from multihier.planning.planners.pddl_task import typed_list

__all__ = ["WIDEN_RINGS", "Descent"]

WIDEN_RINGS = 2
"""How many rings of adjacent symbols a failing region is widened by."""

Regions = list[tuple[frozenset[str] | None, str]]


class Descent:
    """One HPWA run over ``problem`` with ``planner``, started at ``start`` (``perf_counter``
    time) and bounded by ``timeout`` seconds; ``serialize`` refines a conjunctive goal segment
    by segment, ``shorten`` runs the action elimination on the final plan."""

    def __init__(
        self,
        problem: PddlProblem,
        planner: Planner,
        start: float,
        timeout: float,
        *,
        serialize: bool = True,
        shorten: bool = True,
    ) -> None:
        self.problem = problem
        self.planner = planner
        self.start = start
        self.timeout = timeout
        self.serialize = serialize
        self.shorten = shorten
        self.abstract_domain = ""
        self.mobile: frozenset[str] = frozenset()
        self.isolated: frozenset[str] = frozenset()
        self.parameter_types: dict[str, tuple[str, ...]] = {}
        for form in problem.domain_sections[":action"]:
            assert isinstance(form, list)
            assert isinstance(form[1], str)
            fields = {form[i]: form[i + 1] for i in range(2, len(form) - 1, 2)}
            params = fields.get(":parameters", [])
            typed = typed_list(params if isinstance(params, list) else [])
            self.parameter_types[form[1]] = tuple(kind for _, kind in typed)
        self.kappas: dict[int, dict[str, str]] = {}
        self._task: PddlTask | None = None
        self._support: Support | None = None

    @property
    def task(self) -> PddlTask:
        """Return the full ground problem, read for replaying plans."""
        if self._task is None:
            self._task = PddlTask(self.problem.domain_text, self.problem.problem_text)
        return self._task

    @property
    def support(self) -> Support:
        """Return the regions and supports of the ground problem."""
        if self._support is None:
            self._support = Support(self.problem)
        return self._support

    def remaining(self) -> float:
        """Return the seconds left of the run's timeout."""
        return self.timeout - (time.perf_counter() - self.start)

    def call(self, domain: str, problem: str, share: float) -> PlannerResult:
        """Return the planner's result on PDDL text, given ``share`` of the time left."""
        return self.planner.solve(domain, problem, self.remaining() * share)

    def hierarchical(self, h: Hierarchy, order: Sequence[int]) -> SolveResult:
        """Plan the levels of ``order`` (top first, the ground last) and return the result."""
        p = self.problem
        self.abstract_domain = abstract_domain(p)
        self.mobile = mobile_objects(h)
        self.isolated = isolated_objects(h)
        always_objects = p.goal_objects() | p.agent_objects() | self.isolated
        own = self.mobile & always_objects
        self.kappas = {k: kappa_at(h, k, p, own) for k in order}
        records: list[LevelRecord] = []
        mentioned: frozenset[str] = frozenset()  # the symbols the plan of the level above names
        roles: dict[str, set[str]] = {}
        above: int | None = None
        for k in order:
            kappa = self.kappas[k]
            always = frozenset(kappa.get(o, o) for o in always_objects)
            text_of: Callable[[frozenset[str] | None], str] | None = None
            if above is None:
                regions, text_of = self.top(k, own)
            else:
                regions = self.regions(
                    h, k, above=above, mentioned=mentioned, always=always, roles=roles
                )
            outcome = self.plan_level(h, k, regions, text_of)
            records.append(outcome.record)
            result = outcome.result
            if result is None or not result.solved:
                if result is not None and (
                    result.status is PlannerStatus.ERROR or (k == 0 and outcome.whole)
                ):
                    return self.failed(records, result, fell_back=outcome.whole and k == 0)
                return self.flat(records)
            if k == 0:
                return self.finish(result.actions, records, fell_back=False)
            if self.serialize and order[-1] == 0 and order[order.index(k) + 1] == 0:
                serial = refine_segments(self, h, k, result.actions, outcome.text)
                if serial is not None:
                    records.append(serial.record)
                    if serial.result is not None and serial.result.solved:
                        return self.finish(serial.result.actions, records, fell_back=False)
            mentioned = frozenset(a for act in result.actions for a in act.args) | always
            roles = self.roles(result.actions)
            above = k
        return self.flat(records)

    def top(
        self, k: int, own: frozenset[str]
    ) -> tuple[Regions, Callable[[frozenset[str] | None], str] | None]:
        """The problems to try at the first level planned, and how to write them: first
        without the mobile objects the goal does not name (other items), then whole."""
        p = self.problem
        kappa = self.kappas[k]
        others = frozenset(m for m in self.mobile if m in p.objects and m not in own)
        if k == 0 or not others:
            return [(None, "")], None
        symbols = frozenset(kappa.values())

        def text_of(kept: frozenset[str] | None) -> str:
            name = f"{p.name}-l{k}"
            if kept is None:
                return level_problem(p, kappa, None, name=name)
            return level_problem(p, kappa, kept, name=name, leave_out=others)

        return [(symbols, ""), (None, "with-mobile")], text_of

    def regions(
        self,
        h: Hierarchy,
        k: int,
        *,
        above: int,
        mentioned: frozenset[str],
        always: frozenset[str],
        roles: Mapping[str, set[str]],
    ) -> Regions:
        """The kept sets to try at level k: under ``mentioned``, widened, then the whole level.

        A symbol is kept when the symbol above it is in the region; a mobile object when the
        plan above names it, or, once widened, when it lies (initially) in the region. At the
        ground the first try keeps, under each symbol, only the objects of the types the plan
        above used that symbol as (``roles``: ActionDown refines a parameter within its type).
        """
        graph = h.level(above)
        up = h.abstraction(k, above).nu if k < above else {}
        where = h.abstraction(0, above).nu
        symbols = (
            [v for v in h.level(k).vertices if v not in self.mobile]
            if k
            else [o for o in self.problem.objects if o not in self.mobile]
        )
        found: Regions = []
        named = frozenset(m for m in mentioned if m in self.mobile)
        # a mobile object the plan names stays itself above: its region is where it lies
        region = frozenset(s for s in mentioned if s in graph.vertices) | frozenset(
            where[m] for m in named if m in where
        )
        agents = frozenset(where.get(a) for a in self.problem.agents)
        region = connected_region(graph, region, agents)
        total = len(symbols) + len(self.mobile)
        if k == 0 and roles:
            p = self.problem
            typed = frozenset(
                o
                for o in symbols
                if up.get(o) in region
                and roles.get(up[o], set()).intersection(p.ancestors(p.objects[o]))
            )
            found.append((typed | always | named, ""))
        for ring in range(WIDEN_RINGS + 1):
            kept = frozenset(s for s in symbols if up.get(s) in region) | always | named
            if ring:
                kept |= frozenset(m for m in self.mobile if where.get(m) in region)
            if len(kept) >= total:
                break
            if not found or kept != found[-1][0]:
                found.append((kept, f"widen:{ring}" if ring else ("all-types" if found else "")))
            region = region | frozenset(n for s in region for n in graph.neighbours(s))
        if k or not found:  # the whole ground is the flat problem, planned last
            found.append((None, "whole-level" if found else ""))
        return found

    def roles(self, actions: Sequence[GroundAction]) -> dict[str, set[str]]:
        """Return each symbol the plan names, with the parameter types it stands at."""
        found: dict[str, set[str]] = {}
        for action in actions:
            kinds = self.parameter_types.get(action.name, ())
            for arg, kind in zip(action.args, kinds, strict=False):
                found.setdefault(arg, set()).add(kind)
        return found

    def plan_level(
        self,
        h: Hierarchy,
        k: int,
        regions: Sequence[tuple[frozenset[str] | None, str]],
        text_of: Callable[[frozenset[str] | None], str] | None = None,
        check: Callable[[tuple[GroundAction, ...]], str | None] | None = None,
    ) -> LevelOutcome:
        """Plan level ``k`` over each kept set of ``regions`` in turn until one is solved.

        ``text_of`` writes the problem of a kept set (default: :func:`level_problem`),
        ``check`` says why a ground plan fails on the full problem (default: replay it).
        """
        p = self.problem
        kappa = None if k == 0 else self.kappas[k]
        domain = p.domain_text if k == 0 else self.abstract_domain
        if text_of is None:
            text_of = lambda kept: level_problem(p, kappa, kept, name=f"{p.name}-l{k}")  # noqa: E731
        if check is None:
            check = lambda actions: self.task.replay((a.name, a.args) for a in actions)  # noqa: E731
        text = ""
        seconds = 0.0
        used: list[str] = []
        result: PlannerResult | None = None
        kept: frozenset[str] | None = None
        for number, (kept, why) in enumerate(regions):
            if why:
                used.append(why)
            if self.remaining() <= 0:
                break
            text = text_of(kept)
            last = number == len(regions) - 1
            result = self.call(domain, text, 1.0 if (last and k) else 0.5)
            seconds += result.seconds
            if result.solved and k == 0:
                failure = check(result.actions)
                if failure is not None:
                    result = PlannerResult(
                        PlannerStatus.UNSOLVABLE, (), None, result.seconds, result.planner, failure
                    )
            if result.solved or result.status is PlannerStatus.ERROR:
                break
        names: Iterable[str] = (h.level(k).vertices if k else p.objects) if kept is None else kept
        record = LevelRecord(
            level=k,
            name=h.level_names[k],
            symbols=tuple(sorted(names)),
            objects=len(p.objects) if kept is None else len(objects_under(kept, kappa, p)),
            planner_seconds=seconds,
            status=result.status if result is not None else PlannerStatus.TIMEOUT,
            steps=len(result.actions) if result is not None else 0,
            backtracking=tuple(used),
            attempts=len(used) + 1 if result is not None else len(used),
        )
        return LevelOutcome(record, result, kept is None, text)

    def flat(self, records: list[LevelRecord]) -> SolveResult:
        """Plan the full ground problem in one go (the last resort, or ``--flat``)."""
        p = self.problem
        if self.remaining() <= 0:
            return self.done(PlannerStatus.TIMEOUT, (), records, "out of time", records != [])
        result = self.call(p.domain_text, p.problem_text, 1.0)
        records = [
            *records,
            LevelRecord(
                level=0,
                name="ground",
                symbols=tuple(sorted(p.objects)),
                objects=len(p.objects),
                planner_seconds=result.seconds,
                status=result.status,
                steps=len(result.actions),
                backtracking=("flat",) if records else (),
            ),
        ]
        fell_back = len(records) > 1
        if not result.solved:
            return self.failed(records, result, fell_back=fell_back)
        return self.finish(result.actions, records, fell_back=fell_back, shorten=fell_back)

    def finish(
        self,
        actions: tuple[GroundAction, ...],
        records: list[LevelRecord],
        *,
        fell_back: bool,
        shorten: bool = True,
    ) -> SolveResult:
        """Return the solved result of ``actions`` (shortened when ``shorten`` and the run
        shortens), or an ERROR result when the plan fails on the full ground problem."""
        removed = 0
        if shorten and self.shorten:
            shorter = eliminate_actions(self.task, actions)
            removed, actions = len(actions) - len(shorter), shorter
        failure = self.task.replay((a.name, a.args) for a in actions)
        if failure is not None:
            message = f"the plan fails on the ground problem: {failure}"
            return self.done(PlannerStatus.ERROR, (), records, message, fell_back)
        cost = self.task.plan_cost((a.name, a.args) for a in actions)
        return self.done(
            PlannerStatus.SOLVED, actions, records, "", fell_back, cost=cost, shortened=removed
        )

    def failed(
        self, records: list[LevelRecord], result: PlannerResult, *, fell_back: bool = False
    ) -> SolveResult:
        """Return the unsolved result of a run whose last planner call gave ``result``."""
        message = result.message or str(result.status)
        return self.done(result.status, (), records, message, fell_back)

    def done(
        self,
        status: PlannerStatus,
        actions: tuple[GroundAction, ...],
        records: list[LevelRecord],
        message: str,
        fell_back: bool,
        *,
        cost: float | None = None,
        shortened: int = 0,
    ) -> SolveResult:
        """Return the :class:`SolveResult` of the run so far."""
        return SolveResult(
            status=status,
            actions=actions,
            cost=cost,
            seconds=time.perf_counter() - self.start,
            planner=self.planner.name,
            levels=tuple(records),
            validated=status is PlannerStatus.SOLVED,
            fell_back_flat=fell_back,
            message=message,
            names=self.problem.names,
            shortened=shortened,
        )
