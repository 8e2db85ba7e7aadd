"""The runs of the Taskography benchmark (:mod:`multihier.bench_taskography`): finding the
problems, planning each three ways, and summarising.

A Taskography folder holds one sub-folder per domain, each with a ``domain.pddl`` and
problems ``problem<N>.pddl`` (:func:`find_domains`, :func:`find_problems`). From each domain a
sample of the first problems by number is taken (:func:`sample_domains`), and every problem of
it is planned three ways (:func:`run_problem`): flat Fast Downward with ``lama-first``
(``lama``), flat Fast Downward with the project's default search (``default``), and HPWA with
:func:`~multihier.planning.hpwa_pddl.solve_pddl`'s defaults (``hpwa``), each with the same cap
in seconds. Every plan is replayed on the full problem: ``valid``. :func:`summarise` gives the
counts and medians of a list of problems.
"""

from __future__ import annotations

import datetime
import os
import platform
import re
import statistics
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from multihier.bench import BenchError
from multihier.bench.taskography_records import (
    DEFAULT_CAP,
    SEARCHES,
    DomainResult,
    DomainSample,
    FlatCache,
    FlatRun,
    HpwaRun,
    LevelRun,
    ProblemRun,
    TaskographyResult,
    TaskographySummary,
)
from multihier.planning.hpwa_pddl import solve_pddl
from multihier.planning.planners import FastDownwardPlanner, GroundAction, PddlTask

# -- finding the problems --------------------------------------------------------------------


def _number(path: Path) -> int:
    found = re.search(r"(\d+)", path.stem)
    return int(found.group(1)) if found else 0


def _natural(name: str) -> tuple[Any, ...]:
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


def find_problems(folder: Path, count: int | None = None) -> tuple[Path, ...]:
    """Return the ``problem*.pddl`` files of ``folder`` by number, the first ``count`` (None:
    all)."""
    files = sorted(folder.glob("problem*.pddl"), key=lambda p: (_number(p), p.name))
    return tuple(files if count is None else files[:count])


def find_domains(folder: Path) -> tuple[str, ...]:
    """Return the names of the domain folders under ``folder`` (those with a ``domain.pddl``
    and a problem), in natural order; ``folder`` itself when it is such a folder (its name,
    ``""`` standing for it). Raises :class:`BenchError` when there is none."""
    if not folder.is_dir():
        raise BenchError(f"taskography: no folder {folder}")
    if (folder / "domain.pddl").is_file() and find_problems(folder, 1):
        return ("",)
    names = [
        sub.name
        for sub in folder.iterdir()
        if sub.is_dir() and (sub / "domain.pddl").is_file() and find_problems(sub, 1)
    ]
    if not names:
        raise BenchError(f"taskography: no domain folder (domain.pddl, problem*.pddl) in {folder}")
    return tuple(sorted(names, key=_natural))


def sample_domains(
    folder: Path, per_domain: int | None, domains: Sequence[str] | None = None
) -> tuple[DomainSample, ...]:
    """Return the sample to run: for each of ``domains`` (None: :func:`find_domains`), the
    first ``per_domain`` problems (None: every one). Raises :class:`BenchError` for a domain
    without a ``domain.pddl`` or a problem, or a ``per_domain`` below 1."""
    if per_domain is not None and per_domain < 1:
        raise BenchError(f"taskography: problems per domain must be at least 1, got {per_domain}")
    names = find_domains(folder) if domains is None else tuple(domains)
    samples = []
    for name in names:
        sub = folder / name if name else folder
        problems = find_problems(sub, per_domain)
        if not (sub / "domain.pddl").is_file() or not problems:
            raise BenchError(f"taskography: {sub} has no domain.pddl and problem*.pddl")
        samples.append(DomainSample(name or folder.name, sub / "domain.pddl", problems))
    return tuple(samples)


# -- the runs --------------------------------------------------------------------------------


def _valid(domain: str, problem: str, actions: tuple[GroundAction, ...]) -> bool:
    return PddlTask(domain, problem).replay((a.name, a.args) for a in actions) is None


def flat_run(search: str, domain: str, problem: str, cap: float) -> FlatRun:
    """Return one flat Fast Downward run with ``search`` on the PDDL text, killed after
    ``cap`` seconds."""
    planner = FastDownwardPlanner(search)
    start = time.perf_counter()
    result = planner.solve(domain, problem, cap)
    seconds = time.perf_counter() - start
    return FlatRun(
        str(result.status),
        round(seconds, 3),
        len(result.actions) if result.solved else None,
        result.solved and _valid(domain, problem, result.actions),
        measured_at=datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M"),
    )


def hpwa_run(domain: str, problem: str, cap: float, *, repeats: int = 1) -> HpwaRun:
    """Return an HPWA run (:func:`solve_pddl`, its defaults, ``timeout=cap``) on the PDDL
    text: the last of ``repeats`` runs, with the median of their seconds. Raises what
    :func:`solve_pddl` raises for malformed PDDL."""
    times: list[float] = []
    for _ in range(max(repeats, 1)):
        start = time.perf_counter()
        result = solve_pddl(domain, problem, timeout=cap)
        times.append(time.perf_counter() - start)
    seconds = statistics.median(times)
    levels = tuple(
        LevelRun(
            r.level, r.objects, len(r.symbols), round(r.planner_seconds, 3), tuple(r.backtracking)
        )
        for r in result.levels
    )
    return HpwaRun(
        str(result.status),
        round(seconds, 3),
        len(result.actions) if result.solved else None,
        result.solved and _valid(domain, problem, result.actions),
        result.fell_back_flat,
        levels,
    )


