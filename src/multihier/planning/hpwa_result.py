"""The outcome of an HPWA run (:func:`~multihier.planning.hpwa.hpwa`, Sec. II-B): how it
ended (:class:`HPWAStatus`), one :class:`LevelRecord` per level planned, and the
:class:`HPWAResult` that holds them with the plan."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from multihier.planning.plan import Plan

__all__ = ["HPWAResult", "HPWAStatus", "LevelRecord"]


class HPWAStatus(StrEnum):
    """How an HPWA run ended."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True)
class LevelRecord:
    """One level planned: its index, the level's symbols the problem was built over, the
    number of initial facts, the planner's seconds (all attempts), the level's plan (over the
    level's vertex ids), the backtracking used to get it (``widen:1``, ``widen:2``,
    ``isolate:<vertex ids>``, ``replan-above``, ``whole-level``, ``flat``) and the number of
    planner calls."""

    level: int
    symbols: frozenset[str]
    facts: int
    planner_seconds: float
    plan: Plan
    backtracking: tuple[str, ...] = ()
    attempts: int = 1


@dataclass(frozen=True)
class HPWAResult:
    """The outcome of :func:`hpwa` or :func:`flat_plan`.

    ``plan`` is over vertex ids of ``level`` (the ground at level 0; None unless solved);
    ``levels`` one record per level planned, top first; ``cost`` the sum of the navigation
    weights the plan's moves cost (of the ground edges for a ground plan, of the level's
    superedges for an abstract one); ``seconds`` the wall time, translation included;
    ``validated`` whether the plan was simulated on the ground problem and held (abstract plans
    are not); ``fell_back_flat`` whether the ground was planned in one go as a last resort;
    ``message`` says why a run failed or what it had to do; ``keep`` is the region planned
    over, as its ground vertices (None: the whole ground), and ``isolated`` the vertices HPWA
    made symbols of their own at every level to get the plan (blocking doors; the plan's
    symbols are those of the hierarchy restricted to ``keep`` with them isolated:
    :func:`~multihier.planning.region.region`).
    """

    status: HPWAStatus
    plan: Plan | None
    levels: tuple[LevelRecord, ...]
    cost: float | None
    seconds: float
    planner: str
    validated: bool
    fell_back_flat: bool
    message: str = ""
    level: int = 0
    hierarchy: str | None = None
    keep: frozenset[str] | None = None
    isolated: frozenset[str] = frozenset()

    @property
    def solved(self) -> bool:
        """Whether a plan was found."""
        return self.status is HPWAStatus.SOLVED
