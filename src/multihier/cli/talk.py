"""Talking with the planner: ``talk`` (a prompt), ``session`` (a script), ``demo`` (the paper).

- ``multihier talk WORLD|--example NAME [--user U]``: an interactive prompt; each line is a
  command (``help`` lists them), answered with the plan in the person's words. Line editing,
  history and completion of command words and labels (Tab) come from ``readline``.
- ``multihier session WORLD|--example NAME [--user U] --script FILE [--json]``: the commands of
  FILE, one a line (blank lines and lines starting with ``#`` skipped), and the answers; with
  ``--json``, a list with one entry per command: ``command``, ``ok``, ``message``, ``report``
  (the schemas and readings per level of the person's hierarchy, in their labels) and
  ``plan`` (the current plan as ``multihier plan --json`` writes one, with its level). Exits 2
  when a command could not be done (after running them all).
- ``multihier demo``: the paper's two conversations, end to end, as the person reads them.

``--user`` may be left out when the world has one communication hierarchy.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.rule import Rule
from rich.text import Text

from multihier.cli.common import (
    EXIT_ERROR,
    CommandLineError,
    ExampleOption,
    WorldArgument,
    guarded,
    resolve_world,
    stdout_console,
)
from multihier.interaction.commands import SYNONYMS, Vocabulary
from multihier.interaction.conversations import PAPER
from multihier.interaction.planner import DEFAULT_PLANNER
from multihier.interaction.report import plan_json
from multihier.interaction.session import Session
from multihier.interaction.state import Reply
from multihier.world import load_example

UserOption = Annotated[
    str | None,
    typer.Option(
        "--user",
        "-u",
        metavar="U",
        help="Whose words: the owner (or name) of a communication hierarchy. "
        "Not needed when the world has one.",
        show_default=False,
    ),
]
PlannerOption = Annotated[
    str,
    typer.Option(
        "--planner",
        "-p",
        metavar="NAME",
        help="The embedded planner: fast-downward-optimal, or a registry name.",
    ),
]
ScriptOption = Annotated[
    Path,
    typer.Option(
        "--script",
        "-s",
        metavar="FILE",
        help="The commands, one a line ('#' starts a comment line).",
        show_default=False,
    ),
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="Print one JSON entry per command instead of text.")
]

QUIT = ("quit", "exit", "bye")


def script_lines(text: str) -> list[str]:
    """The commands of a script: its lines without blank ones and ``#`` comment lines."""
    return [
        line.strip()
        for line in text.splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    ]


def reply_json(reply: Reply) -> dict[str, Any]:
    """One entry of ``session --json``."""
    report = reply.report
    return {
        "command": reply.command,
        "ok": reply.ok,
        "message": reply.message,
        "report": None if report is None else report.to_json(),
        "plan": None if report is None else plan_json(report),
    }


def print_reply(console: Console, reply: Reply, *, who: str = "you") -> None:
    """A command and its answer, as a person reads them."""
    console.print(Text.assemble((f"{who}> ", "bold green"), (reply.command, "bold")))
    style = "" if reply.ok else "red"
    for line in reply.message.splitlines():
        text = Text(line, style=style)
        if line.rstrip().endswith("(you)"):
            text.stylize("bold yellow")
        console.print(text)
    console.print()


# -- talk -------------------------------------------------------------------------------------


class Completer:
    """Tab completion of command words and of the person's labels (for ``readline``)."""

    def __init__(self, vocabulary: Vocabulary) -> None:
        self.labels = vocabulary.labels()
        self.verbs = sorted({w for w in SYNONYMS if w.isalpha() or " " in w} | set(QUIT))
        self._matches: list[str] = []

    def candidates(self, line: str) -> list[str]:
        """Completions of the last piece of ``line`` (after the last comma)."""
        _, comma, piece = line.rpartition(",")
        lead = piece[: len(piece) - len(piece.lstrip())]
        piece = piece.lstrip()
        if not comma:
            words = piece.split(" ")
            for verb in sorted(self.verbs, key=len, reverse=True):
                if piece.lower().startswith(verb + " "):
                    rest = piece[len(verb) + 1 :]
                    return [f"{piece[: len(verb) + 1]}{x}" for x in self._labels(rest)]
            if len(words) == 1:
                return [v for v in self.verbs if v.startswith(piece.lower())]
            return []
        return [lead + x for x in self._labels(piece)]

    def _labels(self, prefix: str) -> list[str]:
        p = prefix.lower()
        return [x for x in self.labels if x.lower().startswith(p)]

    def complete(self, text: str, state: int) -> str | None:
        """The readline completer: ``state``-th completion of ``text``."""
        if state == 0:
            self._matches = self.candidates(text)
        return self._matches[state] if state < len(self._matches) else None


