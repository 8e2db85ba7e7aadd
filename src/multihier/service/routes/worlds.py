"""Worlds: admins upload world files (YAML text, checked: every problem answered with 422),
anyone signed in lists and reads them, admins delete them."""

from __future__ import annotations

from typing import Annotated, Any

import sqlalchemy as sa
from fastapi import APIRouter, Body
from sqlalchemy.engine import Connection

from multihier.service import store
from multihier.service.deps import AdminDep, ContextDep, PersonDep
from multihier.service.errors import ConflictError, InvalidError, NotFoundError
from multihier.service.schemas import WorldOut, WorldSummary, error_responses
from multihier.service.worldtext import parse_world
from multihier.world import World

router = APIRouter(prefix="/worlds", tags=["worlds"])

_ERRORS = error_responses(401, 403, 404, 409, 413, 422)

YamlBody = Annotated[
    str,
    Body(
        media_type="application/yaml",
        description="A world file (multihier-world/1), as text.",
    ),
]


def world_row(conn: Connection, key: str) -> sa.Row[Any]:
    """The world named ``key``, or with the id ``key``; raises :class:`NotFoundError`."""
    t = store.worlds
    where = t.c.name == key
    if key.isascii() and key.isdigit() and int(key) <= store.MAX_ID:  # an id the database holds
        where = sa.or_(where, t.c.id == int(key))
    row = conn.execute(sa.select(t).where(where).order_by(t.c.id)).first()
    if row is None:
        raise NotFoundError(f"no world {key!r}")
    return row


def summary(row_id: int, world: World) -> dict[str, Any]:
    """The summary fields of ``world``, stored with id ``row_id``."""
    model = world.model
    return {
        "id": row_id,
        "name": world.name,
        "description": world.description,
        "vertices": len(model.ground.vertices),
        "edges": len(model.ground.edges),
        "hierarchies": {n: h.kind.value for n, h in model.hierarchies.items()},
        "robot": world.robot,
    }


def add_world(conn: Connection, text: str, admin_id: int | None) -> tuple[int, World]:
    """Store the world file ``text`` (checked: :class:`InvalidError` with every problem; a name
    taken is :class:`ConflictError`); returns its id and the world."""
    world = parse_world(text)
    if len(world.name) > store.MAX_NAME:  # PostgreSQL refuses it; SQLite would keep it whole
        raise InvalidError(f"the world's name is longer than {store.MAX_NAME} characters")
    taken = conn.execute(sa.select(store.worlds.c.id).where(store.worlds.c.name == world.name))
    if taken.first() is not None:
        raise ConflictError(f"world {world.name!r} exists already (delete it first)")
    key = conn.execute(
        sa.insert(store.worlds).values(
            name=world.name, text=text, created_by=admin_id, created=store.now()
        )
    ).inserted_primary_key
    assert key is not None
    return int(key[0]), world


@router.post("", status_code=201, response_model=WorldSummary, responses=_ERRORS)
def upload_world(text: YamlBody, admin: AdminDep, context: ContextDep) -> dict[str, Any]:
    """Upload a world file; answers its summary (422 with every problem of a bad file)."""
    with store.transaction(context.engine) as conn:
        key, world = add_world(conn, text, admin.id)
    return summary(key, world)


@router.get("", response_model=list[WorldSummary], responses=_ERRORS)
def list_worlds(_person: PersonDep, context: ContextDep) -> list[dict[str, Any]]:
    """Every world, by name."""
    with store.reading(context.engine) as conn:
        rows = conn.execute(sa.select(store.worlds).order_by(store.worlds.c.name)).all()
    return [summary(int(r.id), context.worlds.get(str(r.text))) for r in rows]


@router.get("/{key}", response_model=WorldOut, responses=_ERRORS)
def get_world(key: str, _person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """The world named (or numbered) ``key``: its summary and its YAML."""
    with store.reading(context.engine) as conn:
        row = world_row(conn, key)
    return {**summary(int(row.id), context.worlds.get(str(row.text))), "yaml": str(row.text)}


@router.delete("/{key}", status_code=204, responses=_ERRORS)
def delete_world(key: str, _admin: AdminDep, context: ContextDep) -> None:
    """Delete a world with the hierarchies made over it; sessions keep their own copy."""
    with store.transaction(context.engine) as conn:
        row = world_row(conn, key)
        conn.execute(sa.delete(store.hierarchies).where(store.hierarchies.c.world_id == row.id))
        conn.execute(sa.delete(store.worlds).where(store.worlds.c.id == row.id))
