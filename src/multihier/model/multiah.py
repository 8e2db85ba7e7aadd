"""The multi-AH-graph: one ground graph and several hierarchies over it (Sec. II-A).

All hierarchies share the ground level, which links them: a symbol of one hierarchy is
translated into another by refining it to the ground and abstracting the result up the other
hierarchy. :meth:`MultiAHGraph.check` verifies membership of CVAGraph* (complete, covered
abstractions over connected graphs) and reports every violation, not only the first.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind


@dataclass(frozen=True, slots=True)
class Violation:
    """One way in which a multi-AH-graph falls outside CVAGraph*."""

    hierarchy: str | None
    level: int
    element: str
    message: str

    def __str__(self) -> str:
        where = f"hierarchy {self.hierarchy!r}, level {self.level}" if self.hierarchy else "ground"
        return f"{where}: {self.message}"


class MultiAHGraph:
    """A ground graph and named hierarchies (planning or communication) over it."""

    def __init__(self, ground: AnnotatedGraph, hierarchies: Iterable[Hierarchy] = ()) -> None:
        self._ground = ground
        self._hierarchies: dict[str, Hierarchy] = {}
        for h in hierarchies:
            if h.name in self._hierarchies:
                raise HierarchyError(f"two hierarchies are named {h.name!r}")
            if h.ground is not ground and h.ground != ground:
                raise HierarchyError(
                    f"hierarchy {h.name!r} is not built on the common ground level"
                )
            self._hierarchies[h.name] = h

    @property
    def ground(self) -> AnnotatedGraph:
        return self._ground

    @property
    def hierarchies(self) -> Mapping[str, Hierarchy]:
        return MappingProxyType(self._hierarchies)

    def hierarchy(self, name: str) -> Hierarchy:
        try:
            return self._hierarchies[name]
        except KeyError:
            raise UnknownSymbolError(
                name, "the hierarchies of this world", tuple(self._hierarchies)
            ) from None

    def of_kind(self, kind: HierarchyKind | str) -> tuple[Hierarchy, ...]:
        k = HierarchyKind(kind)
        return tuple(h for h in self._hierarchies.values() if h.kind is k)

    def communication_hierarchies(self, owner: str | None = None) -> tuple[Hierarchy, ...]:
        return tuple(
            h
            for h in self.of_kind(HierarchyKind.COMMUNICATION)
            if owner is None or h.owner == owner
        )

    def with_hierarchy(self, hierarchy: Hierarchy) -> MultiAHGraph:
        """A new multi-AH-graph with ``hierarchy`` added or replaced (by name)."""
        others = [h for n, h in self._hierarchies.items() if n != hierarchy.name]
        return MultiAHGraph(self._ground, [*others, hierarchy])

    def without_hierarchy(self, name: str) -> MultiAHGraph:
        self.hierarchy(name)
        return MultiAHGraph(self._ground, [h for n, h in self._hierarchies.items() if n != name])

    def translate(self, symbol: str, source: str, target: str, level: int | str) -> frozenset[str]:
        """The symbols at ``level`` of hierarchy ``target`` that cover ``symbol`` of ``source``.

        ``symbol`` is refined to the common ground level (ν⁻¹ down ``source``) and its ground
        vertices are abstracted up ``target`` (ν up to ``level``).
        """
        ground = self.hierarchy(source).ground_vertices(symbol)
        return self.hierarchy(target).cover(ground, level)

    # -- CVAGraph* -------------------------------------------------------------------------

    def check(self) -> list[Violation]:
        """Every violation of CVAGraph*: ν total, ε complete, covered, every level connected."""
        out: list[Violation] = []
        out.extend(_connectivity(None, 0, self._ground))
        for h in self._hierarchies.values():
            for i, a in enumerate(h.abstractions, start=1):
                for v in a.unabstracted_vertices():
                    out.append(
                        Violation(h.name, i, v, f"vertex {v!r} of level {i - 1} has no supervertex")
                    )
                for z in a.unabstracted_crossing_edges():
                    e = a.lower.edges[z]
                    out.append(
                        Violation(
                            h.name,
                            i,
                            z,
                            f"edge {z!r} ({e.ini} -> {e.ter}) joins two supervertices but has "
                            "no superedge",
                        )
                    )
                for b in a.uncovered_vertices():
                    out.append(Violation(h.name, i, b, f"supervertex {b!r} has no subvertex"))
                for y in a.uncovered_edges():
                    out.append(Violation(h.name, i, y, f"superedge {y!r} has no subedge"))
                out.extend(_connectivity(h.name, i, a.upper))
        return out

    def is_cvagraph(self) -> bool:
        return not self.check()

    def __repr__(self) -> str:
        names = ", ".join(self._hierarchies)
        return f"<MultiAHGraph: {self._ground!r}; hierarchies: {names or 'none'}>"


def _connectivity(hierarchy: str | None, level: int, graph: AnnotatedGraph) -> list[Violation]:
    if len(graph) == 0:
        return [Violation(hierarchy, level, "", f"level {level} has no vertex")]
    comps = graph.components()
    if len(comps) == 1:
        return []
    out = []
    for comp in comps[1:]:
        sample = sorted(comp)[:5]
        more = f" and {len(comp) - 5} more" if len(comp) > 5 else ""
        out.append(
            Violation(
                hierarchy,
                level,
                sample[0],
                f"level {level} is not connected: {', '.join(sample)}{more} cannot be reached "
                f"from {min(comps[0])!r}",
            )
        )
    return out
