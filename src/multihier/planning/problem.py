"""Planning problems built from any graph: the ground, a level of a hierarchy, or a subgraph.

A :class:`PlanningProblem` is what an embedded planner is given: typed objects (one per
vertex), the initial facts, the goal facts, integer action costs, the domain, and a
:class:`NameMap` between vertex ids and legal PDDL object names. Facts inside a problem are over
vertex ids (Γv is the identity); names are changed only when the text is written
(:func:`~multihier.planning.pddl_text.to_pddl`).

At an abstract level the objects are supervertices (of type ``region``, or their members'
common type) and the initial state is Ψo(level) ∪ Ψa(A)(ground facts): the ground facts,
the robot's place included, mapped up through κ and τ (:func:`~multihier.planning.state.
abstract_state`).

>>> from multihier.model import AnnotatedGraph, Edge, Vertex
>>> from multihier.planning.domain import builtin_domain
>>> g = AnnotatedGraph([Vertex("Hall"), Vertex("Room 3")],
...                    [Edge("a", "Hall", "Room 3"), Edge("b", "Room 3", "Hall")])
>>> p = build_problem(g, builtin_domain("indoor"), robot="Hall", goal="(robot-at Hall)")
>>> p.names.name("Room 3"), p.names.vertex("room_3"), sorted(str(f) for f in p.init)
('room_3', 'Room 3', ['(nav Hall Room 3)', '(nav Room 3 Hall)', '(robot-at Hall)'])
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph
from multihier.planning.domain import Domain
from multihier.planning.goal import parse_goal, refine_symbol
from multihier.planning.pddl_text import (
    Dialect,
    Validation,
    to_pddl,
    to_unified_planning,
    validate_plan,
)
from multihier.planning.state import (
    Fact,
    FactSyntaxError,
    StateAbstraction,
    abstract_costs,
    abstract_state,
    edge_costs,
    parse_facts,
    psi_a,
    psi_o,
)

__all__ = [
    "Dialect",
    "NameMap",
    "PlanningProblem",
    "ProblemError",
    "Validation",
    "build_problem",
    "check_facts",
    "parse_goal",
    "pddl_base_name",
    "refine_symbol",
    "to_pddl",
    "to_unified_planning",
    "validate_plan",
]


class ProblemError(MultihierError):
    """A planning problem cannot be built (names the vertex or fact at fault)."""


# -- the name map -------------------------------------------------------------------------------

_APOSTROPHES = re.compile(r"['\u2018\u2019`\"]")
_ILLEGAL = re.compile(r"[^a-z0-9_-]+")


_IDENTITY = re.compile(r"[a-z](?:[a-z0-9_-]*[a-z0-9])?\Z")


def pddl_base_name(text: str) -> str:
    """A legal PDDL name close to ``text``: lower case, accents dropped, apostrophes removed,
    any other run of illegal characters turned into ``_``, a leading ``v`` when it would not
    start with a letter (``"Sam's Office"`` -> ``sams_office``, ``"3"`` -> ``v3``)."""
    if _IDENTITY.match(text) and "__" not in text:
        return text
    chars = []
    for c in unicodedata.normalize("NFKD", text):
        if c.isascii():
            chars.append(c)
        elif unicodedata.combining(c):
            continue
        elif c.isalnum():
            chars.append(f"_u{ord(c):x}_")
        else:
            chars.append("_")
    s = _ILLEGAL.sub("_", _APOSTROPHES.sub("", "".join(chars).lower()))
    s = re.sub(r"_+", "_", s).strip("_-")
    if not s or not ("a" <= s[0] <= "z"):
        s = "v" + s
    return s


class NameMap:
    """A two-way map between vertex ids and unique legal PDDL names ([a-z][a-z0-9_-]*).

    Deterministic for a given set of ids: an id that is already a legal, unreserved name keeps
    it; every other id takes :func:`pddl_base_name` of itself, or, when that is taken or
    reserved, the first free ``<base>-2``, ``<base>-3``... (ids taken in sorted order).
    """

    __slots__ = ("_to_name", "_to_vertex")

    def __init__(self, vertex_ids: Iterable[str], reserved: Iterable[str] = ()) -> None:
        ids = list(dict.fromkeys(vertex_ids))
        banned = {r.lower() for r in reserved}
        to_name: dict[str, str] = {}
        taken: set[str] = set()
        for v in ids:
            if v not in banned and pddl_base_name(v) == v:
                to_name[v] = v
                taken.add(v)
        for v in sorted(x for x in ids if x not in to_name):
            base = pddl_base_name(v)
            name, k = base, 2
            while name in taken or name in banned:
                name, k = f"{base}-{k}", k + 1
            to_name[v] = name
            taken.add(name)
        self._to_name = {v: to_name[v] for v in ids}
        self._to_vertex = {n: v for v, n in self._to_name.items()}

    def name(self, vertex_id: str) -> str:
        """The PDDL name of ``vertex_id``."""
        try:
            return self._to_name[vertex_id]
        except KeyError:
            raise UnknownSymbolError(
                vertex_id, "the objects of the planning problem", _close(vertex_id, self._to_name)
            ) from None

    def vertex(self, pddl_name: str) -> str:
        """The vertex id a PDDL name stands for (names are read case-insensitively)."""
        try:
            return self._to_vertex[pddl_name.lower()]
        except KeyError:
            raise UnknownSymbolError(
                pddl_name,
                "the PDDL names of the planning problem",
                _close(pddl_name, self._to_vertex),
            ) from None

    def __contains__(self, vertex_id: object) -> bool:
        return vertex_id in self._to_name

    def __len__(self) -> int:
        return len(self._to_name)

    def __iter__(self) -> Iterator[str]:
        return iter(self._to_name)

    def items(self) -> Iterable[tuple[str, str]]:
        """(vertex id, PDDL name) pairs in the order of the ids given."""
        return self._to_name.items()

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, NameMap):
            return NotImplemented
        return self._to_name == other._to_name

    def __hash__(self) -> int:
        return hash(len(self._to_name))

    def __repr__(self) -> str:
        return f"<NameMap of {len(self._to_name)} names>"


def _close(word: str, choices: Iterable[str]) -> list[str]:
    return difflib.get_close_matches(word, list(choices), n=3, cutoff=0.6)


# -- the problem --------------------------------------------------------------------------------


@dataclass(frozen=True)
class PlanningProblem:
    """A planning problem over vertex ids. ``objects`` maps each vertex id to its PDDL type
    (in the graph's order); ``costs`` maps numeric facts such as ``(dist a b)`` to integers."""

    name: str
    domain: Domain
    objects: Mapping[str, str]
    init: frozenset[Fact]
    goal: tuple[Fact, ...]
    costs: Mapping[Fact, int]
    names: NameMap
    robot: str

    def __hash__(self) -> int:
        return hash((self.name, self.init, self.goal))

    def to_pddl(self, dialect: Dialect = "action-costs") -> tuple[str, str]:
        """The domain and problem text (see :func:`~multihier.planning.pddl_text.to_pddl`)."""
        return to_pddl(self, dialect)


def check_facts(
    facts: Iterable[Fact | str], domain: Domain, *, where: str = "facts"
) -> tuple[Fact, ...]:
    """The facts (text is parsed), each checked against the domain: a declared predicate
    (else UnknownSymbolError with suggestions) taking that many arguments."""
    out: list[Fact] = []
    for item in [facts] if isinstance(facts, str) else facts:
        for f in parse_facts(item, where=where) if isinstance(item, str) else (item,):
            params = domain.predicates.get(f.predicate)
            if params is None:
                raise UnknownSymbolError(
                    f.predicate,
                    f"the predicates of domain {domain.name!r}",
                    _close(f.predicate, domain.predicates),
                )
            if len(params) != len(f.args):
                raise FactSyntaxError(
                    f"{where}: {f}: predicate {f.predicate!r} takes {len(params)} "
                    f"argument(s), not {len(f.args)}"
                )
            out.append(f)
    return tuple(out)


def build_problem(
    graph: AnnotatedGraph,
    domain: Domain,
    *,
    robot: str,
    goal: Iterable[Fact | str] | str = (),
    facts: Iterable[Fact | str] | str = (),
    ground: Abstraction | StateAbstraction | None = None,
    name: str | None = None,
) -> PlanningProblem:
    """The planning problem of ``graph`` in ``domain``.

    Without ``ground``, ``graph`` is the ground level or a subgraph of it: the objects are its
    vertices and the initial state is Ψo(graph), ``(robot-at robot)`` and ``facts``.

    With ``ground`` — the abstraction (or its Ψa) from the ground level up to the level that
    ``graph`` is (or is a subgraph of) — ``robot``, ``goal`` and ``facts`` are given at the
    ground and the initial state is Ψo(graph) ∪ abstract_state(Ψo(ground) ∪ robot ∪ facts).

    Facts naming a vertex that is not an object of the problem are left out of the initial
    state (a subgraph holds part of the world); a goal fact that does so raises
    :class:`ProblemError`, and so does a robot outside the graph.
    """
    goal_facts = check_facts(goal, domain, where="goal")
    init_facts = check_facts(facts, domain, where="facts")
    abstract = ground is not None
    objects = {v.id: domain.pddl_type(v.type, abstract=abstract) for v in graph}
    known = objects.keys() | domain.constants.keys()
    init = set(psi_o(graph, domain))
    costs = edge_costs(graph, domain)  # over the graph's own vertices
    lifted_costs: dict[Fact, int] = {}
    if ground is None:
        if robot not in objects:
            raise ProblemError(f"robot place {robot!r} is not a vertex of the graph")
        robot_here = robot
        base = {*init_facts, Fact(domain.robot_at, (robot,))}
    else:
        sa = ground if isinstance(ground, StateAbstraction) else psi_a(ground, domain)
        if robot not in sa.abstraction.lower:
            raise ProblemError(f"robot place {robot!r} is not a vertex of the ground level")
        up = sa.kappa(robot)
        if up is None or up not in objects:
            raise ProblemError(
                f"robot place {robot!r} abstracts to {up!r}, which is not a vertex of the graph"
            )
        robot_here = up
        lifted = {*sa.lower_state, *init_facts, Fact(domain.robot_at, (robot,))}
        base = set(abstract_state(lifted, sa))
        lifted_costs = abstract_costs(edge_costs(sa.abstraction.lower, domain), sa)
        goal_facts = tuple(up for f in goal_facts for up in abstract_state([f], sa))
    added = [f for f in base if f not in init and all(a in known for a in f.args)]
    init.update(added)
    for f in goal_facts:
        missing = [a for a in f.args if a not in known]
        if missing:
            raise ProblemError(f"goal fact {f} names {missing[0]!r}, which is not in the graph")
    for f, c in lifted_costs.items():
        if f not in costs and all(a in known for a in f.args):
            costs[f] = c
    _complete_costs(added, costs, domain)  # Ψo's own relation facts all have their edge's cost
    return PlanningProblem(
        name=pddl_base_name(name or graph.name or "problem"),
        domain=domain,
        objects=MappingProxyType(objects),
        init=frozenset(init),
        goal=tuple(dict.fromkeys(goal_facts)),
        costs=MappingProxyType(costs),
        names=NameMap(objects, reserved=domain.reserved_names),
        robot=robot_here,
    )


def _complete_costs(facts: Iterable[Fact], costs: dict[Fact, int], domain: Domain) -> None:
    """Give every weighted relation fact a cost: a relation without an edge weight (a fact
    given by hand) costs what an edge of the default weight 1.0 costs."""
    weighted = {
        g.relation: g.weight
        for g in domain.gamma.values()
        if g is not None and g.relation is not None and g.weight is not None
    }
    if not weighted:
        return
    for f in facts:
        fn = weighted.get(f.predicate)
        if fn is not None:
            key: Fact = tuple.__new__(Fact, (fn, f.args))
            if key not in costs:
                costs[key] = domain.cost_scale
