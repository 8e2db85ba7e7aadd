"""Ground symbols and relations of a person's hierarchy (Sec. II-C of the paper).

"The user guides the robot to a particular place ... notifying that a symbol has to be created
into the model with a certain label ... can also include relations between them."

- :func:`create_symbol`: a ground symbol with a label at a place. It takes the place's position,
  is joined to it by navigation edges both ways (weight 0), remembers the place in the annotation
  ``created_at``, and joins the person's level-1 group of that place (when there are levels).
- :func:`relate`: an edge between two ground symbols, at least one of them the person's own.

Both take a spec (:mod:`multihier.world.hierarchy_spec`) and its world and return a new spec,
leaving the one given unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from multihier.errors import HierarchyError
from multihier.world.hierarchy_spec import (
    CREATED_AT,
    CREATED_WEIGHT,
    Spec,
    SymbolExistsError,
    copy_spec,
    edge_types,
    ground_symbols,
    is_nav,
    need_label,
    new_id,
    personal_edges,
    personal_vertices,
    place_types,
    unknown_symbol,
)
from multihier.world.world import DEFAULT_EDGE_TYPE, DEFAULT_VERTEX_TYPE, World


def create_symbol(
    spec: Mapping[str, Any],
    world: World,
    *,
    label: str,
    at: str,
    symbol: str | None = None,
    vertex_type: str = DEFAULT_VERTEX_TYPE,
) -> Spec:
    """``spec`` with a new ground symbol labelled ``label`` at the place ``at`` (a ground
    symbol): id ``symbol`` (default: made from the label), of type ``vertex_type``, at the
    place's position, joined to it by navigation edges both ways of weight 0, and in the
    person's level-1 group of ``at`` when the hierarchy has levels."""
    out = copy_spec(spec)
    need_label(label)
    ground = ground_symbols(out, world)
    if at not in ground:
        raise unknown_symbol(at, f"the ground of world {world.name!r}", ground)
    kinds = place_types(out, world)
    at_type, position = _vertex_facts(out, world, at)
    if at_type not in kinds:
        raise HierarchyError(
            f"ground symbol {at!r} is a {at_type}, not a place: a symbol is created at a place"
        )
    if vertex_type not in kinds:
        raise HierarchyError(
            f"vertex type {vertex_type!r} is no type of place of world {world.name!r} "
            f"(one of {', '.join(sorted(kinds))})"
        )
    new = new_id(out, world, symbol, label)
    vertex: dict[str, Any] = {"id": new, "label": label}
    if vertex_type != DEFAULT_VERTEX_TYPE:
        vertex["type"] = vertex_type
    if position is not None:
        vertex["at"] = list(position)
    vertex["annotations"] = {CREATED_AT: at}
    personal = out.setdefault("ground", {})
    personal.setdefault("vertices", []).append(vertex)
    personal.setdefault("edges", []).append({"between": [new, at], "weight": CREATED_WEIGHT})
    if out["levels"]:
        for g in out["levels"][0]["groups"]:
            if at in g["members"]:
                g["members"].append(new)
                break
    return out


def relate(
    spec: Mapping[str, Any],
    world: World,
    *,
    ini: str,
    ter: str,
    edge_type: str = DEFAULT_EDGE_TYPE,
) -> Spec:
    """``spec`` with an edge of ``edge_type`` from ``ini`` to ``ter`` (both ways for ``nav``,
    its weight the distance between the two; 0 for any other type), at least one of the two
    the person's own ground symbol. Raises :class:`SymbolExistsError` when the relation is
    there already."""
    out = copy_spec(spec)
    ground = ground_symbols(out, world)
    for end in (ini, ter):
        if end not in ground:
            raise unknown_symbol(end, f"the ground of world {world.name!r}", ground)
    if ini == ter:
        raise HierarchyError(f"symbol {ini!r} cannot be related to itself")
    own = {v["id"] for v in personal_vertices(out)}
    if ini not in own and ter not in own:
        raise HierarchyError(
            f"{ini!r} and {ter!r} are both symbols of world {world.name!r}, which only an "
            "admin changes: relate a symbol of your own"
        )
    kinds = edge_types(world)
    if edge_type not in kinds:
        raise HierarchyError(
            f"edge type {edge_type!r} is not used in world {world.name!r} "
            f"(one of {', '.join(sorted(kinds))})"
        )
    present = _relations(out, world)
    wanted = [(ini, ter), (ter, ini)] if is_nav(edge_type) else [(ini, ter)]
    missing = [(a, b) for a, b in wanted if (a, b, edge_type) not in present]
    if not missing:
        raise SymbolExistsError(
            f"{ini}->{ter}", f"{ini!r} and {ter!r} are related by {edge_type!r} already"
        )
    edges = out.setdefault("ground", {}).setdefault("edges", [])
    if len(missing) == 2:
        edges.append({"between": [ini, ter]})
        return out
    ((a, b),) = missing
    entry: dict[str, Any] = {"from": a, "to": b}
    if not is_nav(edge_type):
        entry.update(type=edge_type, weight=0)
    edges.append(entry)
    return out


def _vertex_facts(
    spec: Mapping[str, Any], world: World, vertex: str
) -> tuple[str, tuple[float, ...] | None]:
    """The type and position of the ground symbol ``vertex``."""
    for v in personal_vertices(spec):
        if v["id"] == vertex:
            at = v.get("at")
            return str(v.get("type", DEFAULT_VERTEX_TYPE)), None if at is None else tuple(at)
    found = world.model.ground.vertices[vertex]
    return found.type, found.position


def _relations(spec: Mapping[str, Any], world: World) -> set[tuple[str, str, str]]:
    """Every ``(ini, ter, type)`` of the ground's edges, the person's included."""
    out = {(e.ini, e.ter, e.type) for e in world.model.ground.edges.values()}
    for entry in personal_edges(spec):
        kind = entry.get("type", DEFAULT_EDGE_TYPE)
        if "between" in entry:
            a, b = entry["between"]
            out.update({(a, b, kind), (b, a, kind)})
        else:
            out.add((entry["from"], entry["to"], kind))
    return out


__all__ = ["create_symbol", "relate"]
