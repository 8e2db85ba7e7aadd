"""The graph-state functor Ψ = (Ψo, Ψa) of Sec. II-B.

- Γv, the vertex-param translator, is the identity on vertex ids: a fact's parameters are
  vertex ids, and PDDL-legal renaming happens only when text is written (problem.NameMap).
- Γe is the domain's mapping (:class:`~multihier.planning.domain.EdgeGamma`), and β turns one
  edge ``z`` into ``p1 = (Γe1(z) ini)``, ``p2 = (Γe2(z) ter)``, ``p3 = (Γe3(z) ini ter)``,
  each only where its name is defined.
- Ψo(G) is the union of β over the edges of G, plus the unary facts the domain gives vertices
  (a door with ``state: locked`` is ``(locked d)`` and ``(closed d)``).
- Ψa(A) is a :class:`StateAbstraction`: κ = ν on parameters, κ⁻¹ = ν⁻¹, and τ on predicate
  names. For a predicate of a *non-local* edge type (nav), τ is defined (the identity) iff some
  edge of that type is abstracted by ε, as the paper writes it; every other predicate (local
  relations such as ``at``, vertex facts, ``robot-at``) is defined and the identity. So at a
  level of one single vertex GO cannot be abstracted (Fig. 7's "N/A").

>>> from multihier.model import AnnotatedGraph, Edge, Vertex
>>> from multihier.planning.domain import builtin_domain
>>> g = AnnotatedGraph([Vertex("a"), Vertex("d", "door", annotations={"state": "closed"})],
...                    [Edge("ad", "a", "d")])
>>> sorted(str(f) for f in psi_o(g, builtin_domain("indoor")))
['(closed d)', '(nav a d)']
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Mapping
from typing import NamedTuple

from multihier.errors import MultihierError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph, Edge, Vertex
from multihier.planning.domain import Domain, EdgeGamma


class FactSyntaxError(MultihierError):
    """A text of PDDL facts that cannot be read (names the text and the problem)."""


class Fact(NamedTuple):
    """A logical predicate ``(predicate args...)``; ``args`` are vertex ids (Γv)."""

    predicate: str
    args: tuple[str, ...]

    @classmethod
    def of(cls, predicate: str, *args: str) -> Fact:
        """``Fact.of("nav", "a", "b")`` is ``Fact("nav", ("a", "b"))``."""
        return cls(predicate, tuple(args))

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"


def gamma_v(vertex_id: str) -> str:
    """Γv: the parameter that stands for a vertex — its id."""
    return vertex_id


def beta(edge: Edge, domain: Domain) -> frozenset[Fact]:
    """β(z): the facts of one edge, ``{p1, p2, p3}`` where Γe1, Γe2, Γe3 are defined."""
    g = domain.edge_gamma(edge.type)
    if g is None:
        return frozenset()
    ini, ter = gamma_v(edge.ini), gamma_v(edge.ter)
    out = []
    if g.ini is not None:
        out.append(Fact(g.ini, (ini,)))
    if g.ter is not None:
        out.append(Fact(g.ter, (ter,)))
    if g.relation is not None:
        out.append(Fact(g.relation, (ini, ter)))
    return frozenset(out)


def vertex_facts(vertex: Vertex, domain: Domain) -> frozenset[Fact]:
    """The unary facts the domain's vertex rules give ``vertex`` (its type, annotations)."""
    out: set[Fact] = set()
    for rule in domain.vertex_rules:
        if rule.applies(vertex.type, vertex.annotations):
            out.update(Fact(p, (gamma_v(vertex.id),)) for p in rule.facts)
    return frozenset(out)


def psi_o(graph: AnnotatedGraph, domain: Domain) -> frozenset[Fact]:
    """Ψo(G): ⋃ β(z) over the edges of G, plus every vertex's facts."""
    out: set[Fact] = set()
    add = out.add
    make = tuple.__new__  # β inlined, one Γe look-up per edge type: Ψo runs on large graphs
    gammas: dict[str, EdgeGamma | None] = {}
    for e in graph.edges.values():
        if e.type not in gammas:
            gammas[e.type] = domain.edge_gamma(e.type)
        g = gammas[e.type]
        if g is None:
            continue
        if g.ini is not None:
            add(make(Fact, (g.ini, (e.ini,))))
        if g.ter is not None:
            add(make(Fact, (g.ter, (e.ter,))))
        if g.relation is not None:
            add(make(Fact, (g.relation, (e.ini, e.ter))))
    if domain.vertex_rules:
        for v in graph:
            out |= vertex_facts(v, domain)
    return frozenset(out)


