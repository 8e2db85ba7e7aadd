"""The state of one HPWA run (:func:`~multihier.planning.hpwa.hpwa`, Sec. II-B): the task
read and checked, the region planned over (forbidden and allowed vertices restrict the ground,
:mod:`multihier.planning.region`), whether the goal place can be reached at all, one planner
attempt at a level's problem, and the :class:`~multihier.planning.hpwa_result.HPWAResult` built
from what the run found.
"""

from __future__ import annotations

import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

from multihier.errors import UnknownSymbolError
from multihier.planning.domain import resolve_domain
from multihier.planning.exploration import fetched_blocking, reachable_from
from multihier.planning.hpwa_result import HPWAResult, HPWAStatus, LevelRecord
from multihier.planning.levels import Levels, moves_need_relation
from multihier.planning.plan import Action, Plan
from multihier.planning.planners import Planner, PlannerResult, PlannerStatus, get_planner
from multihier.planning.problem import PlanningProblem, check_facts, parse_goal
from multihier.planning.region import Region, RegionCache, keep_of, region
from multihier.planning.state import Fact

# -- internal control flow ----------------------------------------------------------------------


class _StopError(Exception):
    """Ends a run early with a status (a timeout, a planner error)."""

    def __init__(self, status: HPWAStatus, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


class _RestartError(Exception):
    """Plan again from the top with these vertices isolated."""

    def __init__(self, vertices: frozenset[str]) -> None:
        super().__init__(", ".join(sorted(vertices)))
        self.vertices = vertices


class _FlatError(Exception):
    """Give up on the hierarchy: plan the ground in one go."""


@dataclass
class _Attempt:
    problem: PlanningProblem
    result: PlannerResult
    plan: Plan | None


class RunState:
    """The state of one HPWA (or flat) run: set-up, planner attempts, results."""

    def __init__(
        self,
        world: Any,
        goal: Sequence[Fact] | str,
        *,
        planner: str | Planner,
        forbidden: Collection[str],
        allowed: Collection[str] | None,
        timeout: float,
        start: float,
        hierarchy: str | None,
        cache: RegionCache | None,
    ) -> None:
        self.world = world
        self.model = world.model
        self.domain = resolve_domain(world)
        self.start = start
        self.deadline = start + timeout
        self.hierarchy_name = hierarchy
        self.cache = cache
        self.planner: Planner = get_planner(planner) if isinstance(planner, str) else planner
        self.dialect: Any = "strips" if self.planner.name == "pyperplan" else "action-costs"
        if isinstance(goal, str):
            self.goal = parse_goal(world, goal, self.domain)
        else:
            self.goal = check_facts(goal, self.domain, where="goal")
        self.robot: str = world.robot
        self.facts = check_facts(world.facts, self.domain, where="world facts")
        ground = self.model.ground
        self.forbidden = frozenset(forbidden)
        for v in sorted(self.forbidden):
            if v not in ground.vertices:
                raise UnknownSymbolError(v, "the ground vertices (forbidden)")
        self.allowed = None if allowed is None else frozenset(allowed)
        for v in sorted(self.allowed or ()):
            if v not in ground.vertices:
                raise UnknownSymbolError(v, "the ground vertices (allowed)")
        self.isolated: frozenset[str] = frozenset()
        self.unlocks: frozenset[str] | None = None
        self._locked_out: tuple[Region, bool] | None = None
        self.rounds = 0
        self.stop = 0
        self.keep: frozenset[str] | None = None
        self.partial: list[LevelRecord] = []
        self.notes: list[str] = []
        self.fell_back_flat = False
        self.region: Region = region(self.model, self.domain, None, None, cache=cache)
        self.levels = self.levels_of(self.region)

    # -- set-up ---------------------------------------------------------------------------

    def goal_vertices(self) -> frozenset[str]:
        return frozenset(a for f in self.goal for a in f.args if a in self.model.ground.vertices)

    def levels_of(self, where: Region) -> Levels:
        return Levels(where, self.domain, robot=self.robot, goal=self.goal, facts=self.facts)

    def use(self, where: Region) -> None:
        """Plan over ``where`` from now on."""
        self.region = where
        self.levels = self.levels_of(where)

    def prepare(self) -> HPWAResult | None:
        """Restrict the ground; None to go on, else the result of a run that ends here."""
        for what, v in (
            ("robot's place", self.robot),
            *(("goal", g) for g in self.goal_vertices()),
        ):
            if v in self.forbidden:
                return self.result(HPWAStatus.ERROR, f"the {what} {v!r} is forbidden")
        keep = keep_of(
            self.model,
            self.domain,
            robot=self.robot,
            goal=self.goal,
            forbidden=self.forbidden,
            allowed=self.allowed,
            cache=self.cache,
        )
        self.keep = keep
        self.use(
            region(
                self.model,
                self.domain,
                self.hierarchy_name,
                keep,
                isolated=self.isolated,
                cache=self.cache,
            )
        )
        if not self.reachable():
            where = "" if keep is None else " within the region allowed"
            return self.result(
                HPWAStatus.UNSOLVABLE,
                f"the goal cannot be reached from {self.robot!r} on the navigation graph{where}",
            )
        return None

    def reachable(self) -> bool:
        """False when a robot-at goal vertex cannot be reached over navigation edges (only
        decided for domains whose moves follow a non-local relation; else True)."""
        targets = {f.args[0] for f in self.goal if f.predicate == self.domain.robot_at}
        if not targets or not moves_need_relation(self.domain):
            return True
        hpwa_run = self.hierarchy_name is not None
        if hpwa_run and self.hard_blocked() - {self.robot} and not self.locked_out():
            return True  # reached without entering a locked door
        return targets <= reachable_from(self.region.ground, self.robot, self.region.navigation)

    def locked_out(self) -> bool:
        """True when a robot-at goal vertex cannot be reached over navigation edges without
        entering a vertex whose blocking fact only something fetched removes (a locked door;
        decided only for domains whose moves follow a non-local relation, else False). Worked
        out once per region."""
        if self._locked_out is None or self._locked_out[0] is not self.region:
            self._locked_out = (self.region, self._work_out_locked_out())
        return self._locked_out[1]

    def _work_out_locked_out(self) -> bool:
        targets = {f.args[0] for f in self.goal if f.predicate == self.domain.robot_at}
        avoid = self.hard_blocked() - {self.robot}
        if not targets or not avoid or not moves_need_relation(self.domain):
            return False
        reach = reachable_from(self.region.ground, self.robot, self.region.navigation, avoid=avoid)
        return not targets <= reach

    def hard_blocked(self) -> frozenset[str]:
        """The region's ground vertices with a blocking fact only something fetched removes
        (:func:`~multihier.planning.levels.fetched_blocking`: the locked doors)."""
        hard = fetched_blocking(self.domain)
        if not hard:
            return frozenset()
        return frozenset(
            f.args[0] for f in self.levels.local_facts() if f.predicate in hard and len(f.args) == 1
        )

    # -- planning -------------------------------------------------------------------------

    def remaining(self) -> float:
        return self.deadline - time.perf_counter()

    def attempt(
        self, level: int, kept: frozenset[str] | None, *, last_resort: bool = False
    ) -> _Attempt:
        """Build and solve one problem. Raises _StopError on a planner error or when time is up."""
        if self.remaining() <= 0:
            raise _StopError(HPWAStatus.TIMEOUT, "out of time")
        problem = self.levels.problem(level, kept)
        if all(f in problem.init for f in problem.goal):
            result = PlannerResult(
                PlannerStatus.SOLVED, (), 0.0, 0.0, self.planner.name, "the goal holds already"
            )
            return _Attempt(problem, result, Plan())
        domain_text, problem_text = problem.to_pddl(self.dialect)
        left = self.remaining()
        budget = left if last_resort else max(min(left, 1.0), left / 2)
        result = self.planner.solve(domain_text, problem_text, budget)
        if result.status is PlannerStatus.ERROR:
            raise _StopError(HPWAStatus.ERROR, result.message or "the planner failed")
        if result.status is PlannerStatus.TIMEOUT and self.remaining() <= 0:
            raise _StopError(HPWAStatus.TIMEOUT, f"out of time at level {level}")
        plan = None
        if result.solved:
            plan = Plan(
                tuple(
                    Action(a.name, tuple(self.vertex(problem, x) for x in a.args))
                    for a in result.actions
                )
            )
        return _Attempt(problem, result, plan)

    def vertex(self, problem: PlanningProblem, name: str) -> str:
        if name in self.domain.constants:
            return name
        return problem.names.vertex(name)

    def failure(self, attempt: _Attempt) -> tuple[HPWAStatus, str]:
        status = attempt.result.status
        if status is PlannerStatus.UNSOLVABLE:
            return HPWAStatus.UNSOLVABLE, attempt.result.message or "no plan exists"
        return HPWAStatus.TIMEOUT, attempt.result.message or "out of time"

    def record(
        self,
        level: int,
        kept: frozenset[str] | None,
        tried: list[_Attempt],
        final: _Attempt,
        tags: tuple[str, ...],
    ) -> LevelRecord:
        symbols = frozenset(final.problem.objects) if kept is None else kept
        return LevelRecord(
            level=level,
            symbols=symbols,
            facts=len(final.problem.init),
            planner_seconds=sum(t.result.seconds for t in tried),
            plan=final.plan if final.plan is not None else Plan(),
            backtracking=tags,
            attempts=len(tried),
        )

    def lift(self, plan: Plan, level: int) -> Plan:
        """A ground plan abstracted to ``level``: parameters through κ, moves that stay inside
        one symbol dropped."""
        sa = self.levels.state_abstraction(level)
        out = []
        for action in plan:
            args = tuple(sa.kappa(a) or a for a in action.args)
            op = self.domain.operators.get(action.name)
            if op is not None and len(op.cost_parameters) >= 2:
                names = [v for v, _ in op.parameters]
                ends = {args[names.index(c)] for c in op.cost_parameters if c in names}
                if len(ends) < 2:
                    continue
            out.append(Action(action.name, args))
        return Plan(tuple(out))

    def result(
        self,
        status: HPWAStatus,
        message: str,
        *,
        plan: Plan | None = None,
        cost: float | None = None,
        levels: Sequence[LevelRecord] = (),
        validated: bool = False,
        level: int = 0,
    ) -> HPWAResult:
        if self.fell_back_flat and not message:
            message = "planned flat as a last resort"
        return HPWAResult(
            status=status,
            plan=plan,
            levels=tuple(levels),
            cost=cost,
            seconds=time.perf_counter() - self.start,
            planner=self.planner.name,
            validated=validated,
            fell_back_flat=self.fell_back_flat,
            message=message,
            level=level,
            hierarchy=self.hierarchy_name,
            keep=self.keep,
            isolated=self.isolated,
        )
