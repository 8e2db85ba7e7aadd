"""The request and response bodies of the service (pydantic), apart from the domain objects.

Levels of a hierarchy have the shape of a world file's ``levels`` (docs/world-format.md).
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from multihier.service.store import MAX_ID

#: The longest operation text a session accepts, in characters.
MAX_OPERATION = 4000

_ID = r"^[A-Za-z0-9_.-]+$"


class Problem(BaseModel):
    """An error answer: one line, and every problem when there are several."""

    detail: str
    problems: list[str] = []


def error_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The OpenAPI ``responses`` of a route that may answer these error ``statuses``, each with
    the :class:`Problem` body."""
    return {status: {"model": Problem} for status in statuses}


# -- people ---------------------------------------------------------------------------------


class PersonIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=200)
    admin: bool = False


class PersonOut(BaseModel):
    id: int
    name: str
    admin: bool


class PersonCreated(PersonOut):
    token: str = Field(description="The person's bearer token; shown only this once.")


# -- worlds ---------------------------------------------------------------------------------


class WorldSummary(BaseModel):
    id: int
    name: str
    description: str
    vertices: int
    edges: int
    hierarchies: dict[str, str] = Field(description="Each hierarchy's name and kind.")
    robot: str


class WorldOut(WorldSummary):
    yaml: str = Field(description="The world file as uploaded.")


# -- hierarchies ----------------------------------------------------------------------------


class GroupIn(BaseModel):
    """A group of a level: an abstract symbol made of symbols of the level below."""

    model_config = ConfigDict(extra="forbid")
    id: str = Field(pattern=_ID, max_length=200)
    label: str | None = Field(default=None, max_length=500)
    type: str | None = Field(default=None, max_length=200)
    members: list[str] = Field(min_length=1)
    annotations: dict[str, Any] | None = None


class LevelIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=200)
    groups: list[GroupIn]


class HierarchyIn(BaseModel):
    """A communication hierarchy over the ground of ``world`` (its name or id); it may start
    with no levels and be built step by step."""

    model_config = ConfigDict(extra="forbid")
    world: str = Field(min_length=1)
    name: str = Field(pattern=_ID, max_length=200)
    levels: list[LevelIn] = []
    ground_labels: dict[str, str] = {}


class RenameIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    label: str = Field(min_length=1, max_length=500)


class SymbolIn(BaseModel):
    """A ground symbol of the person's own, labelled ``label``, created at the ground vertex
    ``at`` (a place); ``id`` defaults to one made from the label."""

    model_config = ConfigDict(extra="forbid")
    id: str | None = Field(default=None, pattern=_ID, max_length=200)
    label: str = Field(min_length=1, max_length=500)
    at: str = Field(min_length=1, max_length=200)
    type: str = Field(default="place", min_length=1, max_length=200)


class RelationIn(BaseModel):
    """An edge ``from -> to`` of ``type`` (both ways for ``nav``) between ground symbols, at
    least one of them the person's own."""

    model_config = ConfigDict(extra="forbid")
    ini: str = Field(alias="from", min_length=1, max_length=200)
    to: str = Field(min_length=1, max_length=200)
    type: str = Field(default="nav", min_length=1, max_length=200)


class GroupingIn(BaseModel):
    """A new group of ``members``, symbols of ``level`` (a level's name or index; 0 or
    ``ground`` for the ground; default: the first member's level), at the level above;
    ``level_name`` names that level when it is made."""

    model_config = ConfigDict(extra="forbid")
    level: int | str | None = None
    members: list[str] = Field(min_length=1)
    id: str | None = Field(default=None, pattern=_ID, max_length=200)
    label: str = Field(min_length=1, max_length=500)
    level_name: str | None = Field(default=None, min_length=1, max_length=200)


class GroundOut(BaseModel):
    """The person's own ground symbols: world-file vertex and edge entries."""

    vertices: list[dict[str, Any]] = []
    edges: list[dict[str, Any]] = []


class HierarchyOut(BaseModel):
    id: int
    name: str
    world: str
    owner: str
    levels: list[LevelIn]
    ground_labels: dict[str, str]
    ground: GroundOut = Field(default_factory=GroundOut)


# -- sessions -------------------------------------------------------------------------------


class SessionIn(BaseModel):
    """A session over ``world`` (name or id), in the words of one of the person's hierarchies
    (``hierarchy``, its id) or of a person of the world file (``person``, by owner or name),
    going to ``goal`` (the person's words for a place)."""

    model_config = ConfigDict(extra="forbid")
    world: str = Field(min_length=1)
    hierarchy: int | None = Field(default=None, ge=1, le=MAX_ID)
    person: str | None = None
    goal: str = Field(min_length=1, max_length=MAX_OPERATION)


class OperationIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    text: str = Field(min_length=1, max_length=MAX_OPERATION)


class ReplyOut(BaseModel):
    """What an operation answers: ok, the message for the person, the report of the current
    plan and the plan as data (the shape of ``multihier plan --json``)."""

    step: int
    command: str
    ok: bool
    message: str
    report: dict[str, Any] | None
    plan: dict[str, Any] | None


class SessionOut(BaseModel):
    id: int
    world: str
    hierarchy: int | None
    person: str
    steps: int
    finished: bool
    reply: ReplyOut | None = Field(default=None, description="The reply of the first step.")


class ReportOut(BaseModel):
    session: int
    report: dict[str, Any] | None
    text: str | None
    plan: dict[str, Any] | None


class HistoryOut(BaseModel):
    session: int
    steps: list[ReplyOut]
