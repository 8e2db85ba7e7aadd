"""The graph-state functor Ψ: β, Ψo, and Ψa (κ, τ, abstract states)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multihier.model import Abstraction, AnnotatedGraph, Edge, Vertex
from multihier.planning.domain import Domain, builtin_domain, domain_from_text
from multihier.planning.state import (
    Fact,
    FactSyntaxError,
    abstract_costs,
    abstract_state,
    beta,
    edge_costs,
    gamma_v,
    parse_facts,
    psi_a,
    psi_o,
    vertex_facts,
)

F = Fact.of

PAPER = """
(define (domain paper)
  (:requirements :strips :typing)
  (:predicates (location ?a) (navigable ?a ?b) (robot-at ?a) (sees ?a ?b))
  (:action go :parameters (?a ?b)
    :precondition (and (robot-at ?a) (navigable ?a ?b))
    :effect (and (not (robot-at ?a)) (robot-at ?b))))
"""


def _paper_domain(mapping: str) -> Domain:
    return domain_from_text(PAPER, mapping, source="paper")


def _nav(a: str, b: str, w: float = 1.0) -> list[Edge]:
    return [Edge(f"{a}->{b}", a, b, "nav", w), Edge(f"{b}->{a}", b, a, "nav", w)]


def _rooms() -> AnnotatedGraph:
    """Corridor c1 - c2; room A (door dA closed, place a) off c1; room B (door dB locked, place
    b) off c2; Peter at a holds k1; a key box at c2 holds k2; k1 opens dB."""
    vertices = [
        Vertex("c1"),
        Vertex("c2"),
        Vertex("dA", "door", annotations={"state": "closed"}),
        Vertex("a"),
        Vertex("dB", "door", annotations={"state": "locked"}),
        Vertex("b"),
        Vertex("dC", "door", annotations={"state": "open"}),
        Vertex("peter", "person"),
        Vertex("k1", "key"),
        Vertex("box", "keybox"),
        Vertex("k2", "key"),
    ]
    edges = [
        *_nav("c1", "c2", 4.0),
        *_nav("c1", "dA", 1.0),
        *_nav("dA", "a", 1.5),
        *_nav("c2", "dB", 1.0),
        *_nav("dB", "b", 1.25),
        *_nav("c2", "dC", 2.0),
        Edge("p-at", "peter", "a", "at", 0.0),
        Edge("p-k1", "peter", "k1", "holds", 0.0),
        Edge("box-at", "box", "c2", "at", 0.0),
        Edge("k2-in", "k2", "box", "in", 0.0),
        Edge("k1-dB", "k1", "dB", "opens", 0.0),
    ]
    return AnnotatedGraph(vertices, edges, name="rooms")


def test_psi_o_on_a_hand_built_graph_fact_by_fact() -> None:
    facts = psi_o(_rooms(), builtin_domain("indoor"))
    nav_pairs = [("c1", "c2"), ("c1", "dA"), ("dA", "a"), ("c2", "dB"), ("dB", "b"), ("c2", "dC")]
    expected = {F("nav", x, y) for x, y in nav_pairs} | {F("nav", y, x) for x, y in nav_pairs}
    expected |= {
        F("closed", "dA"),
        F("locked", "dB"),
        F("closed", "dB"),
        F("at", "peter", "a"),
        F("holds", "peter", "k1"),
        F("at", "box", "c2"),
        F("in", "k2", "box"),
        F("opens", "k1", "dB"),
    }
    assert facts == expected


def test_beta_gives_p1_p2_p3_as_in_the_paper() -> None:
    d = _paper_domain("edges: {nav: {ini: location, ter: location, relation: navigable}}")
    w = Edge("w", "my desk", "my office's door")
    assert beta(w, d) == {
        F("location", "my desk"),
        F("location", "my office's door"),
        F("navigable", "my desk", "my office's door"),
    }
    only_ter = _paper_domain("edges: {nav: {ter: location, relation: navigable}}")
    assert beta(w, only_ter) == {
        F("location", "my office's door"),
        F("navigable", "my desk", "my office's door"),
    }
    assert beta(Edge("s", "x", "y", "sees"), d) == {F("sees", "x", "y")}  # default Γe
    assert beta(Edge("s", "x", "y", "smells"), d) == frozenset()  # Γe undefined
    assert gamma_v("my desk") == "my desk"


def test_psi_o_is_the_union_of_beta_and_the_vertex_facts() -> None:
    g = _rooms()
    d = builtin_domain("indoor")
    union: set[Fact] = set()
    for e in g.edges.values():
        union |= beta(e, d)
    for v in g:
        union |= vertex_facts(v, d)
    assert psi_o(g, d) == union
    assert vertex_facts(g.vertex("dC"), d) == frozenset()
    assert vertex_facts(g.vertex("dB"), d) == {F("locked", "dB"), F("closed", "dB")}


def test_edge_costs_are_scaled_rounded_integers_least_of_parallel_edges() -> None:
    g = AnnotatedGraph(
        [Vertex("a"), Vertex("b")],
        [Edge("1", "a", "b", "nav", 1.234), Edge("2", "a", "b", "nav", 0.5), Edge("3", "b", "a")],
    )
    costs = edge_costs(g, builtin_domain("indoor"))
    assert costs == {F("dist", "a", "b"): 50, F("dist", "b", "a"): 100}
    assert all(isinstance(c, int) for c in costs.values())


def _two_and_one_levels(g: AnnotatedGraph) -> tuple[Abstraction, Abstraction]:
    two = Abstraction.from_grouping(
        g, {"west": ["c1", "dA", "a", "peter", "k1"], "east": ["c2", "dB", "b", "dC", "box", "k2"]}
    )
    one = Abstraction.from_grouping(two.upper, {"all": ["west", "east"]})
    return two, one


def test_tau_and_kappa_go_abstractable_at_two_vertices_not_at_one() -> None:
    g = _rooms()
    d = builtin_domain("indoor")
    two, one = _two_and_one_levels(g)
    sa2, sa1 = psi_a(two, d), psi_a(one, d)
    assert sa2.kappa("a") == "west"
    assert sa2.kappa("nowhere") is None
    assert sa2.kappa_inverse("west") == {"c1", "dA", "a", "peter", "k1"}
    assert sa2.tau("nav") == "nav"
    assert sa1.tau("nav") is None  # no nav edge is abstracted inside a single vertex
    for p in ("at", "holds", "in", "opens", "closed", "locked", "robot-at", "holding"):
        assert sa2.tau(p) == p
        assert sa1.tau(p) == p
    assert sa1.tau("no-such-predicate") is None
    go, ask = d.operator("go"), d.operator("ask")
    assert all(sa2.tau(p) is not None for p in go.predicates)
    assert any(sa1.tau(p) is None for p in go.predicates)
    assert all(sa1.tau(p) is not None for p in ask.predicates)
    # the composed abstraction from the ground to the single vertex behaves the same
    sa01 = psi_a(one @ two, d)
    assert sa01.tau("nav") is None
    assert sa01.kappa("k2") == "all"


def test_abstract_state_maps_through_kappa_and_tau_and_drops_collapsed_nav() -> None:
    g = _rooms()
    d = builtin_domain("indoor")
    two, one = _two_and_one_levels(g)
    ground = psi_o(g, d) | {F("robot-at", "c1")}
    up = abstract_state(ground, psi_a(two, d))
    assert up == {
        F("nav", "west", "east"),
        F("nav", "east", "west"),
        F("closed", "west"),
        F("closed", "east"),
        F("locked", "east"),
        F("at", "west", "west"),
        F("holds", "west", "west"),
        F("at", "east", "east"),
        F("in", "east", "east"),
        F("opens", "west", "east"),
        F("robot-at", "west"),
    }
    top = abstract_state(up, psi_a(one, d))
    assert F("nav", "all", "all") not in top
    assert F("at", "all", "all") in top  # local relations keep collapsing parameters
    assert F("robot-at", "all") in top
    assert psi_a(two, d).abstract(ground) == up


def test_abstract_state_drops_facts_where_kappa_is_undefined() -> None:
    g = AnnotatedGraph([Vertex("a"), Vertex("b"), Vertex("c")], [*_nav("a", "b"), *_nav("b", "c")])
    partial = Abstraction.from_grouping(g, {"X": ["a"], "Y": ["b"]})  # c has no supervertex
    d = builtin_domain("indoor")
    up = abstract_state(psi_o(g, d), psi_a(partial, d))
    assert up == {F("nav", "X", "Y"), F("nav", "Y", "X")}


def test_abstract_costs_take_the_least_cost_of_the_edges_that_meet() -> None:
    g = AnnotatedGraph(
        [Vertex("a1"), Vertex("a2"), Vertex("b")],
        [*_nav("a1", "a2", 1.0), *_nav("a1", "b", 3.0), *_nav("a2", "b", 2.0)],
    )
    a = Abstraction.from_grouping(g, {"A": ["a1", "a2"], "B": ["b"]})
    d = builtin_domain("indoor")
    assert abstract_costs(edge_costs(g, d), psi_a(a, d)) == {
        F("dist", "A", "B"): 200,
        F("dist", "B", "A"): 200,
    }


def test_identity_abstraction_leaves_the_state_unchanged() -> None:
    g = _rooms()
    d = builtin_domain("indoor")
    facts = psi_o(g, d)
    assert abstract_state(facts, psi_a(Abstraction.identity(g), d)) == facts


@st.composite
def _grouped_graphs(draw: st.DrawFn) -> tuple[AnnotatedGraph, dict[str, list[str]]]:
    n = draw(st.integers(2, 8))
    names = [f"v{i}" for i in range(n)]
    pairs = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] != p[1]),
            max_size=14,
        )
    )
    edges = [Edge(f"e{i}", names[x], names[y]) for i, (x, y) in enumerate(pairs)]
    labels = draw(st.lists(st.integers(0, 2), min_size=n, max_size=n))
    groups: dict[str, list[str]] = {}
    for v, k in zip(names, labels, strict=True):
        groups.setdefault(f"G{k}", []).append(v)
    return AnnotatedGraph([Vertex(v) for v in names], edges), groups


@settings(max_examples=60, deadline=None)
@given(_grouped_graphs())
def test_psi_a_commutes_with_psi_o_on_navigation(
    case: tuple[AnnotatedGraph, dict[str, list[str]]],
) -> None:
    """The nav facts of Ψo(H) are exactly the abstracted nav facts of Ψo(G) (Fig. 4)."""
    g, groups = case
    a = Abstraction.from_grouping(g, groups)
    d = builtin_domain("indoor")
    sa = psi_a(a, d)
    up = abstract_state(sa.lower_state, sa)
    assert {f for f in up if f.predicate == "nav"} == {
        f for f in sa.upper_state if f.predicate == "nav"
    }
    assert (sa.tau("nav") is not None) == bool(a.epsilon)


def test_fact_text() -> None:
    assert str(F("nav", "a", "b")) == "(nav a b)"
    assert F("nav", "a", "b") == Fact("nav", ("a", "b"))


@pytest.mark.parametrize(
    ("text", "facts"),
    [
        ("(robot-at desk)", [F("robot-at", "desk")]),
        ("(robot-at desk) (holding key1)", [F("robot-at", "desk"), F("holding", "key1")]),
        ("(and (robot-at d9) (holding K1))", [F("robot-at", "d9"), F("holding", "K1")]),
        ('(robot-at "Sam\'s Office")', [F("robot-at", "Sam's Office")]),
        ("  (Robot-At desk)  ", [F("robot-at", "desk")]),
        ("", []),
    ],
)
def test_parse_facts(text: str, facts: list[Fact]) -> None:
    assert list(parse_facts(text)) == facts


@pytest.mark.parametrize(
    "text", ["(robot-at", "robot-at desk", "()", "(a (b c))", "(and (a b)", '(a "b)', '("a" b)']
)
def test_parse_facts_rejects_malformed_text(text: str) -> None:
    with pytest.raises(FactSyntaxError, match=r"^goal: "):
        parse_facts(text, where="goal")


def test_the_state_abstraction_serves_action_up() -> None:
    """Ψa is what ActionUp needs: GO lifts to the two-vertex level, not to the single vertex,
    while ASK keeps its objects' symbols at both."""
    from multihier.planning.plan import Action, action_up

    d = builtin_domain("indoor")
    two, one = _two_and_one_levels(_rooms())
    table = d.operator_table()
    go = action_up(Action("go", ("c1", "c2")), psi_a(two, d), table)
    assert go == Action("go", ("west", "east"))
    assert action_up(go, psi_a(one, d), table) is None
    ask = action_up(Action("ask", ("peter", "k1", "a")), psi_a(two, d), table)
    assert ask == Action("ask", ("west", "west", "west"))
    assert action_up(ask, psi_a(one, d), table) == Action("ask", ("all", "all", "all"))
