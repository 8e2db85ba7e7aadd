"""Flat Fast Downward against HPWA (:func:`~multihier.planning.hpwa_pddl.solve_pddl`) on the
Taskography problems.

A Taskography folder holds one sub-folder per domain, each with a ``domain.pddl`` and
problems ``problem<N>.pddl`` (:func:`find_domains`, :func:`find_problems`). From each domain a
sample of the first problems by number is taken (:func:`sample_domains`), and every problem of
it is planned three ways (:func:`run_problem`): flat Fast Downward with ``lama-first``
(``lama``), flat Fast Downward with the project's default search
(:data:`~multihier.planning.planners.DEFAULT_SEARCH`, ``default``), and HPWA with
:func:`solve_pddl`'s defaults (``hpwa``), each with the same cap in seconds.

Wall times include everything: for a flat run the planner call with its translation, for HPWA
reading the PDDL, building the graph and hierarchy, every planner call and the validation.
Every plan is replayed on the full problem (:meth:`PddlTask.replay`): ``valid``. Seconds are
rounded to milliseconds. Per domain and over all of them, :func:`summarise` gives the solved and
valid counts, the median wall times, the median ratio flat / HPWA over the problems both solved,
and how many HPWA plans are no longer than lama-first's.

:meth:`TaskographyResult.to_json` is the JSON of ``benchmarks/taskography.py`` and of the
``taskography.json`` that ``multihier bench --taskography DIR`` writes; :func:`read_flat_runs`
reads the flat runs of such a file back, to run HPWA again without them.

Flat runs are a property of the problem, the search, the cap and the machine, and take most
of the time of a run (up to the cap each). A :class:`FlatCache` (a JSON file, by default
``out/taskography-flat.json`` for the script) keeps them between runs: a flat run is reused
when the problem's text, the search and the cap are the same, and is marked ``cached`` in the
report (a ``*`` in the table), with the times it was measured. HPWA is always run again; with
``repeats`` above 1 its seconds are the median of that many runs.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import os
import platform
import re
import statistics
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from multihier.bench import BenchError
from multihier.planning.hpwa_pddl import solve_pddl
from multihier.planning.planners import (
    DEFAULT_SEARCH,
    FastDownwardPlanner,
    GroundAction,
    PddlTask,
)

DOMAINS: tuple[str, ...] = (
    "taskographyv2tiny1",
    "taskographyv2tiny10",
    "taskographyv2medium1",
    "taskographyv3tiny10bagslots3",
)
"""The four domains of the shared Taskography folder, in the order they are reported."""

LAMA_SEARCH = "lama-first"
SEARCHES: Mapping[str, str] = {"lama": LAMA_SEARCH, "default": DEFAULT_SEARCH}
"""The two flat runs of each problem: their key in a row and Fast Downward's search."""

DEFAULT_PER_DOMAIN = 5
DEFAULT_CAP = 120.0


@dataclass(frozen=True)
class DomainSample:
    """One domain to run: its name (the folder's), its ``domain.pddl`` and the problems."""

    name: str
    domain: Path
    problems: tuple[Path, ...]


@dataclass(frozen=True)
class FlatRun:
    """One flat Fast Downward run: status, wall seconds, plan length (None: unsolved),
    whether the plan replays on the problem, and whether the run was read from a
    :class:`FlatCache` (measured earlier, ``measured_at``, UTC) rather than made now."""

    status: str
    seconds: float
    length: int | None
    valid: bool
    cached: bool = False
    measured_at: str = ""


@dataclass(frozen=True)
class LevelRun:
    """One level HPWA planned: its index, the objects of its problem, the symbols kept, the
    planner's seconds and the backtracking it needed."""

    level: int
    objects: int
    symbols: int
    planner_seconds: float
    backtracking: tuple[str, ...]


@dataclass(frozen=True)
class HpwaRun:
    """One HPWA run: as :class:`FlatRun`, with whether it fell back to flat planning and the
    levels planned (top first)."""

    status: str
    seconds: float
    length: int | None
    valid: bool
    fell_back_flat: bool
    levels: tuple[LevelRun, ...]

    @property
    def ground_objects(self) -> int | None:
        """Return the objects of the ground problem HPWA planned (None: no level planned)."""
        return self.levels[-1].objects if self.levels else None


@dataclass(frozen=True)
class ProblemRun:
    """One problem (``<domain>/<file>``) planned the three ways."""

    problem: str
    lama: FlatRun
    default: FlatRun
    hpwa: HpwaRun


