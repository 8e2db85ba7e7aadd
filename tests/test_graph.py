"""Annotated graphs: validation, reading, components, subgraphs (Sec. II-A)."""

from __future__ import annotations

import math

import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

from multihier.errors import GraphError, MultihierError, UnknownSymbolError
from multihier.model import AnnotatedGraph, Edge, Vertex
from strategies import PROPERTY, graphs


def _line(n: int, name: str = "") -> AnnotatedGraph:
    """v0 -> v1 -> ... -> v(n-1)."""
    return AnnotatedGraph(
        [Vertex(f"v{i}") for i in range(n)],
        [Edge(f"e{i}", f"v{i}", f"v{i + 1}") for i in range(n - 1)],
        name=name,
    )


# -- refused graphs --------------------------------------------------------------------------


def test_loop_is_refused_naming_edge_and_vertex() -> None:
    with pytest.raises(GraphError, match=r"'ab'.*loop.*'a'"):
        AnnotatedGraph([Vertex("a"), Vertex("b")], [Edge("ab", "a", "a")])


def test_dangling_edge_is_refused_naming_edge_and_missing_end() -> None:
    with pytest.raises(GraphError, match=r"edge 'ax'.*dangling.*no vertex 'x'"):
        AnnotatedGraph([Vertex("a")], [Edge("ax", "a", "x")])
    with pytest.raises(GraphError, match=r"edge 'xa'.*no vertex 'x'"):
        AnnotatedGraph([Vertex("a")], [Edge("xa", "x", "a")])


def test_duplicate_vertex_id_is_refused_naming_it() -> None:
    with pytest.raises(GraphError, match="duplicate vertex id 'a'"):
        AnnotatedGraph([Vertex("a"), Vertex("b"), Vertex("a", "door")])


def test_duplicate_edge_id_is_refused_naming_it() -> None:
    with pytest.raises(GraphError, match="duplicate edge id 'e'"):
        AnnotatedGraph([Vertex("a"), Vertex("b")], [Edge("e", "a", "b"), Edge("e", "b", "a", "in")])


def test_errors_name_the_graph_when_it_has_a_name() -> None:
    with pytest.raises(GraphError, match=r"graph 'office': duplicate vertex id 'a'"):
        AnnotatedGraph([Vertex("a"), Vertex("a")], name="office")


@pytest.mark.parametrize("bad", [-1.0, -1e-9, math.nan, math.inf, -math.inf, "heavy", None])
def test_bad_weights_are_refused_naming_the_edge(bad: object) -> None:
    with pytest.raises(GraphError, match=r"edge 'e': weight must be a finite number >= 0"):
        Edge("e", "a", "b", weight=bad)  # type: ignore[arg-type]


def test_zero_and_integer_weights_are_accepted_as_floats() -> None:
    assert Edge("e", "a", "b", weight=0).weight == 0.0
    w = Edge("e", "a", "b", weight=3).weight
    assert w == 3.0
    assert isinstance(w, float)


@pytest.mark.parametrize("bad", ["", 7, None])
def test_empty_or_non_string_ids_are_refused(bad: object) -> None:
    with pytest.raises(GraphError, match="vertex id must be a non-empty string"):
        Vertex(bad)  # type: ignore[arg-type]
    with pytest.raises(GraphError, match="edge id must be a non-empty string"):
        Edge(bad, "a", "b")  # type: ignore[arg-type]


def test_non_numeric_position_is_refused_naming_the_vertex() -> None:
    with pytest.raises(GraphError, match="vertex 'a': position"):
        Vertex("a", position=("north", 1.0))  # type: ignore[arg-type]


def test_graph_errors_are_multihier_errors() -> None:
    assert issubclass(GraphError, MultihierError)


# -- elements and reading --------------------------------------------------------------------


def test_vertex_and_edge_defaults_and_name() -> None:
    v = Vertex("d1", "door", annotations={"state": "closed"}, position=(1, 2))
    assert (v.type, v.label, v.name, v.position) == ("door", None, "d1", (1.0, 2.0))
    assert Vertex("o", label="Sam's office").name == "Sam's office"
    e = Edge("e", "a", "b")
    assert (e.type, e.weight, e.ends) == ("nav", 1.0, ("a", "b"))


def test_annotations_are_frozen_copies() -> None:
    source = {"state": "open"}
    v = Vertex("d", annotations=source)
    source["state"] = "closed"
    assert v.annotations["state"] == "open"
    with pytest.raises(TypeError):
        v.annotations["state"] = "locked"  # type: ignore[index]


def test_equal_elements_hash_alike() -> None:
    a = Vertex("a", annotations={"colour": "red"})
    assert a == Vertex("a", annotations={"colour": "red"})
    assert a != Vertex("a", annotations={"colour": "blue"})
    assert len({a, Vertex("a", annotations={"colour": "red"}), Vertex("b")}) == 2
    assert len({Edge("e", "a", "b"), Edge("e", "a", "b"), Edge("f", "a", "b")}) == 2


def test_reading_a_graph() -> None:
    g = AnnotatedGraph(
        [Vertex("a", label="hall"), Vertex("b"), Vertex("c", label="hall")],
        [Edge("ab", "a", "b"), Edge("cb", "c", "b", "in"), Edge("ba", "b", "a")],
        name="g",
    )
    assert len(g) == 3
    assert "a" in g
    assert "z" not in g
    assert [v.id for v in g] == ["a", "b", "c"]
    assert g.vertex("b").id == "b"
    assert g.edge("cb").type == "in"
    assert [e.id for e in g.out_edges("b")] == ["ba"]
    assert sorted(e.id for e in g.in_edges("b")) == ["ab", "cb"]
    assert g.neighbours("b") == frozenset({"a", "c"})
    assert g.with_label("hall") == ("a", "c")
    with pytest.raises(UnknownSymbolError, match="'z'"):
        g.vertex("z")
    with pytest.raises(UnknownSymbolError, match="'zz'"):
        g.edge("zz")
    with pytest.raises(UnknownSymbolError):
        g.out_edges("z")


