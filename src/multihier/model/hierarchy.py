"""Hierarchies: chains of abstractions from the ground up (Sec. II-A, II-B, II-C).

Level 0 is the ground graph; level ``i`` (1..n) is the upper graph of the ``i``-th
abstraction. Symbol ids are unique across the levels of one hierarchy, so a symbol names
its level by itself. A *planning* hierarchy serves the planner; a *communication* hierarchy
belongs to one person (its owner) and holds that person's labels, including, optionally, the
person's own labels for ground symbols ("the door of my workplace").
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from enum import StrEnum
from functools import cached_property
from types import MappingProxyType

from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph


class HierarchyKind(StrEnum):
    PLANNING = "planning"
    COMMUNICATION = "communication"


class Hierarchy:
    """A named chain of abstractions ``A1: L0 -> L1, ..., An: L(n-1) -> Ln``."""

    def __init__(
        self,
        name: str,
        kind: HierarchyKind | str,
        abstractions: Sequence[Abstraction],
        *,
        ground: AnnotatedGraph | None = None,
        owner: str | None = None,
        level_names: Sequence[str] | None = None,
        ground_labels: Mapping[str, str] | None = None,
    ) -> None:
        if not name:
            raise HierarchyError("a hierarchy needs a non-empty name")
        try:
            self.kind = HierarchyKind(kind)
        except ValueError:
            raise HierarchyError(
                f"hierarchy {name!r}: kind must be 'planning' or 'communication', got {kind!r}"
            ) from None
        if self.kind is HierarchyKind.COMMUNICATION and not owner:
            raise HierarchyError(f"communication hierarchy {name!r} needs an owner")
        if not abstractions and ground is None:
            raise HierarchyError(f"hierarchy {name!r} has neither abstractions nor a ground")
        self.name = name
        self.owner = owner
        self._abstractions = tuple(abstractions)
        self._ground = ground if ground is not None else self._abstractions[0].lower
        below = self._ground
        for i, a in enumerate(self._abstractions, start=1):
            if a.lower is not below and a.lower != below:
                raise HierarchyError(
                    f"hierarchy {name!r}: the abstraction to level {i} does not start at level "
                    f"{i - 1}"
                )
            below = a.upper
        names = list(level_names) if level_names is not None else []
        if names and len(names) != len(self._abstractions) + 1:
            raise HierarchyError(
                f"hierarchy {name!r}: {len(names)} level names for "
                f"{len(self._abstractions) + 1} levels"
            )
        for k, level_name in enumerate(names):
            if not level_name:
                raise HierarchyError(f"hierarchy {name!r}: level {k} has an empty name")
            if level_name in names[:k]:
                raise HierarchyError(
                    f"hierarchy {name!r}: levels {names.index(level_name)} and {k} are both "
                    f"named {level_name!r}"
                )
        self.level_names: tuple[str, ...] = tuple(names) or tuple(
            ["ground"] + [f"L{i}" for i in range(1, len(self._abstractions) + 1)]
        )
        self._ground_labels = dict(ground_labels or {})
        for vid in self._ground_labels:
            if vid not in self._ground.vertices:
                raise UnknownSymbolError(vid, f"the ground labels of hierarchy {name!r}")
        self._level_of: dict[str, int] = {}
        for level, graph in enumerate(self.levels):
            for vid in graph.vertices:
                if vid in self._level_of:
                    raise HierarchyError(
                        f"hierarchy {name!r}: symbol {vid!r} is on level "
                        f"{self._level_of[vid]} and again on level {level}"
                    )
                self._level_of[vid] = level

    # -- levels ----------------------------------------------------------------------------

    @property
    def ground(self) -> AnnotatedGraph:
        return self._ground

    @property
    def abstractions(self) -> tuple[Abstraction, ...]:
        return self._abstractions

    @cached_property
    def levels(self) -> tuple[AnnotatedGraph, ...]:
        return (self._ground, *(a.upper for a in self._abstractions))

    @property
    def height(self) -> int:
        """n: the number of abstractions (the top level's index)."""
        return len(self._abstractions)

    @property
    def ground_labels(self) -> Mapping[str, str]:
        return MappingProxyType(self._ground_labels)

    def level_index(self, level: int | str) -> int:
        """The index of a level given by index or by name."""
        if isinstance(level, int):
            if not 0 <= level <= self.height:
                raise HierarchyError(
                    f"hierarchy {self.name!r} has levels 0..{self.height}, not {level}"
                )
            return level
        if level in self.level_names:
            return self.level_names.index(level)
        if level.isdigit():
            return self.level_index(int(level))
        raise UnknownSymbolError(level, f"the levels of hierarchy {self.name!r}", self.level_names)

    def level(self, level: int | str) -> AnnotatedGraph:
        return self.levels[self.level_index(level)]

    def abstraction(self, low: int | str, high: int | str) -> Abstraction:
        """The abstraction from level ``low`` up to level ``high``, by composition (•)."""
        i, j = self.level_index(low), self.level_index(high)
        if i > j:
            raise HierarchyError(
                f"hierarchy {self.name!r}: no abstraction goes down, from level {i} to {j}"
            )
        return self._composed(i, j)

    def _composed(self, i: int, j: int) -> Abstraction:
        cache: dict[tuple[int, int], Abstraction] = self.__dict__.setdefault("_cache", {})
        key = (i, j)
        if key not in cache:
            if i == j:
                cache[key] = Abstraction.identity(self.levels[i])
            elif j == i + 1:
                cache[key] = self._abstractions[i]
            else:
                cache[key] = self._abstractions[j - 1].compose(self._composed(i, j - 1))
        return cache[key]

    # -- symbols ---------------------------------------------------------------------------

    def level_of(self, symbol: str) -> int:
        """The level that holds ``symbol``."""
        try:
            return self._level_of[symbol]
        except KeyError:
            raise UnknownSymbolError(symbol, f"hierarchy {self.name!r}") from None

    def __contains__(self, symbol: object) -> bool:
        return symbol in self._level_of

    def symbols(self, level: int | str) -> tuple[str, ...]:
        return tuple(self.level(level).vertices)

    def label(self, symbol: str) -> str:
        """The person's word for ``symbol``: its label in this hierarchy, else its id."""
        level = self.level_of(symbol)
        if level == 0 and symbol in self._ground_labels:
            return self._ground_labels[symbol]
        return self.levels[level].vertices[symbol].name

    def supervertex(self, vertex: str, level: int | str) -> str | None:
        """The symbol at ``level`` above ``vertex`` (of any lower level), or None."""
        j = self.level_index(level)
        i = self.level_of(vertex)
        if i > j:
            raise HierarchyError(
                f"hierarchy {self.name!r}: {vertex!r} is on level {i}, above level {j}"
            )
        return self._composed(i, j).supervertex(vertex)

    def ground_vertices(self, symbol: str) -> frozenset[str]:
        """The ground vertices that ``symbol`` stands for (ν⁻¹ down to level 0)."""
        level = self.level_of(symbol)
        if level == 0:
            return frozenset([symbol])
        return self._composed(0, level).subvertices(symbol)

    def subvertices(self, symbol: str) -> frozenset[str]:
        """The symbols one level down that ``symbol`` groups."""
        level = self.level_of(symbol)
        if level == 0:
            return frozenset()
        return self._abstractions[level - 1].subvertices(symbol)

    def find(self, words: str) -> tuple[str, ...]:
        """Symbols whose id or label (in this hierarchy) is exactly ``words``."""
        found = [s for s in self._level_of if s == words or self.label(s) == words]
        return tuple(found)

    def cover(self, ground_vertices: Iterable[str], level: int | str) -> frozenset[str]:
        """The symbols at ``level`` whose subtrees hold any of ``ground_vertices``."""
        a = self._composed(0, self.level_index(level))
        out = {a.supervertex(v) for v in ground_vertices}
        out.discard(None)
        return frozenset(s for s in out if s is not None)

    def __repr__(self) -> str:
        owner = f" of {self.owner!r}" if self.owner else ""
        return f"<Hierarchy {self.name!r} ({self.kind.value}{owner}), levels 0..{self.height}>"
