"""Commands that write worlds: ``generate`` (a building) and ``build-hierarchy`` (automatic
planning hierarchy)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

from multihier.cli.common import ExampleOption, WorldArgument, resolve_world, stdout_console
from multihier.model import Hierarchy
from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.world import save_world
from multihier.world.generate import generate_building

OutOption = Annotated[
    Path, typer.Option("--out", "-o", help="The world file to write.", show_default=False)
]


def _sizes(hierarchy: Hierarchy) -> str:
    return " → ".join(str(len(g)) for g in hierarchy.levels)


def _progress() -> Progress:
    return Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        TimeElapsedColumn(),
        console=stdout_console(),
        transient=True,
    )


def generate(
    out: OutOption,
    places: Annotated[
        int, typer.Option("--places", "-n", help="About how many ground places (100..100000).")
    ] = 1000,
    seed: Annotated[int, typer.Option("--seed", "-s", help="Random seed.")] = 0,
    planning: Annotated[
        bool,
        typer.Option("--planning/--no-planning", help="Add an automatic planning hierarchy."),
    ] = True,
) -> None:
    """Write a generated building: floors, wings, corridors, rooms, doors, keys, people."""
    console = stdout_console()
    with _progress() as progress:
        task = progress.add_task(f"generating a building of about {places} places", total=None)
        world = generate_building(places, seed)
        if planning:
            progress.update(task, description="building the planning hierarchy")
            world = with_planning_hierarchy(world, build_planning_hierarchy(world.model.ground))
        progress.update(task, description=f"writing {out}")
        save_world(world, out)
    ground = world.model.ground
    console.print(f"wrote {out}: {len(ground.vertices)} vertices, {len(ground.edges)} edges")
    for h in world.model.hierarchies.values():
        console.print(f"  {h.name} ({h.kind.value}): {_sizes(h)} symbols per level")


def build_hierarchy(
    out: OutOption,
    world: WorldArgument = None,
    example: ExampleOption = None,
    name: Annotated[str, typer.Option("--name", help="Name of the hierarchy.")] = "planning",
    max_children: Annotated[
        int, typer.Option("--max-children", help="At most this many symbols per group.")
    ] = 8,
    top_size: Annotated[
        int, typer.Option("--top-size", help="Stop when the top level has this many symbols.")
    ] = 8,
) -> None:
    """Build a planning hierarchy from the ground graph alone and write the world with it."""
    loaded = resolve_world(world, example)
    hierarchy = build_planning_hierarchy(
        loaded.model.ground, name=name, max_children=max_children, top_size=top_size
    )
    updated = with_planning_hierarchy(loaded, hierarchy)
    save_world(updated, out)
    stdout_console().print(f"wrote {out}: hierarchy {name!r} with {_sizes(hierarchy)} symbols")
