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
``--flat-from REPORT.json`` reuses the flat runs of an earlier report and runs HPWA only.

    .venv/bin/python benchmarks/taskography.py --per-domain 5 --cap 120
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from multihier.planning.hpwa_pddl import solve_pddl
from multihier.planning.planners import (
    DEFAULT_SEARCH,
    FastDownwardPlanner,
    GroundAction,
    PddlTask,
)

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT.parent / "shared" / "benchmarks" / "taskography"
DOMAINS = (
    "taskographyv2tiny1",
    "taskographyv2tiny10",
    "taskographyv2medium1",
    "taskographyv3tiny10bagslots3",
)


def problems(folder: Path, count: int | None) -> list[Path]:
    """Return the problem files of ``folder`` by number, the first ``count`` (None: all)."""

    def number(path: Path) -> int:
        found = re.search(r"(\d+)", path.stem)
        return int(found.group(1)) if found else 0

    files = sorted(folder.glob("problem*.pddl"), key=number)
    return files if count is None else files[:count]


def _valid(task: PddlTask, actions: tuple[GroundAction, ...]) -> bool:
    return task.replay((a.name, a.args) for a in actions) is None


def flat_run(search: str, domain: str, problem: str, cap: float) -> dict[str, Any]:
    """Return one flat Fast Downward run: status, wall seconds, plan length, validity."""
    planner = FastDownwardPlanner(search)
    start = time.perf_counter()
    result = planner.solve(domain, problem, cap)
    seconds = time.perf_counter() - start
    valid = result.solved and _valid(PddlTask(domain, problem), result.actions)
    return {
        "status": str(result.status),
        "seconds": round(seconds, 3),
        "length": len(result.actions) if result.solved else None,
        "valid": valid,
    }


