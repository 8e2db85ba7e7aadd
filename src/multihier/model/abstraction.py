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
        self._nu_inv: dict[str, frozenset[str]] | None = None
        self._eps_inv: dict[str, frozenset[str]] | None = None
        self._check()

    @classmethod
    def _trusted(
        cls,
        lower: AnnotatedGraph,
        upper: AnnotatedGraph,
        nu: dict[str, str],
        epsilon: dict[str, str],
    ) -> Abstraction:
        """An abstraction known to satisfy (1) by construction (identity, composition, grouping)."""
        a = cls.__new__(cls)
        a._lower, a._upper, a._nu, a._eps = lower, upper, nu, epsilon
        a._nu_inv = a._eps_inv = None
        return a

    def _check(self) -> None:
        lv, le = self._lower.vertices, self._lower.edges
        uv, ue = self._upper.vertices, self._upper.edges
        nu = self._nu
        if not (nu.keys() <= lv.keys() and set(nu.values()) <= uv.keys()):
            for a, b in nu.items():
                if a not in lv:
                    raise AbstractionError(f"ν maps {a!r}, which is no vertex of the lower graph")
                if b not in uv:
                    raise AbstractionError(
                        f"ν maps vertex {a!r} to {b!r}, which is no vertex of the upper graph"
                    )
        for z, y in self._eps.items():
            edge = le.get(z)
            if edge is None:
                raise AbstractionError(f"ε maps {z!r}, which is no edge of the lower graph")
            sup = ue.get(y)
            if sup is None:
                raise AbstractionError(
                    f"ε maps edge {z!r} to {y!r}, which is no edge of the upper graph"
                )
            ni, nt = nu.get(edge.ini), nu.get(edge.ter)
            if ni == sup.ini and nt == sup.ter and ni != nt:
                continue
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
        """ν⁻¹(b): the subvertices of ``b`` in the lower graph (empty when it has none)."""
        if self._nu_inv is None:
            self._nu_inv = _inverse(self._nu)
        return self._nu_inv.get(vertex_id, _NOTHING)

    def subedges(self, edge_id: str) -> frozenset[str]:
        """ε⁻¹(y): the subedges of ``y`` in the lower graph (empty when it has none)."""
        if self._eps_inv is None:
            self._eps_inv = _inverse(self._eps)
        return self._eps_inv.get(edge_id, _NOTHING)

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
        images = set(self._nu.values())
        return [b for b in self._upper.vertices if b not in images]

    def uncovered_edges(self) -> list[str]:
        """Superedges of H without a subedge."""
        images = set(self._eps.values())
        return [y for y in self._upper.edges if y not in images]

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
        return cls._trusted(
            graph, graph, {v: v for v in graph.vertices}, {z: z for z in graph.edges}
        )

    def compose(self, first: Abstraction) -> Abstraction:
        """``self • first``: apply ``first`` (A1), then ``self`` (A2), as in (2).

        Defined only when ℓ⁺(first) = ℓ⁻(self); raises :class:`AbstractionError` otherwise.
        """
        if first.upper is not self.lower and first.upper != self.lower:
            raise AbstractionError(
                "composition A2 • A1 is undefined: the upper graph of A1 "
                f"({first.upper!r}) is not the lower graph of A2 ({self.lower!r})"
            )
        nu2, eps2 = self._nu, self._eps
        nu = {a: nu2[b] for a, b in first._nu.items() if b in nu2}
        eps = {z: eps2[y] for z, y in first._eps.items() if y in eps2}
        # (1) holds for ν2∘ν1, ε2∘ε1 whenever it holds for both factors: no check needed.
        return Abstraction._trusted(first.lower, self.upper, nu, eps)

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
        ``"<type>:<ini>><ter>"`` (``#2``, ``#3``... appended should two such ids coincide) and
        its weight the least weight of its subedges. A supervertex
        takes the type of its subvertices when they share one, otherwise ``"region"``, and the
        mean position of its subvertices when all have one.

        Raises :class:`AbstractionError` for a member that is no vertex of ``lower``, that
        lies in two groups or that one group names twice. A vertex in no group is allowed here
        (ν is partial); the CVAGraph* check reports it.
        """
        labels = labels or {}
        types = types or {}
        annotations = annotations or {}
        lv = lower.vertices
        nu: dict[str, str] = {}
        members: dict[str, list[str]] = {}
        for sup, subs in groups.items():
            group = members[sup] = []
            for a in subs:
                if a not in lv:
                    raise AbstractionError(
                        f"group {sup!r} names {a!r}, which is no vertex of the lower level"
                    )
                if a in nu:
                    if nu[a] == sup:
                        raise AbstractionError(f"group {sup!r} names vertex {a!r} twice")
                    raise AbstractionError(
                        f"vertex {a!r} lies in two groups of one level: {nu[a]!r} and {sup!r}"
                    )
                nu[a] = sup
                group.append(a)
        supervertices = []
        for sup, subs in members.items():
            sub_types = {lv[a].type for a in subs}
            vtype = types.get(sup) or (next(iter(sub_types)) if len(sub_types) == 1 else "region")
            positions = [p for a in subs if (p := lv[a].position) is not None]
            position = None
            if subs and len(positions) == len(subs):
                dims = min(len(p) for p in positions)
                position = tuple(sum(p[i] for p in positions) / len(positions) for i in range(dims))
            supervertices.append(
                Vertex(sup, vtype, labels.get(sup), annotations.get(sup, {}), position)
            )
        weights: dict[tuple[str, str, str], float] = {}
        crossing: dict[str, tuple[str, str, str]] = {}
        for z, e in lower.edges.items():
            ni, nt = nu.get(e.ini), nu.get(e.ter)
            if ni is None or nt is None or ni == nt:
                continue
            key = (e.type, ni, nt)
            w = weights.get(key)
            if w is None or e.weight < w:
                weights[key] = e.weight
            crossing[z] = key
        ids: dict[tuple[str, str, str], str] = {}
        taken: set[str] = set()
        for key in weights:
            t, i, j = key
            sid = base = f"{t}:{i}>{j}"
            n = 1
            while sid in taken:  # ids holding ':' or '>' can spell the same superedge id
                n += 1
                sid = f"{base}#{n}"
            taken.add(sid)
            ids[key] = sid
        superedges = [Edge(ids[key], key[1], key[2], key[0], w) for key, w in weights.items()]
        eps = {z: ids[key] for z, key in crossing.items()}
        upper = AnnotatedGraph(supervertices, superedges, name=name)
        # ε is derived from ν exactly as (1) demands: no check needed.
        return cls._trusted(lower, upper, nu, eps)


_NOTHING: frozenset[str] = frozenset()


def _inverse(f: Mapping[str, str]) -> dict[str, frozenset[str]]:
    """The refining function of ``f``: each image mapped to the set of its preimages."""
    inv: dict[str, list[str]] = {}
    for x, y in f.items():
        inv.setdefault(y, []).append(x)
    return {y: frozenset(xs) for y, xs in inv.items()}