@dataclass(frozen=True)
class TaskographySummary:
    """The counts and medians over a list of problems (None where no problem gives a value).

    The ratios are medians over the problems both runs solved of flat seconds / HPWA seconds;
    ``median_lama_over_median_hpwa`` is the median lama-first seconds over the median HPWA
    seconds; ``hpwa_no_longer_than_lama`` counts, among the ``comparable_lengths`` problems
    both solved, those where HPWA's plan has at most as many steps as lama-first's;
    ``flat_runs_cached`` how many flat runs came from the cache."""

    problems: int
    hpwa_solved: int
    hpwa_solved_valid: int
    lama_solved: int
    default_solved: int
    median_hpwa_seconds: float | None
    median_lama_seconds: float | None
    median_default_seconds: float | None
    median_ratio_lama_over_hpwa: float | None
    median_ratio_default_over_hpwa: float | None
    hpwa_no_longer_than_lama: int
    comparable_lengths: int
    unsolved_by_lama_in_cap: tuple[str, ...]
    median_lama_over_median_hpwa: float | None = None
    flat_runs_cached: int = 0


@dataclass(frozen=True)
class DomainResult:
    """One domain: its name, one row per problem and their summary."""

    name: str
    rows: tuple[ProblemRun, ...]
    summary: TaskographySummary


@dataclass(frozen=True)
class TaskographyResult:
    """Everything one run measured: the machine, the cap (s), the searches, each domain and
    the summary over every problem."""

    machine: dict[str, Any]
    cap_seconds: float
    domains: tuple[DomainResult, ...]
    summary: TaskographySummary
    searches: Mapping[str, str] = dataclasses.field(default_factory=lambda: dict(SEARCHES))
    hpwa_repeats: int = 1
    flat_cache: str = ""

    def to_json(self) -> dict[str, Any]:
        """Return the result as JSON-ready data: ``machine``, ``cap_seconds``, ``searches``,
        ``hpwa_repeats``, ``flat_cache`` (the cache file, ``""`` for none), ``domains`` (name
        to ``rows`` and ``summary``) and ``summary``."""
        return {
            "machine": dict(self.machine),
            "cap_seconds": self.cap_seconds,
            "searches": dict(self.searches),
            "hpwa_repeats": self.hpwa_repeats,
            "flat_cache": self.flat_cache,
            "domains": {
                d.name: {
                    "rows": [dataclasses.asdict(r) for r in d.rows],
                    "summary": dataclasses.asdict(d.summary),
                }
                for d in self.domains
            },
            "summary": dataclasses.asdict(self.summary),
        }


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


# -- the flat cache --------------------------------------------------------------------------


class FlatCache:
    """Flat runs kept in a JSON file between benchmark runs, keyed by the problem's key, the
    search and the cap, and checked against a digest of the domain and problem text."""

    NOTE = (
        "Flat Fast Downward runs of benchmarks/taskography.py, reused while the problem text, "
        "search and cap are the same; delete this file to measure them again."
    )

    def __init__(self, path: Path) -> None:
        self.path = path
        self._entries: dict[str, dict[str, Any]] = {}
        if path.is_file():
            try:
                data = json.loads(path.read_text(encoding="utf-8"))
                self._entries = dict(data["entries"])
            except (OSError, ValueError, KeyError, TypeError) as exc:
                raise BenchError(f"taskography: {path} is not a flat-run cache ({exc})") from exc

    def __len__(self) -> int:
        return len(self._entries)

    @staticmethod
    def _key(key: str, search: str, cap: float) -> str:
        return f"{key}|{search}|{cap:g}"

    @staticmethod
    def digest(domain: str, problem: str) -> str:
        """Return the digest of a domain and problem text that an entry is checked against."""
        return hashlib.sha256((domain + "\0" + problem).encode("utf-8")).hexdigest()[:16]

    def get(self, key: str, search: str, cap: float, digest: str) -> FlatRun | None:
        """Return the cached run of ``key`` with ``search`` and ``cap`` (marked ``cached``),
        None when there is none for this text."""
        entry = self._entries.get(self._key(key, search, cap))
        if entry is None or entry.get("digest") != digest:
            return None
        try:
            run = FlatRun(**entry["run"])
        except TypeError:
            return None
        return dataclasses.replace(run, cached=True)

    def put(self, key: str, search: str, cap: float, digest: str, run: FlatRun) -> None:
        """Store ``run`` and write the file (parent folders made)."""
        stamp = run.measured_at or datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")
        stored = dataclasses.replace(run, cached=False, measured_at=stamp)
        self._entries[self._key(key, search, cap)] = {
            "digest": digest,
            "run": dataclasses.asdict(stored),
        }
        self.path.parent.mkdir(parents=True, exist_ok=True)
        data = {"note": self.NOTE, "entries": self._entries}
        self.path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")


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