def edge_costs(graph: AnnotatedGraph, domain: Domain) -> dict[Fact, int]:
    """The numeric part of Ψo: ``(weight-function ini ter) -> cost`` for every edge whose type
    carries a weight, the weight scaled by the domain's ``cost_scale`` and rounded to an
    integer (the least one where parallel edges differ)."""
    out: dict[Fact, int] = {}
    scale = domain.cost_scale
    weights: dict[str, str | None] = {}
    for e in graph.edges.values():
        if e.type not in weights:
            g = domain.edge_gamma(e.type)
            weights[e.type] = None if g is None else g.weight
        fn = weights[e.type]
        if fn is None:
            continue
        key: Fact = tuple.__new__(Fact, (fn, (e.ini, e.ter)))
        cost = round(e.weight * scale)
        if cost < out.get(key, cost + 1):
            out[key] = cost
    return out


class StateAbstraction:
    """Ψa(A) = (Ψo(G), Ψo(H), τ, κ) for an abstraction A = (G, H, ν, ε)."""

    def __init__(self, abstraction: Abstraction, domain: Domain) -> None:
        self._a = abstraction
        self._domain = domain

    @property
    def abstraction(self) -> Abstraction:
        return self._a

    @property
    def domain(self) -> Domain:
        return self._domain

    @functools.cached_property
    def lower_state(self) -> frozenset[Fact]:
        """Ψo(G)."""
        return psi_o(self._a.lower, self._domain)

    @functools.cached_property
    def upper_state(self) -> frozenset[Fact]:
        """Ψo(H)."""
        return psi_o(self._a.upper, self._domain)

    def kappa(self, param: str) -> str | None:
        """κ(Γv(a)) = Γv(ν(a)); None where ν is undefined."""
        return self._a.supervertex(param)

    def kappa_inverse(self, param: str) -> frozenset[str]:
        """κ⁻¹ = ν⁻¹: the parameters one level down that ``param`` stands for."""
        return self._a.subvertices(param)

    def tau(self, predicate: str) -> str | None:
        """τ(predicate): the identity where defined; None for a predicate the domain does not
        declare and for one of a non-local edge type none of whose edges ε abstracts."""
        return predicate if predicate in self._tau_defined else None

    @functools.cached_property
    def non_local_predicates(self) -> frozenset[str]:
        """The predicates of the non-local edge types met in G (mapped or by default)."""
        out = set(self._domain.non_local_predicates)
        for t in self._edge_types:
            g = self._domain.edge_gamma(t)
            if g is not None and not g.local:
                out |= g.predicates
        return frozenset(out - self._local_predicates)

    @functools.cached_property
    def _local_predicates(self) -> frozenset[str]:
        out: set[str] = {self._domain.robot_at}
        for g in self._domain.gamma.values():
            if g is not None and g.local:
                out |= g.predicates
        for rule in self._domain.vertex_rules:
            out.update(rule.facts)
        return frozenset(out)

    @functools.cached_property
    def _edge_types(self) -> frozenset[str]:
        return frozenset(e.type for e in self._a.lower.edges.values())

    @functools.cached_property
    def _tau_defined(self) -> frozenset[str]:
        lower = self._a.lower.edges
        abstracted_types = {lower[z].type for z in self._a.epsilon}
        kept: set[str] = set()
        for t in abstracted_types:
            g = self._domain.edge_gamma(t)
            if g is not None:
                kept |= g.predicates
        undefined = self.non_local_predicates - kept
        return frozenset(p for p in self._domain.predicates if p not in undefined)

    def abstract(self, facts: Iterable[Fact]) -> frozenset[Fact]:
        """The facts mapped through τ and κ (see :func:`abstract_state`)."""
        return abstract_state(facts, self)

    def __repr__(self) -> str:
        return f"<StateAbstraction of {self._a!r} in domain {self._domain.name!r}>"


