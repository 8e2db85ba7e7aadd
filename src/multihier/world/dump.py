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
from multihier.world.yaml_text import flow, scalar


def dump_world(world: World) -> str:
    """The text of ``world`` as a world file; domain paths are written as held.

    Raises :class:`WorldFileError` when an annotation holds a value YAML cannot write.
    """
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
    try:
        return "\n".join(_lines(world, domain)) + "\n"
    except yaml.YAMLError as e:
        reason = " ".join(str(e).split())
        raise WorldFileError(
            [f"world {world.name!r}: holds a value YAML cannot write: {reason}"]
        ) from None


def _lines(world: World, domain: str | DomainRef) -> list[str]:
    out = [f"format: {FORMAT}", f"name: {scalar(world.name)}"]
    if world.description:
        out.append(f"description: {scalar(world.description)}")
    if isinstance(domain, DomainRef):
        ref: dict[str, str] = {"pddl": domain.pddl.as_posix()}
        if domain.mapping is not None:
            ref["mapping"] = domain.mapping.as_posix()
        out.append(f"domain: {flow(ref)}")
    else:
        out.append(f"domain: {scalar(domain)}")
    out += ["initial:", f"  robot: {scalar(world.robot)}"]
    if world.facts:
        out.append(f"  facts: {flow(world.facts)}")
    ground = world.model.ground
    out.append("vertices:")
    out += [f"  - {flow(_vertex(v))}" for v in ground.vertices.values()]
    if ground.edges:
        out.append("edges:")
        out += [f"  - {flow(entry)}" for entry in _edges(ground)]
    if world.model.hierarchies:
        out.append("hierarchies:")
        for h in world.model.hierarchies.values():
            out += _hierarchy(h)
    return out


def _vertex(v: Vertex) -> dict[str, Any]:
    out: dict[str, Any] = {"id": v.id}
    if v.type != DEFAULT_VERTEX_TYPE:
        out["type"] = v.type
    if v.label is not None:
        out["label"] = v.label
    if v.position is not None:
        out["at"] = v.position
    if v.annotations:
        out["annotations"] = v.annotations
    return out


def _edges(ground: AnnotatedGraph) -> list[dict[str, Any]]:
    positions = {vid: v.position for vid, v in ground.vertices.items()}
    edges = ground.edges
    written: set[str] = set()
    out = []
    for e in edges.values():
        if e.id in written:
            continue
        written.add(e.id)
        entry: dict[str, Any] = {}
        if e.id != default_edge_id(e.type, e.ini, e.ter):
            entry["id"] = e.id
        twin = _twin(e, edges)
        if twin is not None and twin.id not in written:
            written.add(twin.id)
            entry["between"] = (e.ini, e.ter)
        else:
            entry["from"] = e.ini
            entry["to"] = e.ter
        if e.type != DEFAULT_EDGE_TYPE:
            entry["type"] = e.type
        if e.weight != default_weight(positions[e.ini], positions[e.ter]):
            entry["weight"] = e.weight
        if e.label is not None:
            entry["label"] = e.label
        if e.annotations:
            entry["annotations"] = e.annotations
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


def _hierarchy(h: Hierarchy) -> list[str]:
    out = [f"  - name: {scalar(h.name)}", f"    kind: {h.kind.value}"]
    if h.owner is not None:
        out.append(f"    owner: {scalar(h.owner)}")
    if h.ground_labels:
        out.append("    ground_labels:")
        out += [f"      {scalar(v)}: {scalar(label)}" for v, label in h.ground_labels.items()]
    out.append("    levels:" if h.abstractions else "    levels: []")
    for i, a in enumerate(h.abstractions, start=1):
        out += [f"      - name: {scalar(h.level_names[i])}", "        groups:"]
        out += [f"          - {flow(g)}" for g in _groups(a)]
    return out


def _groups(a: Abstraction) -> list[dict[str, Any]]:
    # ν keeps the order in which the groups listed their members; the mean position of a
    # group depends on that order (floating-point sums), so it is kept.
    members: dict[str, list[str]] = {b: [] for b in a.upper.vertices}
    for vid, sup in a.nu.items():
        members[sup].append(vid)
    out = []
    for b, subs in members.items():
        v = a.upper.vertices[b]
        g: dict[str, Any] = {"id": b}
        if v.label is not None:
            g["label"] = v.label
        sub_types = {a.lower.vertices[s].type for s in subs}
        derived = next(iter(sub_types)) if len(sub_types) == 1 else MIXED_GROUP_TYPE
        if v.type != derived:
            g["type"] = v.type
        g["members"] = subs
        if v.annotations:
            g["annotations"] = v.annotations
        out.append(g)
    return out
