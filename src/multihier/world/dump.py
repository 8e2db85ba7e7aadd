"""Writing world files: a world as readable ``multihier-world/1`` YAML.

Vertices, edges and groups are written one per line in flow style, in the order the model
holds them (group members in the order ν holds them, which is the order a file listed them).
Default values are left out: vertex type ``place``, edge type ``nav``, an edge id that is the
default one, a weight that equals the default weight, a group type that the members' types give
anyway; level names are always written. A pair of mirrored edges that one ``between`` entry
would produce (the default ids, or ``X`` and ``X~``; the same type, weight, label and
annotations) is written as that entry. Superedges are never written: loading derives them.

``loads_world(dump_world(w)) == w`` for every world that a file can hold: one whose
abstractions are groupings (ν total, every group non-empty) with superedges as
:meth:`Abstraction.from_grouping` derives them.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from multihier.errors import WorldFileError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, Vertex
from multihier.world.world import (
    DEFAULT_EDGE_TYPE,
    DEFAULT_VERTEX_TYPE,
    FORMAT,
    MIXED_GROUP_TYPE,
    DomainRef,
    World,
    default_edge_id,
    default_weight,
    reverse_edge_id,
)


class _Flow(dict[str, Any]):
    """A mapping written on one line: ``{id: h1, at: [0.0, 2.5]}``."""


class _Dumper(yaml.SafeDumper):
    """The safe dumper, indenting lists inside mappings the way the format's examples do."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:  # noqa: ARG002 - the dumper's signature; lists are never indentless here
        super().increase_indent(flow, False)


class _FlowList(list[Any]):
    """A list written on one line: ``["(holding key4)"]``."""


def _represent_flow(dumper: yaml.SafeDumper, data: _Flow) -> yaml.Node:
    return dumper.represent_mapping("tag:yaml.org,2002:map", data, flow_style=True)


def _represent_flow_list(dumper: yaml.SafeDumper, data: _FlowList) -> yaml.Node:
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True)


# Characters that YAML reads as line breaks (or a byte-order mark) but that PyYAML, allowed to
# write Unicode, would write as they are, in plain or single-quoted style, where reading folds
# them: strings holding one are written double-quoted, where they are escaped.
_READ_AS_BREAKS = frozenset("\x85\u2028\u2029\ufeff")


def _represent_str(dumper: yaml.SafeDumper, data: str) -> yaml.Node:
    style = '"' if not _READ_AS_BREAKS.isdisjoint(data) else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", data, style=style)


_Dumper.add_representer(_Flow, _represent_flow)
_Dumper.add_representer(_FlowList, _represent_flow_list)
_Dumper.add_representer(str, _represent_str)


def dump_world(world: World) -> str:
    """The text of ``world`` as a world file; domain paths are written as held."""
    return _dump(world, world.domain)


def save_world(world: World, path: str | Path) -> None:
    """Write ``world`` to the file at ``path``.

    Domain paths are written relative to the new file's folder, so that the saved file finds
    the same domain files. Raises :class:`WorldFileError` when the file cannot be written.
    """
    path = Path(path)
    domain = world.domain
    if isinstance(domain, DomainRef):
        domain = DomainRef(
            _relative(domain.pddl, path.parent),
            _relative(domain.mapping, path.parent) if domain.mapping is not None else None,
        )
    text = _dump(world, domain)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as e:
        reason = e.strerror or type(e).__name__
        raise WorldFileError([f"{path}:1: world file: cannot write: {reason}"]) from None


def _relative(target: Path, folder: Path) -> Path:
    if target.is_absolute() != folder.is_absolute():
        target, folder = target.absolute(), folder.absolute()
    return Path(os.path.relpath(target, folder))


