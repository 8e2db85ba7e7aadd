"""The records of the Taskography benchmark (:mod:`multihier.bench_taskography`): what is run
(:class:`DomainSample`), what one run measured (:class:`FlatRun`, :class:`HpwaRun` with its
:class:`LevelRun` levels, :class:`ProblemRun`), the summaries (:class:`TaskographySummary`,
:class:`DomainResult`, :class:`TaskographyResult` with its JSON), and the :class:`FlatCache`
that keeps flat runs between benchmark runs.

Flat runs are a property of the problem, the search, the cap and the machine, and take most
of the time of a run (up to the cap each). A :class:`FlatCache` (a JSON file) keeps them: a
flat run is reused when the problem's text, the search and the cap are the same, and is marked
``cached``, with the time it was measured.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from multihier.bench import BenchError
from multihier.planning.planners import DEFAULT_SEARCH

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


__all__ = [
    "DEFAULT_CAP",
    "DEFAULT_PER_DOMAIN",
    "DOMAINS",
    "LAMA_SEARCH",
    "SEARCHES",
    "DomainResult",
    "DomainSample",
    "FlatCache",
    "FlatRun",
    "HpwaRun",
    "LevelRun",
    "ProblemRun",
    "TaskographyResult",
    "TaskographySummary",
]
