"""The benchmark of Fig. 3: flat planning against HPWA on generated buildings of growing size.

For each size a building is generated (:func:`~multihier.world.generate.generate_building`) and
a planning hierarchy built for it (:func:`~multihier.planning.construct.build_planning_hierarchy`);
both times are reported per size, apart from the tasks. The same tasks
(:func:`~multihier.world.generate.sample_tasks`: about a third behind locked doors) are then
planned by HPWA (:func:`~multihier.planning.hpwa.hpwa`) and flat
(:func:`~multihier.planning.hpwa.flat_plan`) with the same embedded planner. Flat planning is
skipped above ``flat_limit`` places (it takes minutes there) and marked as skipped.

What each run measures (wall, planner and translation seconds, the Python heap's and the
planner processes' peaks, cost, steps, success) is told in :mod:`multihier.bench.measure`; the
optimal cost of a task, where it is known, in :mod:`multihier.bench.optimal`. Per size,
:class:`SizeSummary` holds the medians, among them flat / HPWA wall time and HPWA cost /
optimal.

:func:`run_tuning` answers whether tuning the planning hierarchy on sample tasks
(:func:`~multihier.planning.tuning.tune_planning_hierarchy`, the paper's [25]) pays off,
with HPWA's wall time as the cost. :func:`write_json` and :func:`plot_results` write the
results; the ``multihier bench`` command runs it all with a progress bar.

The package: :mod:`~multihier.bench.results` (the records), :mod:`~multihier.bench.fig3` (the
runs of every size and the tuning), :mod:`~multihier.bench.measure` (one run),
:mod:`~multihier.bench.optimal`, :mod:`~multihier.bench.output` (JSON, the plot). Every public
name is importable from ``multihier.bench`` itself.
"""

from __future__ import annotations

from multihier.bench.fig3 import (
    bench_steps,
    prepare_world,
    run_bench,
    run_tuning,
    warm_up,
)
from multihier.bench.measure import (
    GRACE_SECONDS,
    SAMPLE_SECONDS,
    measure_run,
)
from multihier.bench.optimal import (
    optimal_cost,
)
from multihier.bench.output import (
    machine_info,
    plot_results,
    read_json,
    write_json,
)
from multihier.bench.results import (
    DEFAULT_SIZES,
    BenchConfig,
    BenchError,
    BenchResult,
    CandidateMeasure,
    LevelMeasure,
    Progress,
    RunMeasure,
    SizeMeasure,
    SizeSummary,
    TaskMeasure,
    TuningMeasure,
    summarise,
)

__all__ = [
    "DEFAULT_SIZES",
    "GRACE_SECONDS",
    "SAMPLE_SECONDS",
    "BenchConfig",
    "BenchError",
    "BenchResult",
    "CandidateMeasure",
    "LevelMeasure",
    "Progress",
    "RunMeasure",
    "SizeMeasure",
    "SizeSummary",
    "TaskMeasure",
    "TuningMeasure",
    "bench_steps",
    "machine_info",
    "measure_run",
    "optimal_cost",
    "plot_results",
    "prepare_world",
    "read_json",
    "run_bench",
    "run_tuning",
    "summarise",
    "warm_up",
    "write_json",
]
