"""Commands of the planning layer: ``pddl`` (export a level as PDDL) and ``plan`` (plan)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from multihier.cli.common import CommandLineError, ExampleOption, WorldArgument, resolve_world
from multihier.cli.common import stdout_console as console
from multihier.planning.domain import resolve_domain
from multihier.planning.goal import parse_goal
from multihier.planning.hpwa import HPWAResult, flat_plan, hpwa
from multihier.planning.pddl_text import DIALECTS, Dialect
from multihier.planning.planners import get_planner
from multihier.planning.problem import PlanningProblem, build_problem
from multihier.world import World

GoalOption = Annotated[
    str | None,
    typer.Option(
        "--goal",
        "-g",
        help="A vertex id, a label of any hierarchy (e.g. 'Desk', \"Sam's Office\"), "
        "or PDDL facts such as '(robot-at desk) (holding key1)'.",
        show_default=False,
    ),
]


def export_problem(
    world: World,
    goal: str | None,
    hierarchy: str | None = None,
    level: str | None = None,
) -> PlanningProblem:
    """The planning problem of the ground (or of one level of one hierarchy) with the goal."""
    domain = resolve_domain(world)
    goal_facts = parse_goal(world, goal, domain) if goal else ()
    if hierarchy is None and level is None:
        return build_problem(
            world.model.ground,
            domain,
            robot=world.robot,
            goal=goal_facts,
            facts=world.facts,
            name=world.name,
        )
    if hierarchy is None or level is None:
        raise CommandLineError("--hierarchy and --level go together")
    h = world.model.hierarchy(hierarchy)
    index = h.level_index(int(level) if level.isdigit() else level)
    return build_problem(
        h.level(index),
        domain,
        robot=world.robot,
        goal=goal_facts,
        facts=world.facts,
        ground=h.abstraction(0, index) if index else None,
        name=f"{world.name}-{h.name}-{h.level_names[index]}",
    )


def pddl(
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Folder to write domain.pddl and problem.pddl.")
    ],
    world: WorldArgument = None,
    example: ExampleOption = None,
    goal: GoalOption = None,
    hierarchy: Annotated[
        str | None, typer.Option("--hierarchy", help="Export a level of this hierarchy.")
    ] = None,
    level: Annotated[
        str | None, typer.Option("--level", help="The level (index or name) to export.")
    ] = None,
    dialect: Annotated[
        str,
        typer.Option(
            "--dialect",
            help="action-costs (Fast Downward), numeric-fluents (pddl package, ENHSP) or "
            "strips (pyperplan).",
        ),
    ] = "action-costs",
) -> None:
    """Write the planning problem of the ground (or of one level) as domain.pddl + problem.pddl."""
    if dialect not in DIALECTS:
        raise CommandLineError(f"unknown dialect {dialect!r}: use one of {', '.join(DIALECTS)}")
    loaded = resolve_world(world, example)
    problem = export_problem(loaded, goal, hierarchy, level)
    chosen: Dialect = dialect
    domain_text, problem_text = problem.to_pddl(chosen)
    if out.exists() and not out.is_dir():
        raise CommandLineError(f"--out {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    (out / "domain.pddl").write_text(domain_text, encoding="utf-8")
    (out / "problem.pddl").write_text(problem_text, encoding="utf-8")
    console().print(
        f"wrote {out / 'domain.pddl'} and {out / 'problem.pddl'}: "
        f"{len(problem.objects)} objects, {len(problem.init)} facts, {len(problem.goal)} goal facts"
    )


def result_json(world: World, problem: PlanningProblem, result: HPWAResult) -> dict[str, Any]:
    """The JSON of ``multihier plan --json``: status, the steps (action, args as vertex ids,
    labels, performer, the step as PDDL in the names of ``problem``), cost, seconds, planner."""
    domain = problem.domain
    ground = world.model.ground
    steps = []
    for action in result.plan.actions if result.plan is not None else ():
        names = [problem.names.name(a) if a in problem.names else a for a in action.args]
        steps.append(
            {
                "action": action.name,
                "args": list(action.args),
                "labels": [
                    ground.vertices[a].name if a in ground.vertices else a for a in action.args
                ],
                "performer": domain.operator(action.name).performer,
                "pddl": f"({' '.join([action.name, *names])})",
            }
        )
    return {
        "status": result.status.value,
        "plan": steps,
        "cost": result.cost,
        "seconds": round(result.seconds, 4),
        "planner": result.planner,
        "hierarchy": result.hierarchy,
        "fell_back_flat": result.fell_back_flat,
        "validated": result.validated,
        "levels": [
            {
                "level": r.level,
                "symbols": len(r.symbols),
                "facts": r.facts,
                "planner_seconds": round(r.planner_seconds, 4),
                "steps": len(r.plan.actions),
                "backtracking": list(r.backtracking),
            }
            for r in result.levels
        ],
        "message": result.message,
    }


def plan(
    world: WorldArgument = None,
    example: ExampleOption = None,
    goal: GoalOption = None,
    flat: Annotated[
        bool, typer.Option("--flat", help="Plan on the whole ground in one go (no hierarchy).")
    ] = False,
    hierarchy: Annotated[
        str, typer.Option("--hierarchy", help="The planning hierarchy HPWA uses.")
    ] = "planning",
    planner: Annotated[
        str, typer.Option("--planner", "-p", help="Embedded planner (fast-downward, pyperplan…).")
    ] = "fast-downward",
    timeout: Annotated[float, typer.Option("--timeout", help="Seconds per planner call.")] = 60.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
) -> None:
    """Plan a goal: with HPWA over a planning hierarchy, or flat with --flat."""
    if not goal:
        raise CommandLineError("give a --goal: a vertex id, a label, or PDDL facts")
    loaded = resolve_world(world, example)
    problem = export_problem(loaded, goal)
    get_planner(planner)  # an unknown or missing planner is an error before any work
    if flat:
        result = flat_plan(loaded, problem.goal, planner=planner, timeout=timeout)
    else:
        loaded.model.hierarchy(hierarchy)
        result = hpwa(loaded, problem.goal, hierarchy=hierarchy, planner=planner, timeout=timeout)
    data = result_json(loaded, problem, result)
    if as_json:
        typer.echo(json.dumps(data, indent=2, ensure_ascii=False))
    else:
        out = console()
        how = "flat" if flat else f"HPWA over {hierarchy!r}"
        out.print(f"{result.status.value}: {how}, {result.planner}, {result.seconds:.2f} s")
        for i, step in enumerate(data["plan"], start=1):
            who = "" if step["performer"] == "robot" else f"  ({step['performer']})"
            words = " ".join(f'"{w}"' if " " in w else w for w in step["labels"])
            out.print(f"{i:3}. ({step['action'].upper()} {words}){who}", markup=False)
        if result.cost is not None:
            out.print(f"cost {result.cost:g}")
        if result.message:
            out.print(result.message)
    if not result.solved:
        if not as_json:
            typer.echo(f"error: no plan: {result.status.value}: {result.message}", err=True)
        raise typer.Exit(1)
