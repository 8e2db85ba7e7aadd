"""What the routes depend on, as ``Annotated`` aliases: the service's context and the person
who asks."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Annotated

from fastapi import Depends, Path, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.engine import Engine

from multihier.service import store
from multihier.service.auth import Person, person_of_token
from multihier.service.errors import ForbiddenError
from multihier.service.live import LiveSessions
from multihier.service.worldtext import WorldCache


class SessionLocks:
    """One lock per session, so that requests on one session run one after the other."""

    def __init__(self) -> None:
        self._locks: dict[int, threading.Lock] = {}
        self._guard = threading.Lock()

    def of(self, session_id: int) -> threading.Lock:
        """The lock of session ``session_id``."""
        with self._guard:
            return self._locks.setdefault(session_id, threading.Lock())


@dataclass
class Context:
    """The service's explicit context: its database, loaded worlds, session locks and live
    sessions (which share the loaded worlds)."""

    engine: Engine
    worlds: WorldCache = field(default_factory=WorldCache)
    locks: SessionLocks = field(default_factory=SessionLocks)
    live: LiveSessions = field(init=False)

    def __post_init__(self) -> None:
        self.live = LiveSessions(self.worlds)


_bearer = HTTPBearer(auto_error=False, description="The person's token (multihier user add).")


def get_context(request: Request) -> Context:
    """The context of the app serving ``request``."""
    context: Context = request.app.state.context
    return context


ContextDep = Annotated[Context, Depends(get_context)]


def current_person(
    context: ContextDep,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> Person:
    """The person whose bearer token the request carries (401 for none)."""
    with store.reading(context.engine) as conn:
        return person_of_token(conn, None if credentials is None else credentials.credentials)


PersonDep = Annotated[Person, Depends(current_person)]


def current_admin(person: PersonDep) -> Person:
    """The person, who must be an admin (403 otherwise)."""
    if not person.admin:
        raise ForbiddenError(f"only an admin may do this ({person.name!r} is not one)")
    return person


AdminDep = Annotated[Person, Depends(current_admin)]


#: A row id in a path (``/sessions/{session_id}``): 1 to :data:`~multihier.service.store.MAX_ID`
#: (a larger number is refused with 422 before it reaches the database, which cannot hold it).
RowId = Annotated[int, Path(ge=1, le=store.MAX_ID, description="An id, as listed.")]
