"""Flat against HPWA on one small Taskography problem: every summary field is there, the HPWA
plan replays on the problem, and the JSON report reads back; finding domains and problems."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from multihier.bench import BenchError
from multihier.bench_taskography import (
    DomainResult,
    FlatRun,
    HpwaRun,
    LevelRun,
    ProblemRun,
    TaskographySummary,
    find_domains,
    find_problems,
    read_flat_runs,
    run_taskography,
    sample_domains,
    summarise,
    table_row,
    write_json,
)
from multihier.planning.planners import PddlTask

TASKOGRAPHY = Path(__file__).parent.parent.parent / "shared" / "benchmarks" / "taskography"
TINY = TASKOGRAPHY / "taskographyv2tiny1"
SMALL_PROBLEM = "problem3.pddl"  # 17 steps; about 2 s flat, 0.5 s by HPWA


def _copy_tiny(tmp_path: Path) -> Path:
    if not (TINY / SMALL_PROBLEM).is_file():
        pytest.skip(f"no Taskography problems at {TINY}")
    folder = tmp_path / "data" / TINY.name
    folder.mkdir(parents=True)
    shutil.copy(TINY / "domain.pddl", folder / "domain.pddl")
    shutil.copy(TINY / SMALL_PROBLEM, folder / SMALL_PROBLEM)
    return folder.parent


def test_one_tiny_problem_flat_and_hpwa(tmp_path: Path) -> None:
    data = _copy_tiny(tmp_path)
    samples = sample_domains(data, 1)
    assert [s.name for s in samples] == [TINY.name]
    rows: list[ProblemRun] = []
    domains: list[DomainResult] = []
    result = run_taskography(samples, 60.0, progress=rows.append, domain_done=domains.append)
    assert len(rows) == 1
    assert [d.name for d in domains] == [TINY.name]
    row = rows[0]
    assert row.problem == f"{TINY.name}/{SMALL_PROBLEM}"
    assert row.hpwa.status == "solved"
    assert row.hpwa.valid
    assert row.hpwa.levels
    assert row.hpwa.levels[-1].level == 0
    domain_text = (TINY / "domain.pddl").read_text(encoding="utf-8")
    problem_text = (TINY / SMALL_PROBLEM).read_text(encoding="utf-8")
    task = PddlTask(domain_text, problem_text)
    assert task.replay([]) is not None  # the empty plan does not reach the goal
    for flat in (row.lama, row.default):
        assert flat.status == "solved"
        assert flat.valid
        assert flat.length
    summary = result.summary
    assert summary == domains[0].summary
    assert summary.problems == summary.hpwa_solved == summary.hpwa_solved_valid == 1
    assert summary.lama_solved == summary.default_solved == summary.comparable_lengths == 1
    assert summary.median_hpwa_seconds == row.hpwa.seconds
    assert summary.median_ratio_lama_over_hpwa == round(row.lama.seconds / row.hpwa.seconds, 3)
    assert summary.median_ratio_default_over_hpwa is not None
    assert summary.hpwa_no_longer_than_lama == int(row.hpwa.length <= row.lama.length)  # type: ignore[operator]
    assert summary.unsolved_by_lama_in_cap == ()
    report = result.to_json()
    fields = {f.name for f in dataclasses.fields(TaskographySummary)}
    assert set(report["summary"]) == fields
    assert set(report["domains"][TINY.name]["summary"]) == fields
    assert set(report["domains"][TINY.name]["rows"][0]["hpwa"]) == {
        "status", "seconds", "length", "valid", "fell_back_flat", "levels",
    }  # fmt: skip
    assert {"python", "cpus"} <= set(report["machine"])
    write_json(result, tmp_path / "taskography.json")
    assert json.loads((tmp_path / "taskography.json").read_text(encoding="utf-8")) == json.loads(
        json.dumps(report)
    )
    assert read_flat_runs(tmp_path / "taskography.json") == {row.problem: (row.lama, row.default)}


def _flat(status: str, seconds: float, length: int | None) -> FlatRun:
    return FlatRun(status, seconds, length, status == "solved")


def _hpwa(status: str, seconds: float, length: int | None) -> HpwaRun:
    levels = (LevelRun(1, 10, 3, 0.1, ()), LevelRun(0, 40, 40, 0.2, ("widen:1",)))
    return HpwaRun(status, seconds, length, status == "solved", False, levels)


def test_summary_counts_and_medians() -> None:
    rows = [
        ProblemRun("d/problem0.pddl", _flat("solved", 10.0, 12), _flat("solved", 4.0, 12),
                   _hpwa("solved", 1.0, 11)),
        ProblemRun("d/problem1.pddl", _flat("timeout", 60.0, None), _flat("solved", 6.0, 9),
                   _hpwa("solved", 2.0, 9)),
        ProblemRun("d/problem2.pddl", _flat("solved", 3.0, 5), _flat("solved", 3.0, 5),
                   _hpwa("solved", 1.0, 7)),
    ]  # fmt: skip
    s = summarise(rows)
    assert (s.problems, s.hpwa_solved, s.hpwa_solved_valid) == (3, 3, 3)
    assert (s.lama_solved, s.default_solved) == (2, 3)
    assert s.median_hpwa_seconds == 1.0
    assert s.median_lama_seconds == 10.0
    assert s.median_ratio_lama_over_hpwa == 6.5  # 10/1 and 3/1: the timeout is left out
    assert s.median_ratio_default_over_hpwa == 3.0  # 4, 3, 3
    assert (s.hpwa_no_longer_than_lama, s.comparable_lengths) == (1, 2)
    assert s.unsolved_by_lama_in_cap == ("d/problem1.pddl",)
    assert "NO" not in table_row(rows[0])
    assert table_row(rows[0]).endswith(" 40")
    empty = summarise([])
    assert empty.problems == 0
    assert empty.median_hpwa_seconds is None


def test_find_domains_and_problems(tmp_path: Path) -> None:
    for name in ("b10", "b2"):
        folder = tmp_path / name
        folder.mkdir()
        (folder / "domain.pddl").write_text("(define (domain d))", encoding="utf-8")
        for number in (10, 2, 1):
            (folder / f"problem{number}.pddl").write_text("", encoding="utf-8")
    (tmp_path / "notes").mkdir()
    assert find_domains(tmp_path) == ("b2", "b10")
    assert [p.name for p in find_problems(tmp_path / "b2")] == [
        "problem1.pddl", "problem2.pddl", "problem10.pddl",
    ]  # fmt: skip
    assert len(find_problems(tmp_path / "b2", 2)) == 2
    one = sample_domains(tmp_path / "b10", 2)  # a domain folder itself
    assert [(s.name, len(s.problems)) for s in one] == [("b10", 2)]
    with pytest.raises(BenchError, match="notes"):
        sample_domains(tmp_path, 1, ["notes"])
    with pytest.raises(BenchError, match="no domain folder"):
        find_domains(tmp_path / "notes")
    with pytest.raises(BenchError, match="at least 1"):
        sample_domains(tmp_path, 0)


@pytest.mark.slow
def test_bench_command_writes_taskography_json(tmp_path: Path) -> None:
    import typer
    from typer.testing import CliRunner

    from multihier.cli.bench import bench

    data = _copy_tiny(tmp_path)
    app = typer.Typer()
    app.command()(bench)
    out = tmp_path / "out"
    args = ["--sizes", "100", "--tasks", "1", "--flat-limit", "0", "--no-memory"]
    args += ["--timeout", "60", "--taskography", str(data), "--taskography-per-domain", "1"]
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = json.loads((out / "taskography.json").read_text(encoding="utf-8"))
    assert report["cap_seconds"] == 60.0
    assert report["summary"]["hpwa_solved_valid"] == 1
    assert (out / "bench.json").is_file()
    assert f"{TINY.name}: HPWA valid 1/1" in result.output
