"""Communication hierarchies of a person (Sec. II-C): made over a world's ground from levels
of groups, checked against CVAGraph* (422 with every violation), renamed symbol by symbol,
deleted. A person sees only their own; another's is 404."""

from __future__ import annotations

import json
from typing import Any

import sqlalchemy as sa
from fastapi import APIRouter
from sqlalchemy.engine import Connection

from multihier.service import store
from multihier.service.auth import Person
from multihier.service.deps import ContextDep, PersonDep
from multihier.service.errors import ConflictError, NotFoundError
from multihier.service.routes.worlds import world_row
from multihier.service.schemas import HierarchyIn, HierarchyOut, Problem, RenameIn
from multihier.service.worldtext import check_hierarchy, hierarchy_spec

router = APIRouter(prefix="/hierarchies", tags=["hierarchies"])

_ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"model": Problem},
    404: {"model": Problem},
    409: {"model": Problem},
    413: {"model": Problem},
    422: {"model": Problem},
}


def own_hierarchy(conn: Connection, person: Person, hierarchy_id: int) -> sa.Row[Any]:
    """The hierarchy ``hierarchy_id`` of ``person`` with its world's name and text; raises
    :class:`NotFoundError` when there is none or it is another's."""
    h, w = store.hierarchies, store.worlds
    row = conn.execute(
        sa.select(h, w.c.name.label("world_name"), w.c.text.label("world_text"))
        .join(w, w.c.id == h.c.world_id)
        .where(h.c.id == hierarchy_id, h.c.owner_id == person.id)
    ).first()
    if row is None:
        raise NotFoundError(f"no hierarchy {hierarchy_id}")
    return row


def _out(row: sa.Row[Any], owner: str) -> dict[str, Any]:
    spec = json.loads(row.spec)
    return {
        "id": row.id,
        "name": row.name,
        "world": row.world_name,
        "owner": owner,
        "levels": spec["levels"],
        "ground_labels": spec.get("ground_labels", {}),
    }


@router.post("", status_code=201, response_model=HierarchyOut, responses=_ERRORS)
def create_hierarchy(body: HierarchyIn, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """Make a hierarchy over the ground of a world; 422 with the violations when its levels
    break CVAGraph* (a group that is not connected, a symbol in no group or in two)."""
    spec = hierarchy_spec(
        body.name,
        person.name,
        [level.model_dump() for level in body.levels],
        body.ground_labels,
    )
    with store.transaction(context.engine) as conn:
        world = world_row(conn, body.world)
        check_hierarchy(str(world.text), spec)
        t = store.hierarchies
        taken = conn.execute(
            sa.select(t.c.id).where(t.c.owner_id == person.id, t.c.name == body.name)
        ).first()
        if taken is not None:
            raise ConflictError(f"you have a hierarchy {body.name!r} already")
        key = conn.execute(
            sa.insert(t).values(
                owner_id=person.id,
                world_id=world.id,
                name=body.name,
                spec=json.dumps(spec),
                created=store.now(),
            )
        ).inserted_primary_key
        assert key is not None
        row = own_hierarchy(conn, person, int(key[0]))
    return _out(row, person.name)


@router.get("", response_model=list[HierarchyOut], responses=_ERRORS)
def list_hierarchies(person: PersonDep, context: ContextDep) -> list[dict[str, Any]]:
    """The person's own hierarchies."""
    h, w = store.hierarchies, store.worlds
    with store.transaction(context.engine) as conn:
        rows = conn.execute(
            sa.select(h, w.c.name.label("world_name"))
            .join(w, w.c.id == h.c.world_id)
            .where(h.c.owner_id == person.id)
            .order_by(h.c.id)
        ).all()
    return [_out(r, person.name) for r in rows]


@router.get("/{hierarchy_id}", response_model=HierarchyOut, responses=_ERRORS)
def get_hierarchy(hierarchy_id: int, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """One of the person's hierarchies."""
    with store.transaction(context.engine) as conn:
        row = own_hierarchy(conn, person, hierarchy_id)
    return _out(row, person.name)


@router.put("/{hierarchy_id}/symbols/{symbol}", response_model=HierarchyOut, responses=_ERRORS)
def rename_symbol(
    hierarchy_id: int, symbol: str, body: RenameIn, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Give the symbol ``symbol`` (a group id, or a ground vertex id) the label ``label``."""
    with store.transaction(context.engine) as conn:
        row = own_hierarchy(conn, person, hierarchy_id)
        spec = json.loads(row.spec)
        groups = [g for level in spec["levels"] for g in level["groups"] if g["id"] == symbol]
        if groups:
            for g in groups:
                g["label"] = body.label
        else:
            ground = context.worlds.get(str(row.world_text)).model.ground
            if symbol not in ground.vertices:
                raise NotFoundError(f"no symbol {symbol!r} in hierarchy {row.name!r}")
            spec.setdefault("ground_labels", {})[symbol] = body.label
        check_hierarchy(str(row.world_text), spec)
        conn.execute(
            sa.update(store.hierarchies)
            .where(store.hierarchies.c.id == row.id)
            .values(spec=json.dumps(spec))
        )
        row = own_hierarchy(conn, person, hierarchy_id)
    return _out(row, person.name)


@router.delete("/{hierarchy_id}", status_code=204, responses=_ERRORS)
def delete_hierarchy(hierarchy_id: int, person: PersonDep, context: ContextDep) -> None:
    """Delete one of the person's hierarchies (its sessions keep their own copy)."""
    with store.transaction(context.engine) as conn:
        row = own_hierarchy(conn, person, hierarchy_id)
        conn.execute(sa.delete(store.hierarchies).where(store.hierarchies.c.id == row.id))
