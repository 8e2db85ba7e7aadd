"""Embedded planners (Sec. II-B): classical planners that HPWA calls at each level.

Every planner takes PDDL text (a domain and a problem) and a timeout, and returns a
:class:`PlannerResult` with a :class:`PlannerStatus`. Planners are found by name:

- ``fast-downward`` (default): the Fast Downward of ``up-fast-downward``, called directly: a
  small task is translated in this process and only the search binary is started
  (:mod:`.fd_inprocess`); a large one goes through FD's driver as a killable process group
  (:mod:`.fast_downward`);
- ``pyperplan``: pyperplan in process, action costs ignored (:mod:`.pyperplan_search`);
- ``enhsp`` and ``up:<engine>``: unified-planning one-shot engines, small problems only
  (:mod:`.unified`).

>>> planner_names()[0]
'fast-downward'
"""

from multihier.planning.planners.fast_downward import DEFAULT_SEARCH, FastDownwardPlanner
from multihier.planning.planners.pddl_task import PddlTask, PddlTextError
from multihier.planning.planners.pyperplan_search import PyperplanPlanner
from multihier.planning.planners.registry import (
    DEFAULT_PLANNER,
    GuardedPlanner,
    PlannerFactory,
    get_planner,
    planner_names,
    register_planner,
    unregister_planner,
)
from multihier.planning.planners.result import (
    GroundAction,
    Planner,
    PlannerError,
    PlannerMissingError,
    PlannerResult,
    PlannerStatus,
)
from multihier.planning.planners.unified import UnifiedPlanningPlanner

__all__ = [
    "DEFAULT_PLANNER",
    "DEFAULT_SEARCH",
    "FastDownwardPlanner",
    "GroundAction",
    "GuardedPlanner",
    "PddlTask",
    "PddlTextError",
    "Planner",
    "PlannerError",
    "PlannerFactory",
    "PlannerMissingError",
    "PlannerResult",
    "PlannerStatus",
    "PyperplanPlanner",
    "UnifiedPlanningPlanner",
    "get_planner",
    "planner_names",
    "register_planner",
    "unregister_planner",
]
