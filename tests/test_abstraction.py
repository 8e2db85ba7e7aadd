"""Abstractions (G, H, ν, ε): constraints (1), refining functions, the category laws (2)-(4)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from multihier.errors import AbstractionError, MultihierError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Vertex
from strategies import (
    PROPERTY,
    abstractions,
    chain_over,
    chains,
    graphs,
    grouping_abstractions,
    groupings,
)

# -- helpers ---------------------------------------------------------------------------------


def _square() -> AnnotatedGraph:
    """a -> b -> c -> d -> a, plus a parallel typed edge a -> b."""
    return AnnotatedGraph(
        [
            Vertex("a", "place", position=(0, 0)),
            Vertex("b", "place", position=(2, 0)),
            Vertex("c", "door", position=(2, 2)),
            Vertex("d", "place"),
        ],
        [
            Edge("ab", "a", "b", weight=3),
            Edge("ab2", "a", "b", "in", 1),
            Edge("bc", "b", "c", weight=5),
            Edge("bc2", "b", "c", weight=2),
            Edge("cd", "c", "d"),
            Edge("da", "d", "a", weight=4),
        ],
        name="square",
    )


def _with_extra(upper: AnnotatedGraph, vertices: list[Vertex], edges: list[Edge]) -> AnnotatedGraph:
    """``upper`` plus some vertices and edges."""
    return AnnotatedGraph(
        [*upper.vertices.values(), *vertices], [*upper.edges.values(), *edges], name=upper.name
    )


def _revalidated(a: Abstraction) -> Abstraction:
    """``a`` rebuilt through the checking constructor (raises if it breaks (1))."""
    return Abstraction(a.lower, a.upper, a.nu, a.epsilon)


def _crossing(a: Abstraction) -> list[str]:
    """Edges of ℓ⁻(a) whose ends have two different supervertices."""
    out = []
    for z, e in a.lower.edges.items():
        ni, nt = a.supervertex(e.ini), a.supervertex(e.ter)
        if ni is not None and nt is not None and ni != nt:
            out.append(z)
    return out


# -- from_grouping ---------------------------------------------------------------------------


def test_from_grouping_derives_supervertices_and_superedges() -> None:
    g = _square()
    a = Abstraction.from_grouping(
        g,
        {"X": ["a", "b"], "Y": ["c"], "Z": ["d"]},
        labels={"X": "west wing"},
        annotations={"Y": {"floor": 1}},
        name="rooms",
    )
    h = a.upper
    assert h.name == "rooms"
    assert dict(a.nu) == {"a": "X", "b": "X", "c": "Y", "d": "Z"}
    # types: shared type kept, otherwise "region"; positions: mean when all have one
    assert h.vertex("X").type == "place"
    assert h.vertex("X").position == (1.0, 0.0)
    assert h.vertex("X").label == "west wing"
    assert h.vertex("Y").type == "door"
    assert h.vertex("Y").annotations == {"floor": 1}
    assert h.vertex("Z").position is None
    # edges inside X stay unabstracted; parallel crossing edges share a superedge of least weight
    assert a.superedge("ab") is None
    assert a.superedge("ab2") is None
    assert a.superedge("bc") == a.superedge("bc2") == "nav:X>Y"
    assert h.edge("nav:X>Y").weight == 2.0
    assert (h.edge("nav:X>Y").ini, h.edge("nav:X>Y").ter) == ("X", "Y")
    assert set(h.edges) == {"nav:X>Y", "nav:Y>Z", "nav:Z>X"}
    assert a.subedges("nav:X>Y") == frozenset({"bc", "bc2"})
    assert a.is_complete()
    assert a.is_covered()


def test_from_grouping_keeps_one_superedge_per_type() -> None:
    g = _square()
    a = Abstraction.from_grouping(g, {"A": ["a"], "B": ["b", "c", "d"]})
    assert a.superedge("ab") == "nav:A>B"
    assert a.superedge("ab2") == "in:A>B"
    assert a.upper.edge("in:A>B").type == "in"
    assert a.superedge("da") == "nav:B>A"


def test_from_grouping_mixed_types_give_region_unless_given() -> None:
    g = _square()
    a = Abstraction.from_grouping(g, {"A": ["a", "c"], "B": ["b", "d"]}, types={"B": "wing"})
    assert a.upper.vertex("A").type == "region"
    assert a.upper.vertex("B").type == "wing"


def test_from_grouping_refuses_unknown_and_doubly_grouped_members() -> None:
    g = _square()
    with pytest.raises(AbstractionError, match=r"group 'X' names 'q', which is no vertex"):
        Abstraction.from_grouping(g, {"X": ["a", "q"]})
    with pytest.raises(AbstractionError, match=r"vertex 'b' lies in two groups.*'X' and 'Y'"):
        Abstraction.from_grouping(g, {"X": ["a", "b"], "Y": ["b", "c"]})
    with pytest.raises(AbstractionError, match=r"group 'X' names vertex 'a' twice"):
        Abstraction.from_grouping(g, {"X": ["a", "a"]})


def test_from_grouping_partial_grouping_is_incomplete_and_empty_group_uncovered() -> None:
    g = _square()
    a = Abstraction.from_grouping(g, {"X": ["a", "b"], "Y": ["c"], "E": []})
    assert a.unabstracted_vertices() == ["d"]
    assert not a.is_complete()
    assert a.uncovered_vertices() == ["E"]
    assert not a.is_covered()
    assert a.superedge("cd") is None  # its end d has no supervertex
    assert a.unabstracted_crossing_edges() == []


def test_from_grouping_keeps_superedge_ids_apart_when_ids_hold_separators() -> None:
    # type "nav", supervertices "p>q" -> "r" and "p" -> "q>r" both spell "nav:p>q>r"
    g = AnnotatedGraph([Vertex(x) for x in "abcd"], [Edge("ab", "a", "b"), Edge("cd", "c", "d")])
    a = Abstraction.from_grouping(g, {"p>q": ["a"], "r": ["b"], "p": ["c"], "q>r": ["d"]})
    y1, y2 = a.superedge("ab"), a.superedge("cd")
    assert y1 is not None
    assert y2 is not None
    assert y1 != y2
    assert a.upper.edge(y1).ends == ("p>q", "r")
    assert a.upper.edge(y2).ends == ("p", "q>r")


@PROPERTY
@given(graphs(), st.data())
def test_from_grouping_satisfies_constraints_1(g: AnnotatedGraph, data: st.DataObject) -> None:
    groups = data.draw(groupings(g, total=data.draw(st.booleans()), allow_empty=True))
    a = Abstraction.from_grouping(g, groups)
    assert _revalidated(a) == a
    for sup, members in groups.items():
        assert a.subvertices(sup) == frozenset(members)
    # ε is defined exactly on the crossing edges
    assert sorted(a.epsilon) == sorted(_crossing(a))
    assert a.unabstracted_crossing_edges() == []
    assert a.uncovered_edges() == []


# -- the checking constructor: constraints (1) and membership --------------------------------


def test_constructor_refuses_mappings_outside_the_graphs() -> None:
    g = _square()
    h = AnnotatedGraph([Vertex("X"), Vertex("Y")], [Edge("xy", "X", "Y")])
    with pytest.raises(AbstractionError, match=r"ν maps 'q', which is no vertex of the lower"):
        Abstraction(g, h, {"q": "X"}, {})
    with pytest.raises(AbstractionError, match=r"ν maps vertex 'a' to 'Q', which is no vertex"):
        Abstraction(g, h, {"a": "Q"}, {})
    with pytest.raises(AbstractionError, match=r"ε maps 'zz', which is no edge of the lower"):
        Abstraction(g, h, {"a": "X", "b": "Y"}, {"zz": "xy"})
    with pytest.raises(AbstractionError, match=r"ε maps edge 'ab' to 'yy', which is no edge"):
        Abstraction(g, h, {"a": "X", "b": "Y"}, {"ab": "yy"})
    assert issubclass(AbstractionError, MultihierError)


def test_fig2_edges_inside_a_supervertex_or_with_an_unabstracted_end() -> None:
    g = _square()
    h = AnnotatedGraph([Vertex("X"), Vertex("Y")], [Edge("xy", "X", "Y"), Edge("yx", "Y", "X")])
    nu = {"a": "X", "b": "X", "c": "Y"}
    a = Abstraction(g, h, nu, {"bc": "xy"})
    assert a.superedge("bc") == "xy"
    with pytest.raises(AbstractionError, match=r"edge 'ab' .*constraint 1b"):
        Abstraction(g, h, nu, {"ab": "xy"})
    with pytest.raises(AbstractionError, match=r"edge 'cd' .*end 'd' .*constraint 1a"):
        Abstraction(g, h, nu, {"cd": "yx"})
    with pytest.raises(AbstractionError, match=r"edge 'bc' .*'yx' .*constraint 1c"):
        Abstraction(g, h, nu, {"bc": "yx"})


def _complete_with_crossing_edge() -> st.SearchStrategy[Abstraction]:
    """Complete covered abstractions of connected graphs with two groups at least."""
    return graphs(min_vertices=2, connected=True).flatmap(
        lambda g: grouping_abstractions(g, min_groups=2)
    )


@PROPERTY
@given(_complete_with_crossing_edge(), st.data())
def test_superedge_with_disagreeing_ends_is_refused(a: Abstraction, data: st.DataObject) -> None:
    z = data.draw(st.sampled_from(sorted(a.epsilon)))
    e = a.lower.edge(z)
    right = (a.nu[e.ini], a.nu[e.ter])
    sups = sorted(a.upper.vertices)
    wrong = data.draw(
        st.sampled_from([(i, j) for i in sups for j in sups if i != j and (i, j) != right])
    )
    upper = _with_extra(a.upper, [], [Edge("bad", *wrong)])
    with pytest.raises(AbstractionError, match="constraint 1c") as info:
        Abstraction(a.lower, upper, a.nu, {**a.epsilon, z: "bad"})
    assert repr(z) in str(info.value)
    assert "'bad'" in str(info.value)
    # the extra superedge alone breaks nothing: it is only uncovered
    assert Abstraction(a.lower, upper, a.nu, a.epsilon).uncovered_edges() == ["bad"]


@PROPERTY
@given(graphs(min_vertices=2, connected=True), st.data())
def test_edge_inside_one_supervertex_cannot_be_abstracted(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    z = data.draw(st.sampled_from(sorted(g.edges)))
    e = g.edge(z)
    groups = data.draw(groupings(g))
    home = next(s for s, members in groups.items() if e.ini in members)
    for members in groups.values():
        if e.ter in members:
            members.remove(e.ter)
    groups[home].append(e.ter)
    a = Abstraction.from_grouping(g, groups)
    assert a.superedge(z) is None
    upper = _with_extra(a.upper, [Vertex("elsewhere")], [Edge("bad", home, "elsewhere")])
    with pytest.raises(AbstractionError, match="constraint 1b") as info:
        Abstraction(g, upper, a.nu, {**a.epsilon, z: "bad"})
    assert repr(z) in str(info.value)
    assert repr(home) in str(info.value)


@PROPERTY
@given(_complete_with_crossing_edge(), st.data())
def test_edge_with_an_unabstracted_end_cannot_be_abstracted(
    a: Abstraction, data: st.DataObject
) -> None:
    z = data.draw(st.sampled_from(sorted(a.epsilon)))
    e = a.lower.edge(z)
    end = data.draw(st.sampled_from(e.ends))
    nu = {v: b for v, b in a.nu.items() if v != end}
    # keep ε only where the broken end is not involved, except for z itself
    eps = {y: s for y, s in a.epsilon.items() if y == z or end not in a.lower.edge(y).ends}
    with pytest.raises(AbstractionError, match="constraint 1a") as info:
        Abstraction(a.lower, a.upper, nu, eps)
    assert repr(z) in str(info.value)
    assert repr(end) in str(info.value)
    del eps[z]
    assert Abstraction(a.lower, a.upper, nu, eps).supervertex(end) is None


# -- reading an abstraction ------------------------------------------------------------------


def test_nu_and_epsilon_are_read_only_views() -> None:
    a = Abstraction.from_grouping(_square(), {"X": ["a", "b"], "Y": ["c", "d"]})
    with pytest.raises(TypeError):
        a.nu["a"] = "Y"  # type: ignore[index]
    with pytest.raises(TypeError):
        a.epsilon["ab"] = "nav:X>Y"  # type: ignore[index]
    assert a.supervertex("zz") is None
    assert a.superedge("zz") is None
    assert a.subvertices("zz") == frozenset()
    assert a.subedges("zz") == frozenset()
    assert a.lower is not a.upper


@PROPERTY
@given(graphs().flatmap(abstractions))
def test_refining_functions_invert_nu_and_epsilon(a: Abstraction) -> None:
    for v, b in a.nu.items():
        assert v in a.subvertices(b)
    for z, y in a.epsilon.items():
        assert z in a.subedges(y)
    for b in a.upper.vertices:
        assert all(a.supervertex(v) == b for v in a.subvertices(b))
    for y in a.upper.edges:
        assert all(a.superedge(z) == y for z in a.subedges(y))
    refined = [v for b in a.upper.vertices for v in a.subvertices(b)]
    assert sorted(refined) == sorted(a.nu)
    refined_edges = [z for y in a.upper.edges for z in a.subedges(y)]
    assert sorted(refined_edges) == sorted(a.epsilon)


@PROPERTY
@given(graphs().flatmap(abstractions))
def test_complete_and_covered_mean_what_they_say(a: Abstraction) -> None:
    unmapped = [v for v in a.lower.vertices if v not in a.nu]
    unabstracted = [z for z in _crossing(a) if z not in a.epsilon]
    image_v, image_e = set(a.nu.values()), set(a.epsilon.values())
    assert a.unabstracted_vertices() == unmapped
    assert a.unabstracted_crossing_edges() == unabstracted
    assert a.uncovered_vertices() == [b for b in a.upper.vertices if b not in image_v]
    assert a.uncovered_edges() == [y for y in a.upper.edges if y not in image_e]
    assert a.is_complete() == (not unmapped and not unabstracted)
    assert a.is_covered() == (image_v == set(a.upper.vertices) and image_e == set(a.upper.edges))


# -- identity and composition (2)-(4) --------------------------------------------------------


@PROPERTY
@given(graphs())
def test_identity_is_complete_covered_and_the_identity(g: AnnotatedGraph) -> None:
    i = Abstraction.identity(g)
    assert i.lower is g
    assert i.upper is g
    assert all(i.supervertex(v) == v for v in g.vertices)
    assert all(i.superedge(z) == z for z in g.edges)
    assert i.is_covered()
    assert i.is_complete()
    assert len(i.epsilon) == len(g.edges)  # graphs have no loops, so ε can be total here
    assert _revalidated(i) == i


@PROPERTY
@given(graphs().flatmap(abstractions))
def test_identities_are_neutral_on_both_sides(a: Abstraction) -> None:
    assert a @ Abstraction.identity(a.lower) == a
    assert Abstraction.identity(a.upper) @ a == a
    assert a.compose(Abstraction.identity(a.lower)) == a


@PROPERTY
@given(chains(min_length=3, max_length=3))
def test_composition_is_associative(chain: list[Abstraction]) -> None:
    a1, a2, a3 = chain
    left = (a3 @ a2) @ a1
    right = a3 @ (a2 @ a1)
    assert left == right
    assert left.lower is a1.lower
    assert left.upper is a3.upper


@PROPERTY
@given(chains(min_length=2, max_length=2))
def test_composition_composes_the_functions(chain: list[Abstraction]) -> None:
    a1, a2 = chain
    c = a2 @ a1
    assert c.lower is a1.lower
    assert c.upper is a2.upper
    for v in a1.lower.vertices:
        b = a1.supervertex(v)
        assert c.supervertex(v) == (None if b is None else a2.supervertex(b))
    for z in a1.lower.edges:
        y = a1.superedge(z)
        assert c.superedge(z) == (None if y is None else a2.superedge(y))
    assert _revalidated(c) == c  # the composite satisfies (1)


@PROPERTY
@given(chains(min_length=2, max_length=4, complete_covered=True))
def test_composition_of_complete_covered_is_complete_covered(chain: list[Abstraction]) -> None:
    composite = chain[0]
    for a in chain[1:]:
        assert a.is_complete()
        assert a.is_covered()
        composite = a @ composite
        assert composite.is_complete()
        assert composite.is_covered()
    assert composite.lower is chain[0].lower
    assert composite.upper is chain[-1].upper


@PROPERTY
@given(graphs(), st.data())
def test_composing_abstractions_that_do_not_meet_is_refused(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    a1 = data.draw(abstractions(g, prefix="p."))
    a2 = data.draw(abstractions(g, prefix="q."))  # ℓ⁻(a2) = G ≠ ℓ⁺(a1)
    assert a1.upper != a2.lower
    with pytest.raises(AbstractionError, match=r"composition A2 • A1 is undefined"):
        a2 @ a1
    with pytest.raises(AbstractionError):
        a1.compose(a1)


def test_composition_meets_graphs_equal_by_value() -> None:
    a1 = Abstraction.from_grouping(_square(), {"X": ["a", "b"], "Y": ["c", "d"]})
    copy = AnnotatedGraph(a1.upper.vertices.values(), a1.upper.edges.values(), name="copy")
    a2 = Abstraction.from_grouping(copy, {"T": ["X", "Y"]})
    c = a2 @ a1
    assert dict(c.nu) == dict.fromkeys("abcd", "T")
    assert dict(c.epsilon) == {}
    assert c.is_complete()
    assert c.is_covered()


@PROPERTY
@given(graphs(), st.data())
def test_equal_abstractions_hash_alike(g: AnnotatedGraph, data: st.DataObject) -> None:
    chain = data.draw(chain_over(g, min_length=1, max_length=1))
    a = chain[0]
    b = _revalidated(a)
    assert a == b
    assert hash(a) == hash(b)
    assert a != Abstraction.identity(g)
