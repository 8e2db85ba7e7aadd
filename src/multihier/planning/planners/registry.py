"""The planner registry: a planner is found by name and imported only when asked for.

Names: ``fast-downward`` (the default), ``pyperplan``, ``enhsp``, and ``up:<engine>`` for
any other one-shot engine of unified-planning (``up:tamer``, ``up:lpg``). A planner whose
package is missing raises :class:`PlannerMissingError` naming the package to install; an
unknown name raises :class:`UnknownSymbolError` with the closest names.

:func:`get_planner` wraps the planner so that every result carries the wall time of the
call and the registry name, and a planner that raises (other than a MultihierError) gives
an ERROR result naming the exception instead of an exception.
"""

from __future__ import annotations

import difflib
import importlib.util
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.planning.planners.result import (
    Planner,
    PlannerError,
    PlannerMissingError,
    PlannerResult,
    PlannerStatus,
)

PlannerFactory = Callable[[], Planner]

DEFAULT_PLANNER = "fast-downward"
UP_PREFIX = "up:"

#: ENHSP's default search stalls on detours for keys; this one does not.
ENHSP_PARAMS = "-planner sat-hmrphj"


@dataclass(frozen=True)
class _Entry:
    factory: PlannerFactory
    package: str


def _fast_downward() -> Planner:
    from multihier.planning.planners.fast_downward import FastDownwardPlanner

    return FastDownwardPlanner()


def _pyperplan() -> Planner:
    from multihier.planning.planners.pyperplan_search import PyperplanPlanner

    return PyperplanPlanner()


def _enhsp() -> Planner:
    from multihier.planning.planners.unified import UnifiedPlanningPlanner

    for module in ("unified_planning", "up_enhsp"):
        if importlib.util.find_spec(module) is None:
            raise ModuleNotFoundError(f"No module named {module!r}", name=module)
    planner = UnifiedPlanningPlanner("enhsp", name="enhsp", params={"params": ENHSP_PARAMS})
    planner.environment()  # fails here, not at the first call, if the engine cannot load
    return planner


_REGISTRY: dict[str, _Entry] = {
    "fast-downward": _Entry(_fast_downward, "up-fast-downward"),
    "pyperplan": _Entry(_pyperplan, "pyperplan"),
    "enhsp": _Entry(_enhsp, "up-enhsp"),
}


def register_planner(
    name: str, factory: PlannerFactory, *, package: str, replace_existing: bool = False
) -> None:
    """Register ``factory`` under ``name``; ``package`` is what to pip-install if it fails.

    The factory is called by :func:`get_planner`; an ImportError it raises becomes a
    PlannerMissingError naming ``package``.
    """
    if name.startswith(UP_PREFIX):
        raise PlannerError(f"planner name {name!r} is reserved for unified-planning engines")
    if name in _REGISTRY and not replace_existing:
        raise PlannerError(f"planner {name!r} is already registered")
    _REGISTRY[name] = _Entry(factory, package)


def unregister_planner(name: str) -> None:
    """Remove ``name`` from the registry (nothing happens if it is not there)."""
    _REGISTRY.pop(name, None)


def planner_names() -> list[str]:
    """Return the registered names, the default first.

    :func:`get_planner` also accepts ``up:<engine>`` for unified-planning's engines.
    """
    return sorted(_REGISTRY, key=lambda name: (name != DEFAULT_PLANNER, name))


def get_planner(name: str = DEFAULT_PLANNER) -> Planner:
    """Return the planner registered as ``name``, ready to solve.

    Raises PlannerMissingError when its package is not installed and UnknownSymbolError
    (with the closest names) when no planner has that name.
    """
    if name.startswith(UP_PREFIX):
        return GuardedPlanner(name, _up_planner(name))
    entry = _REGISTRY.get(name)
    if entry is None:
        close = difflib.get_close_matches(name, planner_names(), n=3, cutoff=0.5)
        raise UnknownSymbolError(name, "the planner registry", close)
    try:
        planner = entry.factory()
    except ImportError:
        raise PlannerMissingError(name, entry.package) from None
    return GuardedPlanner(name, planner)


def _up_planner(name: str) -> Planner:
    engine = name[len(UP_PREFIX) :]
    if importlib.util.find_spec("unified_planning") is None:
        raise PlannerMissingError(name, "unified-planning")
    from multihier.planning.planners.unified import (
        UnifiedPlanningPlanner,
        engine_installed,
        engine_package,
        known_engines,
    )

    engines = known_engines()
    if engine not in engines:
        choices = [UP_PREFIX + e for e in engines]
        close = difflib.get_close_matches(name, choices, n=3, cutoff=0.5)
        raise UnknownSymbolError(name, "unified-planning's engines", close)
    if not engine_installed(engines[engine]):
        raise PlannerMissingError(name, engine_package(engines[engine]))
    planner = UnifiedPlanningPlanner(engine, name=name)
    planner.environment()  # fails here, not at the first call, if the engine cannot load
    return planner


class GuardedPlanner:
    """A registered planner: results carry the call's wall time and the registry name."""

    def __init__(self, name: str, planner: Planner) -> None:
        self.name = name
        self.planner = planner

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """Return the planner's result; a non-positive timeout gives TIMEOUT at once.

        An exception other than a MultihierError becomes an ERROR result naming it.
        """
        start = time.perf_counter()
        if timeout <= 0:
            return PlannerResult(
                PlannerStatus.TIMEOUT, (), None, 0.0, self.name, f"no time given ({timeout:g} s)"
            )
        try:
            result = self.planner.solve(domain_pddl, problem_pddl, timeout)
        except MultihierError:
            raise
        except Exception as error:
            message = f"planner {self.name!r} failed: {type(error).__name__}: {error}"
            seconds = time.perf_counter() - start
            return PlannerResult(
                PlannerStatus.ERROR, (), None, seconds, self.name, message.splitlines()[0]
            )
        return replace(result, seconds=time.perf_counter() - start, planner=self.name)
