"""What every command shares: the console, finding the world, and the error guard.

The guard is the one place where errors become exit codes: a :class:`MultihierError` is a
problem with the user's input (``error: <message>`` on stderr, exit 2), anything else is a bug
(``internal error: <type>: <message>``, exit 1). Neither prints a traceback unless the
environment variable ``MULTIHIER_DEBUG`` is ``1``.
"""

from __future__ import annotations

import functools
import os
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, ParamSpec, TypeVar

import typer
from rich.console import Console

from multihier.errors import MultihierError, WorldFileError
from multihier.world import World, load_example, load_world

DEBUG_ENV = "MULTIHIER_DEBUG"
EXIT_INTERNAL = 1
EXIT_ERROR = 2

P = ParamSpec("P")
R = TypeVar("R")


def stdout_console() -> Console:
    """A Rich console on standard output, made when a command runs (so that the width in
    ``COLUMNS`` and a captured ``sys.stdout`` are the ones of that run)."""
    return Console(highlight=False)


class CommandLineError(MultihierError):
    """The command line itself is wrong, e.g. both a WORLD file and ``--example`` are given."""


WorldArgument = Annotated[
    Path | None,
    typer.Argument(
        metavar="WORLD",
        help="A world file (YAML, multihier-world/1). Give this or --example.",
        show_default=False,
    ),
]
ExampleOption = Annotated[
    str | None,
    typer.Option(
        "--example",
        "-e",
        metavar="NAME",
        help="A shipped world instead of a file (see `multihier examples`).",
        show_default=False,
    ),
]


def resolve_world(path: Path | None, example: str | None) -> World:
    """The world named on the command line: the file ``path`` or the shipped ``example``.

    Exactly one of the two must be given; raises :class:`CommandLineError` otherwise, and the
    loader's :class:`WorldFileError` or :class:`UnknownSymbolError` for a bad file or name.
    """
    if path is not None and example is not None:
        raise CommandLineError(
            f"give either a WORLD file or --example NAME, not both ({path} and {example!r})"
        )
    if example is not None:
        return load_example(example)
    if path is None:
        raise CommandLineError("give a WORLD file or --example NAME (see `multihier examples`)")
    return load_world(path)


def error_lines(exc: MultihierError) -> list[str]:
    """The lines that report ``exc``: one per problem of a world file, else its message."""
    if isinstance(exc, WorldFileError) and exc.problems:
        return [f"error: {problem}" for problem in exc.problems]
    return [f"error: {exc}"]


def _debug() -> bool:
    return os.environ.get(DEBUG_ENV) == "1"


def guarded(command: Callable[P, R]) -> Callable[P, R]:
    """``command`` wrapped so that no exception leaves it as a traceback.

    Returns a function with the same signature (Typer reads it through ``__wrapped__``).
    ``typer.Exit`` and ``typer.Abort`` pass through unchanged.
    """

    @functools.wraps(command)
    def run(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            return command(*args, **kwargs)
        except (typer.Exit, typer.Abort):
            raise
        except MultihierError as exc:
            if _debug():
                traceback.print_exc(file=sys.stderr)
            for line in error_lines(exc):
                typer.echo(line, err=True)
            raise typer.Exit(EXIT_ERROR) from None
        except Exception as exc:
            if _debug():
                traceback.print_exc(file=sys.stderr)
            message = " ".join(str(exc).split()) or "(no message)"
            typer.echo(f"internal error: {type(exc).__name__}: {message}", err=True)
            raise typer.Exit(EXIT_INTERNAL) from None

    return run
