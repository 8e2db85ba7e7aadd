"""What one call of each embedded planner costs, and which Fast Downward search to use.

1. Fixed cost: every registered planner (and a few unified-planning engines) solves the
   trivial 3-place fixture ``tests/pddl/trivial`` ``--repeat`` times after one warm-up call;
   the table gives the wall time of a call (min, median, max) as ``PlannerResult.seconds``,
   and the median CPU time of the call with its child processes (less sensitive to load).
   ``fast-downward`` translates such a small task in process; ``fast-downward (driver)`` is
   the same planner through Fast Downward's driver (``inprocess_limit=0``), as larger tasks go.
2. Fast Downward searches: ``lazy_greedy([ff()], preferred=[ff()])`` against ``lama-first``
   on generated indoor buildings (rooms in a grid joined by doors, some closed, the goal
   room behind a locked door whose key is in a box far away; typed STRIPS with negative
   preconditions and action costs, like the indoor domain).

Prints both tables and writes them as JSON (``--json``, default ``out/planner_cost.json``).

    .venv/bin/python benchmarks/planner_cost.py --repeat 10 --sizes 1000 3000
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import resource
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from multihier.planning.planners import (
    FastDownwardPlanner,
    Planner,
    PlannerMissingError,
    PlannerStatus,
    get_planner,
    planner_names,
)

ROOT = Path(__file__).resolve().parent.parent
TRIVIAL = ROOT / "tests" / "pddl" / "trivial"
EXTRA_ENGINES = ("up:fast-downward", "up:pyperplan", "up:tamer", "up:lpg")
SEARCHES = ("lazy_greedy([ff()], preferred=[ff()])", "lama-first")

INDOOR_DOMAIN = """
(define (domain indoor)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types place door person key keybox region - symbol)
  (:predicates (robot-at ?p - symbol) (nav ?from ?to - symbol) (closed ?d - symbol)
               (locked ?d - symbol) (holding ?k - key) (opens ?k - key ?d - symbol)
               (at ?x - symbol ?p - symbol) (in ?k - key ?b - keybox)
               (holds ?h - person ?k - key))
  (:functions (total-cost) - number (dist ?from ?to - symbol) - number)
  (:action go :parameters (?from ?to - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?to) (not (closed ?to)))
    :effect (and (not (robot-at ?from)) (robot-at ?to) (increase (total-cost) (dist ?from ?to))))
  (:action open :parameters (?door - door ?from - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?door) (closed ?door) (not (locked ?door)))
    :effect (and (not (closed ?door)) (increase (total-cost) 100)))
  (:action unlock :parameters (?door - door ?key - key ?from - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?door) (locked ?door) (holding ?key)
                       (opens ?key ?door))
    :effect (and (not (locked ?door)) (not (closed ?door)) (increase (total-cost) 100)))
  (:action take :parameters (?key - key ?box - keybox ?place - place)
    :precondition (and (robot-at ?place) (at ?box ?place) (in ?key ?box))
    :effect (and (holding ?key) (not (in ?key ?box)) (increase (total-cost) 100)))
  (:action ask :parameters (?person - person ?key - key ?place - place)
    :precondition (and (robot-at ?place) (at ?person ?place) (holds ?person ?key))
    :effect (and (holding ?key) (not (holds ?person ?key)) (increase (total-cost) 100))))
