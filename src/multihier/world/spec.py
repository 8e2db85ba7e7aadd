"""The checked content of a world file, before the model is built from it.

The ground vertices and edges are model objects already; the hierarchies are groupings with
the lines they came from, so that the model's own checks can point at them. An element is
``ok`` when nothing was wrong with it: the model is built only from sound parts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from multihier.model import Edge, HierarchyKind, Vertex
from multihier.world.world import DEFAULT_DOMAIN, DomainRef


@dataclass(slots=True)
class GroupSpec:
    """One group of a level: a supervertex and its members one level down."""

    id: str
    members: list[str]
    member_lines: list[int]
    label: str | None
    type: str | None
    annotations: dict[str, Any]
    line: int
    ok: bool = True


@dataclass(slots=True)
class LevelSpec:
    """One level of a hierarchy: its groups partition the symbols of the level below."""

    name: str
    line: int
    groups: list[GroupSpec] = field(default_factory=list)
    ok: bool = True


@dataclass(slots=True)
class HierarchySpec:
    """A hierarchy: its header (name, kind, owner, ground labels) and its levels."""

    name: str
    kind: HierarchyKind
    owner: str | None
    ground_labels: dict[str, str]
    line: int
    levels: list[LevelSpec] = field(default_factory=list)
    ok: bool = True
    #: How problems name it: ``hierarchy 'planning'``, or ``hierarchies[2]`` without a name.
    element: str = ""
    named: bool = True


@dataclass(slots=True)
class WorldSpec:
    """What a world file says, checked; ``ground_ok`` when vertices and edges are sound."""

    name: str = ""
    description: str = ""
    domain: str | DomainRef = DEFAULT_DOMAIN
    robot: str = ""
    facts: tuple[str, ...] = ()
    vertices: list[Vertex] = field(default_factory=list)
    edges: list[Edge] = field(default_factory=list)
    ground_ok: bool = True
    ground_line: int = 1
    hierarchies: list[HierarchySpec] = field(default_factory=list)
