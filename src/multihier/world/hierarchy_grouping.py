"""Grouping the symbols of a person's hierarchy into abstract ones (Sec. II-C of the paper).

"Subsequently, the user can select a set of vertexes to make up abstract symbols like rooms or
areas."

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

Each takes a spec (:mod:`multihier.world.hierarchy_spec`) and its world and returns a new spec,
leaving the one given unchanged; each keeps every level a partition of the level below.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from multihier.errors import HierarchyError
from multihier.world.hierarchy_spec import (
    CARRIED,
    Spec,
    copy_spec,
    fresh_id,
    ground_symbols,
    is_carried,
    level_index,
    level_of,
    level_symbols,
    need_label,
    new_id,
    personal_vertices,
    symbol_label,
    taken_ids,
    unknown_symbol,
)
from multihier.world.world import GROUND_LEVEL, World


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
    out = copy_spec(spec)
    need_label(label)
    levels: list[dict[str, Any]] = out["levels"]
    if not members:
        raise HierarchyError("a group needs at least one member")
    k = level_of(out, world, members[0]) if level is None else level_index(out, level)
    below = level_symbols(out, world, k)
    here = set(below)
    seen: set[str] = set()
    for m in members:
        if m in seen:
            raise HierarchyError(f"symbol {m!r} is given twice as a member")
        seen.add(m)
        if m not in here:
            _not_at_level(out, world, m, k)
    new = new_id(out, world, symbol, label)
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
        carried = _carried_entry(fresh_id(f"{symbol}.{levels[j]['name']}", taken), label, symbol)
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
    out = copy_spec(spec)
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
    out = copy_spec(spec)
    need_label(label)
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
        raise unknown_symbol(
            symbol, f"hierarchy {out['name']!r}", [*groups, *ground_symbols(out, world)]
        )
    current = symbol
    for lv in levels[level_of(out, world, symbol) :]:
        above = next((g for g in lv["groups"] if current in g["members"]), None)
        if above is None or not is_carried(above):
            break
        above["label"] = label
        current = above["id"]
    return out


def _not_at_level(spec: Mapping[str, Any], world: World, symbol: str, level: int) -> None:
    """Raise for a member ``symbol`` that is no symbol of level ``level``."""
    found = level_of(spec, world, symbol)
    raise HierarchyError(
        f"symbol {symbol!r} is at level {found} of hierarchy {spec['name']!r}, not at level "
        f"{level}: members of a group are symbols of one level"
    )


def _find_group(spec: Mapping[str, Any], world: World, symbol: str) -> tuple[int, dict[str, Any]]:
    """The level of the group ``symbol`` and its entry; raises for a ground symbol or no group."""
    for j, lv in enumerate(spec["levels"], start=1):
        for g in lv["groups"]:
            if g["id"] == symbol:
                return j, g
    if symbol in ground_symbols(spec, world):
        raise HierarchyError(f"symbol {symbol!r} is a ground symbol, not a group")
    groups = [g["id"] for lv in spec["levels"] for g in lv["groups"]]
    raise unknown_symbol(symbol, f"the groups of hierarchy {spec['name']!r}", groups)


def _new_level_name(spec: Mapping[str, Any], name: str | None) -> str:
    """The name of a new top level: ``name``, refused when blank or taken, else ``L<i>``."""
    names = {GROUND_LEVEL, *(lv["name"] for lv in spec["levels"])}
    if name is None:
        return fresh_id(f"L{len(spec['levels']) + 1}", names)
    if not name.strip() or name in names:
        raise HierarchyError(f"level name {name!r} is blank or taken in hierarchy {spec['name']!r}")
    return name


def _carried(
    spec: Mapping[str, Any], world: World, symbol: str, level: str, taken: Iterable[str]
) -> dict[str, Any]:
    """The singleton group that carries ``symbol`` up into level ``level``."""
    new = fresh_id(f"{symbol}.{level}", taken)
    return _carried_entry(new, symbol_label(spec, world, symbol) or symbol, symbol)


def _carried_entry(group_id: str, label: str | None, symbol: str) -> dict[str, Any]:
    """The entry of the carried singleton ``group_id`` of ``symbol`` labelled ``label``."""
    entry: dict[str, Any] = {"id": group_id}
    if label is not None:
        entry["label"] = label
    entry["members"] = [symbol]
    entry["annotations"] = {CARRIED: True}
    return entry


__all__ = ["group", "rename", "ungroup"]