# -- reading and showing ---------------------------------------------------------------------


def read_flat_runs(path: Path) -> dict[str, tuple[FlatRun, FlatRun]]:
    """Return the flat runs (lama, default) of every problem of a JSON report written from
    :meth:`TaskographyResult.to_json`, by problem key. Raises :class:`BenchError` for a file
    that cannot be read as one."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return {
            row["problem"]: (FlatRun(**row["lama"]), FlatRun(**row["default"]))
            for part in data["domains"].values()
            for row in part["rows"]
        }
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise BenchError(f"taskography: {path} is not a Taskography report ({exc})") from exc


def write_json(result: TaskographyResult, path: Path) -> None:
    """Write ``result`` as indented JSON to ``path`` (parent folders made)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result.to_json(), indent=2) + "\n", encoding="utf-8")


def table_header() -> str:
    """Return the header line of the per-problem table (:func:`table_row`)."""
    head = f"{'problem':<40} {'lama s':>7} {'len':>4} {'dflt s':>7} {'hpwa s':>7} {'len':>4} "
    return head + f"{'ok':>3} {'ratio':>6}  ground objects"


def table_row(row: ProblemRun) -> str:
    """Return one problem's line: flat seconds and lengths (``*``: from the cache), HPWA's,
    whether HPWA's plan is valid, lama / HPWA seconds, the objects of the (largest) ground
    problem (``(flat)`` when HPWA fell back to flat planning)."""
    lama, default, hpwa = row.lama, row.default, row.hpwa
    ratio = lama.seconds / hpwa.seconds if hpwa.seconds else float("nan")
    ground = "-" if hpwa.ground_objects is None else str(hpwa.ground_objects)
    flat = " (flat)" if hpwa.fell_back_flat else ""
    lama_s = f"{lama.seconds:.2f}" + ("*" if lama.cached else "")
    default_s = f"{default.seconds:.2f}" + ("*" if default.cached else "")
    return (
        f"{row.problem:<40} {lama_s:>7} {lama.length or '-':>4} "
        f"{default_s:>7} {hpwa.seconds:>7.2f} {hpwa.length or '-':>4} "
        f"{'yes' if hpwa.valid else 'NO':>3} {ratio:>6.1f}  {ground}{flat}"
    )


def domain_line(domain: DomainResult) -> str:
    """Return the one-line summary of a domain."""
    s = domain.summary
    return (
        f"  {domain.name}: HPWA valid {s.hpwa_solved_valid}/{s.problems}, median wall HPWA "
        f"{s.median_hpwa_seconds} s, lama {s.median_lama_seconds} s "
        f"({s.median_lama_over_median_hpwa}x); median flat "
        f"lama/HPWA {s.median_ratio_lama_over_hpwa}x, default/HPWA "
        f"{s.median_ratio_default_over_hpwa}x, no longer than lama "
        f"{s.hpwa_no_longer_than_lama}/{s.comparable_lengths}"
    )


def flat_line(result: TaskographyResult) -> str:
    """Return the line that says where the flat runs come from (measured now or cached)."""
    rows = [r for d in result.domains for r in d.rows]
    runs = [f for r in rows for f in (r.lama, r.default)]
    cached = [f for f in runs if f.cached]
    if not cached:
        return f"flat runs: {len(runs)} measured in this run"
    stamps = sorted({f.measured_at for f in cached if f.measured_at})
    when = f", measured {stamps[0]} to {stamps[-1]} UTC" if stamps else ""
    return (
        f"flat runs: {len(runs) - len(cached)} measured in this run, {len(cached)} (*) from "
        f"the cache {result.flat_cache}{when}; HPWA measured in this run"
        f" (median of {result.hpwa_repeats})"
    )


def total_line(summary: TaskographySummary) -> str:
    """Return the one-line summary over every problem."""
    s = summary
    return (
        f"all: HPWA valid {s.hpwa_solved_valid}/{s.problems}, median wall HPWA "
        f"{s.median_hpwa_seconds} s, lama {s.median_lama_seconds} s "
        f"({s.median_lama_over_median_hpwa}x); median ratio "
        f"lama/HPWA {s.median_ratio_lama_over_hpwa}x, default/HPWA "
        f"{s.median_ratio_default_over_hpwa}x; no longer than lama "
        f"{s.hpwa_no_longer_than_lama}/{s.comparable_lengths}"
    )
