"""HPWA's case of a goal behind a locked door whose key lies elsewhere, on a generated building.

Generates the building of the Fig. 3 benchmark (``generate_building(places, seed)``, its planning
hierarchy by ``build_planning_hierarchy``), samples its tasks (``sample_tasks``) and plans each
by HPWA and flat with Fast Downward, after one warm-up task, as ``multihier bench`` does. Prints
per task the wall seconds, the planner's seconds, the backtracking HPWA used and the vertices it
isolated. ``--only`` plans one goal; ``--profile`` writes a cProfile of the HPWA runs.

    .venv/bin/python benchmarks/hpwa_locked.py --places 10000 --only f3D-r56-4
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import time

from multihier.bench.fig3 import prepare_world, warm_up
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import HPWAResult, flat_plan, hpwa
from multihier.planning.planners import get_planner
from multihier.planning.region import RegionCache
from multihier.world.generate import sample_tasks


def _line(mode: str, goal: str, r: HPWAResult, seconds: list[float]) -> str:
    tags = [t for rec in r.levels for t in rec.backtracking]
    planner_s = sum(rec.planner_seconds for rec in r.levels)
    return (
        f"{goal:>14} {mode:>5} {r.status!s:>10} median {statistics.median(seconds):6.2f} s "
        f"(runs {', '.join(f'{s:.2f}' for s in seconds)}) planner {planner_s:5.2f} s "
        f"steps {len(r.plan) if r.plan is not None else '-'} cost {r.cost} "
        f"validated {r.validated} flat-fallback {r.fell_back_flat} "
        f"isolated {sorted(r.isolated)} tags {tags}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--places", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tasks", type=int, default=5)
    parser.add_argument("--only", default=None, help="plan only this goal place")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--no-flat", action="store_true")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--cold", action="store_true", help="a fresh region cache per run")
    parser.add_argument("--profile", default=None, help="write a cProfile of HPWA runs here")
    args = parser.parse_args()

    planner = get_planner("fast-downward")
    warm_up(planner, args.seed)
    t0 = time.perf_counter()
    world, gen_s, hier_s = prepare_world(args.places, args.seed)
    resolve_domain(world)
    print(f"{args.places} places: generated {gen_s:.1f} s, hierarchy {hier_s:.1f} s "
          f"(ready in {time.perf_counter() - t0:.1f} s)")  # fmt: skip
    goals = sample_tasks(world, args.tasks, args.seed)
    if args.only is not None:
        goals = [args.only]
    profiler = cProfile.Profile() if args.profile else None
    for goal in goals:
        times: list[float] = []
        result = None
        for _ in range(args.repeats):
            cache = RegionCache() if args.cold else None  # None: shared, as in the bench
            if profiler is not None:
                profiler.enable()
            result = hpwa(world, goal, planner=planner, timeout=args.timeout, cache=cache)
            if profiler is not None:
                profiler.disable()
            times.append(result.seconds)
        assert result is not None
        print(_line("hpwa", goal, result, times), flush=True)
        if not args.no_flat:
            times = []
            for _ in range(args.repeats):
                result = flat_plan(world, goal, planner=planner, timeout=args.timeout)
                times.append(result.seconds)
            print(_line("flat", goal, result, times), flush=True)
    if profiler is not None:
        profiler.dump_stats(args.profile)
        pstats.Stats(args.profile).sort_stats("cumulative").print_stats(30)


if __name__ == "__main__":
    main()