"""


def building(places: int) -> str:
    """Return an indoor problem with about ``places`` rooms in a square grid joined by doors.

    Every third door is closed; the goal room hangs off the far corner behind a locked door
    whose key lies in a box in the opposite corner; a person in the middle holds a spare key.
    """
    width = max(2, math.isqrt(places))
    height = max(2, math.ceil(places / width))
    rooms = [f"r{x}-{y}" for y in range(height) for x in range(width)]
    doors: list[str] = []
    facts = ["(robot-at r0-0)", "(= (total-cost) 0)"]

    def join(a: str, door: str, b: str, dist: int) -> None:
        doors.append(door)
        for u, v in ((a, door), (door, a), (b, door), (door, b)):
            facts.append(f"(nav {u} {v})")
            facts.append(f"(= (dist {u} {v}) {dist})")

    for y in range(height):
        for x in range(width):
            if x + 1 < width:
                join(f"r{x}-{y}", f"dx{x}-{y}", f"r{x + 1}-{y}", 250 + 37 * ((x * 7 + y) % 5))
            if y + 1 < height:
                join(f"r{x}-{y}", f"dy{x}-{y}", f"r{x}-{y + 1}", 300 + 41 * ((x + 3 * y) % 4))
    facts += [f"(closed {door})" for door in doors[::3]]
    join(f"r{width - 1}-{height - 1}", "dgoal", "goal", 200)
    facts += ["(closed dgoal)", "(locked dgoal)", "(opens kgoal dgoal)", "(opens kspare dgoal)"]
    facts += [f"(at box r{width - 1}-0)", "(in kgoal box)"]
    facts += [f"(at ann r{width // 2}-{height // 2})", "(holds ann kspare)"]
    objects = (
        " ".join([*rooms, "goal"])
        + " - place "
        + " ".join(doors)
        + " - door ann - person kgoal kspare - key box - keybox"
    )
    return (
        f"(define (problem building-{len(rooms)})\n  (:domain indoor)\n"
        f"  (:objects {objects})\n  (:init {' '.join(facts)})\n"
        "  (:goal (robot-at goal))\n  (:metric minimize (total-cost)))\n"
    )


def fixed_costs(repeat: int, timeout: float) -> list[dict[str, Any]]:
    """Return one row per planner: its per-call wall times on the trivial fixture."""
    domain = (TRIVIAL / "domain.pddl").read_text(encoding="utf-8")
    problem = (TRIVIAL / "problem.pddl").read_text(encoding="utf-8")
    rows: list[dict[str, Any]] = []
    candidates: list[tuple[str, Planner | None]] = [(n, None) for n in planner_names()]
    candidates.insert(1, ("fast-downward (driver)", FastDownwardPlanner(inprocess_limit=0)))
    candidates.insert(2, ("fast-downward lama-first", FastDownwardPlanner("lama-first")))
    candidates += [(n, None) for n in EXTRA_ENGINES]
    for label, given in candidates:
        start = time.perf_counter()
        try:
            planner = given if given is not None else get_planner(label)
        except PlannerMissingError as error:
            rows.append({"planner": label, "missing": str(error)})
            continue
        setup = time.perf_counter() - start
        first = planner.solve(domain, problem, timeout)
        times, cpu = [], []
        for _ in range(repeat):
            before = _cpu_seconds()
            result = planner.solve(domain, problem, timeout)
            cpu.append(_cpu_seconds() - before)
            times.append(result.seconds)
        rows.append(
            {
                "planner": label,
                "status": result.status.value,
                "message": result.message,
                "setup_s": setup,
                "first_call_s": first.seconds,
                "min_s": min(times),
                "median_s": statistics.median(times),
                "max_s": max(times),
                "median_cpu_s": statistics.median(cpu),
                "calls": repeat,
            }
        )
    return rows


def _cpu_seconds() -> float:
    """Return the CPU time (user + system) of this process and its reaped children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def compare_searches(sizes: list[int], repeat: int, timeout: float) -> list[dict[str, Any]]:
    """Return one row per (building size, search): wall time, plan length and cost."""
    rows: list[dict[str, Any]] = []
    for size in sizes:
        problem = building(size)
        for search in SEARCHES:
            planner = FastDownwardPlanner(search)
            results = [planner.solve(INDOOR_DOMAIN, problem, timeout) for _ in range(repeat)]
            last = results[-1]
            rows.append(
                {
                    "places": size,
                    "search": search,
                    "status": last.status.value,
                    "median_s": statistics.median(r.seconds for r in results),
                    "min_s": min(r.seconds for r in results),
                    "steps": len(last.actions) if last.solved else None,
                    "cost": last.cost,
                    "message": last.message,
                }
            )
    return rows


def _seconds(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value * 1000:.1f} ms" if value < 1 else f"{value:.2f} s"


def main(argv: list[str] | None = None) -> int:
    """Run both measurements, print the tables, write the JSON; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=10, help="calls per planner (default 10)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per call")
    parser.add_argument(
        "--sizes", type=int, nargs="*", default=[1000, 3000], help="building sizes in places"
    )
    parser.add_argument("--search-repeat", type=int, default=3, help="runs per search and size")
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "planner_cost.json")
    args = parser.parse_args(argv)

    fixed = fixed_costs(args.repeat, args.timeout)
    print(f"Fixed cost of one call on the 3-place problem ({args.repeat} calls after a warm-up)")
    print(
        f"{'planner':28} {'status':10} {'min':>10} {'median':>10} {'max':>10} {'1st call':>10}"
        f" {'CPU':>10}"
    )
    for row in fixed:
        if "missing" in row:
            print(f"{row['planner']:28} {'missing':10} {row['missing']}")
            continue
        print(
            f"{row['planner']:28} {row['status']:10} {_seconds(row['min_s']):>10} "
            f"{_seconds(row['median_s']):>10} {_seconds(row['max_s']):>10} "
            f"{_seconds(row['first_call_s']):>10} {_seconds(row['median_cpu_s']):>10}"
        )
    searches = compare_searches(args.sizes, args.search_repeat, args.timeout)
    if searches:
        print("\nFast Downward searches on generated indoor buildings")
        print(f"{'places':>7} {'search':40} {'status':10} {'median':>10} {'steps':>6} {'cost':>8}")
        for row in searches:
            print(
                f"{row['places']:>7} {row['search']:40} {row['status']:10} "
                f"{_seconds(row['median_s']):>10} {row['steps'] or '-':>6} {row['cost'] or '-':>8}"
            )
    report = {
        "python": sys.version.split()[0],
        "machine": platform.platform(),
        "fixed_cost": fixed,
        "fast_downward_searches": searches,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(report, indent=2), encoding="utf-8")
    print(f"\nwritten {args.json}")
    failed = [r for r in fixed if r.get("status") not in (None, PlannerStatus.SOLVED.value)]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
