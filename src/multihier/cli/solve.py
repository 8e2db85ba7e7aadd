"""The ``solve`` command: HPWA on any PDDL domain and problem.

``multihier solve DOMAIN.pddl PROBLEM.pddl [--planner NAME] [--flat] [--json] [--timeout S]``
reads the problem's objects and relations as a graph, builds a planning hierarchy
automatically and runs HPWA (:mod:`multihier.planning.hpwa_pddl`). It prints the plan, one
step a line in the problem's own names, or with ``--json`` the JSON of ``multihier plan
--json`` with one record per level. Exit codes: 0 solved; 1 unsolvable, out of time or a
planner failure (the status on stderr, and the JSON on stdout with ``--json``); 2 a missing
or malformed file (one line, through the command guard).
"""

from __future__ import annotations

import json as json_module
from pathlib import Path
from typing import Annotated

import typer

from multihier.cli.common import CommandLineError
from multihier.planning.hpwa_pddl import DEFAULT_SOLVE_PLANNER, SolveResult, solve_pddl

EXIT_NOT_SOLVED = 1


def _read(path: Path, what: str) -> str:
    if not path.exists():
        raise CommandLineError(f"{what} file {path} does not exist")
    if not path.is_file():
        raise CommandLineError(f"{what} file {path} is not a file")
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CommandLineError(f"{what} file {path} cannot be read: {exc}") from None


def solve(
    domain: Annotated[Path, typer.Argument(metavar="DOMAIN.pddl", help="The PDDL domain.")],
    problem: Annotated[Path, typer.Argument(metavar="PROBLEM.pddl", help="The PDDL problem.")],
    planner: Annotated[
        str,
        typer.Option(
            "--planner",
            "-p",
            help="The embedded planner: a registry name, or fast-downward:SEARCH (an alias "
            "such as lama-first, or a search expression).",
        ),
    ] = DEFAULT_SOLVE_PLANNER,
    flat: Annotated[
        bool, typer.Option("--flat", help="Plan the ground problem in one go, without HPWA.")
    ] = False,
    json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    timeout: Annotated[
        float, typer.Option("--timeout", "-t", help="Seconds for the whole run.", min=0.0)
    ] = 300.0,
) -> None:
    """Plan for a PDDL problem with HPWA over an automatic hierarchy of its objects."""
    domain_text = _read(domain, "domain")
    problem_text = _read(problem, "problem")
    result = solve_pddl(
        domain_text,
        problem_text,
        planner=planner,
        flat=flat,
        timeout=timeout,
        domain_source=str(domain),
        problem_source=str(problem),
    )
    if json:
        typer.echo(json_module.dumps(result.to_json(), indent=2))
    else:
        _print(result)
    if not result.solved:
        message = f": {result.message}" if result.message else ""
        typer.echo(f"{result.status}{message}", err=True)
        raise typer.Exit(EXIT_NOT_SOLVED)


def _print(result: SolveResult) -> None:
    """Print the plan, one PDDL step a line (never wrapped), then a comment line."""
    if not result.solved:
        return
    for step in result.actions:
        typer.echo(result.step_json(step)["pddl"])
    levels = ", ".join(
        f"{r.name}: {r.objects} objects {r.planner_seconds:.2f} s" for r in result.levels
    )
    flat = " (fell back to flat)" if result.fell_back_flat else ""
    typer.echo(
        f"; {len(result.actions)} steps, cost {result.cost:g}, {result.seconds:.2f} s, "
        f"planner {result.planner}{flat}; {levels}"
    )
