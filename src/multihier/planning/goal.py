"""A person's goal, read and refined to the ground (Sec. III-A, phase 1).

A goal is written as a symbol — a vertex id or a label, of the ground or of any level of any
hierarchy ("Sam's Office", "Room 9", "b3") — meaning "the robot goes there", or as PDDL facts
(``(robot-at desk) (holding key1)``) whose arguments are such symbols. Every symbol is refined
to one ground vertex.

**The goal rule** (:func:`rank_goal_places`; ``multihier plan --goal`` through
:func:`refine_symbol`, the interactive session through
:func:`multihier.interaction.goal.goal_candidates`). A symbol of an upper level stands for
several ground vertices, and the robot should go where a person goes *to*, not where one passes
through:

1. **Places.** A ground vertex of the symbol that is a place (of type ``place`` or ``door``, or
   with a navigation edge: ``nav``, or the domain's non-local relations) stands for itself. Any
   other (an object: a person, a key box) stands for where it is: the places its ``at`` edges
   lead to, else those its other edges lead to, else, through the objects it is related to, where
   they are (a key *in* a key box *at* a place). Forbidden vertices are left out.
2. **Tiers.** First a place the world marks with the annotation ``goal: true``; then a place of
   type ``place`` that is no door, entrance nor corridor (its id or label holds none of the
   words "door", "entrance", "entry", "corridor", and neither does the label of its level-1
   symbol in the person's hierarchy): a desk, a room's inside; then the other places of type
   ``place`` (entrances, corridors); then doors; then anything else.
3. **The robot's place**, when it is known, comes first within its tier: the robot is there
   already.
4. **Depth.** Then the deepest: the most nav steps inside the symbol away from its boundary (its
   vertices with a nav edge leaving the symbol), e.g. a desk inside a room.
5. **Distance** from the robot, when it is known (the tie-break input): the cheapest to reach
   first (nav weights; door states ignored); places it cannot reach at all are no candidates.
6. Then one with a label; then the least id.

:func:`refine_symbol` knows the robot when it is given a World (its ``robot``) and the symbol
holds more than one place; a lone place is taken as it is (the planner reports it when it cannot
be reached). The person's hierarchy is, unless one is given, every communication hierarchy of
the model.

How a word is found: a ground vertex id; else the id of a symbol of a hierarchy; else a ground
label (the vertex's own, or a person's own word in a communication hierarchy); else the label of
a symbol of a hierarchy; else the same, ignoring case. Communication hierarchies are searched
before planning ones, and within a stage the first match wins. An unknown word raises
UnknownSymbolError with suggestions.
"""

from __future__ import annotations

import difflib
import heapq
import re
from collections import deque
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from typing import Any

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.model.multiah import MultiAHGraph
from multihier.planning.domain import Domain, builtin_domain, resolve_domain
from multihier.planning.state import Fact, parse_facts

GOAL_ANNOTATION = "goal"
"""The annotation (``goal: true``) that marks the place one goes to within a symbol."""
PLACE = "place"
DOOR = "door"
NAV_TYPES: frozenset[str] = frozenset({"nav"})
"""The navigation edge types when no domain says otherwise."""
AT = "at"

_TRANSIT = re.compile(r"\b(doors?|entrances?|entry)\b", re.IGNORECASE)
_CORRIDOR = re.compile(r"\bcorridors?\b", re.IGNORECASE)


class GoalError(MultihierError):
    """A goal that names no place the robot can go to or reach."""


# -- the goal rule ---------------------------------------------------------------------------


def robot_distances(
    ground: AnnotatedGraph,
    source: str,
    *,
    without: frozenset[str] = frozenset(),
    nav_types: Collection[str] = NAV_TYPES,
) -> dict[str, float]:
    """The cheapest navigation distance from ``source`` to every vertex it reaches.

    Returns a dict vertex -> distance (Dijkstra over the edges of ``nav_types``, the vertices
    ``without`` left out; door states ignored)."""
    best: dict[str, float] = {source: 0.0}
    queue = [(0.0, source)]
    while queue:
        d, v = heapq.heappop(queue)
        if d > best.get(v, float("inf")):
            continue
        for e in ground.out_edges(v):
            if e.type not in nav_types or e.ter in without:
                continue
            nd = d + e.weight
            if nd < best.get(e.ter, float("inf")):
                best[e.ter] = nd
                heapq.heappush(queue, (nd, e.ter))
    return best


def goal_places(
    ground: AnnotatedGraph,
    members: Iterable[str],
    *,
    nav_types: Collection[str] = NAV_TYPES,
    forbidden: frozenset[str] = frozenset(),
) -> set[str]:
    """The places a symbol whose ground vertices are ``members`` stands for (rule 1)."""
    out: set[str] = set()
    for v in members:
        if v in forbidden:
            continue
        if _is_place(ground, v, nav_types):
            out.add(v)
        else:
            out.update(_where(ground, v, nav_types, forbidden))
    return out


