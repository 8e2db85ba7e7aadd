"""Commands of the planning layer: ``pddl`` (export a level as PDDL) and ``plan`` (plan)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from multihier.cli.common import CommandLineError, ExampleOption, WorldArgument, resolve_world
from multihier.cli.common import stdout_console as console
from multihier.planning.domain import resolve_domain
from multihier.planning.goal import parse_goal
from multihier.planning.pddl_text import DIALECTS, Dialect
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