def _dump(world: World, domain: str | DomainRef) -> str:
    doc: dict[str, Any] = {"format": FORMAT, "name": world.name}
    if world.description:
        doc["description"] = world.description
    if isinstance(domain, DomainRef):
        ref: dict[str, Any] = {"pddl": domain.pddl.as_posix()}
        if domain.mapping is not None:
            ref["mapping"] = domain.mapping.as_posix()
        doc["domain"] = ref
    else:
        doc["domain"] = domain
    initial: dict[str, Any] = {"robot": world.robot}
    if world.facts:
        initial["facts"] = _FlowList(world.facts)
    doc["initial"] = initial
    ground = world.model.ground
    doc["vertices"] = [_vertex(v) for v in ground.vertices.values()]
    doc["edges"] = _edges(ground)
    hierarchies = [_hierarchy(h) for h in world.model.hierarchies.values()]
    if hierarchies:
        doc["hierarchies"] = hierarchies
    try:
        return yaml.dump(
            doc, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100, indent=2
        )
    except yaml.YAMLError as e:
        raise WorldFileError(
            [f"world {world.name!r}: holds a value YAML cannot write: {e}"]
        ) from None


def _plain(value: Any) -> Any:
    """Annotation values as YAML-writable data: mappings as dicts, tuples as lists."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _vertex(v: Vertex) -> _Flow:
    out = _Flow(id=v.id)
    if v.type != DEFAULT_VERTEX_TYPE:
        out["type"] = v.type
    if v.label is not None:
        out["label"] = v.label
    if v.position is not None:
        out["at"] = list(v.position)
    if v.annotations:
        out["annotations"] = _plain(v.annotations)
    return out


def _edges(ground: AnnotatedGraph) -> list[_Flow]:
    positions = {vid: v.position for vid, v in ground.vertices.items()}
    edges = ground.edges
    written: set[str] = set()
    out = []
    for e in edges.values():
        if e.id in written:
            continue
        written.add(e.id)
        entry = _Flow()
        twin = _twin(e, edges)
        if twin is not None and twin.id not in written:
            written.add(twin.id)
            if e.id != default_edge_id(e.type, e.ini, e.ter):
                entry["id"] = e.id
            entry["between"] = [e.ini, e.ter]
        else:
            if e.id != default_edge_id(e.type, e.ini, e.ter):
                entry["id"] = e.id
            entry["from"] = e.ini
            entry["to"] = e.ter
        if e.type != DEFAULT_EDGE_TYPE:
            entry["type"] = e.type
        if e.weight != default_weight(positions[e.ini], positions[e.ter]):
            entry["weight"] = e.weight
        if e.label is not None:
            entry["label"] = e.label
        if e.annotations:
            entry["annotations"] = _plain(e.annotations)
        out.append(entry)
    return out


def _twin(e: Edge, edges: Mapping[str, Edge]) -> Edge | None:
    """The reverse edge that a ``between`` entry would make together with ``e``, if present."""
    if e.id == default_edge_id(e.type, e.ini, e.ter):
        twin = edges.get(default_edge_id(e.type, e.ter, e.ini))
    else:
        twin = edges.get(reverse_edge_id(e.id))
    if twin is None or (twin.ini, twin.ter) != (e.ter, e.ini):
        return None
    if (twin.type, twin.weight, twin.label, twin.annotations) != (
        e.type,
        e.weight,
        e.label,
        e.annotations,
    ):
        return None
    return twin


def _hierarchy(h: Hierarchy) -> dict[str, Any]:
    out: dict[str, Any] = {"name": h.name, "kind": h.kind.value}
    if h.owner is not None:
        out["owner"] = h.owner
    if h.ground_labels:
        out["ground_labels"] = dict(h.ground_labels)
    levels = []
    for i, a in enumerate(h.abstractions, start=1):
        level: dict[str, Any] = {"name": h.level_names[i], "groups": _groups(a)}
        levels.append(level)
    out["levels"] = levels
    return out


def _groups(a: Abstraction) -> list[_Flow]:
    # ν keeps the order in which the groups listed their members; the mean position of a
    # group depends on that order (floating-point sums), so it is kept.
    members: dict[str, list[str]] = {b: [] for b in a.upper.vertices}
    for vid, sup in a.nu.items():
        members[sup].append(vid)
    out = []
    for b, subs in members.items():
        v = a.upper.vertices[b]
        g = _Flow(id=b)
        if v.label is not None:
            g["label"] = v.label
        sub_types = {a.lower.vertices[s].type for s in subs}
        derived = next(iter(sub_types)) if len(sub_types) == 1 else MIXED_GROUP_TYPE
        if v.type != derived:
            g["type"] = v.type
        g["members"] = subs
        if v.annotations:
            g["annotations"] = _plain(v.annotations)
        out.append(g)
    return out
