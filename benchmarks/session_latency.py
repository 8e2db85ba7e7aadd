"""How long a person waits: the latency of every session operation (docs/interaction.md).

Plays the paper's two conversations on the shipped worlds (``multihier.interaction.
conversations``) and a conversation on a generated building (``--places``, a planning
hierarchy built by ``build_planning_hierarchy``), each ``--repeat`` times with a fresh session
(nothing remembered from the previous run but what the process has loaded), and prints the
median and the worst wall time of each operation (command word), per world, with the number of
planner calls it made. The target: a median of at most 0.3 s per operation on the shipped
worlds and 1 s on a 10,000-place building.

    .venv/bin/python benchmarks/session_latency.py --repeat 3
    .venv/bin/python benchmarks/session_latency.py --places 10000 --repeat 3 --no-paper
    .venv/bin/python benchmarks/session_latency.py --places 10000 --no-paper --anothers 2

``--anothers N`` asks for another plan N times on the generated building (the second goes on
with the search of the first).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from multihier.interaction.commands import parse_command
from multihier.interaction.conversations import PAPER, Conversation
from multihier.interaction.planner import DEFAULT_PLANNER
from multihier.interaction.session import Session
from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.world import World, load_example
from multihier.world.generate import generate_building, sample_tasks

Timings = dict[str, list[tuple[float, int, bool]]]


def free_goal(world: World, seed: int) -> str:
    """A sampled goal place the robot reaches without passing a locked door (a goal behind
    one costs what HPWA costs to fetch a key; benchmarks/hpwa_quick.py measures that)."""
    ground = world.model.ground
    locked = {v.id for v in ground if v.annotations.get("state") == "locked"}
    reach, stack = {world.robot}, [world.robot]
    while stack:
        for e in ground.out_edges(stack.pop()):
            if e.type == "nav" and e.ter not in reach and e.ter not in locked:
                reach.add(e.ter)
                stack.append(e.ter)
    tasks = sample_tasks(world, 12, seed)
    return next((t for t in tasks if t in reach), tasks[0])


def building_conversation(world: World, seed: int, anothers: int = 1) -> Conversation:
    """A conversation on a generated building: a goal room in the occupant's words, the
    table, a detail, a wing avoided, ``anothers`` times another plan, a suggested way, the
    final plan."""
    occupant = world.model.hierarchy("occupant")
    goal = free_goal(world, seed)
    room = occupant.supervertex(goal, 1)
    goal_wing = occupant.supervertex(goal, 2)
    robot_wing = occupant.supervertex(world.robot, 2)
    assert room is not None
    floors = sorted({f for w in (robot_wing, goal_wing) if w and (f := occupant.supervertex(w, 3))})
    # A wing the task does not need: on the goal's floor, not the goal's nor the floor's core.
    wings = [
        w
        for w in occupant.symbols(2)
        if w not in (goal_wing, robot_wing)
        and occupant.supervertex(w, 3) in floors
        and "core" not in occupant.label(w)
    ]
    avoid = occupant.label(wings[0]) if wings else occupant.label(room)
    via = [occupant.label(f) for f in floors]
    return Conversation(
        world=world.name,
        person="occupant",
        title=f"a generated building of {len(world.model.ground)} places",
        story="",
        commands=(
            f"go to {occupant.label(room)}",
            "table",
            "detail",
            f"avoid {avoid}",
            *["another"] * anothers,
            f"via {', '.join(dict.fromkeys(via))}",
            "finish",
        ),
    )


def play(world: World, conversation: Conversation, planner: str, timings: Timings) -> None:
    """Play ``conversation`` once with a fresh session, adding each operation's wall time."""
    session = Session(world, conversation.person, planner)
    for command in conversation.commands:
        verb = parse_command(command).verb.value
        calls = session.planner.calls - session.planner.hits
        start = time.perf_counter()
        reply = session.apply(command)
        seconds = time.perf_counter() - start
        made = session.planner.calls - session.planner.hits - calls
        timings[verb].append((seconds, made, reply.ok))
        if not reply.ok:
            print(f"  ! {command}: {reply.message.splitlines()[0]}", file=sys.stderr)


def summary(name: str, timings: Timings) -> dict[str, Any]:
    """Median and worst seconds per operation, and the planner calls it made (median)."""
    ops = {}
    for verb, runs in timings.items():
        seconds = [s for s, _, _ in runs]
        ops[verb] = {
            "median_s": round(statistics.median(seconds), 3),
            "max_s": round(max(seconds), 3),
            "planner_calls": statistics.median(c for _, c, _ in runs),
            "runs": len(runs),
            "failed": sum(not ok for _, _, ok in runs),
        }
    every = [s for runs in timings.values() for s, _, _ in runs]
    return {
        "world": name,
        "operations": ops,
        "median_s": round(statistics.median(every), 3),
    }


def print_summary(result: dict[str, Any]) -> None:
    print(f"\n{result['world']}: median over all operations {result['median_s']:.3f} s")
    print(f"  {'operation':10} {'median s':>9} {'max s':>7} {'planner calls':>14} {'failed':>7}")
    for verb, op in result["operations"].items():
        print(
            f"  {verb:10} {op['median_s']:9.3f} {op['max_s']:7.3f} "
            f"{op['planner_calls']:14} {op['failed']:7}"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--repeat", type=int, default=3, help="plays of each conversation")
    parser.add_argument("--planner", default=DEFAULT_PLANNER)
    parser.add_argument("--places", type=int, nargs="*", default=[], help="generated sizes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-paper", action="store_true", help="skip the shipped worlds")
    parser.add_argument(
        "--anothers", type=int, default=1, help="'another' commands on a generated building"
    )
    parser.add_argument("--json", type=Path, help="write the results here")
    args = parser.parse_args(argv)
    results = []
    print(
        f"python {platform.python_version()}, {os.cpu_count()} cores, "
        f"load {os.getloadavg()[0]:.2f}, planner {args.planner}, {args.repeat} plays"
    )
    if not args.no_paper:
        for conversation in PAPER:
            world = load_example(conversation.world)
            timings: Timings = defaultdict(list)
            for _ in range(args.repeat):
                play(world, conversation, args.planner, timings)
            results.append(summary(conversation.world, timings))
            print_summary(results[-1])
    for places in args.places:
        start = time.perf_counter()
        base = generate_building(places, args.seed)
        world = with_planning_hierarchy(base, build_planning_hierarchy(base.model.ground))
        made = time.perf_counter() - start
        conversation = building_conversation(world, args.seed, args.anothers)
        print(f"\ngenerated {len(world.model.ground)} places in {made:.1f} s:")
        for command in conversation.commands:
            print(f"  {command}")
        timings = defaultdict(list)
        for _ in range(args.repeat):
            play(world, conversation, args.planner, timings)
        results.append(summary(f"building-{places}", timings))
        print_summary(results[-1])
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
