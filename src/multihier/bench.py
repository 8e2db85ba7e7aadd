"""The benchmark of Fig. 3: flat planning against HPWA on generated buildings of growing size.

For each size a building is generated (:func:`~multihier.world.generate.generate_building`) and
a planning hierarchy built for it (:func:`~multihier.planning.construct.build_planning_hierarchy`);
both times are reported per size, apart from the tasks. The same tasks
(:func:`~multihier.world.generate.sample_tasks`: about a third behind locked doors) are then
planned by HPWA (:func:`~multihier.planning.hpwa.hpwa`) and flat
(:func:`~multihier.planning.hpwa.flat_plan`) with the same embedded planner. Flat planning is
skipped above ``flat_limit`` places (it takes minutes there) and marked as skipped.

What is measured for each run, in this process after one warm-up task (:func:`warm_up`: what
loads on first use is loaded once, as in a long-lived robot process):

- ``seconds``: the wall time of the call, translation included (building each level's problem,
  writing its PDDL text, validating the plan); ``planner_seconds``: the part spent in the
  embedded planner (the sum over every level and attempt); ``translation_seconds`` the rest;
- ``python_peak_bytes``: the peak of the Python heap (``tracemalloc``) of a second run of the
  same task in a forked process (tracing slows Python code down; a fork shares the world and
  traces this run alone; None when memory is not traced), and
  ``planner_peak_bytes``: the largest resident set of the planner processes (the run's
  descendants, summed over those alive; a translator run in this process is not among them),
  sampled every :data:`SAMPLE_SECONDS` (a process shorter than that may be missed: 0).
  ``getrusage(RUSAGE_CHILDREN).ru_maxrss`` cannot be used: a child started by fork (or
  vfork) and exec keeps its parent's high-water mark, so it reports the size of this process;
- ``cost`` (the navigation weight of the plan), ``steps``, ``success`` (solved and validated
  on the ground problem), and what HPWA had to do (levels, backtracking, fell back flat).

The **optimal cost** of a task is known when a plain Dijkstra over the navigation graph that
avoids locked doors costs as much as one that passes every door: the plan needs no key and no
plan can be cheaper. Otherwise it is None (n/a). Per size, :class:`SizeSummary` holds the
medians, among them flat / HPWA wall time and HPWA cost / optimal.

:func:`run_tuning` answers whether tuning the planning hierarchy on sample tasks
(:func:`~multihier.planning.construct.tune_planning_hierarchy`, the paper's [25]) pays off,
with HPWA's wall time as the cost. :func:`write_json` and :func:`plot_results` write the
results; the ``multihier bench`` command runs it all with a progress bar.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import multiprocessing
import os
import platform
import statistics
import sys
import threading
import time
import tracemalloc
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import psutil

from multihier.errors import MultihierError
from multihier.planning.construct import (
    build_planning_hierarchy,
    tune_planning_hierarchy,
    with_planning_hierarchy,
)
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import HPWAResult, flat_plan, hpwa
from multihier.planning.planners import Planner, get_planner
from multihier.planning.region import RegionCache
from multihier.world.generate import generate_building, sample_tasks
from multihier.world.world import World

DEFAULT_SIZES: tuple[int, ...] = (1000, 3000, 10000, 30000, 100000)
SAMPLE_SECONDS = 0.005
"""How often the planner processes' memory is sampled."""
GRACE_SECONDS = 60.0
"""How long past its timeout a run's process may take before it is killed."""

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
    """One run (HPWA or flat) of one task; see the module notes for each figure."""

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
    :meth:`~multihier.planning.construct.Tuning.gain` against the default (8, 8)."""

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


# -- the benchmark -------------------------------------------------------------------------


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


# -- one run, in a process of its own -----------------------------------------------------


def measure_run(
    world: World,
    goal: str,
    mode: str,
    planner: Planner,
    timeout: float,
    *,
    memory: bool = False,
    fork: bool = False,
    cold: bool = False,
) -> RunMeasure:
    """Plan ``goal`` in ``world`` by ``mode`` (``"hpwa"`` or ``"flat"``); returns its
    :class:`RunMeasure`. ``memory`` traces the Python heap; ``fork`` runs it in a forked
    process (killed, status ``killed``, should it outlive ``timeout`` by
    :data:`GRACE_SECONDS`), so that the heap traced is this run's alone; ``cold`` gives it a
    fresh region cache."""
    if mode not in ("hpwa", "flat"):
        raise BenchError(f"bench: unknown mode {mode!r} (hpwa or flat)")
    start = time.perf_counter()
    data: dict[str, Any] | None
    if fork:
        data, ended = _forked(world, goal, mode, planner, timeout, memory=memory, cold=cold)
    else:
        data = _run_once(world, goal, mode, planner, timeout, memory=memory, cold=cold)
        ended = None
    if data is None or "error" in data:
        message = data["error"] if data else f"the run's process ended (code {ended})"
        status = "error" if data else "killed"
        return RunMeasure(
            status, False, time.perf_counter() - start, 0.0, 0.0, None, 0, None, None,
            False, False, message,
        )  # fmt: skip
    levels = tuple(LevelMeasure(**lv) for lv in data.pop("levels"))
    return RunMeasure(**data, levels=levels)


def _forked(
    world: World,
    goal: str,
    mode: str,
    planner: Planner,
    timeout: float,
    *,
    memory: bool,
    cold: bool,
) -> tuple[dict[str, Any] | None, int | None]:
    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    process = ctx.Process(
        target=_worker,
        args=(send, world, goal, mode, planner, timeout),
        kwargs={"memory": memory, "cold": cold},
        daemon=True,
    )
    process.start()
    send.close()
    data: dict[str, Any] | None = None
    try:
        if receive.poll(timeout + GRACE_SECONDS):
            data = receive.recv()
    except EOFError:
        data = None
    finally:
        receive.close()
        if data is None and process.is_alive():
            process.kill()
        process.join()
    return data, process.exitcode


def _worker(send: Connection, *args: Any, memory: bool, cold: bool) -> None:
    try:
        send.send(_run_once(*args, memory=memory, cold=cold))
    finally:
        send.close()


def _run_once(
    world: World,
    goal: str,
    mode: str,
    planner: Planner,
    timeout: float,
    *,
    memory: bool,
    cold: bool,
) -> dict[str, Any]:
    """One run in this process: its figures as a dict, or ``{"error": ...}``."""
    try:
        if memory:
            tracemalloc.start()
        with _ChildMemory() as children:
            start = time.perf_counter()
            cache = RegionCache() if cold else None
            if mode == "hpwa":
                result = hpwa(world, goal, planner=planner, timeout=timeout, cache=cache)
            else:
                result = flat_plan(world, goal, planner=planner, timeout=timeout, cache=cache)
            seconds = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1] if memory else None
        return _row(result, seconds, peak, children.peak)
    except Exception as exc:  # reported with the run, the benchmark carries on
        return {"error": f"{type(exc).__name__}: {exc}"}
    finally:
        if memory:
            tracemalloc.stop()


class _ChildMemory:
    """Samples, in a thread, the summed resident set of this process's live descendants, read
    from ``/proc`` (``task/*/children`` and ``statm``; psutil where that is missing). A child
    not yet past its exec (this process's command line) is not counted."""

    def __init__(self, interval: float = SAMPLE_SECONDS) -> None:
        self.interval = interval
        self.peak = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._pid = os.getpid()
        self._cmdline = _read_proc(self._pid, "cmdline")
        self._proc = self._cmdline is not None and Path(f"/proc/{self._pid}/task").is_dir()
        self._page = os.sysconf("SC_PAGE_SIZE") if self._proc else 0

    def __enter__(self) -> _ChildMemory:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()

    def _loop(self) -> None:
        while not self._stop.wait(self.interval):
            total = self._sample_proc() if self._proc else _sample_psutil()
            self.peak = max(self.peak, total)

    def _sample_proc(self) -> int:
        total = 0
        stack = _proc_children(self._pid)
        while stack:
            pid = stack.pop()
            statm = _read_proc(pid, "statm")
            if statm is None or _read_proc(pid, "cmdline") == self._cmdline:
                continue
            total += int(statm.split()[1]) * self._page
            stack.extend(_proc_children(pid))
        return total


def _read_proc(pid: int, name: str) -> str | None:
    try:
        return Path(f"/proc/{pid}/{name}").read_text(encoding="utf-8", errors="replace")
    except (OSError, IndexError):
        return None


def _proc_children(pid: int) -> list[int]:
    out: list[int] = []
    try:
        tasks = list(Path(f"/proc/{pid}/task").iterdir())
    except OSError:
        return out
    for task in tasks:
        try:
            out.extend(int(w) for w in (task / "children").read_text().split())
        except OSError:
            continue
    return out


def _sample_psutil() -> int:
    me = psutil.Process()
    cmdline = me.cmdline()
    total = 0
    for child in me.children(recursive=True):
        try:
            if child.cmdline() != cmdline:
                total += child.memory_info().rss
        except psutil.Error:
            continue
    return total


def _row(result: HPWAResult, seconds: float, peak: int | None, rss: int) -> dict[str, Any]:
    planner_s = sum(r.planner_seconds for r in result.levels)
    return {
        "status": str(result.status),
        "success": result.solved and result.validated,
        "seconds": seconds,
        "planner_seconds": planner_s,
        "translation_seconds": max(seconds - planner_s, 0.0),
        "python_peak_bytes": peak,
        "planner_peak_bytes": rss,
        "cost": result.cost,
        "steps": len(result.plan) if result.plan is not None else None,
        "validated": result.validated,
        "fell_back_flat": result.fell_back_flat,
        "message": result.message,
        "levels": [
            {
                "level": r.level,
                "symbols": len(r.symbols),
                "facts": r.facts,
                "planner_seconds": r.planner_seconds,
                "attempts": r.attempts,
                "backtracking": tuple(r.backtracking),
            }
            for r in result.levels
        ],
    }


# -- the optimal cost ------------------------------------------------------------------------


def _dijkstra(world: World, goal: str, *, avoid_locked: bool) -> float | None:
    ground = world.model.ground
    locked: set[str] = set()
    if avoid_locked:
        locked = {v.id for v in ground if v.annotations.get("state") == "locked"}
    best = {world.robot: 0.0}
    queue = [(0.0, world.robot)]
    while queue:
        d, u = heapq.heappop(queue)
        if u == goal:
            return d
        if d > best.get(u, math.inf):
            continue
        for e in ground.out_edges(u):
            if e.type != "nav" or e.ter in locked:
                continue
            nd = d + e.weight
            if nd < best.get(e.ter, math.inf):
                best[e.ter] = nd
                heapq.heappush(queue, (nd, e.ter))
    return None


def optimal_cost(world: World, goal: str) -> tuple[bool, float | None]:
    """Whether reaching ``goal`` needs a key, and the optimal navigation cost (None: n/a).

    The optimum is known when the cheapest route avoiding locked doors costs as much as the
    cheapest route through every door (a lower bound for any plan)."""
    free = _dijkstra(world, goal, avoid_locked=False)
    keyless = _dijkstra(world, goal, avoid_locked=True)
    needs_key = keyless is None
    if keyless is None or free is None or not math.isclose(keyless, free, abs_tol=1e-9):
        return needs_key, None
    return needs_key, keyless


# -- tuning --------------------------------------------------------------------------------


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


# -- output ----------------------------------------------------------------------------------


def machine_info() -> dict[str, Any]:
    """The machine the benchmark runs on: Python, platform, processor, cores, load."""
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average": list(load) if load else None,
    }


def write_json(result: BenchResult, path: Path) -> None:
    """Write ``result`` as indented JSON to ``path`` (parent folders made)."""
    import json

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result.to_json(), indent=2) + "\n", encoding="utf-8")


def read_json(path: Path) -> BenchResult:
    """The :class:`BenchResult` that :func:`write_json` wrote to ``path`` (to plot it again)."""
    import json

    data = json.loads(path.read_text(encoding="utf-8"))

    def run(d: dict[str, Any] | None) -> RunMeasure | None:
        if d is None:
            return None
        levels = tuple(
            LevelMeasure(**{**lv, "backtracking": tuple(lv["backtracking"])}) for lv in d["levels"]
        )
        return RunMeasure(**{**d, "levels": levels})

    def size(d: dict[str, Any]) -> SizeMeasure:
        tasks = []
        for t in d["tasks"]:
            h = run(t["hpwa"])
            assert h is not None
            tasks.append(TaskMeasure(**{**t, "hpwa": h, "flat": run(t["flat"])}))
        summary = SizeSummary(**d["summary"])
        return SizeMeasure(
            **{**d, "levels": tuple(d["levels"]), "tasks": tuple(tasks), "summary": summary}
        )

    tuning = None
    if data.get("tuning") is not None:
        t = data["tuning"]
        candidates = tuple(
            CandidateMeasure(**{**c, "costs": tuple(c["costs"])}) for c in t["candidates"]
        )
        tuning = TuningMeasure(
            **{**t, "goals": tuple(t["goals"]), "candidates": candidates, "best": tuple(t["best"])}
        )
    config = BenchConfig(**{**data["config"], "sizes": tuple(data["config"]["sizes"])})
    return BenchResult(
        config,
        data["machine"],
        data["started"],
        tuple(size(d) for d in data["sizes"]),
        tuning,
        data["seconds"],
    )


@dataclass
class _Series:
    sizes: list[int] = field(default_factory=list)
    medians: list[float] = field(default_factory=list)
    points: list[tuple[int, float]] = field(default_factory=list)


def plot_results(result: BenchResult, path: Path) -> None:
    """Draw Fig. 3 as a PNG at ``path``: wall time per task against places, flat and HPWA
    (medians joined, each task a dot, log-log), and the planner's peak memory (median)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = {"flat": _Series(), "HPWA": _Series()}
    memory: dict[str, list[tuple[int, float]]] = {"flat": [], "HPWA": []}
    for s in result.sizes:
        for name, pick in (("HPWA", "hpwa"), ("flat", "flat")):
            runs = [getattr(t, pick) for t in s.tasks]
            done = [r for r in runs if r is not None and r.success]
            line = series[name]
            line.points += [(s.size, r.seconds) for r in done]
            if done:
                line.sizes.append(s.size)
                line.medians.append(statistics.median(r.seconds for r in done))
                peak = statistics.median(r.planner_peak_bytes for r in done) / 2**20
                memory[name].append((s.size, peak))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, colour in (("flat", "tab:red"), ("HPWA", "tab:blue")):
        line = series[name]
        if line.points:
            xs, ys = zip(*line.points, strict=True)
            left.scatter(xs, ys, color=colour, alpha=0.35, s=14)
        if line.sizes:
            left.plot(line.sizes, line.medians, "o-", color=colour, label=f"{name} (median)")
        if memory[name]:
            xs, ys = zip(*memory[name], strict=True)
            right.plot(xs, ys, "o-", color=colour, label=name)
    left.set(xscale="log", yscale="log", xlabel="places", ylabel="wall time per task (s)")
    left.set_title(f"Planning time, {result.config.planner}")
    right.set(xscale="log", xlabel="places", ylabel="planner peak RSS (MiB)")
    right.set_title("Planner memory (median run)")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)
