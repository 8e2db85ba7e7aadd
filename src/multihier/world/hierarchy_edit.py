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

- :func:`create_symbol`: a ground symbol with a label at a place. It takes the place's position,
  is joined to it by navigation edges both ways (weight 0), remembers the place in the annotation
  ``created_at``, and joins the person's level-1 group of that place (when there are levels).
- :func:`relate`: an edge between two ground symbols, at least one of them the person's own.
- :func:`group`: a new supervertex at the level above the members' level. A missing level is
  made, every other symbol of the members' level *carried* up into it as a singleton group
  (id ``<symbol>.<level name>``, the symbol's label or else its id, annotation ``carried:
  true``). Members leave the groups they were in (a group left empty disappears, and so does a
  carried singleton above it). At the next level up the new group joins the one group *of the
  person's own* (not carried) above its members' former groups; when those are all carried
  singletons it is carried up itself and the same is asked one level higher; when they are two
  or more of the person's own groups, it is refused naming them.
- :func:`ungroup`: a group's members are carried up individually into its place. After a group
  or an ungroup, a top level left with carried singletons only is removed.
- :func:`rename`: a new label for a group, a ground vertex of the world (a ground label of the
  person's) or one of the person's ground symbols; carried singletons above follow it.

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
