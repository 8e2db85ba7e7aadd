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
"""

from __future__ import annotations

import copy
import difflib
import re
import unicodedata
from collections.abc import Iterable, Mapping, Sequence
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
    types.update(ground.vertices[e.ter].type for e in ground.edges.values() if _is_nav(e.type))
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


# -- the steps --------------------------------------------------------------------------------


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
    out = _copy(spec)
    _need_label(label)
    ground = ground_symbols(out, world)
    if at not in ground:
        raise _unknown(at, f"the ground of world {world.name!r}", ground)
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
    new = _new_id(out, world, symbol, label)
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
    out = _copy(spec)
    ground = ground_symbols(out, world)
    for end in (ini, ter):
        if end not in ground:
            raise _unknown(end, f"the ground of world {world.name!r}", ground)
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
    wanted = [(ini, ter), (ter, ini)] if _is_nav(edge_type) else [(ini, ter)]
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
    if not _is_nav(edge_type):
        entry.update(type=edge_type, weight=0)
    edges.append(entry)
    return out


def group(
    spec: Mapping[str, Any],
    world: World,
    *,
    members: Sequence[str],
    label: str,
    level: int | str | None = None,
    symbol: str | None = None,
    level_name: str | None = None,
) -> Spec:
    """``spec`` with a new group ``symbol`` (default: made from the label) labelled ``label``
    of ``members``, symbols of level ``level`` (default: the level of the first member), at the
    level above. When that level does not exist it is made (named ``level_name``, default
    ``L<i>``) with every other symbol carried up into it. Members leave their groups (a group
    left empty disappears); the new group joins, at the next level up, the one group of the
    person's own above their former groups (carried singletons do not count: with none, it is
    carried up itself), and is refused when there are two or more. A top level left with
    carried singletons only is removed."""
    out = _copy(spec)
    _need_label(label)
    levels: list[dict[str, Any]] = out["levels"]
    if not members:
        raise HierarchyError("a group needs at least one member")
    k = _level_of(out, world, members[0]) if level is None else level_index(out, level)
    below = level_symbols(out, world, k)
    here = set(below)
    seen: set[str] = set()
    for m in members:
        if m in seen:
            raise HierarchyError(f"symbol {m!r} is given twice as a member")
        seen.add(m)
        if m not in here:
            _not_at_level(out, world, m, k)
    new = _new_id(out, world, symbol, label)
    entry: dict[str, Any] = {"id": new, "label": label, "members": list(members)}
    if k == len(levels):
        name = _new_level_name(out, level_name)
        taken = set(taken_ids(out, world)) | {new}
        groups = []
        for s in below:
            if s not in seen:
                carried = _carried(out, world, s, name, taken)
                taken.add(carried["id"])
                groups.append(carried)
        levels.append({"name": name, "groups": [*groups, entry]})
        return out
    upper = levels[k]["groups"]
    home = {m: g["id"] for g in upper for m in g["members"]}
    old = list(dict.fromkeys(home[m] for m in members))
    for g in upper:
        g["members"] = [m for m in g["members"] if m not in seen]
    upper.append(entry)
    _place(out, world, k + 1, symbol=new, label=label, old=old, members=members)
    _drop_empty(levels, k)
    _prune(levels)
    return out


def _place(
    spec: Spec,
    world: World,
    level: int,
    *,
    symbol: str,
    label: str,
    old: list[str],
    members: Sequence[str],
) -> None:
    """Put the new group ``symbol`` of level ``level`` into the level above: into the one group
    of the person's own among the groups above ``old`` (its members' former groups); carried up
    itself when those are all carried singletons (and so on upwards); refused when there are
    two or more."""
    levels: list[dict[str, Any]] = spec["levels"]
    taken = set(taken_ids(spec, world))
    below = old
    for j in range(level, len(levels)):
        groups = levels[j]["groups"]
        parent = {m: g for g in groups for m in g["members"]}
        supers = list({id(g): g for g in (parent[s] for s in below)}.values())
        own = [g for g in supers if not is_carried(g)]
        if len(own) > 1:
            names = ", ".join(repr(g["id"]) for g in own)
            raise HierarchyError(
                f"members {', '.join(repr(m) for m in members)} lie in different groups at "
                f"level {levels[j]['name']!r} ({names}): group symbols that share one"
            )
        if own:
            own[0]["members"].append(symbol)
            return
        carried = _carried_entry(_fresh(f"{symbol}.{levels[j]['name']}", taken), label, symbol)
        taken.add(carried["id"])
        groups.append(carried)
        symbol = carried["id"]
        below = [g["id"] for g in supers]


def _drop_empty(levels: list[dict[str, Any]], start: int) -> None:
    """Remove the groups left without members from ``levels[start]`` upwards, and from the
    groups above them."""
    gone: set[str] = set()
    for lv in levels[start:]:
        if gone:
            for g in lv["groups"]:
                g["members"] = [m for m in g["members"] if m not in gone]
        gone = {g["id"] for g in lv["groups"] if not g["members"]}
        lv["groups"] = [g for g in lv["groups"] if g["id"] not in gone]


def _prune(levels: list[dict[str, Any]]) -> None:
    """Remove every top level made of carried singletons only."""
    while levels and all(is_carried(g) for g in levels[-1]["groups"]):
        levels.pop()


def ungroup(spec: Mapping[str, Any], world: World, symbol: str) -> Spec:
    """``spec`` without the group ``symbol``: each of its members carried up as a singleton
    group into its place (joining its supergroup, if any); then every top level made of
    carried singletons only is removed."""
    out = _copy(spec)
    levels: list[dict[str, Any]] = out["levels"]
    j, found = _find_group(out, world, symbol)
    if is_carried(found):
        raise HierarchyError(
            f"symbol {symbol!r} is {found['members'][0]!r} carried up, not a group: "
            "there is nothing to ungroup"
        )
    name = levels[j - 1]["name"]
    taken = set(taken_ids(out, world))
    singles = []
    for m in found["members"]:
        carried = _carried(out, world, m, name, taken)
        taken.add(carried["id"])
        singles.append(carried)
    groups = levels[j - 1]["groups"]
    at = next(i for i, g in enumerate(groups) if g["id"] == symbol)
    groups[at : at + 1] = singles
    if j < len(levels):
        for g in levels[j]["groups"]:
            if symbol in g["members"]:
                i = g["members"].index(symbol)
                g["members"][i : i + 1] = [s["id"] for s in singles]
    _prune(levels)
    return out


def rename(spec: Mapping[str, Any], world: World, symbol: str, label: str) -> Spec:
    """``spec`` with ``label`` as the person's word for ``symbol``: a group's label (a carried
    singleton renamed becomes a group of the person's own), a personal ground symbol's label,
    or a ground label of a world vertex. Carried singletons above it take the label too."""
    out = _copy(spec)
    _need_label(label)
    levels: list[dict[str, Any]] = out["levels"]
    groups = {g["id"]: g for lv in levels for g in lv["groups"]}
    personal = {v["id"]: v for v in personal_vertices(out)}
    if symbol in groups:
        g = groups[symbol]
        g["label"] = label
        if is_carried(g):
            annotations = {k: v for k, v in g["annotations"].items() if k != CARRIED}
            if annotations:
                g["annotations"] = annotations
            else:
                del g["annotations"]
    elif symbol in personal:
        for v in out["ground"]["vertices"]:
            if v["id"] == symbol:
                v["label"] = label
    elif symbol in world.model.ground.vertices:
        out.setdefault("ground_labels", {})[symbol] = label
    else:
        raise _unknown(symbol, f"hierarchy {out['name']!r}", [*groups, *ground_symbols(out, world)])
    current = symbol
    for lv in levels[_level_of(out, world, symbol) :]:
        above = next((g for g in lv["groups"] if current in g["members"]), None)
        if above is None or not is_carried(above):
            break
        above["label"] = label
        current = above["id"]
    return out


# -- helpers ----------------------------------------------------------------------------------


def _copy(spec: Mapping[str, Any]) -> Spec:
    out = copy.deepcopy(dict(spec))
    out["levels"] = list(out.get("levels") or [])
    return out


def _is_nav(edge_type: str) -> bool:
    return edge_type == DEFAULT_EDGE_TYPE


def _need_label(label: str) -> None:
    if not label.strip():
        raise HierarchyError("a symbol needs a label that is not blank")


def _unknown(symbol: str, where: str, choices: Iterable[str]) -> UnknownSymbolError:
    close = difflib.get_close_matches(symbol, list(choices), n=3, cutoff=0.6)
    return UnknownSymbolError(symbol, where, close)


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


def _level_of(spec: Mapping[str, Any], world: World, symbol: str) -> int:
    if symbol in ground_symbols(spec, world):
        return 0
    for j, lv in enumerate(spec["levels"], start=1):
        if any(g["id"] == symbol for g in lv["groups"]):
            return j
    every = [s for i in range(len(spec["levels"]) + 1) for s in level_symbols(spec, world, i)]
    raise _unknown(symbol, f"hierarchy {spec['name']!r}", every)


def _not_at_level(spec: Mapping[str, Any], world: World, symbol: str, level: int) -> None:
    """Raise for a member ``symbol`` that is no symbol of level ``level``."""
    found = _level_of(spec, world, symbol)
    raise HierarchyError(
        f"symbol {symbol!r} is at level {found} of hierarchy {spec['name']!r}, not at level "
        f"{level}: members of a group are symbols of one level"
    )


def _find_group(spec: Mapping[str, Any], world: World, symbol: str) -> tuple[int, dict[str, Any]]:
    for j, lv in enumerate(spec["levels"], start=1):
        for g in lv["groups"]:
            if g["id"] == symbol:
                return j, g
    if symbol in ground_symbols(spec, world):
        raise HierarchyError(f"symbol {symbol!r} is a ground symbol, not a group")
    groups = [g["id"] for lv in spec["levels"] for g in lv["groups"]]
    raise _unknown(symbol, f"the groups of hierarchy {spec['name']!r}", groups)


def _new_id(spec: Mapping[str, Any], world: World, symbol: str | None, label: str) -> str:
    taken = taken_ids(spec, world)
    if symbol is not None:
        if not ID_PATTERN.fullmatch(symbol):
            raise HierarchyError(
                f"id {symbol!r} is not made of letters, digits, '_', '.' and '-' only"
            )
        if symbol in taken:
            raise SymbolExistsError(symbol, f"symbol {symbol!r} exists already: choose another id")
        return symbol
    return _fresh(_slug(label), taken)


def _slug(label: str) -> str:
    plain = unicodedata.normalize("NFKD", label).encode("ascii", "ignore").decode("ascii")
    plain = re.sub(r"['\u2019]", "", plain.lower())
    return re.sub(r"[^a-z0-9]+", "-", plain).strip("-") or "symbol"


def _fresh(base: str, taken: Iterable[str]) -> str:
    used = set(taken)
    if base not in used:
        return base
    n = 2
    while f"{base}-{n}" in used:
        n += 1
    return f"{base}-{n}"


def _new_level_name(spec: Mapping[str, Any], name: str | None) -> str:
    names = {GROUND_LEVEL, *(lv["name"] for lv in spec["levels"])}
    if name is None:
        return _fresh(f"L{len(spec['levels']) + 1}", names)
    if not name.strip() or name in names:
        raise HierarchyError(f"level name {name!r} is blank or taken in hierarchy {spec['name']!r}")
    return name


def _carried(
    spec: Mapping[str, Any], world: World, symbol: str, level: str, taken: Iterable[str]
) -> dict[str, Any]:
    """The singleton group that carries ``symbol`` up into level ``level``."""
    new = _fresh(f"{symbol}.{level}", taken)
    return _carried_entry(new, symbol_label(spec, world, symbol) or symbol, symbol)


def _carried_entry(group_id: str, label: str | None, symbol: str) -> dict[str, Any]:
    entry: dict[str, Any] = {"id": group_id}
    if label is not None:
        entry["label"] = label
    entry["members"] = [symbol]
    entry["annotations"] = {CARRIED: True}
    return entry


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
