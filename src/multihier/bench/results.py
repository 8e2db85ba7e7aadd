"""The records of the Fig. 3 benchmark: what to run and what each run, task and size measured.

:class:`BenchConfig` says what to run; a :class:`BenchResult` holds, per building size, a
:class:`SizeMeasure` with its tasks (:class:`TaskMeasure`: an HPWA and a flat
:class:`RunMeasure`, each with the :class:`LevelMeasure` of the levels HPWA planned) and their
medians (:func:`summarise` gives the :class:`SizeSummary`); the tuning is a
:class:`TuningMeasure`. Every record is a frozen dataclass, so that a result is JSON as it is
(:meth:`BenchResult.to_json`) and reads back equal (:func:`multihier.bench.output.read_json`).
"""

from __future__ import annotations

import dataclasses
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from multihier.errors import MultihierError

DEFAULT_SIZES: tuple[int, ...] = (1000, 3000, 10000, 30000, 100000)

Progress = Callable[[str], None]
"""Called once after each step (a size prepared, a run done) with what was done."""


class BenchError(MultihierError):
    """The benchmark cannot run as configured (a size out of range, no task...)."""


@dataclass(frozen=True)
class BenchConfig:
    """What to run: building sizes (places), tasks per size, the embedded planner, the size
    above which flat planning is skipped, the timeout of one run (s), the seed of the buildings
    and tasks, whether the Python heap is traced (``tracemalloc``) and whether runs start
    cold."""

    sizes: tuple[int, ...] = DEFAULT_SIZES
    tasks: int = 5
    planner: str = "fast-downward"
    flat_limit: int = 10000
    timeout: float = 120.0
    seed: int = 0
    memory: bool = True
    cold: bool = False
    """Give each run a fresh region cache (:class:`~multihier.planning.region.RegionCache`):
    every task pays what the default cache otherwise keeps between the tasks of a world."""


@dataclass(frozen=True)
class LevelMeasure:
    """One level HPWA planned: its index, symbols kept, initial facts, planner seconds,
    planner calls and the backtracking it needed."""

    level: int
    symbols: int
    facts: int
    planner_seconds: float
    attempts: int
    backtracking: tuple[str, ...]


@dataclass(frozen=True)
class RunMeasure:
    """One run (HPWA or flat) of one task; see :mod:`multihier.bench.measure` for each
    figure."""

    status: str
    success: bool
    seconds: float
    planner_seconds: float
    translation_seconds: float
    python_peak_bytes: int | None
    planner_peak_bytes: int
    cost: float | None
    steps: int | None
    validated: bool
    fell_back_flat: bool
    message: str
    levels: tuple[LevelMeasure, ...] = ()


@dataclass(frozen=True)
class TaskMeasure:
    """One task of one size: the goal place, whether reaching it needs a key, the optimal
    cost (None: n/a), the HPWA run, and the flat run (None when ``flat_skipped``)."""

    goal: str
    needs_key: bool
    optimal_cost: float | None
    hpwa: RunMeasure
    flat: RunMeasure | None
    flat_skipped: bool


@dataclass(frozen=True)
class SizeSummary:
    """The medians over the tasks of one size (None where no task gives a value)."""

    hpwa_solved: int
    flat_solved: int | None
    hpwa_median_seconds: float | None
    hpwa_median_planner_seconds: float | None
    flat_median_seconds: float | None
    median_flat_over_hpwa: float | None
    """Median over the tasks both solved of flat seconds / HPWA seconds."""
    median_hpwa_cost_over_optimal: float | None
    median_flat_cost_over_optimal: float | None
    tasks_with_optimal: int
    hpwa_max_planner_peak_bytes: int
    flat_max_planner_peak_bytes: int | None


@dataclass(frozen=True)
class SizeMeasure:
    """One building size: the places asked for, the ground's vertices and edges, the
    symbols of each level of the planning hierarchy, the seconds to generate the world and
    to build the hierarchy (not part of any task), the tasks and their summary."""

    size: int
    vertices: int
    edges: int
    levels: tuple[int, ...]
    generate_seconds: float
    hierarchy_seconds: float
    flat_skipped: bool
    load_average: float | None
    """The machine's 1-minute load average when the size's tasks began."""
    tasks: tuple[TaskMeasure, ...]
    summary: SizeSummary


@dataclass(frozen=True)
class CandidateMeasure:
    """One parameterisation tried by the tuning: its cost (mean HPWA seconds), per task."""

    max_children: int
    top_size: int
    height: int
    cost: float
    costs: tuple[float, ...]


@dataclass(frozen=True)
class TuningMeasure:
    """The tuning of the planning hierarchy on sample tasks of one building; ``gain`` is
    :meth:`~multihier.planning.tuning.Tuning.gain` against the default (8, 8)."""

    places: int
    goals: tuple[str, ...]
    candidates: tuple[CandidateMeasure, ...]
    best: tuple[int, int]
    gain: float | None
    seconds: float


@dataclass(frozen=True)
class BenchResult:
    """Everything one benchmark run measured, with the machine it ran on."""

    config: BenchConfig
    machine: dict[str, Any]
    started: str
    sizes: tuple[SizeMeasure, ...]
    tuning: TuningMeasure | None = None
    seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """The result as JSON-ready data (every dataclass as a dict)."""
        return dataclasses.asdict(self)


def _median(values: Sequence[float]) -> float | None:
    return statistics.median(values) if values else None


def summarise(tasks: Sequence[TaskMeasure]) -> SizeSummary:
    """The medians over ``tasks`` (see :class:`SizeSummary`)."""
    hp = [t.hpwa for t in tasks]
    flats = [t.flat for t in tasks if t.flat is not None]
    ratios = [
        t.flat.seconds / t.hpwa.seconds
        for t in tasks
        if t.flat is not None and t.flat.success and t.hpwa.success and t.hpwa.seconds > 0
    ]

    def over_optimal(pick: Callable[[TaskMeasure], RunMeasure | None]) -> list[float]:
        out = []
        for t in tasks:
            run = pick(t)
            if run is not None and run.success and run.cost is not None and t.optimal_cost:
                out.append(run.cost / t.optimal_cost)
        return out

    return SizeSummary(
        hpwa_solved=sum(r.success for r in hp),
        flat_solved=sum(r.success for r in flats) if flats else None,
        hpwa_median_seconds=_median([r.seconds for r in hp]),
        hpwa_median_planner_seconds=_median([r.planner_seconds for r in hp]),
        flat_median_seconds=_median([r.seconds for r in flats]),
        median_flat_over_hpwa=_median(ratios),
        median_hpwa_cost_over_optimal=_median(over_optimal(lambda t: t.hpwa)),
        median_flat_cost_over_optimal=_median(over_optimal(lambda t: t.flat)),
        tasks_with_optimal=sum(t.optimal_cost is not None for t in tasks),
        hpwa_max_planner_peak_bytes=max((r.planner_peak_bytes for r in hp), default=0),
        flat_max_planner_peak_bytes=(max(r.planner_peak_bytes for r in flats) if flats else None),
    )