def run_problem(
    key: str,
    domain: str,
    problem: str,
    cap: float,
    *,
    flat: tuple[FlatRun, FlatRun] | None = None,
    cache: FlatCache | None = None,
    repeats: int = 1,
) -> ProblemRun:
    """Return the three runs of one problem named ``key``; ``flat`` (lama, default) are
    earlier flat runs to keep instead of running them again; else each flat run is read from
    ``cache`` when it holds it, and stored there when it is made; HPWA is run ``repeats``
    times (:func:`hpwa_run`)."""
    if flat is None:
        digest = FlatCache.digest(domain, problem)
        runs = []
        for name in ("lama", "default"):
            search = SEARCHES[name]
            found = cache.get(key, search, cap, digest) if cache is not None else None
            if found is None:
                found = flat_run(search, domain, problem, cap)
                if cache is not None:
                    cache.put(key, search, cap, digest, found)
            runs.append(found)
        flat = (runs[0], runs[1])
    hpwa = hpwa_run(domain, problem, cap, repeats=repeats)
    return ProblemRun(key, flat[0], flat[1], hpwa)


def run_taskography(
    samples: Iterable[DomainSample],
    cap: float = DEFAULT_CAP,
    *,
    earlier: Mapping[str, tuple[FlatRun, FlatRun]] | None = None,
    progress: Callable[[ProblemRun], None] | None = None,
    domain_done: Callable[[DomainResult], None] | None = None,
    machine: dict[str, Any] | None = None,
    cache: FlatCache | None = None,
    repeats: int = 1,
) -> TaskographyResult:
    """Run every problem of ``samples`` (:func:`run_problem`, ``cap`` seconds per run) and
    return the :class:`TaskographyResult`. ``earlier`` maps problem keys to flat runs to
    reuse (:func:`read_flat_runs`), ``cache`` keeps flat runs between runs; HPWA runs
    ``repeats`` times per problem; ``progress`` is called after each problem, ``domain_done``
    after each domain; ``machine`` defaults to this Python's version and the core count."""
    earlier = earlier or {}
    domains = []
    for sample in samples:
        domain = sample.domain.read_text(encoding="utf-8")
        rows = []
        for path in sample.problems:
            key = f"{sample.name}/{path.name}"
            problem = path.read_text(encoding="utf-8")
            row = run_problem(
                key, domain, problem, cap, flat=earlier.get(key), cache=cache, repeats=repeats
            )
            rows.append(row)
            if progress is not None:
                progress(row)
        done = DomainResult(sample.name, tuple(rows), summarise(rows))
        domains.append(done)
        if domain_done is not None:
            domain_done(done)
    every = [row for d in domains for row in d.rows]
    if machine is None:
        machine = {"python": platform.python_version(), "cpus": os.cpu_count()}
    return TaskographyResult(
        machine,
        cap,
        tuple(domains),
        summarise(every),
        hpwa_repeats=max(repeats, 1),
        flat_cache=str(cache.path) if cache is not None else "",
    )


def _median(values: Sequence[float]) -> float | None:
    return round(statistics.median(values), 3) if values else None


def summarise(rows: Sequence[ProblemRun]) -> TaskographySummary:
    """Return the :class:`TaskographySummary` of ``rows``."""

    def ratios(pick: Callable[[ProblemRun], FlatRun]) -> list[float]:
        return [
            pick(r).seconds / r.hpwa.seconds
            for r in rows
            if pick(r).status == "solved" and r.hpwa.status == "solved" and r.hpwa.seconds > 0
        ]

    comparable = [(r.lama.length, r.hpwa.length) for r in rows]
    pairs = [(lama, hpwa) for lama, hpwa in comparable if lama is not None and hpwa]
    median_hpwa = _median([r.hpwa.seconds for r in rows])
    median_lama = _median([r.lama.seconds for r in rows])
    return TaskographySummary(
        problems=len(rows),
        hpwa_solved=sum(1 for r in rows if r.hpwa.status == "solved"),
        hpwa_solved_valid=sum(1 for r in rows if r.hpwa.valid),
        lama_solved=sum(1 for r in rows if r.lama.status == "solved"),
        default_solved=sum(1 for r in rows if r.default.status == "solved"),
        median_hpwa_seconds=median_hpwa,
        median_lama_seconds=median_lama,
        median_default_seconds=_median([r.default.seconds for r in rows]),
        median_ratio_lama_over_hpwa=_median(ratios(lambda r: r.lama)),
        median_ratio_default_over_hpwa=_median(ratios(lambda r: r.default)),
        hpwa_no_longer_than_lama=sum(1 for lama, hpwa in pairs if hpwa <= lama),
        comparable_lengths=len(pairs),
        unsolved_by_lama_in_cap=tuple(r.problem for r in rows if r.lama.status != "solved"),
        median_lama_over_median_hpwa=(
            round(median_lama / median_hpwa, 3) if median_lama and median_hpwa else None
        ),
        flat_runs_cached=sum(int(r.lama.cached) + int(r.default.cached) for r in rows),
    )


__all__ = [
    "find_domains",
    "find_problems",
    "flat_run",
    "hpwa_run",
    "run_problem",
    "run_taskography",
    "sample_domains",
    "summarise",
]
