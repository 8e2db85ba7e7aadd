"""The planning service: :func:`create_app` makes the FastAPI application over a database.

Errors never carry a stack trace: a :class:`~multihier.errors.MultihierError` answers 4xx with
``{"detail": "<one line>"}`` (and ``problems``, one line each, when there are several: a world
file's problems, a hierarchy's CVAGraph* violations), anything else 500 with a generic line.
"""

from __future__ import annotations

import logging
import os
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from multihier import __version__
from multihier.errors import MultihierError, UnknownSymbolError, WorldFileError
from multihier.planning.planners import fd_inprocess
from multihier.service import store
from multihier.service.deps import Context
from multihier.service.errors import InvalidError, ServiceError, UnauthorizedError
from multihier.service.limits import BodyLimit
from multihier.service.routes import hierarchies, maps, people, sessions, web, worlds

log = logging.getLogger("multihier.service")

INTERNAL = "internal error: the request could not be done (it has been logged)"


def _one_line(text: str) -> str:
    return " ".join(text.split()) or "(no message)"


def status_of(error: MultihierError) -> int:
    """The HTTP status that answers ``error``: the service's own, else 422 (bad input)."""
    if isinstance(error, ServiceError):
        return error.status
    return 422


def _problems(error: MultihierError) -> list[str]:
    if isinstance(error, InvalidError):
        return list(error.problems)
    if isinstance(error, WorldFileError):
        return list(error.problems)
    if isinstance(error, UnknownSymbolError):
        return list(error.suggestions)
    return []


async def _multihier_error(_request: Request, error: Exception) -> JSONResponse:
    assert isinstance(error, MultihierError)
    body: dict[str, object] = {"detail": _one_line(str(error))}
    problems = _problems(error)
    if problems and not isinstance(error, UnknownSymbolError):
        body["problems"] = problems
    headers = {"WWW-Authenticate": "Bearer"} if isinstance(error, UnauthorizedError) else None
    return JSONResponse(body, status_code=status_of(error), headers=headers)


async def _validation_error(_request: Request, error: Exception) -> JSONResponse:
    assert isinstance(error, RequestValidationError)
    problems = [
        f"{'.'.join(str(p) for p in e.get('loc', ()))}: {e.get('msg', 'invalid')}"
        for e in error.errors()
    ]
    first = problems[0] if problems else "invalid request"
    more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
    return JSONResponse({"detail": first + more, "problems": problems}, status_code=422)


async def _internal_error(request: Request, error: Exception) -> JSONResponse:
    log.error("%s %s failed", request.method, request.url.path, exc_info=error)
    return JSONResponse({"detail": INTERNAL}, status_code=500)


#: The environment variable that sets the number of translator processes of the service
#: (``multihier serve --translators N``); 0 translates in the server process.
TRANSLATORS_ENV = "MULTIHIER_TRANSLATORS"


def translators_from_environment() -> int | None:
    """The number of translator processes :data:`TRANSLATORS_ENV` asks for (None when it is
    unset or empty: one per core). Raises MultihierError when it is not a whole number >= 0."""
    text = os.environ.get(TRANSLATORS_ENV, "").strip()
    if not text:
        return None
    if not text.isdigit():
        raise MultihierError(
            f"{TRANSLATORS_ENV}={text!r}: the number of translator processes must be a whole "
            "number >= 0"
        )
    return int(text)


@asynccontextmanager
async def _lifespan(app: FastAPI) -> AsyncIterator[None]:
    """Before serving: what every first request would otherwise wait for, and Fast
    Downward's translator pool (shut down after serving)."""
    context: Context = app.state.context
    context.live.warm()
    pool = before = fd_inprocess.translator_pool()
    translators: int | None = app.state.translators
    if translators != 0:
        try:
            pool = fd_inprocess.use_translator_pool(translators)
        except ModuleNotFoundError:  # no Fast Downward: nothing to translate
            log.warning("Fast Downward is not installed: no translator pool")
    try:
        yield
    finally:  # a pool that was in use already (the same one kept) is its owner's to end
        if pool is not None and pool is not before and fd_inprocess.translator_pool() is pool:
            fd_inprocess.use_translator_pool(0)


def create_app(db_url: str = store.DEFAULT_DB, *, translators: int | None = None) -> FastAPI:
    """The service over the database ``db_url`` (created and migrated to the latest schema
    version when needed); returns the FastAPI application.

    While it serves (its lifespan), Fast Downward's small translations run in ``translators``
    worker processes (:func:`~multihier.planning.planners.fd_inprocess.use_translator_pool`;
    None: :data:`TRANSLATORS_ENV`, else one per core; 0: in the server process)."""
    if translators is None:
        translators = translators_from_environment()
    elif translators < 0:
        raise MultihierError(f"translators={translators}: must be >= 0")
    engine = store.make_engine(db_url)
    store.migrate(engine)
    app = FastAPI(
        title="multihier planning service",
        version=__version__,
        description=(
            "Multihierarchical interactive task planning: worlds, people, their communication "
            "hierarchies, and planning sessions in their words. Authenticate with "
            "'Authorization: Bearer <token>' (`multihier user add NAME` prints one)."
        ),
        lifespan=_lifespan,
    )
    app.state.context = Context(engine)
    app.state.translators = translators
    app.add_exception_handler(MultihierError, _multihier_error)
    app.add_exception_handler(RequestValidationError, _validation_error)
    app.add_exception_handler(Exception, _internal_error)
    app.add_middleware(BodyLimit)
    for module in (worlds, people, hierarchies, sessions, maps, web):
        app.include_router(module.router)
    return app


#: The environment variable that names the database of :func:`app_from_environment`.
DB_ENV = "MULTIHIER_DB"


def app_from_environment() -> FastAPI:
    """The service over the database the environment variable :data:`DB_ENV` names (else
    :data:`~multihier.service.store.DEFAULT_DB`): the factory that each worker process of
    ``multihier serve --workers N`` calls."""
    return create_app(os.environ.get(DB_ENV) or store.DEFAULT_DB)


__all__ = [
    "DB_ENV",
    "INTERNAL",
    "TRANSLATORS_ENV",
    "app_from_environment",
    "create_app",
    "status_of",
    "translators_from_environment",
]
