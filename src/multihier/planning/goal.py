"""A person's goal, read and refined to the ground (Sec. III-A, phase 1).

A goal is written as a symbol — a vertex id or a label, of the ground or of any level of any
hierarchy ("Sam's Office", "Room 9", "b3") — meaning "the robot goes there", or as PDDL facts
(``(robot-at desk) (holding key1)``) whose arguments are such symbols. Every symbol is refined
to one ground vertex.

Where a symbol goes (the rule of :func:`refine_symbol`): a symbol of an upper level stands for
several ground vertices, and the robot should go where a person goes *to*, not where one passes
through. Among the symbol's navigable ground vertices (those with a non-local relation such as
nav), one the world marks with the annotation ``goal: true`` comes first; then places are
preferred to doors and to anything else; among those, a vertex that is not a
door nor an entrance (its type is door, or its id or label holds the word "door", "entrance"
or "entry") is preferred; then the deepest one — the most nav steps inside the symbol away from
its boundary (its vertices with a nav edge leaving it), e.g. a desk inside a room; then one with
a label; then the least id. An object (a person, a key box) stands for the navigable vertex it
is related to (where it is).

How a word is found: a ground vertex id; else the id of a symbol of a hierarchy; else a ground
label (the vertex's own, or a person's own word in a communication hierarchy); else the label of
a symbol of a hierarchy; else the same, ignoring case. Communication hierarchies are searched
before planning ones, and within a stage the first match wins. An unknown word raises
UnknownSymbolError with suggestions.
"""

from __future__ import annotations

import difflib
import re
from collections import deque
from collections.abc import Iterator
from typing import Any

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.model.multiah import MultiAHGraph
from multihier.planning.domain import Domain, builtin_domain, resolve_domain
from multihier.planning.state import Fact, parse_facts

_TRANSIT = re.compile(r"\b(door|doors|entrance|entry)\b", re.IGNORECASE)


class GoalError(MultihierError):
    """A goal that names no place the robot can go to."""


def _split(world_or_graph: Any) -> tuple[AnnotatedGraph, tuple[Hierarchy, ...], str, Any]:
    if isinstance(world_or_graph, AnnotatedGraph):
        return world_or_graph, (), world_or_graph.name or "the graph", None
    if isinstance(world_or_graph, MultiAHGraph):
        model, world = world_or_graph, None
    else:
        model, world = world_or_graph.model, world_or_graph
    comm = [h for h in model.hierarchies.values() if h.kind is HierarchyKind.COMMUNICATION]
    plan = [h for h in model.hierarchies.values() if h.kind is not HierarchyKind.COMMUNICATION]
    where = f"world {world.name!r}" if world is not None else "the world"
    return model.ground, (*comm, *plan), where, world


def parse_goal(world_or_graph: Any, text: str, domain: Domain | None = None) -> tuple[Fact, ...]:
    """The goal facts over ground vertex ids that ``text`` means.

    ``world_or_graph`` is a World (its model and domain are used), a MultiAHGraph or a ground
    AnnotatedGraph; ``domain`` defaults to the world's, else the built-in indoor domain.
    ``text`` is a symbol (the goal is ``(robot-at v)`` for the vertex it refines to) or PDDL
    facts whose arguments are symbols (a symbol with spaces may be double-quoted).
    """
    ground, hierarchies, where, world = _split(world_or_graph)
    if domain is None:
        domain = resolve_domain(world) if world is not None else builtin_domain("indoor")
    stripped = text.strip()
    if not stripped:
        raise GoalError("the goal is empty: name a place or write PDDL facts")
    if not stripped.startswith("("):
        return (Fact(domain.robot_at, (refine_symbol(world_or_graph, stripped, domain),)),)
    out = []
    for f in parse_facts(stripped, where="goal"):
        params = domain.predicates.get(f.predicate)
        if params is None:
            suggestions = difflib.get_close_matches(f.predicate, list(domain.predicates), 3, 0.6)
            raise UnknownSymbolError(
                f.predicate, f"the predicates of domain {domain.name!r}", suggestions
            )
        if len(params) != len(f.args):
            raise GoalError(
                f"goal {f}: predicate {f.predicate!r} takes {len(params)} argument(s), "
                f"not {len(f.args)}"
            )
        if f.predicate == domain.robot_at:
            args = tuple(refine_symbol(world_or_graph, a, domain) for a in f.args)
        else:
            args = tuple(_one_vertex(ground, hierarchies, where, a) for a in f.args)
        out.append(Fact(f.predicate, args))
    return tuple(out)