def psi_a(abstraction: Abstraction, domain: Domain) -> StateAbstraction:
    """Ψa(A): the state abstraction that follows the graph abstraction ``abstraction``."""
    return StateAbstraction(abstraction, domain)


def abstract_state(facts: Iterable[Fact], state_abstraction: StateAbstraction) -> frozenset[Fact]:
    """The facts one level up: each fact mapped through τ (its name) and κ (its parameters);
    dropped where either is undefined, and dropped when it is of a non-local predicate and
    its parameters collapse (``(nav a b)`` with a, b in one supervertex)."""
    sa = state_abstraction
    non_local = sa.non_local_predicates
    out: set[Fact] = set()
    for f in facts:
        p = sa.tau(f.predicate)
        if p is None:
            continue
        args = tuple(sa.kappa(a) for a in f.args)
        if any(a is None for a in args):
            continue
        up = Fact(p, tuple(a for a in args if a is not None))
        if p in non_local and len(set(up.args)) < len(set(f.args)):
            continue  # (nav a b) inside one supervertex is no relation between two symbols
        out.add(up)
    return frozenset(out)


def abstract_costs(
    costs: Mapping[Fact, int], state_abstraction: StateAbstraction
) -> dict[Fact, int]:
    """Numeric facts one level up: parameters mapped through κ (dropped where undefined, and
    where they collapse for the weight of a non-local relation); where several meet, the least
    cost."""
    sa = state_abstraction
    non_local = {
        g.weight
        for g in sa.domain.gamma.values()
        if g is not None and g.weight is not None and not g.local
    }
    out: dict[Fact, int] = {}
    for f, cost in costs.items():
        args = tuple(sa.kappa(a) for a in f.args)
        if any(a is None for a in args):
            continue
        up = Fact(f.predicate, tuple(a for a in args if a is not None))
        if f.predicate in non_local and len(set(up.args)) < len(set(f.args)):
            continue
        if cost < out.get(up, cost + 1):
            out[up] = cost
    return out


# -- facts as text ------------------------------------------------------------------------------

_TOKEN = re.compile(r'\s*(?:(\()|(\))|"([^"]*)"|([^\s()"]+))')


def parse_facts(text: str, *, where: str = "facts") -> tuple[Fact, ...]:
    """The facts written in ``text``: ``(p a b) (q c)``, optionally inside ``(and ...)``.

    An argument with spaces may be double-quoted (``(robot-at "Sam's Office")``). Raises
    :class:`FactSyntaxError` naming ``where`` for unbalanced parentheses, nesting beyond one
    level, an empty fact, or text outside parentheses.
    """
    tokens = _tokens(text, where)
    out: list[Fact] = []
    i = 0
    depth_and = False
    while i < len(tokens):
        kind, value = tokens[i]
        if kind == ")" and depth_and:
            depth_and = False
            i += 1
            continue
        if kind != "(":
            raise FactSyntaxError(f"{where}: expected '(' but found {value!r} in {text!r}")
        if (
            not depth_and
            and i + 2 < len(tokens)
            and tokens[i + 1] == ("word", "and")
            and tokens[i + 2][0] == "("
        ):
            depth_and = True
            i += 2
            continue
        j = i + 1
        words: list[str] = []
        while j < len(tokens) and tokens[j][0] in ("word", "quoted"):
            words.append(tokens[j][1])
            j += 1
        if j >= len(tokens) or tokens[j][0] != ")":
            raise FactSyntaxError(f"{where}: unbalanced or nested parentheses in {text!r}")
        if not words or tokens[i + 1][0] == "quoted":
            raise FactSyntaxError(f"{where}: a fact needs a predicate name in {text!r}")
        out.append(Fact(words[0].lower(), tuple(words[1:])))
        i = j + 1
    if depth_and:
        raise FactSyntaxError(f"{where}: unbalanced parentheses in {text!r}")
    return tuple(out)


def _tokens(text: str, where: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None:
            raise FactSyntaxError(f"{where}: unreadable text at {text[pos:]!r}")
        if m.group(1):
            out.append(("(", "("))
        elif m.group(2):
            out.append((")", ")"))
        elif m.group(3) is not None:
            out.append(("quoted", m.group(3)))
        else:
            out.append(("word", m.group(4)))
        pos = m.end()
    return out
