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

The modules: :mod:`~multihier.bench.taskography_records` (the records and the flat cache),
:mod:`~multihier.bench.taskography_runs` (finding the problems, the runs, the summaries) and
:mod:`~multihier.bench.taskography_report` (JSON and the table). Every public name is
importable from here.
"""

from __future__ import annotations

from multihier.bench.taskography_records import (
    DEFAULT_CAP,
    DEFAULT_PER_DOMAIN,
    DOMAINS,
    LAMA_SEARCH,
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
from multihier.bench.taskography_report import (
    domain_line,
    flat_line,
    read_flat_runs,
    table_header,
    table_row,
    total_line,
    write_json,
)
from multihier.bench.taskography_runs import (
    find_domains,
    find_problems,
    flat_run,
    hpwa_run,
    run_problem,
    run_taskography,
    sample_domains,
    summarise,
)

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
    "domain_line",
    "find_domains",
    "find_problems",
    "flat_line",
    "flat_run",
    "hpwa_run",
    "read_flat_runs",
    "run_problem",
    "run_taskography",
    "sample_domains",
    "summarise",
    "table_header",
    "table_row",
    "total_line",
    "write_json",
]
