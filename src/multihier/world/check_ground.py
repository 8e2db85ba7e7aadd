"""Checking the ground level of a world file: its vertices and edges.

Each vertex and edge becomes a model object, or its problems are reported and it is left out.
Large worlds write most vertices and edges in a few plain ways (one flow mapping per line,
annotations of scalars at most); those are taken by a fast path
(:meth:`GroundChecker._plain_vertex`, :meth:`GroundChecker._plain_edge`) that only accepts,
and everything else gets the full check that reports every detail.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from multihier.model import Edge, Vertex
from multihier.world.checker import Checker, finite
from multihier.world.problems import describe
from multihier.world.world import (
    DEFAULT_EDGE_TYPE,
    DEFAULT_VERTEX_TYPE,
    ID_PATTERN,
    default_edge_id,
    default_weight,
    reverse_edge_id,
)
from multihier.world.yaml_lines import LineDict, LineList

VERTEX_KEYS = frozenset(("id", "type", "label", "at", "annotations"))
EDGE_KEYS = frozenset(("id", "from", "to", "between", "type", "weight", "label", "annotations"))
_NO_ANNOTATIONS: Mapping[str, Any] = MappingProxyType({})
_SCALARS = (str, int, float, bool, type(None))


def _flat_annotations(value: Any) -> Mapping[str, Any] | None:
    """Annotations of the plain kind (absent, or string keys to scalars), else None."""
    if value is None:
        return _NO_ANNOTATIONS
    if type(value) is not LineDict or value.duplicates:
        return None
    for k, v in value.items():
        if type(k) is not str or type(v) not in _SCALARS:
            return None
    return dict(value)


class GroundChecker(Checker):
    """Checks of ``vertices`` and ``edges``; sound ones go into ``spec``."""

    def vertices(self, value: Any, line: int) -> None:
        """Check the ``vertices`` list; sound vertices go into the spec."""
        items = self.seq(value, line, "vertices", "vertices")
        if items is None:
            self.spec.ground_ok = False
            return
        before = len(self.p)
        for i, item in enumerate(items):
            self.vertex(item, items.line_of(i), i)
        if len(self.p) > before:
            self.spec.ground_ok = False

    def vertex(self, item: Any, line: int, index: int) -> None:
        """Check one vertex entry (item ``index``, on ``line``) and keep it when sound."""
        if self._plain_vertex(item):
            return
        element = f"vertices[{index}]"
        m = self.mapping(item, line, element, "a vertex")
        if m is None:
            return
        if isinstance(m.get("id"), str):
            element = f"vertex {m['id']!r}"
        before = len(self.p)
        self.keys(m, element, VERTEX_KEYS, ("id",))
        vid = self.text(m, "id", element, required=True, ident=True)
        if vid is not None:
            if vid in self.vertex_ids:
                first = self.vertex_ids[vid]
                self.p.add(m.line_of("id"), element, f"duplicate vertex id (first on line {first})")
            else:
                self.vertex_ids[vid] = m.line
        vtype = self.text(m, "type", element, required="type" in m) or DEFAULT_VERTEX_TYPE
        label = self.text(m, "label", element)
        position = self.position(m, element)
        annotations = self.annotations(m, element)
        if len(self.p) > before or vid is None or annotations is None:
            return
        self.positions[vid] = position
        self.spec.vertices.append(Vertex(vid, vtype, label, annotations, position))

    def _plain_vertex(self, m: Any) -> bool:
        """Take a vertex written in the commonest way (flat annotations at most); True if taken.

        A fast path for large worlds: anything unusual is left to :meth:`vertex`, which checks
        (and reports) every detail.
        """
        if type(m) is not LineDict or m.duplicates or not VERTEX_KEYS.issuperset(m):
            return False
        annotations = _flat_annotations(m.get("annotations"))
        if annotations is None:
            return False
        vid = m.get("id")
        vtype = m.get("type", DEFAULT_VERTEX_TYPE)
        label = m.get("label")
        if not (
            type(vid) is str
            and vid not in self.vertex_ids
            and type(vtype) is str
            and vtype
            and (label is None or type(label) is str)
            and ID_PATTERN.fullmatch(vid)
        ):
            return False
        at = m.get("at")
        position = None
        if at is not None:
            if not (type(at) is LineList and 2 <= len(at) <= 3 and all(map(finite, at))):
                return False
            position = tuple(map(float, at))
        self.vertex_ids[vid] = m.line
        self.positions[vid] = position
        self.spec.vertices.append(Vertex(vid, vtype, label, annotations, position))
        return True

    def position(self, m: LineDict, element: str) -> tuple[float, ...] | None:
        """The coordinates ``at`` of a vertex, None when absent (or wrong, and reported)."""
        value = m.get("at")
        if value is None:
            return None
        line = m.line_of("at")
        if not isinstance(value, LineList):
            self.p.add(line, element, f"at must be a list of 2 or 3 numbers, got {describe(value)}")
            return None
        if len(value) not in (2, 3):
            self.p.add(line, element, f"at must have 2 or 3 numbers, got {len(value)}")
            return None
        for c in value:
            if not finite(c):
                self.p.add(line, element, f"at must hold finite numbers, got {describe(c)}")
                return None
        return tuple(float(c) for c in value)

    def edges(self, value: Any, line: int) -> None:
        """Check the ``edges`` list; sound edges go into the spec."""
        items = self.seq(value, line, "edges", "edges")
        if items is None:
            self.spec.ground_ok = False
            return
        before = len(self.p)
        seen: dict[str, int] = {}
        for i, item in enumerate(items):
            self.edge(item, items.line_of(i), i, seen)
        if len(self.p) > before:
            self.spec.ground_ok = False

    def edge(self, item: Any, line: int, index: int, seen: dict[str, int]) -> None:
        """Check one edge entry; ``seen`` maps the edge ids so far to their lines."""
        if self._plain_edge(item, seen):
            return
        element = f"edges[{index}]"
        m = self.mapping(item, line, element, "an edge")
        if m is None:
            return
        etype_raw = m.get("type", DEFAULT_EDGE_TYPE)
        etype = etype_raw if isinstance(etype_raw, str) and etype_raw else DEFAULT_EDGE_TYPE
        ends = self._ends(m)
        eid_raw = m.get("id")
        if isinstance(eid_raw, str) and eid_raw:
            element = f"edge {eid_raw!r}"
        elif ends is not None:
            element = f"edge {default_edge_id(etype, *ends)!r}"
        before = len(self.p)
        self.keys(m, element, EDGE_KEYS)
        self.text(m, "type", element, required="type" in m)
        eid = self.text(m, "id", element, required="id" in m)
        label = self.text(m, "label", element)
        self._check_ends(m, element)
        weight = self.weight(m, element)
        annotations = self.annotations(m, element)
        if len(self.p) > before or ends is None or annotations is None:
            return
        ini, ter = ends
        if weight is None:
            weight = default_weight(self.positions.get(ini), self.positions.get(ter))
        pairs = [(eid or default_edge_id(etype, ini, ter), ini, ter)]
        if "between" in m:
            back = reverse_edge_id(eid) if eid else default_edge_id(etype, ter, ini)
            pairs.append((back, ter, ini))
        for edge_id, a, b in pairs:
            if edge_id in seen:
                self.p.add(
                    line, f"edge {edge_id!r}", f"duplicate edge id (first on line {seen[edge_id]})"
                )
                continue
            seen[edge_id] = line
            self.spec.edges.append(Edge(edge_id, a, b, etype, weight, label, annotations))

    def _plain_edge(self, m: Any, seen: dict[str, int]) -> bool:
        """Take an edge written in the commonest way (flat annotations at most); True if taken.

        The fast path of :meth:`edge`, as :meth:`_plain_vertex` is of :meth:`vertex`.
        """
        if type(m) is not LineDict or m.duplicates or not EDGE_KEYS.issuperset(m):
            return False
        annotations = _flat_annotations(m.get("annotations"))
        if annotations is None:
            return False
        pair = m.get("between")
        if pair is not None:
            if "from" in m or "to" in m or type(pair) is not LineList or len(pair) != 2:
                return False
            ini, ter = pair
        else:
            ini, ter = m.get("from"), m.get("to")
        etype = m.get("type", DEFAULT_EDGE_TYPE)
        eid = m.get("id")
        label = m.get("label")
        weight = m.get("weight")
        vertex_ids = self.vertex_ids
        if not (
            type(ini) is str
            and type(ter) is str
            and ini != ter
            and ini in vertex_ids
            and ter in vertex_ids
            and type(etype) is str
            and etype
            and ("id" not in m or (type(eid) is str and eid))
            and (label is None or type(label) is str)
            and (weight is None or (finite(weight) and weight >= 0))
        ):
            return False
        if weight is None:
            weight = default_weight(self.positions.get(ini), self.positions.get(ter))
        forward = eid or default_edge_id(etype, ini, ter)
        if pair is None:
            if forward in seen:
                return False
            seen[forward] = m.line
            self.spec.edges.append(Edge(forward, ini, ter, etype, weight, label, annotations))
            return True
        back = reverse_edge_id(eid) if eid else default_edge_id(etype, ter, ini)
        if forward in seen or back in seen:
            return False
        seen[forward] = seen[back] = m.line
        self.spec.edges.append(Edge(forward, ini, ter, etype, weight, label, annotations))
        self.spec.edges.append(Edge(back, ter, ini, etype, weight, label, annotations))
        return True

    def _ends(self, m: LineDict) -> tuple[str, str] | None:
        """``(ini, ter)`` when the entry names two string ends, by from/to or between."""
        if "between" in m:
            pair = m["between"]
            if isinstance(pair, list) and len(pair) == 2 and all(isinstance(x, str) for x in pair):
                return (pair[0], pair[1])
            return None
        ini, ter = m.get("from"), m.get("to")
        if isinstance(ini, str) and isinstance(ter, str):
            return (ini, ter)
        return None

    def _check_ends(self, m: LineDict, element: str) -> None:
        """Report ends that are missing, of the wrong kind, unknown or equal (a loop)."""
        names: list[tuple[str, int]] = []
        if "between" in m:
            line = m.line_of("between")
            if "from" in m or "to" in m:
                self.p.add(line, element, "give either between or from/to, not both")
            pair = m["between"]
            if not (isinstance(pair, list) and len(pair) == 2):
                self.p.add(line, element, f"between must list 2 vertices, got {describe(pair)}")
                return
            names = [(x, line) for x in pair]
        else:
            for key in ("from", "to"):
                if key not in m:
                    self.p.add(m.line, element, f"missing required key {key!r} (or between)")
                else:
                    names.append((m[key], m.line_of(key)))
        for name, line in names:
            if not isinstance(name, str):
                self.p.add(line, element, f"an end must be a vertex id, got {describe(name)}")
            elif name not in self.vertex_ids:
                hint = self.p.did_you_mean(name, self.vertex_ids)
                self.p.add(line, element, f"unknown vertex {name!r}{hint}")
        if len(names) == 2 and names[0][0] == names[1][0] and isinstance(names[0][0], str):
            self.p.add(names[1][1], element, f"loop: both ends are {names[0][0]!r}")

    def weight(self, m: LineDict, element: str) -> float | None:
        """The explicit weight of an edge, None when absent (or wrong, and reported)."""
        value = m.get("weight")
        if value is None:
            return None
        line = m.line_of("weight")
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.p.add(line, element, f"weight must be a number, got {describe(value)}")
            return None
        if not finite(value) or value < 0:
            self.p.add(line, element, f"weight must be a finite number >= 0, got {value!r}")
            return None
        return float(value)
