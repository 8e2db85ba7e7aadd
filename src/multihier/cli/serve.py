"""``multihier serve`` (the planning service over HTTP) and ``multihier user add NAME``."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from multihier.cli.common import ExampleOption, WorldArgument, guarded, resolve_world

#: The embedded default store (``multihier.service.store.DEFAULT_DB``; the service itself, with
#: FastAPI and SQLAlchemy, is imported only by the commands that use it).
DEFAULT_DB = "sqlite:///multihier.db"

DbOption = Annotated[
    str,
    typer.Option(
        "--db",
        metavar="URL",
        help="The database, an SQLAlchemy URL (an SQLite file is created on first start).",
    ),
]


def serve(
    db: DbOption = DEFAULT_DB,
    host: Annotated[str, typer.Option("--host", help="The address to listen on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", help="The port to listen on.")] = 8000,
    workers: Annotated[
        int,
        typer.Option(
            "--workers",
            min=1,
            help="Server processes (each keeps its own live sessions; all share the database).",
        ),
    ] = 1,
    access_log: Annotated[
        bool, typer.Option("--access-log/--no-access-log", help="Log every request.")
    ] = True,
    translators: Annotated[
        int | None,
        typer.Option(
            "--translators",
            min=0,
            help=(
                "Fast Downward translator processes per server process (default: one per "
                "core; 0 translates in the server process)."
            ),
        ),
    ] = None,
) -> None:
    """Run the planning service (OpenAPI description at /docs and /openapi.json)."""
    import os

    import uvicorn

    from multihier.service import create_app, store
    from multihier.service.app import DB_ENV, TRANSLATORS_ENV

    if translators is not None:
        os.environ[TRANSLATORS_ENV] = str(translators)  # for the worker processes too

    options: dict[str, Any] = {
        "host": host,
        "port": port,
        "log_level": "info",
        "access_log": access_log,
    }
    if workers == 1:
        uvicorn.run(create_app(db, translators=translators), **options)
        return
    engine = store.make_engine(db)  # migrate once, before the workers start
    try:
        store.migrate(engine)
    finally:
        engine.dispose()
    os.environ[DB_ENV] = db
    uvicorn.run(
        "multihier.service.app:app_from_environment", factory=True, workers=workers, **options
    )


def user_add(
    name: Annotated[str, typer.Argument(help="The person's name.")],
    admin: Annotated[bool, typer.Option("--admin", help="May manage worlds and people.")] = False,
    db: DbOption = DEFAULT_DB,
) -> None:
    """Make a person of the service and print their token (shown only this once)."""
    from multihier.service import store
    from multihier.service.auth import add_person

    engine = store.make_engine(db)
    try:
        store.migrate(engine)
        with store.transaction(engine) as conn:
            _person, token = add_person(conn, name, admin=admin)
    finally:
        engine.dispose()
    typer.echo(token)


def world_add(
    world: WorldArgument = None,
    example: ExampleOption = None,
    db: DbOption = DEFAULT_DB,
) -> None:
    """Add a world to the service's database (as an admin's upload would), checked first; a
    world of that name already there is an error and is left as it was."""
    from multihier.service import store
    from multihier.service.routes.worlds import add_world
    from multihier.world import example_path

    loaded = resolve_world(world, example)  # every problem of a bad file, with its line
    source = example_path(example) if example is not None else world
    assert source is not None
    text = source.read_text(encoding="utf-8")
    engine = store.make_engine(db)
    try:
        store.migrate(engine)
        with store.transaction(engine) as conn:
            key, _world = add_world(conn, text, None)
    finally:
        engine.dispose()
    typer.echo(f"world {loaded.name!r} added (id {key})")


def register(app: typer.Typer) -> None:
    """Add ``serve`` and the ``user`` commands (``user add``) to ``app``."""
    app.command("serve")(guarded(serve))
    users = typer.Typer(
        name="user", help="The people of the planning service.", no_args_is_help=True
    )
    users.command("add")(guarded(user_add))
    app.add_typer(users, name="user")
    worlds = typer.Typer(
        name="world", help="The worlds of the planning service.", no_args_is_help=True
    )
    worlds.command("add")(guarded(world_add))
    app.add_typer(worlds, name="world")
