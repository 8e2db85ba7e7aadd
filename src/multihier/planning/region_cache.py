"""The regions of planning runs, kept: :class:`Region` (the ground a run may use and the
planning hierarchy over it) and :class:`RegionCache`, a small LRU cache of them, with
:data:`SHARED_CACHE` shared by the sessions of a process and :data:`DEFAULT_CACHE` used by
:func:`~multihier.planning.region.region` unless given another.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.model.multiah import MultiAHGraph


@dataclass(eq=False)
class Region:
    """The ground a planning run may use and the planning hierarchy over it.

    ``ground`` is the world's ground restricted to ``keep`` (all of it when ``keep`` is None);
    ``hierarchy`` the planning hierarchy restricted likewise (None when planning flat).
    ``navigation`` are the navigation edge types, ``navigable`` the vertices with such an edge,
    ``ties`` the edge types that tie objects to where they are
    (:func:`~multihier.planning.region.tie_types`).
    ``memo`` holds what planners derive from the region once (state abstractions, lifted facts).
    """

    ground: AnnotatedGraph
    hierarchy: Hierarchy | None
    keep: frozenset[str] | None
    navigation: frozenset[str]
    navigable: frozenset[str]
    ties: frozenset[str]
    memo: dict[Any, Any] = field(default_factory=dict)


class RegionCache:
    """A small LRU cache of regions, keyed by the world's model and the restriction.

    With a ``parent`` (a cache shared by the sessions of a process, :data:`SHARED_CACHE`), a
    region not kept here is looked for there, and a region made is kept in both: a region
    depends only on the model and the restriction, so the sessions of one world make each
    once. Safe to use from several threads."""

    def __init__(self, size: int = 8, *, parent: RegionCache | None = None) -> None:
        self.size = size
        self.parent = parent
        self._entries: OrderedDict[tuple[Any, ...], tuple[MultiAHGraph, Region]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, model: MultiAHGraph, key: tuple[Any, ...]) -> Region | None:
        """The cached region of ``model`` for ``key`` (here, else in the parent), or None."""
        full = (id(model), *key)
        with self._lock:
            entry = self._entries.get(full)
            if entry is not None and entry[0] is model:
                self._entries.move_to_end(full)
                return entry[1]
        if self.parent is None:
            return None
        found = self.parent.get(model, key)
        if found is not None:
            self._keep(full, model, found)
        return found

    def put(self, model: MultiAHGraph, key: tuple[Any, ...], region: Region) -> None:
        """Keep ``region`` (and in the parent), forgetting the least recently used one beyond
        the size."""
        self._keep((id(model), *key), model, region)
        if self.parent is not None:
            self.parent.put(model, key, region)

    def _keep(self, full: tuple[Any, ...], model: MultiAHGraph, region: Region) -> None:
        with self._lock:
            self._entries[full] = (model, region)
            self._entries.move_to_end(full)
            while len(self._entries) > self.size:
                self._entries.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)


SHARED_CACHE = RegionCache(size=64)
"""The regions the sessions of a process share (the parent of each session's cache)."""

DEFAULT_CACHE = RegionCache()
"""The cache :func:`region` uses unless given another."""
