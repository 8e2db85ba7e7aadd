"""The command line: ``multihier`` with examples, check, translations, pddl, plan, solve, generate,
build-hierarchy, bench, talk, session, demo, serve and user.

The console script ``multihier`` runs :data:`app`. Every command runs inside
:func:`multihier.cli.common.guarded`, so an error is one line on stderr and an exit code
(2 for a problem with the input, 1 for an internal error), never a traceback.
"""

from __future__ import annotations

from typing import Annotated

import typer

from multihier import __version__
from multihier.cli.bench import bench
from multihier.cli.build import build_hierarchy, generate
from multihier.cli.common import guarded
from multihier.cli.planning import pddl, plan
from multihier.cli.serve import register as register_serve
from multihier.cli.solve import solve
from multihier.cli.talk import register as register_talk
from multihier.cli.translations import translations
from multihier.cli.world import check, examples

app = typer.Typer(
    name="multihier",
    help="Multihierarchical interactive task planning: one world model, several hierarchies.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
)

for command in (
    examples,
    check,
    translations,
    pddl,
    plan,
    solve,
    generate,
    build_hierarchy,
    bench,
):
    app.command()(guarded(command))
register_talk(app)
register_serve(app)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"multihier {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_print_version, is_eager=True, help="Print the version."
        ),
    ] = False,
) -> None:
    """Multihierarchical interactive task planning (Galindo, Fernández-Madrigal, González 2008)."""


__all__ = ["app"]
