"""The runs of the Fig. 3 benchmark: buildings of growing size, their tasks, and the tuning.

For each size a building is generated (:func:`~multihier.world.generate.generate_building`) and
a planning hierarchy built for it (:func:`~multihier.planning.construct.build_planning_hierarchy`);
both times are reported per size, apart from the tasks. The same tasks
(:func:`~multihier.world.generate.sample_tasks`: about a third behind locked doors) are then
planned by HPWA (:func:`~multihier.planning.hpwa.hpwa`) and flat
(:func:`~multihier.planning.hpwa.flat_plan`) with the same embedded planner, each run measured
by :func:`~multihier.bench.measure.measure_run`. Flat planning is skipped above ``flat_limit``
places (it takes minutes there) and marked as skipped.

:func:`run_tuning` answers whether tuning the planning hierarchy on sample tasks
(:func:`~multihier.planning.tuning.tune_planning_hierarchy`, the paper's [25]) pays off,
with HPWA's wall time as the cost.
"""

from __future__ import annotations

import dataclasses
import os
import time
from datetime import UTC, datetime
from typing import Any

from multihier.bench.measure import measure_run
from multihier.bench.optimal import optimal_cost
from multihier.bench.output import machine_info
from multihier.bench.results import (
    BenchConfig,
    BenchError,
    BenchResult,
    CandidateMeasure,
    Progress,
    RunMeasure,
    SizeMeasure,
    TaskMeasure,
    TuningMeasure,
    summarise,
)
from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import hpwa
from multihier.planning.planners import Planner, get_planner
from multihier.planning.tuning import tune_planning_hierarchy
from multihier.world.generate import generate_building, sample_tasks
from multihier.world.world import World


def bench_steps(config: BenchConfig) -> int:
    """How many times :func:`run_bench` calls its progress callback for ``config``."""
    total = 0
    for size in config.sizes:
        runs = 2 if size <= config.flat_limit else 1
        total += 1 + config.tasks * runs
    return total


def run_bench(config: BenchConfig, progress: Progress | None = None) -> BenchResult:
    """Run the benchmark of ``config``; returns a :class:`BenchResult`.

    Raises :class:`BenchError` for no size or no task, the generator's error for a size out
    of range and :class:`~multihier.errors.UnknownSymbolError` for an unknown planner.
    """
    if not config.sizes:
        raise BenchError("bench: no building size to run")
    if config.tasks < 1:
        raise BenchError(f"bench: tasks must be at least 1, got {config.tasks}")
    planner = get_planner(config.planner)
    warm_up(planner, config.seed)
    start = time.perf_counter()
    started = datetime.now(UTC).isoformat(timespec="seconds")
    sizes = tuple(_run_size(size, config, planner, progress) for size in config.sizes)
    return BenchResult(config, machine_info(), started, sizes, seconds=time.perf_counter() - start)


def prepare_world(size: int, seed: int) -> tuple[World, float, float]:
    """A generated building of ``size`` places with its planning hierarchy; returns the world,
    the seconds to generate it and the seconds to build the hierarchy."""
    t0 = time.perf_counter()
    world = generate_building(size, seed)
    t1 = time.perf_counter()
    hierarchy = build_planning_hierarchy(world.model.ground)
    world = with_planning_hierarchy(world, hierarchy)
    return world, t1 - t0, time.perf_counter() - t1


def _run_size(
    size: int, config: BenchConfig, planner: Planner, progress: Progress | None
) -> SizeMeasure:
    world, generate_s, hierarchy_s = prepare_world(size, config.seed)
    levels = tuple(len(g) for g in world.model.hierarchy("planning").levels)
    resolve_domain(world)  # parsed once here, shared by the forked runs
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    if progress is not None:
        progress(f"{size} places: world and hierarchy ready")
    skip_flat = size > config.flat_limit
    tasks = []
    for goal in sample_tasks(world, config.tasks, config.seed):
        h = _timed_and_traced(world, goal, "hpwa", planner, config)
        if progress is not None:
            progress(f"{size} places: HPWA to {goal} {h.status} in {h.seconds:.2f} s")
        f = None
        if not skip_flat:
            f = _timed_and_traced(world, goal, "flat", planner, config)
            if progress is not None:
                progress(f"{size} places: flat to {goal} {f.status} in {f.seconds:.2f} s")
        needs_key, optimal = optimal_cost(world, goal)
        tasks.append(TaskMeasure(goal, needs_key, optimal, h, f, skip_flat))
    ground = world.model.ground
    return SizeMeasure(
        size=size,
        vertices=len(ground),
        edges=len(ground.edges),
        levels=levels,
        generate_seconds=generate_s,
        hierarchy_seconds=hierarchy_s,
        flat_skipped=skip_flat,
        load_average=load,
        tasks=tuple(tasks),
        summary=summarise(tasks),
    )


def _timed_and_traced(
    world: World, goal: str, mode: str, planner: Planner, config: BenchConfig
) -> RunMeasure:
    """A run timed in this process without tracemalloc and, when ``config.memory``, the
    Python peak of a second, traced run of the same task in a forked process."""
    timed = measure_run(world, goal, mode, planner, config.timeout, cold=config.cold)
    if not config.memory:
        return timed
    traced = measure_run(
        world, goal, mode, planner, config.timeout, memory=True, fork=True, cold=config.cold
    )
    return dataclasses.replace(timed, python_peak_bytes=traced.python_peak_bytes)


def warm_up(planner: Planner, seed: int = 0) -> None:
    """Plan one task on a small building in this process, so that what the planner and HPWA
    load on first use (the domain, a translator module) is loaded before runs are forked."""
    world, _, _ = prepare_world(100, seed)
    for goal in sample_tasks(world, 1, seed):
        hpwa(world, goal, planner=planner, timeout=60.0)


def run_tuning(
    places: int = 10000,
    tasks: int = 3,
    *,
    planner: str = "fast-downward",
    seed: int = 0,
    timeout: float = 60.0,
    progress: Progress | None = None,
) -> TuningMeasure:
    """Tune the planning hierarchy of a ``places`` building on ``tasks`` sample tasks with
    HPWA's wall time as the cost (a failed task costs twice ``timeout``); returns a
    :class:`TuningMeasure` with each candidate's cost and the gain over the default."""
    start = time.perf_counter()
    world = generate_building(places, seed)
    goals = sample_tasks(world, tasks, seed + 1)
    engine = get_planner(planner)
    warm_up(engine, seed)
    resolve_domain(world)

    def cost(hierarchy: Any, goal: str) -> float:
        planned = with_planning_hierarchy(world, hierarchy)
        run = measure_run(planned, goal, "hpwa", engine, timeout)
        if progress is not None:
            progress(f"tuning {places} places: {goal} {run.status} in {run.seconds:.2f} s")
        return run.seconds if run.success else 2 * timeout

    tuning = tune_planning_hierarchy(world.model.ground, goals, cost)
    candidates = tuple(
        CandidateMeasure(s.max_children, s.top_size, s.height, s.cost, s.costs)
        for s in tuning.scores
    )
    best = (tuning.best.max_children, tuning.best.top_size)
    return TuningMeasure(
        places, tuple(goals), candidates, best, tuning.gain(), time.perf_counter() - start
    )
