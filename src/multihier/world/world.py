"""A world: the multi-AH-graph of a world file together with its planning context.

A world file (``multihier-world/1``, see docs/world-format.md) holds the ground level, the
hierarchies over it, the planning domain, the robot's initial vertex and extra initial facts.
:class:`World` is what loading one gives. Two worlds are equal when their contents are: the same
ground graph, the same hierarchies (kind, owner, level names, ground labels, and equal levels and
abstractions), domain, robot, facts, name and description. Where a world was read from
(:attr:`World.source`) does not count.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from multihier.model import Hierarchy, MultiAHGraph

#: The ``format`` value of every world file this version reads and writes.
FORMAT = "multihier-world/1"

#: The domain of a world file that names none.
DEFAULT_DOMAIN = "indoor"

#: What vertex ids, group ids and world names are made of.
ID_PATTERN = re.compile(r"[A-Za-z0-9_.-]+")

DEFAULT_VERTEX_TYPE = "place"
DEFAULT_EDGE_TYPE = "nav"
#: The type of a group whose members do not share one.
MIXED_GROUP_TYPE = "region"
#: The name of level 0 of every hierarchy.
GROUND_LEVEL = "ground"


def default_edge_id(edge_type: str, ini: str, ter: str) -> str:
    """The id of an edge written without one: ``ini->ter`` for nav, ``type:ini->ter`` else."""
    if edge_type == DEFAULT_EDGE_TYPE:
        return f"{ini}->{ter}"
    return f"{edge_type}:{ini}->{ter}"


def reverse_edge_id(edge_id: str) -> str:
    """The id of the reverse edge of a ``between`` entry with an explicit ``id``."""
    return edge_id + "~"


def default_weight(ini_at: Sequence[float] | None, ter_at: Sequence[float] | None) -> float:
    """The weight of an edge written without one.

    The Euclidean distance between the ends' coordinates (over the coordinates both have) when
    both ends have some, else 1.0.
    """
    if ini_at is None or ter_at is None:
        return 1.0
    n = min(len(ini_at), len(ter_at))
    return math.dist(ini_at[:n], ter_at[:n])


def default_level_name(index: int) -> str:
    """The name of level ``index`` (1-based) of a hierarchy when the file gives none."""
    return f"L{index}"


@dataclass(frozen=True, slots=True)
class DomainRef:
    """A world's own planning domain: a PDDL domain file and, optionally, a mapping file.

    Loading a world file joins relative paths to the file's folder, so the paths can be opened
    as they are; a world read from a string keeps them as written.
    """

    pddl: Path
    mapping: Path | None = None


@dataclass(frozen=True, slots=True, eq=False)
class World:
    """The content of a world file."""

    name: str
    description: str
    model: MultiAHGraph
    domain: str | DomainRef
    robot: str
    facts: tuple[str, ...] = ()
    source: Path | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, World):
            return NotImplemented
        return (
            self.name == other.name
            and self.description == other.description
            and self.domain == other.domain
            and self.robot == other.robot
            and self.facts == other.facts
            and same_model(self.model, other.model)
        )

    def __hash__(self) -> int:
        return hash((self.name, self.robot, len(self.model.ground)))


def same_hierarchy(a: Hierarchy, b: Hierarchy) -> bool:
    """True when two hierarchies hold the same levels, abstractions, labels, kind and owner."""
    return (
        a.name == b.name
        and a.kind is b.kind
        and a.owner == b.owner
        and a.level_names == b.level_names
        and dict(a.ground_labels) == dict(b.ground_labels)
        and a.ground == b.ground
        and a.abstractions == b.abstractions
    )


def same_model(a: MultiAHGraph, b: MultiAHGraph) -> bool:
    """True when two multi-AH-graphs have equal ground graphs and equal hierarchies by name."""
    if a is b:
        return True
    if a.ground != b.ground or set(a.hierarchies) != set(b.hierarchies):
        return False
    return all(same_hierarchy(h, b.hierarchies[n]) for n, h in a.hierarchies.items())
