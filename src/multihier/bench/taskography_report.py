"""Reading and showing Taskography results (:mod:`multihier.bench_taskography`): the JSON
report (:func:`write_json`, and :func:`read_flat_runs` to reuse its flat runs) and the lines of
the console table.
"""

from __future__ import annotations

import json
from pathlib import Path

from multihier.bench import BenchError
from multihier.bench.taskography_records import (
    DomainResult,
    FlatRun,
    ProblemRun,
    TaskographyResult,
    TaskographySummary,
)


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


__all__ = [
    "domain_line",
    "flat_line",
    "read_flat_runs",
    "table_header",
    "table_row",
    "total_line",
    "write_json",
]
