"""Any one-shot planner of unified-planning (ENHSP, Tamer, LPG...), for small problems.

The PDDL text is read into a unified-planning ``Problem`` by its ``PDDLReader`` and solved by
``OneshotPlanner(name=engine)`` with the timeout. Building and writing a ``Problem`` grows
with the square of the number of objects (it enumerates every grounding of every fluent), so
this path suits small problems, validation and comparisons; Fast Downward and pyperplan are
called without it. The engines' credits are not printed (the ``credits_stream`` of
unified-planning's global environment is cleared), and their warnings are recorded in the
result's message instead of being shown.

Each plan an engine returns is replayed on the PDDL text before it is passed on: a plan
that breaks a precondition or misses the goal gives an ERROR result (some engines return
plans that ignore preconditions). Text beyond conjunctions of literals is not replayed; the
result then has no cost and says so.
"""

from __future__ import annotations

import importlib.util
import time
import warnings
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from multihier.planning.planners.pddl_task import PddlTask, PddlTextError
from multihier.planning.planners.result import (
    GroundAction,
    PlannerError,
    PlannerResult,
    PlannerStatus,
)

_STATUS = {
    "SOLVED_SATISFICING": PlannerStatus.SOLVED,
    "SOLVED_OPTIMALLY": PlannerStatus.SOLVED,
    "UNSOLVABLE_PROVEN": PlannerStatus.UNSOLVABLE,
    "UNSOLVABLE_INCOMPLETELY": PlannerStatus.UNSOLVABLE,
    "TIMEOUT": PlannerStatus.TIMEOUT,
}


def known_engines() -> dict[str, str]:
    """Return unified-planning's known engines: name -> the module that implements it.

    Importing unified-planning costs most of a second; this is only called for ``up:`` names.
    """
    from unified_planning.engines import factory

    return {name: module for name, (module, _cls) in factory.DEFAULT_ENGINES.items()}


def engine_package(module: str) -> str:
    """Return the pip package of an engine module (``up_tamer.engine`` -> ``up-tamer``).

    >>> engine_package("up_enhsp.enhsp_planner")
    'up-enhsp'
    """
    return module.split(".", maxsplit=1)[0].replace("_", "-")


def engine_installed(module: str) -> bool:
    """Return whether the top-level package of ``module`` can be imported."""
    return importlib.util.find_spec(module.split(".", maxsplit=1)[0]) is not None


class UnifiedPlanningPlanner:
    """The unified-planning one-shot engine ``engine``, with ``params`` for its constructor."""

    def __init__(
        self,
        engine: str,
        *,
        name: str | None = None,
        params: Mapping[str, Any] | None = None,
    ) -> None:
        self.engine = engine
        self.name = name if name is not None else f"up:{engine}"
        self.params = dict(params or {})
        self._environment: Any = None

    def environment(self) -> Any:
        """Return this planner's unified-planning environment (created on first use)."""
        if self._environment is None:
            from unified_planning.environment import get_environment

            # The global environment: unified-planning 1.3's PDDL reader builds the action
            # costs metric there whatever environment it is given.
            environment = get_environment()
            environment.credits_stream = None
            if self.engine not in environment.factory.engines:
                reason = _import_failure(known_engines().get(self.engine, self.engine))
                raise PlannerError(f"unified-planning cannot load engine {self.engine!r}: {reason}")
            if not environment.factory.engine(self.engine).is_oneshot_planner():
                raise PlannerError(f"unified-planning engine {self.engine!r} is not a planner")
            self._environment = environment
        return self._environment

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """Return the engine's result, read back into PDDL names and replayed on the text."""
        start = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = self._solve(domain_pddl, problem_pddl, timeout)
        notes = [result.message] if result.message else []
        notes += [str(w.message).splitlines()[0] for w in caught]
        seconds = time.perf_counter() - start
        return replace(result, seconds=seconds, message="; ".join(dict.fromkeys(notes)))

    def _solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        from unified_planning.exceptions import UPException
        from unified_planning.io import PDDLReader

        start = time.perf_counter()

        def result(status: PlannerStatus, message: str) -> PlannerResult:
            return PlannerResult(status, (), None, 0.0, self.name, message)

        unchecked = ""
        try:
            task: PddlTask | None = PddlTask(domain_pddl, problem_pddl)
        except PddlTextError as error:  # beyond conjunctions of literals: cannot replay
            task, unchecked = None, f"plan not replayed: {error}"
        try:
            environment = self.environment()
            problem = PDDLReader(environment).parse_problem_string(domain_pddl, problem_pddl)
            remaining = timeout - (time.perf_counter() - start)
            if remaining <= 0:
                return result(PlannerStatus.TIMEOUT, "no time left after reading the problem")
            factory = environment.factory
            with factory.OneshotPlanner(name=self.engine, params=self.params or None) as engine:
                answer = engine.solve(problem, timeout=remaining)
        except UPException as error:
            first = str(error).strip().splitlines()[0] if str(error).strip() else ""
            return result(PlannerStatus.ERROR, f"{type(error).__name__}: {first}")
        status = _STATUS.get(answer.status.name, PlannerStatus.ERROR)
        if status is not PlannerStatus.SOLVED or answer.plan is None:
            return result(status, f"engine status {answer.status.name}")
        steps = tuple(_ground_action(step) for step in answer.plan.actions)
        if task is None:
            return PlannerResult(status, steps, None, 0.0, self.name, unchecked)
        pairs = [(step.name, step.args) for step in steps]
        fault = task.replay(pairs)
        if fault is not None:
            return result(PlannerStatus.ERROR, f"the engine returned an invalid plan: {fault}")
        return PlannerResult(status, steps, task.plan_cost(pairs), 0.0, self.name)


def _import_failure(module: str) -> str:
    """Return why ``module`` does not import (its ImportError), or that it does."""
    try:
        importlib.import_module(module)
    except ImportError as error:
        return str(error)
    return "its module imports, but the engine did not register"


def _ground_action(step: Any) -> GroundAction:
    args = []
    for parameter in step.actual_parameters:
        args.append(parameter.object().name if parameter.is_object_exp() else str(parameter))
    return GroundAction(step.action.name.lower(), tuple(a.lower() for a in args))
