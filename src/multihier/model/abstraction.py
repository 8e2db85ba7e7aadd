"""Abstractions of graphs ``A = (G, H, ν, ε)`` (Sec. II-A, constraints (1), (2)–(4)).

``ν`` maps vertices of the lower graph ``G`` to supervertices of the upper graph ``H``;
``ε`` maps edges to superedges. Both are partial functions, constrained by (1): an edge is
abstracted only when both its ends are, into two *different* supervertices, and then its
superedge joins exactly those supervertices in the same direction.

The practical reading of *complete* used throughout multihier (also in docs/architecture.md):
the paper calls an abstraction complete when ν and ε are total, but (1) forbids abstracting an
edge inside one supervertex, so ε can only be total on the edges that cross between two
supervertices. Here an abstraction is **complete** when ν is total and ε is defined for
exactly the edges whose ends fall in different supervertices; edges inside a group stay
unabstracted. It is **covered** when ν and ε are onto (every supervertex has a subvertex,
every superedge a subedge).

>>> from multihier.model.graph import AnnotatedGraph, Edge, Vertex
>>> g = AnnotatedGraph([Vertex("a"), Vertex("b"), Vertex("c")],
...                    [Edge("ab", "a", "b"), Edge("bc", "b", "c")])
>>> a = Abstraction.from_grouping(g, {"X": ["a", "b"], "Y": ["c"]})
>>> a.supervertex("b"), sorted(a.subvertices("X")), a.superedge("ab")
('X', ['a', 'b'], None)
>>> a.is_complete(), a.is_covered()
(True, True)
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping
from types import MappingProxyType
from typing import Any

from multihier.errors import AbstractionError
from multihier.model.graph import AnnotatedGraph, Edge, Vertex


class Abstraction:
    """An abstraction from ``lower`` (G) to ``upper`` (H), checked against constraints (1)."""

    __slots__ = ("_eps", "_eps_inv", "_lower", "_nu", "_nu_inv", "_upper")

    def __init__(
        self,
        lower: AnnotatedGraph,
        upper: AnnotatedGraph,
        nu: Mapping[str, str],
        epsilon: Mapping[str, str],
    ) -> None:
        self._lower = lower
        self._upper = upper
        self._nu = dict(nu)
        self._eps = dict(epsilon)
        self._check()
        nu_inv: dict[str, set[str]] = defaultdict(set)
        for a, b in self._nu.items():
            nu_inv[b].add(a)
        eps_inv: dict[str, set[str]] = defaultdict(set)
        for z, y in self._eps.items():
            eps_inv[y].add(z)
        self._nu_inv = {b: frozenset(s) for b, s in nu_inv.items()}
        self._eps_inv = {y: frozenset(s) for y, s in eps_inv.items()}

    def _check(self) -> None:
        lv, le = self._lower.vertices, self._lower.edges
        uv, ue = self._upper.vertices, self._upper.edges
        for a, b in self._nu.items():
            if a not in lv:
                raise AbstractionError(f"ν maps {a!r}, which is no vertex of the lower graph")
            if b not in uv:
                raise AbstractionError(
                    f"ν maps vertex {a!r} to {b!r}, which is no vertex of the upper graph"
                )
        for z, y in self._eps.items():
            if z not in le:
                raise AbstractionError(f"ε maps {z!r}, which is no edge of the lower graph")
            if y not in ue:
                raise AbstractionError(
                    f"ε maps edge {z!r} to {y!r}, which is no edge of the upper graph"
                )
            edge, sup = le[z], ue[y]
            ni, nt = self._nu.get(edge.ini), self._nu.get(edge.ter)
            if ni is None or nt is None:
                missing = edge.ini if ni is None else edge.ter
                raise AbstractionError(
                    f"edge {z!r} ({edge.ini} -> {edge.ter}) is abstracted to {y!r} but its "
                    f"end {missing!r} has no supervertex (constraint 1a)"
                )
            if ni == nt:
                raise AbstractionError(
                    f"edge {z!r} ({edge.ini} -> {edge.ter}) lies inside supervertex {ni!r} "
                    f"and cannot be abstracted, yet ε maps it to {y!r} (constraint 1b)"
                )
            if (sup.ini, sup.ter) != (ni, nt):
                raise AbstractionError(
                    f"edge {z!r} ({edge.ini} -> {edge.ter}) is abstracted to superedge {y!r} "
                    f"({sup.ini} -> {sup.ter}) whose ends disagree with its supervertices "
                    f"({ni} -> {nt}) (constraint 1c)"
                )

    # -- the four components ---------------------------------------------------------------

    @property
    def lower(self) -> AnnotatedGraph:
        """ℓ⁻(A) = G."""
        return self._lower

    @property
    def upper(self) -> AnnotatedGraph:
        """ℓ⁺(A) = H."""
        return self._upper

    @property
    def nu(self) -> Mapping[str, str]:
        return MappingProxyType(self._nu)

    @property
    def epsilon(self) -> Mapping[str, str]:
        return MappingProxyType(self._eps)

    def supervertex(self, vertex_id: str) -> str | None:
        """ν(a), or None where ν is undefined."""
        return self._nu.get(vertex_id)

    def superedge(self, edge_id: str) -> str | None:
        """ε(z), or None where ε is undefined."""
        return self._eps.get(edge_id)

    def subvertices(self, vertex_id: str) -> frozenset[str]:
        """ν⁻¹(b): the subvertices of ``b`` in the lower graph."""
        return self._nu_inv.get(vertex_id, frozenset())

    def subedges(self, edge_id: str) -> frozenset[str]:
        """ε⁻¹(y): the subedges of ``y`` in the lower graph."""
        return self._eps_inv.get(edge_id, frozenset())

    # -- properties ------------------------------------------------------------------------

    def unabstracted_vertices(self) -> list[str]:
        """Vertices of G where ν is undefined."""
        return [v for v in self._lower.vertices if v not in self._nu]

    def unabstracted_crossing_edges(self) -> list[str]:
        """Edges of G whose ends have two different supervertices but no superedge."""
        out = []
        for z, e in self._lower.edges.items():
            if z in self._eps:
                continue
            ni, nt = self._nu.get(e.ini), self._nu.get(e.ter)
            if ni is not None and nt is not None and ni != nt:
                out.append(z)
        return out

    def uncovered_vertices(self) -> list[str]:
        """Supervertices of H without a subvertex."""
        return [b for b in self._upper.vertices if b not in self._nu_inv]

    def uncovered_edges(self) -> list[str]:
        """Superedges of H without a subedge."""
        return [y for y in self._upper.edges if y not in self._eps_inv]

    def is_complete(self) -> bool:
        """ν total and ε defined on every edge that crosses between two supervertices."""
        return not self.unabstracted_vertices() and not self.unabstracted_crossing_edges()

    def is_covered(self) -> bool:
        """ν and ε onto."""
        return not self.uncovered_vertices() and not self.uncovered_edges()

    # -- the category: identity and composition -------------------------------------------

    @classmethod
    def identity(cls, graph: AnnotatedGraph) -> Abstraction:
        """I(G) = (G, G, id, id)."""
        return cls(graph, graph, {v: v for v in graph.vertices}, {z: z for z in graph.edges})

    def compose(self, first: Abstraction) -> Abstraction:
        """``self • first``: apply ``first`` (A1), then ``self`` (A2), as in (2).

        Defined only when ℓ⁺(first) = ℓ⁻(self); raises :class:`AbstractionError` otherwise.
        """
        if first.upper is not self.lower and first.upper != self.lower:
            raise AbstractionError(
                "composition A2 • A1 is undefined: the upper graph of A1 "
                f"({first.upper!r}) is not the lower graph of A2 ({self.lower!r})"
            )
        nu = {a: self._nu[b] for a, b in first._nu.items() if b in self._nu}
        eps = {z: self._eps[y] for z, y in first._eps.items() if y in self._eps}
        return Abstraction(first.lower, self.upper, nu, eps)

    def __matmul__(self, first: Abstraction) -> Abstraction:
        """``A2 @ A1`` is ``A2 • A1``."""
        return self.compose(first)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Abstraction):
            return NotImplemented
        return (
            self._nu == other._nu
            and self._eps == other._eps
            and self._lower == other._lower
            and self._upper == other._upper
        )

    def __hash__(self) -> int:
        return hash((len(self._nu), len(self._eps)))

    def __repr__(self) -> str:
        return (
            f"<Abstraction {self._lower.name or 'G'} -> {self._upper.name or 'H'}: "
            f"{len(self._nu)} ν, {len(self._eps)} ε>"
        )

    # -- building from a grouping ----------------------------------------------------------

    @classmethod
    def from_grouping(
        cls,
        lower: AnnotatedGraph,
        groups: Mapping[str, Iterable[str]],
        *,
        labels: Mapping[str, str] | None = None,
        types: Mapping[str, str] | None = None,
        annotations: Mapping[str, Mapping[str, Any]] | None = None,
        name: str = "",
    ) -> Abstraction:
        """Group the vertices of ``lower`` into supervertices and derive the superedges.

        ``groups`` maps each supervertex id to its subvertices. One superedge is derived per
        ordered pair of supervertices and edge type that some crossing edge joins; its id is
        ``"<type>:<ini>><ter>"`` and its weight the least weight of its subedges. A supervertex
        takes the type of its subvertices when they share one, otherwise ``"region"``, and the
        mean position of its subvertices when all have one.

        Raises :class:`AbstractionError` for a member that is no vertex of ``lower`` or that
        lies in two groups. A vertex in no group is allowed here (ν is partial); the CVAGraph*
        check reports it.
        """
        labels = labels or {}
        types = types or {}
        annotations = annotations or {}
        nu: dict[str, str] = {}
        members: dict[str, list[str]] = {}
        for sup, subs in groups.items():
            members[sup] = []
            for a in subs:
                if a not in lower.vertices:
                    raise AbstractionError(
                        f"group {sup!r} names {a!r}, which is no vertex of the lower level"
                    )
                if a in nu:
                    raise AbstractionError(
                        f"vertex {a!r} lies in two groups of one level: {nu[a]!r} and {sup!r}"
                    )
                nu[a] = sup
                members[sup].append(a)
        supervertices = []
        for sup, subs in members.items():
            sub_types = {lower.vertices[a].type for a in subs}
            vtype = types.get(sup) or (next(iter(sub_types)) if len(sub_types) == 1 else "region")
            positions = [lower.vertices[a].position for a in subs]
            position = None
            if subs and all(p is not None for p in positions):
                dims = min(len(p) for p in positions if p is not None)
                position = tuple(
                    sum(p[i] for p in positions if p is not None) / len(positions)
                    for i in range(dims)
                )
            supervertices.append(
                Vertex(sup, vtype, labels.get(sup), annotations.get(sup, {}), position)
            )
        weights: dict[tuple[str, str, str], float] = {}
        eps: dict[str, str] = {}
        for z, e in lower.edges.items():
            ni, nt = nu.get(e.ini), nu.get(e.ter)
            if ni is None or nt is None or ni == nt:
                continue
            key = (e.type, ni, nt)
            weights[key] = min(weights.get(key, e.weight), e.weight)
            eps[z] = f"{e.type}:{ni}>{nt}"
        superedges = [Edge(f"{t}:{i}>{j}", i, j, t, w) for (t, i, j), w in weights.items()]
        upper = AnnotatedGraph(supervertices, superedges, name=name)
        return cls(lower, upper, nu, eps)