def hpwa_run(domain: str, problem: str, cap: float) -> dict[str, Any]:
    """Return one HPWA run: status, wall seconds, plan length, validity and level records."""
    start = time.perf_counter()
    result = solve_pddl(domain, problem, timeout=cap)
    seconds = time.perf_counter() - start
    valid = result.solved and _valid(PddlTask(domain, problem), result.actions)
    return {
        "status": str(result.status),
        "seconds": round(seconds, 3),
        "length": len(result.actions) if result.solved else None,
        "valid": valid,
        "fell_back_flat": result.fell_back_flat,
        "levels": [
            {
                "level": r.level,
                "objects": r.objects,
                "symbols": len(r.symbols),
                "planner_seconds": round(r.planner_seconds, 3),
                "backtracking": list(r.backtracking),
            }
            for r in result.levels
        ],
    }


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Return the medians and target checks of a list of per-problem rows."""

    def ratios(key: str) -> list[float]:
        return [
            r[key]["seconds"] / r["hpwa"]["seconds"]
            for r in rows
            if r[key]["status"] == "solved" and r["hpwa"]["status"] == "solved"
        ]

    lama, default = ratios("lama"), ratios("default")
    comparable = [r for r in rows if r["lama"]["length"] is not None and r["hpwa"]["length"]]
    return {
        "problems": len(rows),
        "hpwa_solved_valid": sum(1 for r in rows if r["hpwa"]["valid"]),
        "lama_solved": sum(1 for r in rows if r["lama"]["status"] == "solved"),
        "median_hpwa_seconds": _median([r["hpwa"]["seconds"] for r in rows]),
        "median_lama_seconds": _median([r["lama"]["seconds"] for r in rows]),
        "median_default_seconds": _median([r["default"]["seconds"] for r in rows]),
        "median_ratio_lama_over_hpwa": _median(lama),
        "median_ratio_default_over_hpwa": _median(default),
        "hpwa_no_longer_than_lama": sum(
            1 for r in comparable if r["hpwa"]["length"] <= r["lama"]["length"]
        ),
        "comparable_lengths": len(comparable),
        "unsolved_by_lama_in_cap": [r["problem"] for r in rows if r["lama"]["status"] != "solved"],
    }


def _median(values: list[float]) -> float | None:
    return round(statistics.median(values), 3) if values else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DATA, help="the Taskography folder")
    parser.add_argument("--per-domain", type=int, default=5, help="problems per domain")
    parser.add_argument("--all", action="store_true", help="every problem of every domain")
    parser.add_argument("--cap", type=float, default=120.0, help="seconds per run")
    parser.add_argument("--domains", nargs="*", default=list(DOMAINS))
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "taskography.json")
    parser.add_argument(
        "--flat-from",
        type=Path,
        default=None,
        help="reuse the flat runs of this earlier JSON report (HPWA is run again)",
    )
    args = parser.parse_args(argv)
    earlier: dict[str, dict[str, Any]] = {}
    if args.flat_from is not None:
        old = json.loads(args.flat_from.read_text(encoding="utf-8"))
        for part in old["domains"].values():
            for past in part["rows"]:
                earlier[past["problem"]] = past
    report: dict[str, Any] = {
        "machine": {"python": platform.python_version(), "cpus": _cpus()},
        "cap_seconds": args.cap,
        "searches": {"lama": "lama-first", "default": DEFAULT_SEARCH},
        "domains": {},
    }
    every: list[dict[str, Any]] = []
    header = f"{'problem':<40} {'lama s':>7} {'len':>4} {'dflt s':>7} {'hpwa s':>7} {'len':>4} "
    print(header + f"{'ok':>3} {'ratio':>6}  ground objects")
    for name in args.domains:
        folder = args.data / name
        domain = (folder / "domain.pddl").read_text(encoding="utf-8")
        rows: list[dict[str, Any]] = []
        for path in problems(folder, None if args.all else args.per_domain):
            problem = path.read_text(encoding="utf-8")
            key = f"{name}/{path.name}"
            if key in earlier:
                lama, default = earlier[key]["lama"], earlier[key]["default"]
            else:
                lama = flat_run("lama-first", domain, problem, args.cap)
                default = flat_run(DEFAULT_SEARCH, domain, problem, args.cap)
            row: dict[str, Any] = {
                "problem": key,
                "lama": lama,
                "default": default,
                "hpwa": hpwa_run(domain, problem, args.cap),
            }
            rows.append(row)
            lama, default, hpwa = row["lama"], row["default"], row["hpwa"]
            ratio = lama["seconds"] / hpwa["seconds"] if hpwa["seconds"] else float("nan")
            ground = hpwa["levels"][-1]["objects"] if hpwa["levels"] else "-"
            flat = " (flat)" if hpwa["fell_back_flat"] else ""
            print(
                f"{row['problem']:<40} {lama['seconds']:>7.2f} {lama['length'] or '-':>4} "
                f"{default['seconds']:>7.2f} {hpwa['seconds']:>7.2f} {hpwa['length'] or '-':>4} "
                f"{'yes' if hpwa['valid'] else 'NO':>3} {ratio:>6.1f}  {ground}{flat}",
                flush=True,
            )
        report["domains"][name] = {"rows": rows, "summary": summary(rows)}
        every.extend(rows)
        s = report["domains"][name]["summary"]
        print(
            f"  {name}: HPWA valid {s['hpwa_solved_valid']}/{s['problems']}, median flat "
            f"lama/HPWA {s['median_ratio_lama_over_hpwa']}x, default/HPWA "
            f"{s['median_ratio_default_over_hpwa']}x, no longer than lama "
            f"{s['hpwa_no_longer_than_lama']}/{s['comparable_lengths']}",
            flush=True,
        )
    report["summary"] = summary(every)
    s = report["summary"]
    print(
        f"all: HPWA valid {s['hpwa_solved_valid']}/{s['problems']}, median wall HPWA "
        f"{s['median_hpwa_seconds']} s, lama {s['median_lama_seconds']} s; median ratio "
        f"lama/HPWA {s['median_ratio_lama_over_hpwa']}x, default/HPWA "
        f"{s['median_ratio_default_over_hpwa']}x; no longer than lama "
        f"{s['hpwa_no_longer_than_lama']}/{s['comparable_lengths']}"
    )
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {args.json}")
    return 0


def _cpus() -> int | None:
    import os

    return os.cpu_count()


if __name__ == "__main__":
    sys.exit(main())
