"""The Γ mapping of a domain: how a graph's edges and vertices become facts (Sec. II-B).

Γe gives, for each edge type, three predicate names (Γe1, Γe2, Γe3) = (``ini``, ``ter``,
``relation``), either of the first two possibly absent; whether the relation is *local* (it ties
an object to where it is and is abstracted together with it); and the numeric function that
carries the edge's weight. Vertex rules give unary facts by vertex type and annotation. The
mapping also says who performs each operator, the predicate of the robot's place, the types of
vertices, and how weights become integer costs. It is a small YAML file, checked against the
PDDL domain it maps into; the format is in ``docs/domains.md``.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import yaml

from multihier.planning._pddl_parse import DomainError, ParsedDomain

PERFORMERS = ("robot", "person")


@dataclass(frozen=True, slots=True)
class EdgeGamma:
    """Γe for one edge type: ``(Γe1, Γe2, Γe3)`` = (``ini``, ``ter``, ``relation``).

    An edge ``z`` of this type gives ``(ini Γv(ini z))``, ``(ter Γv(ter z))`` and
    ``(relation Γv(ini z) Γv(ter z))``, each only where its name is given. ``weight`` names the
    binary numeric function that takes the edge's weight (scaled to an integer), if any.
    """

    edge_type: str
    ini: str | None
    ter: str | None
    relation: str | None
    local: bool
    weight: str | None = None

    @property
    def predicates(self) -> frozenset[str]:
        """The predicate names this Γe yields."""
        return frozenset(p for p in (self.ini, self.ter, self.relation) if p is not None)


@dataclass(frozen=True, slots=True)
class VertexRule:
    """Unary facts for vertices: of ``vertex_type`` (any when None) whose annotation
    ``annotation`` equals ``value`` (present with any value when ``value`` is None; no
    condition when ``annotation`` is None) give ``(p v)`` for every ``p`` in ``facts``."""

    vertex_type: str | None
    annotation: str | None
    value: Any
    facts: tuple[str, ...]

    def applies(self, vertex_type: str, annotations: Mapping[str, Any]) -> bool:
        """True when a vertex of this type with these annotations gets the rule's facts."""
        if self.vertex_type is not None and vertex_type != self.vertex_type:
            return False
        if self.annotation is None:
            return True
        if self.annotation not in annotations:
            return False
        return self.value is None or annotations[self.annotation] == self.value


@dataclass(frozen=True, slots=True)
class GammaMapping:
    """A checked Γ mapping: Γe per edge type (None: undefined), vertex rules, performers by
    operator, the robot's place predicate, types and the cost scale."""

    edges: Mapping[str, EdgeGamma | None]
    vertex_rules: tuple[VertexRule, ...]
    performers: Mapping[str, str]
    robot_at: str
    root_type: str
    region_type: str
    type_map: Mapping[str, str]
    cost_scale: int


def read_gamma(parsed: ParsedDomain, text: str | None, where: str) -> GammaMapping:
    """The Γ mapping in the YAML ``text`` (None: every default), checked against ``parsed``.

    Raises :class:`DomainError` whose one-line message starts with ``where`` and names the
    element at fault.
    """
    data: dict[str, Any] = {}
    if text is not None:
        try:
            loaded = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            line = getattr(getattr(exc, "problem_mark", None), "line", None)
            at = f":{line + 1}" if line is not None else ""
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "YAML error"
            raise DomainError(f"{where}{at}: not YAML ({first})") from None
        if loaded is not None and not isinstance(loaded, dict):
            raise DomainError(f"{where}: must be a YAML mapping")
        data = loaded or {}
    return _MappingReader(parsed, data, where).gamma()


def _close(word: str, choices: list[str]) -> list[str]:
    return difflib.get_close_matches(word, choices, n=3, cutoff=0.6)


_MAPPING_KEYS = (
    "format",
    "domain",
    "robot_at",
    "root_type",
    "region_type",
    "cost_scale",
    "types",
    "edges",
    "vertices",
    "performers",
)
_EDGE_KEYS = ("ini", "ter", "relation", "local", "weight")
_RULE_KEYS = ("type", "annotation", "value", "facts")


