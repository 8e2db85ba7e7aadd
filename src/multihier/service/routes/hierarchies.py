"""Communication hierarchies of a person (Sec. II-C): made over a world's ground from levels
of groups (or from nothing), built step by step (a ground symbol created at a place, a relation,
a group, an ungroup, a rename), checked against CVAGraph* at every change (422 with every
violation; nothing is written on refusal), deleted. A person sees only their own; another's is
404."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import sqlalchemy as sa
from fastapi import APIRouter
from sqlalchemy.engine import Connection

from multihier.errors import UnknownSymbolError
from multihier.service import store
from multihier.service.auth import Person
from multihier.service.deps import Context, ContextDep, PersonDep, RowId
from multihier.service.errors import ConflictError, NotFoundError
from multihier.service.routes.worlds import world_row
from multihier.service.schemas import (
    GroupingIn,
    HierarchyIn,
    HierarchyOut,
    RelationIn,
    RenameIn,
    SymbolIn,
    error_responses,
)
from multihier.service.worldtext import check_hierarchy, hierarchy_spec
from multihier.world import World
from multihier.world import hierarchy_edit as edit

router = APIRouter(prefix="/hierarchies", tags=["hierarchies"])

_ERRORS = error_responses(401, 404, 409, 413, 422)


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
        "ground": {
            "vertices": edit.personal_vertices(spec),
            "edges": edit.personal_edges(spec),
        },
    }


Step = Callable[[dict[str, Any], World], dict[str, Any]]


def _change(hierarchy_id: int, person: Person, context: Context, step: Step) -> dict[str, Any]:
    """Apply ``step`` to the spec of the person's hierarchy ``hierarchy_id`` and keep the result
    when it passes CVAGraph*, in one transaction; answers the whole hierarchy. A symbol or
    relation that exists already is 409, and so is a spec changed by another writer meanwhile
    (the write is conditional on the spec read); any other refusal 422; nothing is written
    then."""
    with store.transaction(context.engine) as conn:
        row = own_hierarchy(conn, person, hierarchy_id)
        world = context.worlds.get(str(row.world_text))
        try:
            spec = step(json.loads(row.spec), world)
        except edit.SymbolExistsError as error:
            raise ConflictError(str(error)) from None
        check_hierarchy(str(row.world_text), spec)
        t = store.hierarchies
        done = conn.execute(
            sa.update(t).where(t.c.id == row.id, t.c.spec == row.spec).values(spec=json.dumps(spec))
        )
        if done.rowcount != 1:
            raise ConflictError(f"hierarchy {row.name!r} changed meanwhile: send it again")
        row = own_hierarchy(conn, person, hierarchy_id)
    return _out(row, person.name)


def _found(symbol: str, step: Step) -> Step:
    """``step``, with an unknown ``symbol`` (the one the path names) answered 404."""

    def run(spec: dict[str, Any], world: World) -> dict[str, Any]:
        try:
            return step(spec, world)
        except UnknownSymbolError as error:
            if error.symbol != symbol:
                raise
            raise NotFoundError(f"no symbol {symbol!r} in hierarchy {spec['name']!r}") from None

    return run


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
def get_hierarchy(hierarchy_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """One of the person's hierarchies."""
    with store.transaction(context.engine) as conn:
        row = own_hierarchy(conn, person, hierarchy_id)
    return _out(row, person.name)


@router.put("/{hierarchy_id}/symbols/{symbol}", response_model=HierarchyOut, responses=_ERRORS)
def rename_symbol(
    hierarchy_id: RowId, symbol: str, body: RenameIn, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Give the symbol ``symbol`` (a group id, a ground vertex id, or one of the person's own
    ground symbols) the label ``label``; carried singletons above it follow."""

    def step(spec: dict[str, Any], world: World) -> dict[str, Any]:
        return edit.rename(spec, world, symbol, body.label)

    return _change(hierarchy_id, person, context, _found(symbol, step))


@router.post(
    "/{hierarchy_id}/symbols", status_code=201, response_model=HierarchyOut, responses=_ERRORS
)
def create_symbol(
    hierarchy_id: RowId, body: SymbolIn, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Create a ground symbol of the person's own labelled ``label`` at the place ``at``: it
    takes the place's position and is joined to it both ways; 409 for an id taken."""

    def step(spec: dict[str, Any], world: World) -> dict[str, Any]:
        return edit.create_symbol(
            spec, world, label=body.label, at=body.at, symbol=body.id, vertex_type=body.type
        )

    return _change(hierarchy_id, person, context, step)


@router.post(
    "/{hierarchy_id}/relations", status_code=201, response_model=HierarchyOut, responses=_ERRORS
)
def create_relation(
    hierarchy_id: RowId, body: RelationIn, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Relate two ground symbols, at least one of them the person's own, by an edge of
    ``type`` (both ways for ``nav``); 409 when they are related so already."""

    def step(spec: dict[str, Any], world: World) -> dict[str, Any]:
        return edit.relate(spec, world, ini=body.ini, ter=body.to, edge_type=body.type)

    return _change(hierarchy_id, person, context, step)


@router.post(
    "/{hierarchy_id}/groups", status_code=201, response_model=HierarchyOut, responses=_ERRORS
)
def create_group(
    hierarchy_id: RowId, body: GroupingIn, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Group ``members`` of one level into a new symbol labelled ``label`` at the level above
    (made when missing, the other symbols carried up into it); 409 for an id taken, 422 when
    the members' groups lie in different groups above or CVAGraph* breaks."""

    def step(spec: dict[str, Any], world: World) -> dict[str, Any]:
        return edit.group(
            spec,
            world,
            members=body.members,
            label=body.label,
            level=body.level,
            symbol=body.id,
            level_name=body.level_name,
        )

    return _change(hierarchy_id, person, context, step)


@router.delete("/{hierarchy_id}/groups/{symbol}", response_model=HierarchyOut, responses=_ERRORS)
def delete_group(
    hierarchy_id: RowId, symbol: str, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Ungroup ``symbol``: its members are carried up individually into its place; a top
    level left with carried singletons only is removed."""

    def step(spec: dict[str, Any], world: World) -> dict[str, Any]:
        return edit.ungroup(spec, world, symbol)

    return _change(hierarchy_id, person, context, _found(symbol, step))


@router.delete("/{hierarchy_id}", status_code=204, responses=_ERRORS)
def delete_hierarchy(hierarchy_id: RowId, person: PersonDep, context: ContextDep) -> None:
    """Delete one of the person's hierarchies (its sessions keep their own copy)."""
    with store.transaction(context.engine) as conn:
        row = own_hierarchy(conn, person, hierarchy_id)
        conn.execute(sa.delete(store.hierarchies).where(store.hierarchies.c.id == row.id))
