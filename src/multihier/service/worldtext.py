"""World files as the service keeps them: checked on upload, and a person's world made of a
world and one of their communication hierarchies.

A person's hierarchy is kept as the hierarchy entry of a world file (name, kind, owner,
ground_labels, levels) with one more key, ``ground``: the person's own ground symbols
(``{vertices, edges}``, world-file entries; see :mod:`multihier.world.hierarchy_edit`).
:func:`person_world_text` writes the world with those symbols added to its ground, every planning
hierarchy extended over them (a created symbol joins, at every level, the supervertex of the
place it was created at), and that hierarchy as its only communication hierarchy, so that
loading it checks the hierarchy against CVAGraph* exactly as a world file is checked. The world
itself is never changed: the person's symbols belong to the person's view only.
"""

from __future__ import annotations

import hashlib
import re
import threading
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import yaml

from multihier.errors import WorldFileError
from multihier.service.errors import InvalidError
from multihier.world import World, loads_world
from multihier.world.hierarchy_edit import CREATED_AT, personal_edges, personal_vertices

_WHERE = re.compile(r"^[^\n]*?:\d+: ")


def parse_world(text: str, source: str = "<upload>") -> World:
    """The world written in ``text``. Raises :class:`InvalidError` with every problem of the
    file, one line each (``<upload>:<line>: <element>: <problem>``)."""
    try:
        return loads_world(text, source)
    except WorldFileError as error:
        raise InvalidError(
            f"the world file has {len(error.problems)} problem(s): {error}", error.problems
        ) from None


def hierarchy_spec(
    name: str, owner: str, levels: list[dict[str, Any]], ground_labels: Mapping[str, str]
) -> dict[str, Any]:
    """The spec of a communication hierarchy ``name`` of ``owner``: its world-file entry, with
    no personal ground symbols yet (``levels`` may be empty)."""
    spec: dict[str, Any] = {"name": name, "kind": "communication", "owner": owner}
    if ground_labels:
        spec["ground_labels"] = dict(ground_labels)
    spec["levels"] = [_clean_level(level) for level in levels]
    return spec


def _clean_level(level: Mapping[str, Any]) -> dict[str, Any]:
    groups = [{k: v for k, v in g.items() if v is not None} for g in level["groups"]]
    return {"name": level["name"], "groups": groups}


def person_world_text(world_text: str, spec: Mapping[str, Any]) -> str:
    """The world file ``world_text`` with the person's ground symbols of ``spec`` added to its
    ground and to its planning hierarchies, and the hierarchy ``spec`` as its only
    communication hierarchy."""
    doc = yaml.safe_load(world_text)
    assert isinstance(doc, dict), "an uploaded world was checked to be a mapping"
    kept = [h for h in doc.get("hierarchies") or [] if h.get("kind") != "communication"]
    vertices, edges = personal_vertices(spec), personal_edges(spec)
    if vertices or edges:
        doc["vertices"] = [*(doc.get("vertices") or []), *vertices]
        doc["edges"] = [*(doc.get("edges") or []), *edges]
        for h in kept:
            _extend(h, vertices)
    entry = {k: v for k, v in spec.items() if k != "ground"}
    doc["hierarchies"] = [*kept, entry]
    return str(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))


def _extend(hierarchy: dict[str, Any], vertices: list[dict[str, Any]]) -> None:
    """Put each created vertex into the level-1 group of ``hierarchy`` (a world-file entry)
    that holds the place it was created at; higher levels then hold it too."""
    levels = hierarchy.get("levels") or []
    if not levels:
        return
    groups = levels[0].get("groups") or []
    for v in vertices:
        place = (v.get("annotations") or {}).get(CREATED_AT)
        for g in groups:
            members = g.get("members") or []
            if place in members:
                g["members"] = [*members, v["id"]]
                break


def check_hierarchy(world_text: str, spec: Mapping[str, Any]) -> str:
    """The text of the person's world of ``spec`` over ``world_text``, checked. Raises
    :class:`InvalidError` with every violation (of CVAGraph*, or of the shape of the levels),
    each ``<element>: <problem>``."""
    text = person_world_text(world_text, spec)
    try:
        loads_world(text, "<hierarchy>")
    except WorldFileError as error:
        problems = tuple(_WHERE.sub("", p, count=1) for p in error.problems)
        first = problems[0] if problems else "malformed hierarchy"
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise InvalidError(
            f"hierarchy {spec['name']!r} is refused: {first}{more}", problems
        ) from None
    return text


class WorldCache:
    """Worlds loaded from their text, the most recently used ``size`` kept (thread-safe)."""

    def __init__(self, size: int = 64) -> None:
        self.size = size
        self._worlds: OrderedDict[str, World] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, text: str) -> World:
        """The world ``text`` holds (loaded once per distinct text)."""
        key = hashlib.sha256(text.encode("utf-8")).hexdigest()
        with self._lock:
            found = self._worlds.get(key)
            if found is not None:
                self._worlds.move_to_end(key)
                return found
        world = parse_world(text, "<session world>")
        with self._lock:
            self._worlds[key] = world
            while len(self._worlds) > self.size:
                self._worlds.popitem(last=False)
        return world