class _MappingReader:
    """Checks a Γ mapping against the parsed domain; every error names the element."""

    def __init__(self, parsed: ParsedDomain, data: Mapping[str, Any], where: str) -> None:
        self.p = parsed
        self.data = data
        self.where = where

    def fail(self, element: str, problem: str) -> DomainError:
        return DomainError(f"{self.where}: {element}: {problem}")

    def _keys(self, value: Any, allowed: tuple[str, ...], element: str) -> Mapping[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(element, "must be a mapping")
        for k in value:
            if k not in allowed:
                hint = _close(str(k), list(allowed))
                more = f" (did you mean {hint[0]!r}?)" if hint else ""
                raise self.fail(element, f"unknown key {k!r}{more}")
        return value

    def _mapping(self, value: Any, element: str) -> dict[str, Any]:
        if value is None:
            return {}
        if not isinstance(value, dict):
            raise self.fail(element, "must be a mapping")
        return {str(k): v for k, v in value.items()}

    def predicate(self, value: Any, arity: int, element: str) -> str | None:
        if value is None:
            return None
        if not isinstance(value, str):
            raise self.fail(element, f"must be a predicate name, got {value!r}")
        params = self.p.predicates.get(value)
        if params is None or len(params) != arity:
            kind = {1: "unary", 2: "binary"}.get(arity, f"{arity}-ary")
            near = [p for p, a in self.p.predicates.items() if len(a) == arity]
            hint = _close(value, near)
            more = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise self.fail(element, f"no {kind} predicate {value!r} in the domain{more}")
        return value

    def gamma(self) -> GammaMapping:
        d = self._keys(self.data, _MAPPING_KEYS, "top level")
        p = self.p
        if "domain" in d and d["domain"] != p.name:
            raise self.fail("domain", f"names {d['domain']!r} but the PDDL domain is {p.name!r}")
        robot_at = self.predicate(d.get("robot_at", "robot-at"), 1, "robot_at")
        if robot_at is None:
            raise self.fail("robot_at", "a unary predicate for the robot's place is required")
        root = d.get("root_type", "symbol" if "symbol" in p.types else "object")
        region = d.get("region_type", "region" if "region" in p.types else root)
        for key, t in (("root_type", root), ("region_type", region)):
            if t != "object" and t not in p.types:
                raise self.fail(key, f"no type {t!r} in the domain")
        scale = d.get("cost_scale", 100)
        if isinstance(scale, bool) or not isinstance(scale, int) or scale <= 0:
            raise self.fail("cost_scale", f"must be a positive integer, got {scale!r}")
        type_map: dict[str, str] = {}
        for vt, pt in self._mapping(d.get("types"), "types").items():
            if pt != "object" and pt not in p.types:
                raise self.fail(f"types.{vt}", f"no type {pt!r} in the domain")
            type_map[str(vt)] = str(pt)
        gamma: dict[str, EdgeGamma | None] = {}
        for et, spec in self._mapping(d.get("edges"), "edges").items():
            gamma[str(et)] = None if spec is None else self.edge(str(et), spec)
        rules = self.rules(d.get("vertices", []) or [])
        performers = self.performers(self._mapping(d.get("performers"), "performers"))
        return GammaMapping(
            edges=MappingProxyType(gamma),
            vertex_rules=rules,
            performers=MappingProxyType(performers),
            robot_at=robot_at,
            root_type=str(root),
            region_type=str(region),
            type_map=MappingProxyType(type_map),
            cost_scale=scale,
        )

    def edge(self, edge_type: str, spec: Any) -> EdgeGamma:
        element = f"edges.{edge_type}"
        s = self._keys(spec, _EDGE_KEYS, element)
        local = s.get("local", False)
        if not isinstance(local, bool):
            raise self.fail(f"{element}.local", f"must be true or false, got {local!r}")
        weight = s.get("weight")
        if weight is not None and len(self.p.functions.get(str(weight), ())) != 2:
            raise self.fail(f"{element}.weight", f"no binary function {weight!r} in the domain")
        return EdgeGamma(
            edge_type,
            self.predicate(s.get("ini"), 1, f"{element}.ini"),
            self.predicate(s.get("ter"), 1, f"{element}.ter"),
            self.predicate(s.get("relation"), 2, f"{element}.relation"),
            local=local,
            weight=None if weight is None else str(weight),
        )

    def rules(self, specs: Any) -> tuple[VertexRule, ...]:
        if not isinstance(specs, list):
            raise self.fail("vertices", "must be a list of rules")
        out = []
        for i, spec in enumerate(specs):
            element = f"vertices[{i}]"
            s = self._keys(spec, _RULE_KEYS, element)
            facts = s.get("facts")
            if not isinstance(facts, list) or not facts:
                raise self.fail(f"{element}.facts", "must be a non-empty list of predicate names")
            names = tuple(str(self.predicate(f, 1, f"{element}.facts")) for f in facts)
            vtype, ann = s.get("type"), s.get("annotation")
            out.append(
                VertexRule(
                    None if vtype is None else str(vtype),
                    None if ann is None else str(ann),
                    s.get("value"),
                    names,
                )
            )
        return tuple(out)

    def performers(self, spec: Mapping[str, Any]) -> dict[str, str]:
        out: dict[str, str] = {}
        for name, who in spec.items():
            if name not in self.p.operators:
                hint = _close(str(name), list(self.p.operators))
                more = f" (did you mean {hint[0]!r}?)" if hint else ""
                raise self.fail(f"performers.{name}", f"no operator {name!r} in the domain{more}")
            if who not in PERFORMERS:
                raise self.fail(f"performers.{name}", f"must be robot or person, got {who!r}")
            out[str(name)] = str(who)
        return out
