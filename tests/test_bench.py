"""The benchmark of Fig. 3 on a tiny run: every field of the JSON is there, the plot is a PNG.

No timing is asserted: only that the figures exist and are consistent with each other.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest
import typer
from typer.testing import CliRunner

from multihier.bench import (
    BenchConfig,
    BenchResult,
    LevelMeasure,
    RunMeasure,
    SizeMeasure,
    SizeSummary,
    TaskMeasure,
    bench_steps,
    optimal_cost,
    plot_results,
    read_json,
    run_bench,
    summarise,
    write_json,
)
from multihier.cli.bench import bench, parse_sizes
from multihier.cli.common import CommandLineError
from multihier.world.generate import generate_building

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _fields(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


def _check_run(run: dict[str, Any]) -> None:
    assert set(run) == _fields(RunMeasure)
    assert run["seconds"] >= run["planner_seconds"] >= 0
    assert run["planner_peak_bytes"] >= 0
    if run["success"]:
        assert run["status"] == "solved"
        assert run["validated"]
        assert run["cost"] is not None
        assert run["steps"] is not None
        assert run["planner_peak_bytes"] > 0 or run["steps"] == 0
    for level in run["levels"]:
        assert set(level) == _fields(LevelMeasure)


@pytest.mark.slow
def test_tiny_bench_writes_every_field_and_a_png(tmp_path: Path) -> None:
    config = BenchConfig(sizes=(100, 200), tasks=2, flat_limit=100, timeout=60.0, seed=0)
    steps: list[str] = []
    result = run_bench(config, steps.append)
    assert len(steps) == bench_steps(config) == (1 + 2 * 2) + (1 + 2)
    write_json(result, tmp_path / "bench.json")
    plot_results(result, tmp_path / "fig3.png")
    data = json.loads((tmp_path / "bench.json").read_text(encoding="utf-8"))
    assert set(data) == {"config", "machine", "started", "sizes", "tuning", "seconds"}
    assert data["config"]["sizes"] == [100, 200]
    assert [s["size"] for s in data["sizes"]] == [100, 200]
    for size in data["sizes"]:
        assert set(size) == _fields(SizeMeasure)
        assert set(size["summary"]) == _fields(SizeSummary)
        assert size["levels"][0] == size["vertices"]
        assert len(size["levels"]) >= 2
        assert size["flat_skipped"] == (size["size"] > 100)
        assert len(size["tasks"]) == 2
        for task in size["tasks"]:
            assert set(task) == _fields(TaskMeasure)
            _check_run(task["hpwa"])
            assert (task["flat"] is None) == size["flat_skipped"]
            if task["flat"] is not None:
                _check_run(task["flat"])
            if task["needs_key"]:
                assert task["optimal_cost"] is None
        assert size["summary"]["hpwa_solved"] == 2
    small = data["sizes"][0]["summary"]
    assert small["flat_solved"] == 2
    assert small["median_flat_over_hpwa"] is not None
    assert data["sizes"][1]["summary"]["flat_median_seconds"] is None
    assert (tmp_path / "fig3.png").read_bytes().startswith(PNG_MAGIC)
    assert read_json(tmp_path / "bench.json") == result


def test_optimal_cost_is_na_behind_a_locked_door() -> None:
    world = generate_building(200, 0)
    ground = world.model.ground
    locked = [v.id for v in ground if v.annotations.get("state") == "locked"]
    assert locked
    sides = [e.ter for e in ground.out_edges(locked[0]) if e.type == "nav"]
    # one side of the door is the corridor's entrance, the other the room it locks
    found = [optimal_cost(world, v) for v in sides]
    assert (False, None) not in found
    assert any(needs and cost is None for needs, cost in found)
    assert any(not needs and cost is not None and cost > 0 for needs, cost in found)
    needs, cost = optimal_cost(world, world.robot)
    assert not needs
    assert cost == 0.0


def test_parse_sizes() -> None:
    assert parse_sizes("1000, 3_000,10000") == (1000, 3000, 10000)
    with pytest.raises(CommandLineError, match="'1e3'"):
        parse_sizes("1e3")


@pytest.mark.slow
def test_bench_command_writes_json_and_png(tmp_path: Path) -> None:
    app = typer.Typer()
    app.command()(bench)
    out = tmp_path / "out"
    args = ["--sizes", "100", "--tasks", "1", "--flat-limit", "100", "--no-memory"]
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "bench.json").read_text(encoding="utf-8"))
    assert data["sizes"][0]["tasks"][0]["hpwa"]["python_peak_bytes"] is None
    assert data["sizes"][0]["tasks"][0]["flat"]["status"] == "solved"
    assert (out / "fig3.png").read_bytes().startswith(PNG_MAGIC)
    assert "wrote" in result.output


def _run(seconds: float, cost: float | None, *, success: bool = True) -> RunMeasure:
    level = LevelMeasure(1, 4, 10, seconds / 2, 1, ())
    status = "solved" if success else "unsolvable"
    return RunMeasure(
        status, success, seconds, seconds / 2, seconds / 2, None, 1000, cost, 3, success,
        False, "", (level,),
    )  # fmt: skip


def test_summaries_and_json_round_trip_without_planning(tmp_path: Path) -> None:
    tasks = [
        TaskMeasure("g1", False, 10.0, _run(1.0, 12.0), _run(4.0, 10.0), False),
        TaskMeasure("g2", True, None, _run(3.0, 20.0), _run(3.0, None, success=False), False),
        TaskMeasure("g3", False, 5.0, _run(2.0, 5.0), _run(8.0, 5.0), False),
    ]
    summary = summarise(tasks)
    assert summary.hpwa_solved == 3
    assert summary.flat_solved == 2
    assert summary.hpwa_median_seconds == 2.0
    assert summary.median_flat_over_hpwa == 4.0  # g1 and g3 both solved: 4 and 4
    assert summary.median_hpwa_cost_over_optimal == pytest.approx(1.1)  # 1.2 and 1.0
    assert summary.median_flat_cost_over_optimal == 1.0
    assert summary.tasks_with_optimal == 2
    size = SizeMeasure(100, 120, 300, (120, 20, 3), 0.1, 0.2, False, None, tuple(tasks), summary)
    result = BenchResult(BenchConfig(sizes=(100,), tasks=3), {"cores": 2}, "now", (size,))
    write_json(result, tmp_path / "out" / "bench.json")
    assert read_json(tmp_path / "out" / "bench.json") == result
    assert summarise([tasks[1]]).median_flat_over_hpwa is None


def test_the_old_import_paths_still_work() -> None:
    from multihier import bench as package
    from multihier.bench.results import BenchError

    assert all(hasattr(package, name) for name in package.__all__)
    assert package.BenchError is BenchError
    assert package.measure_run.__module__ == "multihier.bench.measure"