def test_graph_is_read_only() -> None:
    g = _line(2)
    with pytest.raises(TypeError):
        g.vertices["x"] = Vertex("x")  # type: ignore[index]
    with pytest.raises(TypeError):
        g.edges["x"] = Edge("x", "v0", "v1")  # type: ignore[index]


def test_parallel_edges_are_allowed() -> None:
    g = AnnotatedGraph(
        [Vertex("a"), Vertex("b")], [Edge("e1", "a", "b"), Edge("e2", "a", "b", "in")]
    )
    assert [e.id for e in g.out_edges("a")] == ["e1", "e2"]


def test_equality_is_by_value_and_ignores_the_name() -> None:
    assert _line(3, "x") == _line(3, "y")
    assert hash(_line(3, "x")) == hash(_line(3, "y"))
    assert _line(3) != _line(4)
    weighted = AnnotatedGraph(
        [Vertex("v0"), Vertex("v1"), Vertex("v2")],
        [Edge("e0", "v0", "v1", weight=2), Edge("e1", "v1", "v2")],
    )
    assert weighted != _line(3)


# -- components and connectivity ------------------------------------------------------------


def test_components_largest_first_ignoring_direction() -> None:
    g = AnnotatedGraph(
        [Vertex(x) for x in "abcdef"],
        [Edge("ba", "b", "a"), Edge("bc", "b", "c"), Edge("ed", "e", "d")],
    )
    assert g.components() == [frozenset("abc"), frozenset("de"), frozenset("f")]
    assert not g.is_connected()


def test_components_ties_are_ordered_by_smallest_id() -> None:
    g = AnnotatedGraph([Vertex("z"), Vertex("b"), Vertex("m")])
    assert g.components() == [frozenset("b"), frozenset("m"), frozenset("z")]


def test_is_connected() -> None:
    assert _line(5).is_connected()
    assert AnnotatedGraph([Vertex("a")]).is_connected()
    assert not AnnotatedGraph([]).is_connected()
    assert not AnnotatedGraph([Vertex("a"), Vertex("b")]).is_connected()


@PROPERTY
@given(graphs(max_vertices=10))
def test_components_are_the_weak_components(g: AnnotatedGraph) -> None:
    comps = g.components()
    expected = {frozenset(c) for c in nx.weakly_connected_components(g.to_networkx())}
    assert set(comps) == expected
    assert len(comps) == len(expected)
    assert [len(c) for c in comps] == sorted((len(c) for c in comps), reverse=True)
    assert g.is_connected() == (len(comps) == 1)
    where = {v: i for i, c in enumerate(comps) for v in c}
    assert all(where[e.ini] == where[e.ter] for e in g.edges.values())


@PROPERTY
@given(graphs(max_vertices=10, connected=True))
def test_connected_graphs_are_connected(g: AnnotatedGraph) -> None:
    assert g.is_connected()
    assert g.components() == [frozenset(g.vertices)]


# -- subgraphs and networkx -----------------------------------------------------------------


def test_subgraph_keeps_induced_edges_and_the_name() -> None:
    g = AnnotatedGraph(
        [Vertex(x) for x in "abcd"],
        [Edge("ab", "a", "b"), Edge("bc", "b", "c"), Edge("ca", "c", "a"), Edge("cd", "c", "d")],
        name="g",
    )
    s = g.subgraph(["a", "c", "d"])
    assert set(s.vertices) == {"a", "c", "d"}
    assert set(s.edges) == {"ca", "cd"}
    assert s.name == "g"
    assert g.subgraph(["a"], name="one").name == "one"
    assert len(g) == 4  # the original is untouched
    with pytest.raises(UnknownSymbolError, match="'x'"):
        g.subgraph(["a", "x"])


@PROPERTY
@given(graphs(max_vertices=10), st.data())
def test_subgraph_is_induced(g: AnnotatedGraph, data: st.DataObject) -> None:
    keep = data.draw(st.sets(st.sampled_from(sorted(g.vertices))))
    s = g.subgraph(keep)
    assert set(s.vertices) == keep
    expected = {z for z, e in g.edges.items() if e.ini in keep and e.ter in keep}
    assert set(s.edges) == expected
    assert all(s.vertices[v] == g.vertices[v] for v in keep)
    assert all(s.edges[z] == g.edges[z] for z in expected)


def test_to_networkx_carries_ids_types_and_weights() -> None:
    g = AnnotatedGraph(
        [Vertex("a", "door", label="front"), Vertex("b")],
        [Edge("ab", "a", "b", "nav", 2.5), Edge("ab2", "a", "b", "in")],
        name="g",
    )
    nxg = g.to_networkx()
    assert set(nxg.nodes) == {"a", "b"}
    assert nxg.nodes["a"]["type"] == "door"
    assert nxg.nodes["a"]["label"] == "front"
    assert nxg.edges["a", "b", "ab"]["weight"] == 2.5
    assert nxg.edges["a", "b", "ab2"]["type"] == "in"
    assert nxg.number_of_edges() == 2