def _readline(completer: Completer) -> None:
    try:
        import readline
    except ImportError:  # pragma: no cover - not on every platform
        return
    readline.set_completer_delims(",")
    readline.set_completer(completer.complete)
    readline.parse_and_bind("tab: complete")


def talk(
    world: WorldArgument = None,
    example: ExampleOption = None,
    user: UserOption = None,
    planner: PlannerOption = DEFAULT_PLANNER,
) -> None:
    """Talk with the planner about a task, in your own words ('help' lists the commands)."""
    loaded = resolve_world(world, example)
    session = Session(loaded, user, planner)
    console = stdout_console()
    owner = session.person.owner or session.person.name
    console.print(
        Text(
            f"world {loaded.name}, words of {owner}, planner {planner}. "
            "Say where to go (e.g. 'go to …'), 'help' for the commands, 'quit' to leave.",
            style="bold",
        )
    )
    _readline(Completer(session.vocabulary))
    while True:
        try:
            line = input("you> ")
        except (EOFError, KeyboardInterrupt):
            console.print()
            break
        if not line.strip():
            continue
        if line.strip().lower() in QUIT:
            break
        reply = session.apply(line)
        style = "" if reply.ok else "red"
        console.print(Text(reply.message, style=style))
        console.print()


# -- session ----------------------------------------------------------------------------------


def run_script(session: Session, lines: Iterable[str]) -> list[Reply]:
    """The replies of ``session`` to each line, in order."""
    return [session.apply(line) for line in lines]


def session_command(
    script: ScriptOption,
    world: WorldArgument = None,
    example: ExampleOption = None,
    user: UserOption = None,
    as_json: JsonOption = False,
    planner: PlannerOption = DEFAULT_PLANNER,
) -> None:
    """Play a scripted conversation: one command a line, each answered."""
    try:
        text = script.read_text(encoding="utf-8")
    except OSError as exc:
        raise CommandLineError(f"{script}: cannot read ({exc.strerror or exc})") from None
    loaded = resolve_world(world, example)
    session = Session(loaded, user, planner)
    replies = run_script(session, script_lines(text))
    if as_json:
        typer.echo(json.dumps([reply_json(r) for r in replies], indent=2, ensure_ascii=False))
    else:
        console = stdout_console()
        for reply in replies:
            print_reply(console, reply)
    failed = [(k, r) for k, r in enumerate(replies, start=1) if not r.ok]
    if failed:
        k, first = failed[0]
        reason = first.message.splitlines()[0] if first.message else "failed"
        typer.echo(
            f"error: {script}: {len(failed)} of {len(replies)} commands failed "
            f"(command {k}, {first.command!r}: {reason})",
            err=True,
        )
        raise typer.Exit(EXIT_ERROR)


# -- demo -------------------------------------------------------------------------------------


def demo(planner: PlannerOption = DEFAULT_PLANNER) -> None:
    """Play the paper's two conversations, end to end, as the person reads them."""
    console = stdout_console()
    console.print(
        Text(
            "multihier demo: the two conversations of the paper (Galindo, Fernández-Madrigal, "
            "González 2008). The person speaks in their own words; the robot plans with HPWA "
            "over its planning hierarchy and answers in the person's words.",
            style="bold",
        )
    )
    for conversation in PAPER:
        world = load_example(conversation.world)
        session = Session(world, conversation.person, planner)
        console.print(Rule(Text(conversation.title, style="bold")))
        console.print(Text(conversation.story, style="italic"))
        console.print()
        for command in conversation.commands:
            print_reply(console, session.apply(command), who=conversation.person)


def register(app: typer.Typer) -> None:
    """Add ``talk``, ``session`` and ``demo`` to ``app``."""
    app.command("talk")(guarded(talk))
    app.command("session")(guarded(session_command))
    app.command("demo")(guarded(demo))