def refine_symbol(world_or_graph: Any, symbol: str, domain: Domain | None = None) -> str:
    """The ground vertex a person means by ``symbol`` as a place to go to (module notes)."""
    ground, hierarchies, where, world = _split(world_or_graph)
    if domain is None:
        domain = resolve_domain(world) if world is not None else builtin_domain("indoor")
    members = _ground_of(ground, hierarchies, where, symbol)
    navigable = _navigable(ground, domain)
    if len(members) == 1:
        (only,) = members
        if only in navigable:
            return only
        near = sorted(e.ter for e in ground.out_edges(only) if e.ter in navigable)
        if not near:
            raise GoalError(f"symbol {symbol!r} is no place the robot can go to")
        return near[0]
    candidates = [v for v in members if v in navigable]
    if not candidates:
        raise GoalError(f"symbol {symbol!r} holds no place the robot can go to")
    depth = _depths(ground, frozenset(members), navigable)

    def rank(v: str) -> tuple[int, int, int, int, int, str]:
        vertex = ground.vertices[v]
        marked = 0 if vertex.annotations.get("goal") is True else 1
        kind = 0 if vertex.type == "place" else 1 if vertex.type == "door" else 2
        words = f"{vertex.id} {vertex.label or ''}".replace("_", " ")
        transit = int(vertex.type == "door" or bool(_TRANSIT.search(words)))
        return (marked, kind, transit, -depth.get(v, 0), int(vertex.label is None), v)

    return min(candidates, key=rank)


def _navigable(ground: AnnotatedGraph, domain: Domain) -> frozenset[str]:
    out: set[str] = set()
    for e in ground.edges.values():
        g = domain.edge_gamma(e.type)
        if g is not None and not g.local:
            out.add(e.ini)
            out.add(e.ter)
    return frozenset(out)


def _depths(ground: AnnotatedGraph, members: frozenset[str], nav: frozenset[str]) -> dict[str, int]:
    """Nav steps inside ``members`` from its boundary (members with an edge leaving it)."""
    inside = members & nav

    def neighbours(v: str) -> Iterator[str]:
        for e in ground.out_edges(v):
            yield e.ter
        for e in ground.in_edges(v):
            yield e.ini

    boundary = [v for v in sorted(inside) if any(n not in members for n in neighbours(v))]
    depth = dict.fromkeys(boundary, 0)
    queue = deque(boundary)
    while queue:
        v = queue.popleft()
        for n in neighbours(v):
            if n in inside and n not in depth:
                depth[n] = depth[v] + 1
                queue.append(n)
    return depth


def _one_vertex(
    ground: AnnotatedGraph, hierarchies: tuple[Hierarchy, ...], where: str, symbol: str
) -> str:
    members = _ground_of(ground, hierarchies, where, symbol)
    if len(members) != 1:
        raise GoalError(
            f"symbol {symbol!r} stands for {len(members)} ground vertices; name one of them"
        )
    return next(iter(members))


def _ground_of(
    ground: AnnotatedGraph, hierarchies: tuple[Hierarchy, ...], where: str, word: str
) -> frozenset[str]:
    """The ground vertices the word names (see the module notes for the search order)."""
    for matches in _stages(ground, hierarchies, word):
        for found in matches:
            return found
    names: list[str] = list(ground.vertices)
    names += [v.label for v in ground if v.label]
    for h in hierarchies:
        names += list(h.ground_labels.values())
        for level in h.levels[1:]:
            names += [*level.vertices, *(v.label for v in level if v.label)]
    unique = list(dict.fromkeys(names))
    lowered = {n.lower(): n for n in unique}
    close = difflib.get_close_matches(word.lower(), list(lowered), n=3, cutoff=0.6)
    raise UnknownSymbolError(word, where, [lowered[c] for c in close])


def _stages(
    ground: AnnotatedGraph, hierarchies: tuple[Hierarchy, ...], word: str
) -> Iterator[Iterator[frozenset[str]]]:
    def ids(w: str, fold: bool) -> Iterator[frozenset[str]]:
        def same(a: str) -> bool:
            return a.lower() == w.lower() if fold else a == w

        for v in ground.vertices:
            if same(v):
                yield frozenset([v])
        for h in hierarchies:
            for level in h.levels[1:]:
                for s in level.vertices:
                    if same(s):
                        yield h.ground_vertices(s)

    def labels(w: str, fold: bool) -> Iterator[frozenset[str]]:
        def same(a: str | None) -> bool:
            return a is not None and (a.lower() == w.lower() if fold else a == w)

        for v in ground:
            if same(v.label):
                yield frozenset([v.id])
        for h in hierarchies:
            for vid, label in h.ground_labels.items():
                if same(label):
                    yield frozenset([vid])
        for h in hierarchies:
            for level in h.levels[1:]:
                for s in level:
                    if same(s.label):
                        yield h.ground_vertices(s.id)

    yield ids(word, False)
    yield labels(word, False)
    yield ids(word, True)
    yield labels(word, True)
