"""HPWA against flat planning on generated buildings: a quick look, not the Fig. 3 benchmark.

For each size a building is generated (``generate_building(size, seed)``), a planning hierarchy
is built for it (``build_planning_hierarchy``), and the same tasks (``sample_tasks``: about a
third behind locked doors) are planned twice with the same embedded planner: by HPWA and flat
(``flat_plan``). Times are wall clock per task, translation included; each run's plan is
validated by simulation. The optimal cost is known where a plain Dijkstra over the navigation
graph (locked doors avoided, closed ones opened for free) reaches the goal: the robot needs no
key there. Prints one line per task and the medians per size; ``--json`` writes everything.

    .venv/bin/python benchmarks/hpwa_quick.py --sizes 1000 10000 --tasks 5
"""

from __future__ import annotations

import argparse
import heapq
import json
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.planning.hpwa import HPWAResult, flat_plan, hpwa
from multihier.world import World
from multihier.world.generate import generate_building, sample_tasks

ROOT = Path(__file__).resolve().parent.parent


def dijkstra(world: World, goal: str) -> float | None:
    """The least nav weight from the robot to ``goal`` without passing a locked door."""
    ground = world.model.ground
    locked = {v.id for v in ground if v.annotations.get("state") == "locked"}
    best = {world.robot: 0.0}
    queue = [(0.0, world.robot)]
    while queue:
        d, u = heapq.heappop(queue)
        if u == goal:
            return d
        if d > best.get(u, float("inf")):
            continue
        for e in ground.out_edges(u):
            if e.type != "nav" or e.ter in locked:
                continue
            nd = d + e.weight
            if nd < best.get(e.ter, float("inf")):
                best[e.ter] = nd
                heapq.heappush(queue, (nd, e.ter))
    return None


def _row(result: HPWAResult) -> dict[str, Any]:
    return {
        "status": str(result.status),
        "seconds": result.seconds,
        "planner_seconds": sum(r.planner_seconds for r in result.levels),
        "cost": result.cost,
        "steps": len(result.plan) if result.plan is not None else None,
        "validated": result.validated,
        "fell_back_flat": result.fell_back_flat,
        "levels": [
            {"level": r.level, "symbols": len(r.symbols), "facts": r.facts,
             "seconds": r.planner_seconds, "backtracking": list(r.backtracking)}
            for r in result.levels
        ],
    }  # fmt: skip


def run(
    size: int, seed: int, tasks: int, *, planner: str, flat: bool, timeout: float
) -> dict[str, Any]:
    """Plan ``tasks`` tasks on one building of ``size`` places; returns the measurements."""
    start = time.perf_counter()
    world = generate_building(size, seed)
    hierarchy = build_planning_hierarchy(world.model.ground)
    world = with_planning_hierarchy(world, hierarchy)
    prepared = time.perf_counter() - start
    out: dict[str, Any] = {
        "size": size,
        "vertices": len(world.model.ground),
        "edges": len(world.model.ground.edges),
        "levels": [len(g) for g in hierarchy.levels],
        "prepare_seconds": prepared,
        "tasks": [],
    }
    for goal in sample_tasks(world, tasks, seed):
        h = hpwa(world, goal, planner=planner, timeout=timeout)
        f = flat_plan(world, goal, planner=planner, timeout=timeout) if flat else None
        best = dijkstra(world, goal)
        task = {"goal": goal, "hpwa": _row(h), "flat": _row(f) if f else None, "dijkstra": best}
        out["tasks"].append(task)
        line = (
            f"  {size:>6} {goal:<22} hpwa {h.status:<8} {h.seconds:6.2f} s cost {h.cost or 0:8.1f}"
        )
        if f is not None:
            line += f" | flat {f.status:<8} {f.seconds:6.2f} s cost {f.cost or 0:8.1f}"
        if best is not None:
            line += f" | dijkstra {best:8.1f}"
        tags = [t for r in h.levels for t in r.backtracking]
        print(line + (f" | {' '.join(tags)}" if tags else ""), flush=True)
    return out


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def summary(size: dict[str, Any]) -> dict[str, Any]:
    """Medians over the tasks of one size."""
    tasks = size["tasks"]
    hp = [t["hpwa"] for t in tasks]
    fl = [t["flat"] for t in tasks if t["flat"] is not None]
    out: dict[str, Any] = {
        "size": size["size"],
        "hpwa_solved": sum(r["status"] == "solved" for r in hp),
        "hpwa_median_s": _median([r["seconds"] for r in hp]),
        "hpwa_median_planner_s": _median([r["planner_seconds"] for r in hp]),
    }
    if fl:
        out["flat_solved"] = sum(r["status"] == "solved" for r in fl)
        out["flat_median_s"] = _median([r["seconds"] for r in fl])
        ratios = [f["seconds"] / h["seconds"] for h, f in zip(hp, fl, strict=True) if h["seconds"]]
        out["median_flat_over_hpwa"] = _median(ratios)
        costs = [
            h["cost"] / f["cost"]
            for h, f in zip(hp, fl, strict=True)
            if h["cost"] is not None and f["cost"]
        ]
        out["median_cost_hpwa_over_flat"] = _median(costs)
    optimal = [
        t["hpwa"]["cost"] / t["dijkstra"]
        for t in tasks
        if t["dijkstra"] and t["hpwa"]["cost"] is not None
    ]
    out["median_cost_hpwa_over_dijkstra"] = _median(optimal)
    out["tasks_with_dijkstra"] = len(optimal)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000])
    parser.add_argument("--tasks", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--planner", default="fast-downward")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--no-flat", action="store_true", help="plan with HPWA only")
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "hpwa_quick.json")
    args = parser.parse_args(argv)
    sizes = []
    print(f"planner {args.planner}, {args.tasks} tasks per size, seed {args.seed}")
    for size in args.sizes:
        sizes.append(
            run(
                size,
                args.seed,
                args.tasks,
                planner=args.planner,
                flat=not args.no_flat,
                timeout=args.timeout,
            )
        )
    print()
    print(f"{'size':>7} {'HPWA med s':>11} {'flat med s':>11} {'flat/HPWA':>10} "
          f"{'cost/flat':>10} {'cost/opt':>9} solved")  # fmt: skip
    summaries = [summary(s) for s in sizes]
    for s in summaries:

        def cell(key: str, fmt: str, row: dict[str, Any] = s) -> str:
            value = row.get(key)
            return format(value, fmt) if value is not None else "-"

        solved = f"{s['hpwa_solved']}/{args.tasks}"
        if "flat_solved" in s:
            solved += f" (flat {s['flat_solved']}/{args.tasks})"
        times = f"{cell('hpwa_median_s', '11.2f')} {cell('flat_median_s', '11.2f')}"
        ratio = cell("median_flat_over_hpwa", "10.1f")
        costs = (
            f"{cell('median_cost_hpwa_over_flat', '10.3f')} "
            f"{cell('median_cost_hpwa_over_dijkstra', '9.3f')}"
        )
        print(f"{s['size']:>7} {times} {ratio} {costs} {solved}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    report = {
        "machine": {"python": sys.version.split()[0], "platform": platform.platform()},
        "planner": args.planner,
        "sizes": sizes,
        "summary": summaries,
    }
    args.json.write_text(json.dumps(report, indent=2), encoding="utf-8")
    print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
