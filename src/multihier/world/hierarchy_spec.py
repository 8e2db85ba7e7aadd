"""The hierarchy spec a person edits (Sec. II-C of the paper), and what is read from it.

A spec is the hierarchy entry of a world file (``name``, ``kind``, ``owner``, ``ground_labels``,
``levels``) with one more key, ``ground``: the person's own ground symbols (``{vertices: [...],
edges: [...]}``, entries in the shape of a world file's ``vertices`` and ``edges``). Here are the
readers of a spec over its world (the ground symbols, the symbols of a level, the ids taken, a
symbol's label, the types a symbol or relation may have) and the pieces every edit shares (the
copy it edits, new ids, the errors). The edits are in :mod:`multihier.world.hierarchy_symbols`
and :mod:`multihier.world.hierarchy_grouping`; :mod:`multihier.world.hierarchy_edit` gathers
them all.
"""

from __future__ import annotations

import copy
import difflib
import re
import unicodedata
from collections.abc import Iterable, Mapping
from typing import Any

from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.model import HierarchyKind
from multihier.world.world import (
    DEFAULT_EDGE_TYPE,
    DEFAULT_VERTEX_TYPE,
    GROUND_LEVEL,
    ID_PATTERN,
    World,
)

#: The annotation that marks a singleton group carried up from the level below.
CARRIED = "carried"
#: The annotation of a person's ground symbol naming the place it was created at.
CREATED_AT = "created_at"
#: The weight of the navigation edges between a created symbol and its place.
CREATED_WEIGHT = 0.0

Spec = dict[str, Any]


class SymbolExistsError(HierarchyError):
    """A symbol id or a relation that exists already (``symbol`` names it)."""

    def __init__(self, symbol: str, message: str) -> None:
        self.symbol = symbol
        super().__init__(message)


# -- reading a spec ---------------------------------------------------------------------------