def rank_goal_places(
    ground: AnnotatedGraph,
    members: Collection[str],
    *,
    nav_types: Collection[str] = NAV_TYPES,
    people: Sequence[Hierarchy] = (),
    robot: str | None = None,
    reach: Mapping[str, float] | None = None,
    forbidden: frozenset[str] = frozenset(),
) -> list[str]:
    """The places the robot may go to for a symbol whose ground vertices are ``members``, best
    first by the goal rule (module notes); empty when there is none.

    ``people`` are the hierarchies whose level-1 labels may call a place a corridor. With
    ``robot``, its place comes first when it is of the best tier, and ``reach`` (the distances
    from the robot, computed when not given) leaves out what it cannot reach and breaks ties.
    """
    places = goal_places(ground, members, nav_types=nav_types, forbidden=forbidden)
    if robot is not None and reach is None:
        reach = robot_distances(ground, robot, without=forbidden, nav_types=nav_types)
    if reach is not None:
        places = {v for v in places if v in reach}
    if not places:
        return []
    inside = frozenset(members) - forbidden
    depth = _depths(ground, inside, nav_types) if len(places) > 1 else {}
    tiers = {v: _tier(ground, v, people) for v in places}
    vertices = ground.vertices

    def key(v: str) -> tuple[int, int, int, float, int, str]:
        here = 0 if v == robot else 1
        far = reach[v] if reach is not None else 0.0
        return (tiers[v], here, -depth.get(v, 0), far, int(vertices[v].label is None), v)

    return sorted(places, key=key)


def _is_place(ground: AnnotatedGraph, v: str, nav_types: Collection[str]) -> bool:
    if ground.vertices[v].type in (PLACE, DOOR):
        return True
    return any(e.type in nav_types for e in ground.out_edges(v)) or any(
        e.type in nav_types for e in ground.in_edges(v)
    )


def _where(
    ground: AnnotatedGraph, obj: str, nav_types: Collection[str], forbidden: frozenset[str]
) -> set[str]:
    """The places an object is at (its ``at`` edges, else its other edges, else through the
    objects it is related to), breadth-first."""
    seen = {obj}
    layer = [obj]
    while layer:
        found: set[str] = set()
        following: list[str] = []
        for u in layer:
            edges = [e for e in ground.out_edges(u) if e.ter not in forbidden]
            at = {e.ter for e in edges if e.type == AT and _is_place(ground, e.ter, nav_types)}
            near = at or {e.ter for e in edges if _is_place(ground, e.ter, nav_types)}
            found |= near
            following += [e.ter for e in edges if e.ter not in seen and e.ter not in near]
        if found:
            return found
        layer = list(dict.fromkeys(following))
        seen.update(layer)
    return set()


def _tier(ground: AnnotatedGraph, v: str, people: Sequence[Hierarchy]) -> int:
    vertex = ground.vertices[v]
    if vertex.annotations.get(GOAL_ANNOTATION) is True:
        return 0
    if vertex.type == PLACE:
        words = f"{vertex.id.replace('_', ' ')} {vertex.label or ''}"
        if _TRANSIT.search(words) or _CORRIDOR.search(words):
            return 2
        for person in people:
            upper = person.supervertex(v, 1) if person.height >= 1 else None
            if upper is not None and _CORRIDOR.search(person.label(upper)):
                return 2
        return 1
    return 3 if vertex.type == DOOR else 4


def _depths(
    ground: AnnotatedGraph, members: frozenset[str], nav_types: Collection[str]
) -> dict[str, int]:
    """Nav steps inside ``members`` from its boundary (members with a nav edge leaving it)."""

    def neighbours(v: str) -> Iterator[str]:
        for e in ground.out_edges(v):
            if e.type in nav_types:
                yield e.ter
        for e in ground.in_edges(v):
            if e.type in nav_types:
                yield e.ini

    boundary = [v for v in sorted(members) if any(n not in members for n in neighbours(v))]
    depth = dict.fromkeys(boundary, 0)
    queue = deque(boundary)
    while queue:
        v = queue.popleft()
        for n in neighbours(v):
            if n in members and n not in depth:
                depth[n] = depth[v] + 1
                queue.append(n)
    return depth


# -- goals in words --------------------------------------------------------------------------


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


def refine_symbol(
    world_or_graph: Any,
    symbol: str,
    domain: Domain | None = None,
    *,
    person: Hierarchy | None = None,
) -> str:
    """The ground vertex a person means by ``symbol`` as a place to go to: the first of
    :func:`rank_goal_places` (module notes). ``person`` is whose level-1 labels may call a place
    a corridor (default: every communication hierarchy of the model). Raises
    :class:`GoalError` when the symbol holds no place (the robot can reach)."""
    ground, hierarchies, where, world = _split(world_or_graph)
    if domain is None:
        domain = resolve_domain(world) if world is not None else builtin_domain("indoor")
    members = _ground_of(ground, hierarchies, where, symbol)
    nav_types = _nav_types(ground, domain)
    people = (person,) if person is not None else _people(hierarchies)
    several = len(goal_places(ground, members, nav_types=nav_types)) > 1
    robot = world.robot if several and world is not None else None
    ranked = rank_goal_places(ground, members, nav_types=nav_types, people=people, robot=robot)
    if not ranked:
        reach = "reach" if robot is not None else "go to"
        raise GoalError(f"symbol {symbol!r} holds no place the robot can {reach}")
    return ranked[0]


def _people(hierarchies: Sequence[Hierarchy]) -> tuple[Hierarchy, ...]:
    return tuple(h for h in hierarchies if h.kind is HierarchyKind.COMMUNICATION)


def _nav_types(ground: AnnotatedGraph, domain: Domain) -> frozenset[str]:
    """The edge types of ``ground`` whose Γe is defined and not local (``nav``)."""
    out = set()
    for t in {e.type for e in ground.edges.values()}:
        g = domain.edge_gamma(t)
        if g is not None and not g.local:
            out.add(t)
    return frozenset(out)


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
