"""Flat Fast Downward against HPWA (`multihier solve`) on the Taskography problems.

For each of the four domains in ``../shared/benchmarks/taskography/`` (or ``--data``), the
first ``--per-domain`` problems (``--all``: every one) are planned three ways: flat Fast
Downward with ``lama-first``, flat Fast Downward with the project's default search
(``DEFAULT_SEARCH``), and :func:`~multihier.planning.hpwa_pddl.solve_pddl` with its defaults.
Wall times include everything: for flat runs the planner process with its translation, for
HPWA reading the PDDL, building the graph and hierarchy, every planner call and the
validation. Every plan is replayed on the full problem (:meth:`PddlTask.replay`).

Prints a table per problem and a summary per domain (median ratio flat / HPWA, plans no longer
than lama-first's) and writes everything as JSON (``--json``, default out/taskography.json).

Flat runs are cached between runs in ``--flat-cache`` (default out/taskography-flat.json):
a flat run of the same problem text, search and cap is read from there instead of measured
again, marked ``*`` in the table and ``cached`` in the JSON, and the output says how many
came from the cache and when they were measured. ``--no-flat-cache`` measures every flat run
now (and stores nothing); deleting the file measures them again once. ``--flat-from
REPORT.json`` reuses the flat runs of an earlier report instead. HPWA is always measured in
the run, ``--repeats`` times per problem (the median is reported; default 3).
The library is :mod:`multihier.bench_taskography`; ``multihier bench --taskography DIR`` runs
the same.

    .venv/bin/python benchmarks/taskography.py --per-domain 5 --cap 120
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from multihier.bench_taskography import (
    DEFAULT_CAP,
    DEFAULT_PER_DOMAIN,
    DOMAINS,
    DomainResult,
    FlatCache,
    ProblemRun,
    domain_line,
    flat_line,
    read_flat_runs,
    run_taskography,
    sample_domains,
    table_header,
    table_row,
    total_line,
    write_json,
)

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT.parent / "shared" / "benchmarks" / "taskography"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--data", type=Path, default=DATA, help="the Taskography folder")
    parser.add_argument(
        "--per-domain", type=int, default=DEFAULT_PER_DOMAIN, help="problems per domain"
    )
    parser.add_argument("--all", action="store_true", help="every problem of every domain")
    parser.add_argument("--cap", type=float, default=DEFAULT_CAP, help="seconds per run")
    parser.add_argument("--domains", nargs="*", default=list(DOMAINS))
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "taskography.json")
    parser.add_argument(
        "--flat-from",
        type=Path,
        default=None,
        help="reuse the flat runs of this earlier JSON report (HPWA is run again)",
    )
    parser.add_argument(
        "--flat-cache",
        type=Path,
        default=ROOT / "out" / "taskography-flat.json",
        help="keep flat runs between runs in this file (reused for the same problem text)",
    )
    parser.add_argument(
        "--no-flat-cache", action="store_true", help="measure every flat run in this run"
    )
    parser.add_argument("--repeats", type=int, default=3, help="HPWA runs per problem (median)")
    args = parser.parse_args(argv)
    earlier = read_flat_runs(args.flat_from) if args.flat_from is not None else {}
    cache = None if args.no_flat_cache else FlatCache(args.flat_cache)
    samples = sample_domains(args.data, None if args.all else args.per_domain, args.domains)

    def problem_done(row: ProblemRun) -> None:
        print(table_row(row), flush=True)

    def domain_done(domain: DomainResult) -> None:
        print(domain_line(domain), flush=True)

    print(table_header())
    result = run_taskography(
        samples,
        args.cap,
        earlier=earlier,
        progress=problem_done,
        domain_done=domain_done,
        cache=cache,
        repeats=args.repeats,
    )
    print(total_line(result.summary))
    print(flat_line(result))
    write_json(result, args.json)
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
