"""Maps: what the web page draws. A world's ground with the coordinates of its vertices, and
its hierarchies level by level, each symbol with the ground vertices it stands for (ν⁻¹ down
to the ground); and what a session restricts the planner to (the symbols the person rejected,
the region of ``via`` and ``choose``), which its replies tell only in words.

A person sees the world's planning hierarchies and one communication hierarchy at a time: one
of their own (``hierarchy``, its id; another's is 404), a person of the world file
(``person``), or every person of the world file when neither is given. A session's map is of
the session's own copy of its world, in the words of its person.
"""

from __future__ import annotations

import json
from typing import Annotated, Any

import sqlalchemy as sa
from fastapi import APIRouter, Query
from pydantic import BaseModel, Field
from sqlalchemy.engine import Connection

from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.service import store
from multihier.service.auth import Person
from multihier.service.deps import Context, ContextDep, PersonDep, RowId
from multihier.service.errors import InvalidError, NotFoundError
from multihier.service.routes.hierarchies import own_hierarchy
from multihier.service.routes.worlds import world_row
from multihier.service.schemas import error_responses
from multihier.service.worldtext import person_world_text
from multihier.world import World

router = APIRouter(tags=["maps"])

_ERRORS = error_responses(401, 404, 422)


# -- bodies -----------------------------------------------------------------------------------


class MapVertex(BaseModel):
    """A ground vertex: its type (place, door, person, key...), label, and plane coordinates
    (``None`` when the world file gives none)."""

    id: str
    type: str
    label: str
    x: float | None
    y: float | None
    annotations: dict[str, Any] = {}


class MapEdge(BaseModel):
    """A ground edge ``ini -> ter`` (a ``between`` of the world file is two of them)."""

    ini: str
    ter: str
    type: str


class MapSymbol(BaseModel):
    """A symbol of a level above the ground, in the hierarchy's words."""

    id: str
    label: str
    members_ground: list[str] = Field(description="The ground vertices it stands for.")


class MapLevel(BaseModel):
    level: int = Field(description="The level's index (1 is the level above the ground).")
    name: str
    symbols: list[MapSymbol]


class MapHierarchy(BaseModel):
    name: str
    kind: str
    owner: str | None
    ground_labels: dict[str, str] = Field(description="The person's own words for ground ids.")
    levels: list[MapLevel] = Field(description="The levels above the ground, lowest first.")


class MapOut(BaseModel):
    world: str
    robot: str = Field(description="The ground vertex where the robot is.")
    vertices: list[MapVertex]
    edges: list[MapEdge]
    hierarchies: list[MapHierarchy]


class Restriction(BaseModel):
    """Symbols the person named (their words) and the ground vertices they stand for (``None``
    when the restriction is not in force)."""

    words: list[str]
    ground: list[str] | None


class SessionView(BaseModel):
    """What a session restricts the planner to, and where it stands."""

    session: int
    world: str
    person: str = Field(description="The name of the person's communication hierarchy.")
    hierarchy: int | None
    robot: str
    goal_words: str
    goal: str | None = Field(description="The ground vertex the goal was refined to.")
    avoiding: Restriction = Field(description="The rejected symbols (``avoid``).")
    via: Restriction
    chosen: Restriction
    planning_level: int
    shown: int = Field(description="The level of the person's hierarchy they are shown.")
    accepted: bool
    finished: bool


# -- building the map -------------------------------------------------------------------------


def _hierarchy_out(h: Hierarchy) -> dict[str, Any]:
    levels = [
        {
            "level": k,
            "name": h.level_names[k],
            "symbols": [
                {"id": s, "label": h.label(s), "members_ground": sorted(h.ground_vertices(s))}
                for s in h.symbols(k)
            ],
        }
        for k in range(1, h.height + 1)
    ]
    return {
        "name": h.name,
        "kind": h.kind.value,
        "owner": h.owner,
        "ground_labels": dict(h.ground_labels),
        "levels": levels,
    }


def map_of(world: World, people: list[Hierarchy] | None = None) -> dict[str, Any]:
    """The map of ``world``: its ground, its planning hierarchies and the communication
    hierarchies ``people`` (default: every one of the world)."""
    model = world.model
    vertices = []
    for v in model.ground.vertices.values():
        at = v.position
        vertices.append(
            {
                "id": v.id,
                "type": v.type,
                "label": v.name,
                "x": at[0] if at is not None and len(at) >= 1 else None,
                "y": at[1] if at is not None and len(at) >= 2 else None,
                "annotations": json.loads(json.dumps(dict(v.annotations), default=str)),
            }
        )
    edges = [{"ini": e.ini, "ter": e.ter, "type": e.type} for e in model.ground.edges.values()]
    shown = list(model.of_kind(HierarchyKind.PLANNING))
    shown += model.of_kind(HierarchyKind.COMMUNICATION) if people is None else people
    return {
        "world": world.name,
        "robot": world.robot,
        "vertices": vertices,
        "edges": edges,
        "hierarchies": [_hierarchy_out(h) for h in shown],
    }


