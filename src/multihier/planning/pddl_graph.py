"""Ψ read backwards: a PDDL problem's objects and relations as an annotated graph.

:func:`read_pddl` reads a domain and a problem (PDDL text) into a :class:`PddlProblem`;
:func:`pddl_graph` turns it into an :class:`~multihier.model.graph.AnnotatedGraph` that
:func:`~multihier.planning.construct.build_planning_hierarchy` can cluster:

- every object of the problem (and every constant of the domain) is a vertex, typed by its
  PDDL type;
- a predicate is *static* when no action adds or deletes it (an action whose effect is richer
  than a conjunction of literals makes every predicate it names dynamic);
- every binary fact of the initial state ``(p a b)`` gives an edge ``a -> b`` of type ``p``;
  a fact of a dynamic predicate (an item *at* a location) gives one too, flagged with the
  annotation ``dynamic: True``: it groups an object with its place but may change;
- a fact of three or more objects gives an edge from its first object to each other one
  (annotation ``position``); a fact relating an object to itself gives none;
- unary facts become vertex annotations: ``{predicate: True}`` for a static one, the names of
  the dynamic ones under ``dynamic``;
- *navigation* predicates are the static binary ones that relate objects of one same type and
  whose first and second objects overlap (``roomsconnected`` between rooms): these are the
  edges along which places are grouped; every other edge ties an object to where it is;
- an object in no relation at all (a bag slot) stays a vertex without edges, annotated
  ``isolated: True``. The hierarchy keeps it a symbol of its own at every level, and HPWA
  treats it as a *global* object that every level's problem keeps.

Both texts are read with the s-expression reader of :mod:`.planners.pddl_task`: enough for
types, predicates, effects, objects, facts and goals, and five times faster than the ``pddl``
package on the Taskography problems (0.07 s against 0.35 s, most of it building its grammar).
A malformed text raises a one-line error naming the file. PDDL is case-insensitive: names are
kept lower-case, and :attr:`PddlProblem.names` gives back each name as the text spells it.

>>> p = read_pddl(TINY_DOMAIN, TINY_PROBLEM)
>>> sorted(p.static), sorted(p.navigation)
(['at', 'conn'], ['conn'])
>>> g = pddl_graph(p)
>>> sorted((e.ini, e.ter, e.type, dict(e.annotations)) for e in g.edges.values())[:2]
[('ball', 'r1', 'at', {}), ('bot', 'r1', 'in', {'dynamic': True})]
>>> sorted(p.agents), p.spelled("ball")
(['bot'], 'Ball')
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from multihier.model.graph import AnnotatedGraph, Edge, Vertex
from multihier.planning._pddl_parse import DomainError
from multihier.planning.planners.pddl_task import (
    PddlTextError,
    SExpr,
    format_sexpr,
    parse_sexpr,
    sections,
    typed_list,
)

__all__ = [
    "TINY_DOMAIN",
    "TINY_PROBLEM",
    "InitEntry",
    "PddlProblem",
    "pddl_graph",
    "read_pddl",
]

TINY_DOMAIN = """(define (domain tiny) (:requirements :typing)
  (:types room ball robot)
  (:predicates (conn ?a ?b - room) (at ?x - ball ?r - room) (in ?r - robot ?x - room))
  (:action move :parameters (?r - robot ?a ?b - room)
    :precondition (and (in ?r ?a) (conn ?a ?b))
    :effect (and (not (in ?r ?a)) (in ?r ?b))))"""
"""A two-room domain for examples and tests: a robot moves along ``conn``."""

TINY_PROBLEM = """(define (problem tiny1) (:domain tiny)
  (:objects r1 r2 - room Ball - ball bot - robot)
  (:init (conn r1 r2) (conn r2 r1) (at Ball r1) (in bot r1))
  (:goal (in bot r2)))"""
"""The problem of :data:`TINY_DOMAIN`: move from ``r1`` to ``r2``."""

_NAME = re.compile(r"[^\s()]+")


@dataclass(frozen=True, slots=True)
class InitEntry:
    """One entry of ``:init``: the s-expression as read and the objects it names."""

    expr: SExpr
    objects: tuple[str, ...]
    predicate: str
    numeric: bool = False


@dataclass(frozen=True)
class PddlProblem:
    """A PDDL domain and problem as HPWA needs them (names lower-case).

    ``objects`` maps each problem object to its type, ``constants`` the domain's constants;
    ``init`` holds the initial state's entries in order, ``goal`` the goal formula as read;
    ``static`` the predicates no action changes, ``navigation`` the static predicates read as
    navigation (see the module notes), ``agents`` the objects of the types every action takes
    as a parameter (the robot); ``types`` each type's parent; ``names`` maps a lower-case name
    to the text's spelling.
    """

    domain_text: str
    problem_text: str
    name: str
    domain_name: str
    objects: Mapping[str, str]
    constants: Mapping[str, str]
    init: tuple[InitEntry, ...]
    goal: SExpr
    static: frozenset[str]
    navigation: frozenset[str]
    agents: frozenset[str]
    names: Mapping[str, str]
    types: Mapping[str, str | None]
    domain_sections: Mapping[str, list[SExpr]] = field(repr=False)
    problem_sections: Mapping[str, list[SExpr]] = field(repr=False)

    def ancestors(self, kind: str) -> tuple[str, ...]:
        """Return ``kind`` and the types above it, nearest first (``object`` left out)."""
        found: list[str] = []
        while kind and kind != "object" and kind not in found:
            found.append(kind)
            kind = self.types.get(kind) or ""
        return tuple(found)

    def spelled(self, name: str) -> str:
        """Return ``name`` as the PDDL text spells it (itself when the text lacks it)."""
        return self.names.get(name, name)

    def goal_objects(self) -> frozenset[str]:
        """Return the objects (not variables, not constants) the goal names."""
        return frozenset(_names_in(self.goal) & self.objects.keys())

    def agent_objects(self) -> frozenset[str]:
        """Return the agents and every object an initial fact relates an agent to."""
        found = set(self.agents)
        for entry in self.init:
            if found.intersection(entry.objects):
                found.update(entry.objects)
        return frozenset(found & self.objects.keys())


def read_pddl(
    domain_text: str, problem_text: str, *, domain_source: str = "domain", problem_source: str = ""
) -> PddlProblem:
    """Return the domain and problem read from PDDL text.

    Raises :class:`DomainError` (a :class:`~multihier.errors.MultihierError`) naming
    ``domain_source`` for a malformed domain and :class:`PddlTextError` naming
    ``problem_source`` for a malformed problem or one that does not fit the domain (an
    object of an undeclared type, a fact of an unknown predicate).
    """
    where = problem_source or "problem"
    dom = _read_domain(domain_text, domain_source)
    try:
        prob = sections(parse_sexpr(problem_text), "problem")
        objects = dict(typed_list(prob.get(":objects", [])))
    except PddlTextError as exc:
        raise PddlTextError(f"{where}: {exc}") from None
    constants = dict(dom.constants)
    for obj, kind in objects.items():
        if kind not in dom.types:
            raise PddlTextError(f"{where}: object {obj!r} has undeclared type {kind!r}")
    predicates = dom.predicates
    known = frozenset(objects.keys() | constants.keys())
    init: list[InitEntry] = []
    for expr in prob.get(":init", []):
        init.append(_init_entry(expr, predicates, known, where))
    goal_parts = prob.get(":goal", [])
    if len(goal_parts) != 1:
        raise PddlTextError(f"{where}: expected one goal formula, found {len(goal_parts)}")
    goal = goal_parts[0]
    unknown = sorted(n for n in _names_in(goal) if n not in known and not n.startswith("?"))
    unknown = [n for n in unknown if n not in predicates and n not in _KEYWORDS]
    if unknown:
        raise PddlTextError(f"{where}: the goal names unknown object {unknown[0]!r}")
    static = frozenset(predicates.keys() - dom.dynamic)
    every = {**objects, **constants}
    navigation = _navigation(init, static, predicates, every)
    agents = _agents(dom.parameter_types, dom.types, objects)
    names: dict[str, str] = {}
    for text in (problem_text, domain_text):
        for token in _NAME.findall(_strip_comments(text)):
            names.setdefault(token.lower(), token)
    name = prob["name"][0]
    domain_name = dom.sections["name"][0]
    return PddlProblem(
        domain_text=domain_text,
        problem_text=problem_text,
        name=name if isinstance(name, str) else "problem",
        domain_name=domain_name if isinstance(domain_name, str) else "domain",
        objects=objects,
        constants=constants,
        init=tuple(init),
        goal=goal,
        static=static,
        navigation=navigation,
        agents=agents,
        names=names,
        types=dom.types,
        domain_sections=dom.sections,
        problem_sections=prob,
    )


def pddl_graph(problem: PddlProblem) -> AnnotatedGraph:
    """Return the annotated graph of ``problem``'s objects and initial relations.

    Vertices are the objects and constants (type: the PDDL type); edges and annotations as the
    module notes say. Edge ids are ``"<predicate> <ini> <ter>"`` (``"/<position>"`` appended
    for facts of three or more objects); a fact given twice gives one edge.
    """
    unary: dict[str, dict[str, Any]] = {}
    edges: dict[str, Edge] = {}
    related: set[str] = set()
    for entry in problem.init:
        if entry.numeric:
            continue
        objs, pred = entry.objects, entry.predicate
        dynamic = pred not in problem.static
        if len(objs) == 1:
            notes = unary.setdefault(objs[0], {})
            if dynamic:
                notes["dynamic"] = (*notes.get("dynamic", ()), pred)
            else:
                notes[pred] = True
            continue
        for position, other in enumerate(objs[1:], start=2):
            if other == objs[0]:
                continue
            eid = f"{pred} {objs[0]} {other}" + (f"/{position}" if len(objs) > 2 else "")
            if eid in edges:
                continue
            notes = {"dynamic": True} if dynamic else {}
            if len(objs) > 2:
                notes["position"] = position
            edges[eid] = Edge(eid, objs[0], other, pred, 1.0, annotations=notes)
            related.update((objs[0], other))
    vertices = []
    every = {**problem.objects, **problem.constants}
    for obj in sorted(every):
        notes = dict(unary.get(obj, {}))
        if obj not in related:
            notes["isolated"] = True
        if obj in problem.constants:
            notes["constant"] = True
        if isinstance(notes.get("dynamic"), tuple):
            notes["dynamic"] = tuple(sorted(set(notes["dynamic"])))
        vertices.append(Vertex(obj, every[obj], problem.spelled(obj), notes))
    return AnnotatedGraph(vertices, edges.values(), name=problem.name)


def object_edge_types(problem: PddlProblem) -> frozenset[str]:
    """Return the predicates whose facts tie an object to where it is (all but navigation)."""
    return frozenset(e.predicate for e in problem.init if not e.numeric) - problem.navigation


# -- internals -------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Domain:
    sections: dict[str, list[SExpr]]
    types: dict[str, str | None]
    constants: dict[str, str]
    predicates: dict[str, int]
    dynamic: frozenset[str]
    parameter_types: tuple[frozenset[str], ...]


def _read_domain(text: str, source: str) -> _Domain:
    """The parts of a domain HPWA needs, read with the s-expression reader.

    A predicate is dynamic when an action's effect names it anywhere (inside ``when`` and
    ``forall`` too). Raises :class:`DomainError` naming ``source``.
    """
    try:
        dom = sections(parse_sexpr(text), "domain")
        types: dict[str, str | None] = {"object": None}
        for name, parent in typed_list(dom.get(":types", [])):
            types[name] = None if name == "object" else parent
        constants = dict(typed_list(dom.get(":constants", [])))
        predicates: dict[str, int] = {}
        for form in dom.get(":predicates", []):
            if not isinstance(form, list) or not form or not isinstance(form[0], str):
                raise PddlTextError(f"malformed predicate {format_sexpr(form)[:60]!r}")
            predicates[form[0]] = len(typed_list(form[1:]))
        if not dom[":action"]:
            raise PddlTextError("the domain has no action")
        dynamic: set[str] = set()
        parameter_types: list[frozenset[str]] = []
        for action in dom[":action"]:
            assert isinstance(action, list)
            if len(action) < 2 or not isinstance(action[1], str):
                raise PddlTextError("an action without a name")
            fields = {action[k]: action[k + 1] for k in range(2, len(action) - 1, 2)}
            for key in fields:
                if key not in (":parameters", ":precondition", ":effect"):
                    raise PddlTextError(f"action {action[1]!r}: unknown field {key!r}")
            params = fields.get(":parameters", [])
            typed = typed_list(params if isinstance(params, list) else [])
            parameter_types.append(frozenset(kind for _, kind in typed))
            dynamic |= _heads(fields.get(":effect", [])) & predicates.keys()
    except PddlTextError as exc:
        raise DomainError(f"{source}: {exc}") from None
    for kind in {*constants.values(), *(k for ks in parameter_types for k in ks)}:
        if kind not in types and not kind.startswith("("):
            raise DomainError(f"{source}: undeclared type {kind!r}")
    return _Domain(dom, types, constants, predicates, frozenset(dynamic), tuple(parameter_types))


_KEYWORDS = frozenset({"and", "or", "not", "imply", "exists", "forall", "when", "=", "-"})


def _strip_comments(text: str) -> str:
    return re.sub(r";[^\n]*", "", text)


def _names_in(expr: SExpr) -> set[str]:
    if isinstance(expr, str):
        return {expr}
    found: set[str] = set()
    for part in expr[1:] if expr and isinstance(expr[0], str) else expr:
        found |= _names_in(part)
    return found


def _heads(expr: SExpr) -> set[str]:
    """The first words of every list in ``expr`` (predicate names and connectives)."""
    if isinstance(expr, str) or not expr:
        return set()
    found = {expr[0]} if isinstance(expr[0], str) else set()
    for part in expr:
        found |= _heads(part)
    return found


def _init_entry(
    expr: SExpr, predicates: Mapping[str, int], known: frozenset[str], where: str
) -> InitEntry:
    def shown() -> str:  # written out only for an error message
        return repr(format_sexpr(expr)[:80])

    if not isinstance(expr, list) or not expr:
        raise PddlTextError(f"{where}: malformed initial fact {shown()}")
    if expr[0] == "=" and len(expr) == 3 and isinstance(expr[1], list):
        term = expr[1]
        objs = tuple(a for a in term[1:] if isinstance(a, str))
        first = term[0] if term else "?"
        return InitEntry(expr, objs, first if isinstance(first, str) else "?", numeric=True)
    if expr[0] == "not" and len(expr) == 2:  # closed world: a negative fact says nothing
        return _init_entry(expr[1], predicates, known, where)
    head = expr[0]
    if not isinstance(head, str) or not all(isinstance(a, str) for a in expr[1:]):
        raise PddlTextError(f"{where}: malformed initial fact {shown()}")
    if head not in predicates:
        raise PddlTextError(f"{where}: initial fact {shown()} of unknown predicate {head!r}")
    objs = tuple(a for a in expr[1:] if isinstance(a, str))
    if len(objs) != predicates[head]:
        raise PddlTextError(
            f"{where}: initial fact {shown()}: {head!r} takes {predicates[head]} arguments"
        )
    for obj in objs:
        if obj not in known:
            raise PddlTextError(f"{where}: initial fact {shown()} names unknown object {obj!r}")
    return InitEntry(expr, objs, head)


def _navigation(
    init: Sequence[InitEntry],
    static: frozenset[str],
    predicates: Mapping[str, int],
    types: Mapping[str, str],
) -> frozenset[str]:
    """Static binary predicates relating objects of one type, first and second ends shared."""
    firsts: dict[str, set[str]] = {}
    seconds: dict[str, set[str]] = {}
    mixed: set[str] = set()
    for entry in init:
        pred = entry.predicate
        if entry.numeric or pred not in static or predicates.get(pred) != 2:
            continue
        a, b = entry.objects
        if types.get(a) != types.get(b):
            mixed.add(pred)
        firsts.setdefault(pred, set()).add(a)
        seconds.setdefault(pred, set()).add(b)
    return frozenset(p for p in firsts if p not in mixed and firsts[p] & seconds.get(p, set()))


def _agents(
    parameter_types: Sequence[frozenset[str]],
    types: Mapping[str, str | None],
    objects: Mapping[str, str],
) -> frozenset[str]:
    """Objects of the type (or subtypes) that every action takes as a parameter; among several
    such types, the one with the fewest objects (``agent`` rather than ``location``)."""
    if not parameter_types:
        return frozenset()
    parent = types

    def ancestors(kind: str) -> set[str]:
        seen = {kind}
        while (up := parent.get(kind)) is not None and up not in seen:
            seen.add(up)
            kind = up
        return seen

    common: frozenset[str] | None = None
    for kinds in parameter_types:
        common = kinds - {"object"} if common is None else common & kinds
    if not common:
        return frozenset()
    members = {k: {o for o, kind in objects.items() if k in ancestors(kind)} for k in common}
    fewest = min((len(m) for m in members.values() if m), default=0)
    return frozenset(o for m in members.values() if len(m) == fewest for o in m)
