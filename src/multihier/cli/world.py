"""Commands about world files: ``examples`` (the shipped worlds) and ``check`` (one world)."""

from __future__ import annotations

import json
from typing import Annotated

import typer
from rich.table import Table
from rich.text import Text

from multihier.cli.common import (
    ExampleOption,
    WorldArgument,
    resolve_world,
    stdout_console,
)
from multihier.cli.summary import print_summary, summary_data
from multihier.world import list_examples, load_example

JsonOption = Annotated[
    bool, typer.Option("--json", help="Print the summary as JSON instead of tables.")
]


def examples() -> None:
    """List the shipped example worlds: name, description, size."""
    console = stdout_console()
    listing = Table.grid(padding=(0, 2))
    listing.add_column(style="bold cyan", no_wrap=True)
    listing.add_column()
    for name in list_examples():
        world = load_example(name)
        ground = world.model.ground
        size = (
            f"{len(ground.vertices)} vertices, {len(ground.edges)} edges; "
            f"hierarchies: {', '.join(world.model.hierarchies)}"
        )
        listing.add_row(Text(name), Text.assemble((size, "bold"), "\n", world.description))
    console.print(Text("shipped worlds", style="bold"))
    console.print(listing)
    console.print(Text("Use one with:  multihier check --example NAME"))


def check(
    world: WorldArgument = None,
    example: ExampleOption = None,
    as_json: JsonOption = False,
) -> None:
    """Load a world, print its levels, verify it is in CVAGraph*.

    The loader checks CVAGraph* and refuses a world outside it (every violation on its own
    line, exit 2), so a world that loads is in CVAGraph* and is not checked a second time.
    """
    loaded = resolve_world(world, example)
    if as_json:
        typer.echo(json.dumps(summary_data(loaded, ()), indent=2, ensure_ascii=False))
    else:
        print_summary(loaded, (), stdout_console())
