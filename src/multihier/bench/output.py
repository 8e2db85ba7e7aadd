"""The output of the Fig. 3 benchmark: the machine it ran on, JSON written and read back, the
plot (a PNG: wall time per task and the planner's peak memory against places)."""

from __future__ import annotations

import os
import platform
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from multihier.bench.results import (
    BenchConfig,
    BenchResult,
    CandidateMeasure,
    LevelMeasure,
    RunMeasure,
    SizeMeasure,
    SizeSummary,
    TaskMeasure,
    TuningMeasure,
)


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
