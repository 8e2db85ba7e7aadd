"""People: admins make them (the answer carries the token, once); a person reads self."""

from __future__ import annotations

from typing import Any

import sqlalchemy as sa
from fastapi import APIRouter

from multihier.service import store
from multihier.service.auth import add_person
from multihier.service.deps import AdminDep, ContextDep, PersonDep, RowId
from multihier.service.errors import NotFoundError
from multihier.service.schemas import PersonCreated, PersonIn, PersonOut, error_responses

router = APIRouter(prefix="/people", tags=["people"])

_ERRORS = error_responses(401, 403, 404, 409, 422)


@router.post("", status_code=201, response_model=PersonCreated, responses=_ERRORS)
def create_person(body: PersonIn, _admin: AdminDep, context: ContextDep) -> dict[str, Any]:
    """Make a person; answers them with their token (shown only here)."""
    with store.transaction(context.engine) as conn:
        person, token = add_person(conn, body.name, admin=body.admin)
    return {"id": person.id, "name": person.name, "admin": person.admin, "token": token}


@router.get("", response_model=list[PersonOut], responses=_ERRORS)
def list_people(_admin: AdminDep, context: ContextDep) -> list[dict[str, Any]]:
    """Every person (admins only)."""
    t = store.people
    with store.reading(context.engine) as conn:
        rows = conn.execute(sa.select(t.c.id, t.c.name, t.c.admin).order_by(t.c.id)).all()
    return [{"id": r.id, "name": r.name, "admin": r.admin} for r in rows]


@router.get("/me", response_model=PersonOut, responses=_ERRORS)
def read_me(person: PersonDep) -> dict[str, Any]:
    """The person who asks."""
    return {"id": person.id, "name": person.name, "admin": person.admin}


@router.get("/{person_id}", response_model=PersonOut, responses=_ERRORS)
def read_person(person_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """A person: oneself, or anyone for an admin (another's is 404)."""
    if person_id == person.id:
        return {"id": person.id, "name": person.name, "admin": person.admin}
    if not person.admin:
        raise NotFoundError(f"no person {person_id}")
    t = store.people
    with store.reading(context.engine) as conn:
        row = conn.execute(
            sa.select(t.c.id, t.c.name, t.c.admin).where(t.c.id == person_id)
        ).first()
    if row is None:
        raise NotFoundError(f"no person {person_id}")
    return {"id": row.id, "name": row.name, "admin": row.admin}
