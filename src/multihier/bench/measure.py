"""One run of the Fig. 3 benchmark, timed, and traced in a process of its own.

What is measured for each run, in this process after one warm-up task
(:func:`~multihier.bench.fig3.warm_up`: what loads on first use is loaded once, as in a
long-lived robot process):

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
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
import tracemalloc
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import psutil

from multihier.bench.results import BenchError, LevelMeasure, RunMeasure
from multihier.planning.hpwa import HPWAResult, flat_plan, hpwa
from multihier.planning.planners import Planner
from multihier.planning.region import RegionCache
from multihier.world.world import World

SAMPLE_SECONDS = 0.005
"""How often the planner processes' memory is sampled."""
GRACE_SECONDS = 60.0
"""How long past its timeout a run's process may take before it is killed."""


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
