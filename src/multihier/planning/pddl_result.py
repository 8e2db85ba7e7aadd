"""What HPWA on PDDL returns: one :class:`LevelRecord` per level planned, and the
:class:`SolveResult` of a whole run (:func:`~multihier.planning.hpwa_pddl.solve_pddl`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from multihier.planning.planners import GroundAction, PlannerResult, PlannerStatus

__all__ = ["LevelOutcome", "LevelRecord", "SolveResult"]


@dataclass(frozen=True)
class LevelRecord:
    """One level planned: its index and name, the symbols kept (ids of that level; at the
    ground, object names), the number of objects of its problem (the largest one, when the
    level was refined segment by segment), the planner's seconds over all attempts, the status
    and length of its last plan, the backtracking used (``widen:1``, ``widen:2``,
    ``whole-level``, ``flat``; ``segments:N`` for a refinement in N segments) and the number of
    planner calls."""

    level: int
    name: str
    symbols: tuple[str, ...]
    objects: int
    planner_seconds: float
    status: PlannerStatus
    steps: int
    backtracking: tuple[str, ...] = ()
    attempts: int = 1

    def to_json(self) -> dict[str, Any]:
        """Return the record as JSON data."""
        return {
            "level": self.level,
            "name": self.name,
            "symbols": list(self.symbols),
            "objects": self.objects,
            "planner_seconds": round(self.planner_seconds, 4),
            "status": str(self.status),
            "steps": self.steps,
            "backtracking": list(self.backtracking),
            "attempts": self.attempts,
        }


@dataclass(frozen=True)
class SolveResult:
    """The outcome of :func:`~multihier.planning.hpwa_pddl.solve_pddl`.

    ``actions`` is the ground plan (lower-case PDDL names; empty unless solved), ``cost`` its
    cost on the full problem (action costs, else its length), ``seconds`` the wall time of the
    whole run (reading, hierarchy, every planner call including its translation, validation),
    ``levels`` one record per level planned, top first; ``validated`` whether the plan was
    replayed on the full ground problem and held; ``fell_back_flat`` whether the ground was
    planned in one go as a last resort; ``message`` why a run failed; ``shortened`` how many
    steps the final action elimination removed.
    """

    status: PlannerStatus
    actions: tuple[GroundAction, ...]
    cost: float | None
    seconds: float
    planner: str
    levels: tuple[LevelRecord, ...]
    validated: bool
    fell_back_flat: bool
    message: str = ""
    names: Mapping[str, str] = field(default_factory=dict, repr=False)
    shortened: int = 0

    @property
    def solved(self) -> bool:
        """Return whether a plan was found."""
        return self.status is PlannerStatus.SOLVED

    def step_json(self, action: GroundAction) -> dict[str, Any]:
        """Return one step as ``multihier plan --json`` writes it (names as the text spells)."""
        name = self.names.get(action.name, action.name)
        labels = [self.names.get(a, a) for a in action.args]
        return {
            "action": name,
            "args": list(action.args),
            "labels": labels,
            "performer": "robot",
            "pddl": "(" + " ".join([name, *labels]) + ")",
        }

    def to_json(self) -> dict[str, Any]:
        """Return the result as the JSON of ``multihier plan --json``, plus ``levels``."""
        return {
            "status": str(self.status),
            "plan": [self.step_json(a) for a in self.actions],
            "cost": self.cost,
            "seconds": round(self.seconds, 4),
            "planner": self.planner,
            "levels": [r.to_json() for r in self.levels],
            "validated": self.validated,
            "fell_back_flat": self.fell_back_flat,
            "shortened": self.shortened,
            "message": self.message,
        }


@dataclass(frozen=True)
class LevelOutcome:
    """How planning one level ended: its record, the last planner result (None: no call
    made), whether the problem was the whole level, and the text of the last problem."""

    record: LevelRecord
    result: PlannerResult | None
    whole: bool
    text: str = ""
