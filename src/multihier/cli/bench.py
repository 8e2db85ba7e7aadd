"""The ``bench`` command: the benchmark of Fig. 3, flat planning against HPWA.

``multihier bench [--sizes 1000,3000,10000,30000,100000] [--tasks 5] [--planner NAME]
[--flat-limit 10000] [--timeout 120] [--seed 0] [--out out/bench] [--tune]
[--taskography DIR [--taskography-per-domain 5]]`` runs :func:`multihier.bench.run_bench` with
a progress bar, writes ``bench.json`` and ``fig3.png`` into the ``--out`` folder and prints one
line per size. With ``--taskography`` it also plans a sample of the Taskography problems under
``DIR`` flat and by HPWA (:mod:`multihier.bench_taskography`, ``--timeout`` seconds per run),
prints a table of them and writes ``taskography.json`` next to ``bench.json``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from multihier.bench import (
    DEFAULT_SIZES,
    BenchConfig,
    BenchResult,
    bench_steps,
    machine_info,
    plot_results,
    run_bench,
    run_tuning,
    write_json,
)
from multihier.bench_taskography import (
    DEFAULT_PER_DOMAIN,
    DomainSample,
    TaskographyResult,
    domain_line,
    run_taskography,
    sample_domains,
    table_header,
    table_row,
    total_line,
)
from multihier.bench_taskography import write_json as write_taskography_json
from multihier.cli.common import CommandLineError, stdout_console
from multihier.planning.planners import DEFAULT_PLANNER
from multihier.planning.tuning import DEFAULT_CANDIDATES

DEFAULT_SIZES_TEXT = ",".join(map(str, DEFAULT_SIZES))


def parse_sizes(text: str) -> tuple[int, ...]:
    """The sizes of a comma-separated list such as ``1000,3000``; raises CommandLineError."""
    sizes = []
    for part in text.split(","):
        word = part.strip().replace("_", "")
        if not word.isdigit():
            raise CommandLineError(f"--sizes: {part.strip()!r} is not a whole number of places")
        sizes.append(int(word))
    return tuple(sizes)


def bench(
    sizes: Annotated[
        str, typer.Option("--sizes", help="Building sizes in places, comma-separated.")
    ] = DEFAULT_SIZES_TEXT,
    tasks: Annotated[int, typer.Option("--tasks", help="Tasks per size.", min=1)] = 5,
    planner: Annotated[
        str, typer.Option("--planner", "-p", help="The embedded planner (registry name).")
    ] = DEFAULT_PLANNER,
    flat_limit: Annotated[
        int, typer.Option("--flat-limit", help="Skip flat planning above this many places.")
    ] = 10000,
    timeout: Annotated[
        float, typer.Option("--timeout", "-t", help="Seconds for one run.", min=0.0)
    ] = 120.0,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the buildings and tasks.")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Folder for bench.json and fig3.png.")] = Path(
        "out/bench"
    ),
    memory: Annotated[
        bool,
        typer.Option("--memory/--no-memory", help="Trace the Python heap (tracemalloc)."),
    ] = True,
    cold: Annotated[
        bool, typer.Option("--cold", help="A fresh region cache for every run.")
    ] = False,
    tune: Annotated[
        bool, typer.Option("--tune", help="Also tune the planning hierarchy on sample tasks.")
    ] = False,
    tune_places: Annotated[
        int, typer.Option("--tune-places", help="Places of the building tuned on.")
    ] = 10000,
    tune_tasks: Annotated[int, typer.Option("--tune-tasks", help="Sample tasks.", min=1)] = 3,
    taskography: Annotated[
        Path | None,
        typer.Option(
            "--taskography",
            metavar="DIR",
            help="Also plan Taskography problems (one folder per domain) flat and by HPWA.",
            show_default=False,
        ),
    ] = None,
    taskography_per_domain: Annotated[
        int,
        typer.Option("--taskography-per-domain", help="Taskography problems per domain.", min=1),
    ] = DEFAULT_PER_DOMAIN,
) -> None:
    """Benchmark flat planning against HPWA on generated buildings (Fig. 3)."""
    config = BenchConfig(
        sizes=parse_sizes(sizes),
        tasks=tasks,
        planner=planner,
        flat_limit=flat_limit,
        timeout=timeout,
        seed=seed,
        memory=memory,
        cold=cold,
    )
    console = stdout_console()
    samples: tuple[DomainSample, ...] = ()
    if taskography is not None:
        samples = sample_domains(taskography, taskography_per_domain)
    total = bench_steps(config) + (len(DEFAULT_CANDIDATES) * tune_tasks if tune else 0)
    total += sum(len(s.problems) for s in samples)
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console, transient=True) as progress:
        bar = progress.add_task("bench", total=total)

        def step(what: str) -> None:
            progress.update(bar, advance=1, description=what)
            progress.console.print(what, highlight=False)

        result = run_bench(config, step)
        if tune:
            tuning = run_tuning(
                tune_places, tune_tasks, planner=planner, seed=seed, timeout=timeout,
                progress=step,
            )  # fmt: skip
            result = BenchResult(
                result.config, result.machine, result.started, result.sizes, tuning,
                result.seconds + tuning.seconds,
            )  # fmt: skip
        tasko: TaskographyResult | None = None
        if samples:
            tasko = run_taskography(
                samples, timeout, progress=lambda row: step(table_row(row)),
                machine=machine_info(),
            )  # fmt: skip
    write_json(result, out / "bench.json")
    plot_results(result, out / "fig3.png")
    _print_summary(console, result)
    console.print(f"wrote {out / 'bench.json'} and {out / 'fig3.png'}", highlight=False)
    if tasko is not None:
        write_taskography_json(tasko, out / "taskography.json")
        _print_taskography(console, tasko)
        console.print(f"wrote {out / 'taskography.json'}", highlight=False)


def _cell(value: float | None, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def _print_summary(console: Console, result: BenchResult) -> None:
    console.print(
        f"{'places':>7} {'HPWA s':>8} {'flat s':>8} {'flat/HPWA':>9} {'cost/opt':>8} "
        f"{'solved':>10}  gen s  hier s",
        highlight=False,
    )
    for s in result.sizes:
        m = s.summary
        solved = f"{m.hpwa_solved}/{len(s.tasks)}"
        solved += " flat skip" if s.flat_skipped else f" {m.flat_solved}/{len(s.tasks)}"
        console.print(
            f"{s.size:>7} {_cell(m.hpwa_median_seconds, '8.2f')} "
            f"{_cell(m.flat_median_seconds, '8.2f')} {_cell(m.median_flat_over_hpwa, '9.1f')} "
            f"{_cell(m.median_hpwa_cost_over_optimal, '8.3f')} {solved:>10} "
            f"{s.generate_seconds:6.1f} {s.hierarchy_seconds:6.1f}",
            highlight=False,
        )
    if result.tuning is not None:
        t = result.tuning
        scores = ", ".join(f"({c.max_children},{c.top_size}): {c.cost:.2f} s" for c in t.candidates)
        console.print(
            f"tuning on {t.places} places: {scores}; best {t.best}, gain "
            f"{_cell(t.gain, '.2f')}x over (8, 8)",
            highlight=False,
        )


def _print_taskography(console: Console, result: TaskographyResult) -> None:
    console.print(f"Taskography, {result.cap_seconds:g} s per run", highlight=False, soft_wrap=True)
    console.print(table_header(), highlight=False, soft_wrap=True)
    for domain in result.domains:
        for row in domain.rows:
            console.print(table_row(row), highlight=False, soft_wrap=True)
        console.print(domain_line(domain), highlight=False, soft_wrap=True)
    console.print(total_line(result.summary), highlight=False, soft_wrap=True)
