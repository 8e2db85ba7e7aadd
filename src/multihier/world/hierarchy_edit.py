"""Editing a communication hierarchy step by step (Sec. II-C of the paper).

"The user guides the robot to a particular place ... notifying that a symbol has to be created
into the model with a certain label ... can also include relations between them ... Subsequently,
the user can select a set of vertexes to make up abstract symbols like rooms or areas." Each
function here is one such step over a hierarchy *spec*: the hierarchy entry of a world file
(``name``, ``kind``, ``owner``, ``ground_labels``, ``levels``) with one more key, ``ground``,
the person's own ground symbols (``{vertices: [...], edges: [...]}``, entries in the shape of a
world file's ``vertices`` and ``edges``). A spec is a plain dict (JSON); every function takes
the spec and the world it is over and returns a new spec, leaving the one given unchanged, or
raises a :class:`~multihier.errors.MultihierError` with a one-line message naming the symbol.

The steps: :func:`create_symbol` (a ground symbol with a label at a place) and :func:`relate`
(an edge with one of the person's own symbols), described in
:mod:`multihier.world.hierarchy_symbols`; :func:`group` (symbols not grouped yet *carried* up as
singletons), :func:`ungroup` and :func:`rename`, described in
:mod:`multihier.world.hierarchy_grouping`.

Every id is new across the whole world: no ground vertex, no group of any hierarchy of the
world, no symbol of the person's. These functions keep each level a partition of the level
below; whether the whole still lies in CVAGraph* is for the world loader to say, on the world
built with the person's ground symbols (``multihier.service.worldtext.check_hierarchy``).

The steps are split by concept: :mod:`multihier.world.hierarchy_spec` (the spec's readers and
what the steps share), :mod:`multihier.world.hierarchy_symbols` (ground symbols, relations) and
:mod:`multihier.world.hierarchy_grouping` (group, ungroup, rename). Every name is importable
from here.
"""

from __future__ import annotations

from multihier.world.hierarchy_grouping import group, rename, ungroup
from multihier.world.hierarchy_spec import (
    CARRIED,
    CREATED_AT,
    CREATED_WEIGHT,
    Spec,
    SymbolExistsError,
    edge_types,
    ground_symbols,
    is_carried,
    level_index,
    level_symbols,
    personal_edges,
    personal_vertices,
    place_types,
    symbol_label,
    taken_ids,
)
from multihier.world.hierarchy_symbols import create_symbol, relate

__all__ = [
    "CARRIED",
    "CREATED_AT",
    "CREATED_WEIGHT",
    "Spec",
    "SymbolExistsError",
    "create_symbol",
    "edge_types",
    "ground_symbols",
    "group",
    "is_carried",
    "level_index",
    "level_symbols",
    "personal_edges",
    "personal_vertices",
    "place_types",
    "relate",
    "rename",
    "symbol_label",
    "taken_ids",
    "ungroup",
]