def person_of(world: World, name: str) -> Hierarchy:
    """The communication hierarchy of the world file's person ``name`` (its owner or its
    name); raises :class:`NotFoundError` when there is none."""
    for h in world.model.of_kind(HierarchyKind.COMMUNICATION):
        if name in (h.owner, h.name):
            return h
    raise NotFoundError(f"no person {name!r} in world {world.name!r}")


@router.get("/worlds/{key}/map", response_model=MapOut, responses=_ERRORS)
def world_map(
    key: str,
    person: PersonDep,
    context: ContextDep,
    hierarchy: Annotated[int | None, Query(ge=1, le=store.MAX_ID)] = None,
    who: Annotated[str | None, Query(alias="person")] = None,
) -> dict[str, Any]:
    """The map of the world named (or numbered) ``key``, with the person's own hierarchy
    ``hierarchy`` (404 for another's), or the world file's person ``person`` (an owner or a
    hierarchy name), or every person of the world file."""
    if hierarchy is not None and who is not None:
        raise InvalidError("give a hierarchy or a person of the world file, not both")
    with store.reading(context.engine) as conn:
        row = world_row(conn, key)
        text = str(row.text)
        if hierarchy is not None:
            h = own_hierarchy(conn, person, hierarchy)
            if h.world_id != row.id:
                raise InvalidError(
                    f"hierarchy {h.name!r} is over world {h.world_name!r}, not {row.name!r}"
                )
            text = person_world_text(text, json.loads(h.spec))
    world = context.worlds.get(text)
    if hierarchy is not None:
        return map_of(world, list(world.model.of_kind(HierarchyKind.COMMUNICATION)))
    if who is not None:
        return map_of(world, [person_of(world, who)])
    return map_of(world)


# -- sessions ---------------------------------------------------------------------------------


def _session_row(conn: Connection, person: Person, session_id: int) -> sa.Row[Any]:
    t = store.sessions
    row = conn.execute(sa.select(t).where(t.c.id == session_id, t.c.owner_id == person.id)).first()
    if row is None:
        raise NotFoundError(f"no session {session_id}")
    return row


def _session(
    person: Person, context: Context, session_id: int
) -> tuple[sa.Row[Any], World, dict[str, Any]]:
    """The row of the person's session ``session_id``, its own world and its stored state."""
    with store.reading(context.engine) as conn:
        row = _session_row(conn, person, session_id)
    return row, context.worlds.get(str(row.world_text)), json.loads(row.state)


@router.get("/sessions/{session_id}/map", response_model=MapOut, responses=_ERRORS)
def session_map(session_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """The map of the session's own copy of its world, in the words of its person."""
    _row, world, data = _session(person, context, session_id)
    return map_of(world, [person_of(world, str(data["person"]))])


def _restriction(state: dict[str, Any], words: str, ground: str) -> dict[str, Any]:
    found = state.get(ground)
    return {
        "words": [str(w) for w in state.get(words, ())],
        "ground": None if found is None else [str(v) for v in found],
    }


@router.get("/sessions/{session_id}/view", response_model=SessionView, responses=_ERRORS)
def session_view(session_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """Where the session stands: its goal, the symbols the person rejected (and their ground
    vertices), the regions of ``via`` and ``choose``, its levels, accepted and finished."""
    row, world, data = _session(person, context, session_id)
    state = data["state"]
    avoiding = _restriction(state, "forbidden_words", "forbidden")
    return {
        "session": session_id,
        "world": str(row.world_name),
        "person": str(data["person"]),
        "hierarchy": row.hierarchy_id,
        "robot": world.robot,
        "goal_words": str(state.get("goal_words", "")),
        "goal": state.get("goal"),
        "avoiding": avoiding,
        "via": _restriction(state, "via_words", "via"),
        "chosen": _restriction(state, "chosen_words", "chosen"),
        "planning_level": int(state.get("level", 0)),
        "shown": int(state.get("shown", 0)),
        "accepted": bool(state.get("accepted", False)),
        "finished": bool(state.get("finished", False)),
    }