def personal_vertices(spec: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The person's own ground vertices of ``spec`` (world-file vertex entries, in order)."""
    ground = spec.get("ground") or {}
    return list(ground.get("vertices") or [])


def personal_edges(spec: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The person's own ground edges of ``spec`` (world-file edge entries, in order)."""
    ground = spec.get("ground") or {}
    return list(ground.get("edges") or [])


def ground_symbols(spec: Mapping[str, Any], world: World) -> list[str]:
    """The ids of the ground level under ``spec``: the world's vertices, then the person's."""
    return [*world.model.ground.vertices, *(v["id"] for v in personal_vertices(spec))]


def level_symbols(spec: Mapping[str, Any], world: World, level: int) -> list[str]:
    """The symbols of level ``level`` of ``spec`` (0: the ground), in order."""
    if level == 0:
        return ground_symbols(spec, world)
    return [g["id"] for g in spec["levels"][level - 1]["groups"]]


def level_index(spec: Mapping[str, Any], level: int | str) -> int:
    """The index of ``level`` (an index, ``ground``, or a level's name) in ``spec``; raises
    UnknownSymbolError for no such level."""
    levels = spec.get("levels") or []
    names = [GROUND_LEVEL, *(lv["name"] for lv in levels)]
    if isinstance(level, int) or level.isdigit():
        i = int(level)
        if 0 <= i < len(names):
            return i
    elif level in names:
        return names.index(level)
    raise UnknownSymbolError(str(level), f"the levels of hierarchy {spec['name']!r}", names)


def place_types(spec: Mapping[str, Any], world: World) -> frozenset[str]:
    """The vertex types a symbol may be created with or at: ``place`` and every type of a
    ground vertex that a navigation edge ends at (``door`` in the indoor worlds)."""
    ground = world.model.ground
    types = {DEFAULT_VERTEX_TYPE}
    types.update(ground.vertices[e.ter].type for e in ground.edges.values() if is_nav(e.type))
    types.update(v.get("type", DEFAULT_VERTEX_TYPE) for v in personal_vertices(spec))
    return frozenset(types)


def edge_types(world: World) -> frozenset[str]:
    """The edge types a relation may have: ``nav`` and every type the world's ground uses."""
    return frozenset({DEFAULT_EDGE_TYPE, *(e.type for e in world.model.ground.edges.values())})


def taken_ids(spec: Mapping[str, Any], world: World) -> frozenset[str]:
    """Every id a new symbol may not have: the ground's (the world's and the person's), every
    group of the world's hierarchies but its communication ones, and the person's groups."""
    taken = set(ground_symbols(spec, world))
    for h in world.model.hierarchies.values():
        if h.kind is not HierarchyKind.COMMUNICATION:
            for upper in h.levels[1:]:
                taken.update(upper.vertices)
    for lv in spec.get("levels") or []:
        taken.update(g["id"] for g in lv["groups"])
    return frozenset(taken)


def symbol_label(spec: Mapping[str, Any], world: World, symbol: str) -> str | None:
    """The person's word for ``symbol`` (a group's label, a ground label of the person's, a
    ground vertex's own label), or None when it has none."""
    for lv in spec.get("levels") or []:
        for g in lv["groups"]:
            if g["id"] == symbol:
                label: str | None = g.get("label")
                return label
    labels = spec.get("ground_labels") or {}
    if symbol in labels:
        return str(labels[symbol])
    for v in personal_vertices(spec):
        if v["id"] == symbol:
            return v.get("label")
    vertex = world.model.ground.vertices.get(symbol)
    return None if vertex is None else vertex.label


def is_carried(group: Mapping[str, Any]) -> bool:
    """True when ``group`` (a group entry) is a singleton carried up from the level below."""
    return bool((group.get("annotations") or {}).get(CARRIED))


# -- shared by the edits ----------------------------------------------------------------------


def copy_spec(spec: Mapping[str, Any]) -> Spec:
    """A deep copy of ``spec`` to edit, its ``levels`` a list (empty when missing)."""
    out = copy.deepcopy(dict(spec))
    out["levels"] = list(out.get("levels") or [])
    return out


def is_nav(edge_type: str) -> bool:
    """True when ``edge_type`` is the navigation type (``nav``)."""
    return edge_type == DEFAULT_EDGE_TYPE


def need_label(label: str) -> None:
    """Return None for a label with a character that is not blank; raise HierarchyError
    otherwise."""
    if not label.strip():
        raise HierarchyError("a symbol needs a label that is not blank")


def unknown_symbol(symbol: str, where: str, choices: Iterable[str]) -> UnknownSymbolError:
    """The UnknownSymbolError for ``symbol`` in ``where``, suggesting the close ones of
    ``choices``."""
    close = difflib.get_close_matches(symbol, list(choices), n=3, cutoff=0.6)
    return UnknownSymbolError(symbol, where, close)


def level_of(spec: Mapping[str, Any], world: World, symbol: str) -> int:
    """The level of ``symbol`` in ``spec`` (0: the ground); raises UnknownSymbolError for a
    symbol of no level."""
    if symbol in ground_symbols(spec, world):
        return 0
    for j, lv in enumerate(spec["levels"], start=1):
        if any(g["id"] == symbol for g in lv["groups"]):
            return j
    every = [s for i in range(len(spec["levels"]) + 1) for s in level_symbols(spec, world, i)]
    raise unknown_symbol(symbol, f"hierarchy {spec['name']!r}", every)


def new_id(spec: Mapping[str, Any], world: World, symbol: str | None, label: str) -> str:
    """The id of a new symbol: ``symbol`` when given (raising for a malformed or taken id,
    :class:`SymbolExistsError` for the latter), else one made from ``label`` that no
    symbol has (:func:`taken_ids`)."""
    taken = taken_ids(spec, world)
    if symbol is not None:
        if not ID_PATTERN.fullmatch(symbol):
            raise HierarchyError(
                f"id {symbol!r} is not made of letters, digits, '_', '.' and '-' only"
            )
        if symbol in taken:
            raise SymbolExistsError(symbol, f"symbol {symbol!r} exists already: choose another id")
        return symbol
    return fresh_id(_slug(label), taken)


def _slug(label: str) -> str:
    """The lowercase ASCII id made from ``label`` (``symbol`` when nothing is left)."""
    plain = unicodedata.normalize("NFKD", label).encode("ascii", "ignore").decode("ascii")
    plain = re.sub(r"['\u2019]", "", plain.lower())
    return re.sub(r"[^a-z0-9]+", "-", plain).strip("-") or "symbol"


def fresh_id(base: str, taken: Iterable[str]) -> str:
    """``base``, or ``base-<n>`` with the least ``n`` from 2 that is not in ``taken``."""
    used = set(taken)
    if base not in used:
        return base
    n = 2
    while f"{base}-{n}" in used:
        n += 1
    return f"{base}-{n}"


__all__ = [
    "CARRIED",
    "CREATED_AT",
    "CREATED_WEIGHT",
    "Spec",
    "SymbolExistsError",
    "copy_spec",
    "edge_types",
    "fresh_id",
    "ground_symbols",
    "is_carried",
    "is_nav",
    "level_index",
    "level_of",
    "level_symbols",
    "need_label",
    "new_id",
    "personal_edges",
    "personal_vertices",
    "place_types",
    "symbol_label",
    "taken_ids",
    "unknown_symbol",
]
