"""Annotated graphs (Sec. II-A): finite directed multigraphs without loops.

Vertices stand for elements of the world (distinctive places, doors, objects, people); edges
for relations between them (navigability, "holds", "in"), each with a type and a weight.
Both carry an optional human label and free annotations (pose, door state, colour...).

A graph is validated when built and read-only afterwards.

>>> g = AnnotatedGraph([Vertex("a"), Vertex("b")], [Edge("ab", "a", "b")])
>>> [e.id for e in g.out_edges("a")]
['ab']
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from multihier.errors import GraphError, UnknownSymbolError

if TYPE_CHECKING:
    import networkx as nx

Annotations = Mapping[str, Any]

_EMPTY: Annotations = MappingProxyType({})


def _freeze(annotations: Annotations | None) -> Annotations:
    if not annotations:
        return _EMPTY
    return MappingProxyType(dict(annotations))


@dataclass(frozen=True, slots=True)
class Vertex:
    """A vertex: an element of the world at some level of detail."""

    id: str
    type: str = "place"
    label: str | None = None
    annotations: Annotations = field(default_factory=dict, hash=False)
    position: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise GraphError(f"vertex id must be a non-empty string, got {self.id!r}")
        object.__setattr__(self, "annotations", _freeze(self.annotations))
        if self.position is not None:
            try:
                position = tuple(float(c) for c in self.position)
            except (TypeError, ValueError):
                raise GraphError(
                    f"vertex {self.id!r}: position must be a sequence of numbers, "
                    f"got {self.position!r}"
                ) from None
            object.__setattr__(self, "position", position)

    @property
    def name(self) -> str:
        """What a person reads: the label, or the id when there is none."""
        return self.label if self.label is not None else self.id


@dataclass(frozen=True, slots=True)
class Edge:
    """A directed edge ``ini -> ter`` of a given type (the relation) and weight."""

    id: str
    ini: str
    ter: str
    type: str = "nav"
    weight: float = 1.0
    label: str | None = None
    annotations: Annotations = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise GraphError(f"edge id must be a non-empty string, got {self.id!r}")
        weight = self.weight
        if type(weight) is not float:
            try:
                weight = float(weight)
            except (TypeError, ValueError):
                raise GraphError(
                    f"edge {self.id!r}: weight must be a finite number >= 0, got {weight!r}"
                ) from None
            object.__setattr__(self, "weight", weight)
        if not 0.0 <= weight < math.inf:  # also refuses NaN
            raise GraphError(f"edge {self.id!r}: weight must be a finite number >= 0, got {weight}")
        object.__setattr__(self, "annotations", _freeze(self.annotations))

    @property
    def ends(self) -> tuple[str, str]:
        return (self.ini, self.ter)


class AnnotatedGraph:
    """A finite directed multigraph without loops, ``(V, E, γ, ini, ter)``.

    Raises :class:`GraphError` naming the offending element for a duplicate vertex or edge
    id, a loop (an edge whose ends coincide) or a dangling edge (an end that is no vertex).
    """

    __slots__ = ("_edges", "_in", "_name", "_out", "_vertices")

    def __init__(
        self, vertices: Iterable[Vertex], edges: Iterable[Edge] = (), *, name: str = ""
    ) -> None:
        self._name = name
        self._vertices: dict[str, Vertex] = {}
        for v in vertices:
            if v.id in self._vertices:
                raise GraphError(f"{self._where()}duplicate vertex id {v.id!r}")
            self._vertices[v.id] = v
        self._edges: dict[str, Edge] = {}
        self._out: dict[str, list[Edge]] = {vid: [] for vid in self._vertices}
        self._in: dict[str, list[Edge]] = {vid: [] for vid in self._vertices}
        for e in edges:
            if e.id in self._edges:
                raise GraphError(f"{self._where()}duplicate edge id {e.id!r}")
            for end in (e.ini, e.ter):
                if end not in self._vertices:
                    raise GraphError(
                        f"{self._where()}edge {e.id!r} ({e.ini} -> {e.ter}) is dangling: "
                        f"no vertex {end!r}"
                    )
            if e.ini == e.ter:
                raise GraphError(f"{self._where()}edge {e.id!r} is a loop on vertex {e.ini!r}")
            self._edges[e.id] = e
            self._out[e.ini].append(e)
            self._in[e.ter].append(e)

    def _where(self) -> str:
        return f"graph {self._name!r}: " if self._name else ""

    # -- reading ---------------------------------------------------------------------------

    @property
    def name(self) -> str:
        return self._name

    @property
    def vertices(self) -> Mapping[str, Vertex]:
        return MappingProxyType(self._vertices)

    @property
    def edges(self) -> Mapping[str, Edge]:
        return MappingProxyType(self._edges)

    def __len__(self) -> int:
        return len(self._vertices)

    def __contains__(self, vertex_id: object) -> bool:
        return vertex_id in self._vertices

    def __iter__(self) -> Iterator[Vertex]:
        return iter(self._vertices.values())

    def vertex(self, vertex_id: str) -> Vertex:
        try:
            return self._vertices[vertex_id]
        except KeyError:
            raise UnknownSymbolError(vertex_id, self._name or "the graph") from None

    def edge(self, edge_id: str) -> Edge:
        try:
            return self._edges[edge_id]
        except KeyError:
            raise UnknownSymbolError(edge_id, self._name or "the graph") from None

    def out_edges(self, vertex_id: str) -> tuple[Edge, ...]:
        return tuple(self._out[self.vertex(vertex_id).id])

    def in_edges(self, vertex_id: str) -> tuple[Edge, ...]:
        return tuple(self._in[self.vertex(vertex_id).id])

    def neighbours(self, vertex_id: str) -> frozenset[str]:
        """Vertices joined to ``vertex_id`` by an edge in either direction."""
        self.vertex(vertex_id)
        return frozenset(e.ter for e in self._out[vertex_id]) | frozenset(
            e.ini for e in self._in[vertex_id]
        )

    def with_label(self, label: str) -> tuple[str, ...]:
        """Ids of the vertices whose label is exactly ``label``."""
        return tuple(v.id for v in self._vertices.values() if v.label == label)

    # -- structure -------------------------------------------------------------------------

    def components(self) -> list[frozenset[str]]:
        """Weakly connected components, largest first (ties by smallest id)."""
        seen: set[str] = set()
        found: list[frozenset[str]] = []
        for start in self._vertices:
            if start in seen:
                continue
            comp = {start}
            stack = [start]
            while stack:
                v = stack.pop()
                for e in self._out[v]:
                    if e.ter not in comp:
                        comp.add(e.ter)
                        stack.append(e.ter)
                for e in self._in[v]:
                    if e.ini not in comp:
                        comp.add(e.ini)
                        stack.append(e.ini)
            seen |= comp
            found.append(frozenset(comp))
        found.sort(key=lambda c: (-len(c), min(c)))
        return found

    def is_connected(self) -> bool:
        """True when every vertex is reachable from every other, ignoring edge direction."""
        return len(self._vertices) > 0 and len(self.components()) == 1

    def subgraph(self, vertex_ids: Iterable[str], *, name: str | None = None) -> AnnotatedGraph:
        """The subgraph induced by ``vertex_ids`` (edges with both ends kept)."""
        keep = set(vertex_ids)
        for vid in keep:
            self.vertex(vid)
        return AnnotatedGraph(
            (v for v in self._vertices.values() if v.id in keep),
            (e for e in self._edges.values() if e.ini in keep and e.ter in keep),
            name=self._name if name is None else name,
        )

    def to_networkx(self) -> nx.MultiDiGraph[str]:
        """A networkx view: node and edge attributes carry type, label, weight, annotations."""
        import networkx as nx

        g: nx.MultiDiGraph[str] = nx.MultiDiGraph(name=self._name)
        for v in self._vertices.values():
            g.add_node(v.id, type=v.type, label=v.label, position=v.position)
        for e in self._edges.values():
            g.add_edge(e.ini, e.ter, key=e.id, type=e.type, weight=e.weight, label=e.label)
        return g

    # -- equality --------------------------------------------------------------------------

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, AnnotatedGraph):
            return NotImplemented
        return self._vertices == other._vertices and self._edges == other._edges

    def __hash__(self) -> int:
        return hash((len(self._vertices), len(self._edges)))

    def __repr__(self) -> str:
        name = f" {self._name!r}" if self._name else ""
        return f"<AnnotatedGraph{name}: {len(self._vertices)} vertices, {len(self._edges)} edges>"
