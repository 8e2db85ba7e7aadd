"""The multi-AH-graph: hierarchies over a common ground, translation, CVAGraph* (Sec. II-A)."""

from __future__ import annotations

from collections import Counter

import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.model import (
    Abstraction,
    AnnotatedGraph,
    Edge,
    Hierarchy,
    HierarchyKind,
    MultiAHGraph,
    Vertex,
    Violation,
)
from strategies import PROPERTY, chain_over, graphs


def _ground() -> AnnotatedGraph:
    """Six places in a line p0 - p1 - ... - p5, navigable both ways."""
    edges = [Edge(f"f{i}", f"p{i}", f"p{i + 1}") for i in range(5)]
    edges += [Edge(f"b{i}", f"p{i + 1}", f"p{i}") for i in range(5)]
    return AnnotatedGraph([Vertex(f"p{i}") for i in range(6)], edges, name="ground")


def _planning(g: AnnotatedGraph) -> Hierarchy:
    """Rooms r0={p0,p1}, r1={p2,p3}, r2={p4,p5}; wings w0={r0,r1}, w1={r2}."""
    a1 = Abstraction.from_grouping(g, {"r0": ["p0", "p1"], "r1": ["p2", "p3"], "r2": ["p4", "p5"]})
    a2 = Abstraction.from_grouping(a1.upper, {"w0": ["r0", "r1"], "w1": ["r2"]})
    return Hierarchy("plan", "planning", [a1, a2], level_names=["ground", "rooms", "wings"])


def _sam(g: AnnotatedGraph) -> Hierarchy:
    """Sam's zones: a={p0,p1,p2}, b={p3,p4,p5}; then everything."""
    a1 = Abstraction.from_grouping(
        g, {"za": ["p0", "p1", "p2"], "zb": ["p3", "p4", "p5"]}, labels={"za": "my corner"}
    )
    a2 = Abstraction.from_grouping(a1.upper, {"all": ["za", "zb"]})
    return Hierarchy("sam", "communication", [a1, a2], owner="Sam")


def _model() -> MultiAHGraph:
    g = _ground()
    return MultiAHGraph(g, [_planning(g), _sam(g)])


# -- construction ----------------------------------------------------------------------------


def test_hierarchies_by_name_and_kind() -> None:
    m = _model()
    assert list(m.hierarchies) == ["plan", "sam"]
    assert m.hierarchy("sam").owner == "Sam"
    assert [h.name for h in m.of_kind("planning")] == ["plan"]
    assert [h.name for h in m.of_kind(HierarchyKind.COMMUNICATION)] == ["sam"]
    assert [h.name for h in m.communication_hierarchies("Sam")] == ["sam"]
    assert m.communication_hierarchies("Ann") == ()
    assert [h.name for h in m.communication_hierarchies()] == ["sam"]
    with pytest.raises(UnknownSymbolError, match=r"'pln' in the hierarchies") as info:
        m.hierarchy("pln")
    assert info.value.suggestions == ("plan", "sam")


def test_hierarchies_must_share_the_ground() -> None:
    g = _ground()
    other = AnnotatedGraph([*g.vertices.values(), Vertex("p6")], g.edges.values())
    with pytest.raises(HierarchyError, match=r"hierarchy 'plan' is not built on the common ground"):
        MultiAHGraph(g, [_planning(other)])
    with pytest.raises(HierarchyError, match="'plan' is not built on the common ground"):
        MultiAHGraph(g, [_sam(g), _planning(other)])
    # a ground equal by value is the same ground
    copy = AnnotatedGraph(g.vertices.values(), g.edges.values(), name="copy")
    assert list(MultiAHGraph(g, [_planning(copy)]).hierarchies) == ["plan"]


def test_hierarchy_names_are_unique() -> None:
    g = _ground()
    with pytest.raises(HierarchyError, match="two hierarchies are named 'plan'"):
        MultiAHGraph(g, [_planning(g), _planning(g)])


def test_with_and_without_hierarchy_return_new_models() -> None:
    g = _ground()
    m = MultiAHGraph(g, [_planning(g)])
    m2 = m.with_hierarchy(_sam(g))
    assert list(m.hierarchies) == ["plan"]
    assert list(m2.hierarchies) == ["plan", "sam"]
    replacement = Hierarchy("plan", "planning", [], ground=g)
    m3 = m2.with_hierarchy(replacement)
    assert m3.hierarchy("plan") is replacement
    assert m2.hierarchy("plan") is not replacement
    assert list(m3.without_hierarchy("plan").hierarchies) == ["sam"]
    with pytest.raises(UnknownSymbolError):
        m3.without_hierarchy("nobody")
    assert m3.ground is g


# -- translation through the ground ----------------------------------------------------------


def test_translate_between_hierarchies() -> None:
    m = _model()
    assert m.translate("r1", "plan", "sam", 1) == frozenset({"za", "zb"})
    assert m.translate("r0", "plan", "sam", 1) == frozenset({"za"})
    assert m.translate("za", "sam", "plan", "rooms") == frozenset({"r0", "r1"})
    assert m.translate("za", "sam", "plan", "wings") == frozenset({"w0"})
    assert m.translate("zb", "sam", "plan", 2) == frozenset({"w0", "w1"})
    assert m.translate("all", "sam", "plan", 0) == frozenset(m.ground.vertices)
    assert m.translate("p4", "plan", "sam", 2) == frozenset({"all"})
    assert m.translate("w1", "plan", "plan", 1) == frozenset({"r2"})
    with pytest.raises(UnknownSymbolError, match=r"'zz' in hierarchy 'plan'"):
        m.translate("zz", "plan", "sam", 1)
    with pytest.raises(UnknownSymbolError):
        m.translate("r1", "plan", "nobody", 1)


@PROPERTY
@given(graphs(connected=True), st.data())
def test_translate_refines_to_the_ground_and_abstracts_up(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    first = Hierarchy("a", "planning", data.draw(chain_over(g, prefix="a")))
    second = Hierarchy("b", "communication", data.draw(chain_over(g, prefix="b")), owner="Person")
    m = MultiAHGraph(g, [first, second])
    level = data.draw(st.integers(0, first.height))
    symbol = data.draw(st.sampled_from(sorted(first.levels[level].vertices)))
    target = data.draw(st.integers(0, second.height))
    expected = {second.supervertex(v, target) for v in first.ground_vertices(symbol)}
    assert m.translate(symbol, "a", "b", target) == frozenset(expected - {None})


@PROPERTY
@given(graphs(connected=True), st.data())
def test_translate_into_the_same_complete_covered_hierarchy_is_the_identity(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    h = Hierarchy("a", "planning", data.draw(chain_over(g, prefix="a", complete_covered=True)))
    m = MultiAHGraph(g, [h])
    level = data.draw(st.integers(0, h.height))
    symbol = data.draw(st.sampled_from(sorted(h.levels[level].vertices)))
    assert m.translate(symbol, "a", "a", level) == frozenset({symbol})
    above = data.draw(st.integers(level, h.height))
    assert m.translate(symbol, "a", "a", above) == frozenset({h.supervertex(symbol, above)})


# -- CVAGraph* -------------------------------------------------------------------------------


def test_a_cvagraph_has_no_violation() -> None:
    m = _model()
    assert m.check() == []
    assert m.is_cvagraph()


def test_check_reports_every_violation() -> None:
    g = _ground()
    # level 1 leaves p2 out, so r0 and r1 are cut apart; level 2 has an empty supervertex
    a1 = Abstraction.from_grouping(g, {"r0": ["p0", "p1"], "r1": ["p3", "p4", "p5"]})
    a2 = Abstraction.from_grouping(a1.upper, {"w0": ["r0", "r1"], "ghost": []})
    broken = Hierarchy("broken", "planning", [a1, a2])
    # built by hand: b2 crosses X|Y without a superedge; "yx" has no subedge
    upper = AnnotatedGraph([Vertex("X"), Vertex("Y")], [Edge("xy", "X", "Y"), Edge("yx", "Y", "X")])
    nu = {f"p{i}": ("X" if i < 3 else "Y") for i in range(6)}
    hand = Hierarchy("hand", "planning", [Abstraction(g, upper, nu, {"f2": "xy"})])
    m = MultiAHGraph(g, [broken, _planning(g), hand])
    found = m.check()
    assert not m.is_cvagraph()
    keys = sorted((v.hierarchy or "", v.level, v.element) for v in found)
    assert keys == [
        ("broken", 1, "p2"),  # a vertex with no supervertex
        ("broken", 1, "r1"),  # level 1 is not connected
        ("broken", 2, "ghost"),  # a supervertex with no subvertex
        ("broken", 2, "w0"),  # ...which leaves level 2 disconnected (ties: smallest id first)
        ("hand", 1, "b2"),  # a crossing edge with no superedge
        ("hand", 1, "yx"),  # a superedge with no subedge
    ]
    text = [str(v) for v in found]
    assert "hierarchy 'broken', level 1: vertex 'p2' of level 0 has no supervertex" in text
    assert any("level 1 is not connected: r1 cannot be reached from 'r0'" in t for t in text)
    assert "hierarchy 'broken', level 2: supervertex 'ghost' has no subvertex" in text
    assert any("level 2 is not connected: w0 cannot be reached from 'ghost'" in t for t in text)
    assert any(
        "edge 'b2' (p3 -> p2) joins two supervertices but has no superedge" in t for t in text
    )
    assert "hierarchy 'hand', level 1: superedge 'yx' has no subedge" in text


def test_check_reports_a_disconnected_ground() -> None:
    g = AnnotatedGraph(
        [Vertex(x) for x in "abcdefg"],
        [Edge("ab", "a", "b"), Edge("cd", "c", "d"), Edge("ce", "c", "e")],
    )
    found = MultiAHGraph(g).check()
    assert [(v.hierarchy, v.level, v.element) for v in found] == [
        (None, 0, "a"),
        (None, 0, "f"),
        (None, 0, "g"),
    ]
    assert str(found[0]) == "ground: level 0 is not connected: a, b cannot be reached from 'c'"


def test_check_abbreviates_large_components() -> None:
    g = AnnotatedGraph(
        [Vertex(f"v{i}") for i in range(10)],
        [Edge(f"e{i}", f"v{i}", f"v{i + 1}") for i in range(9) if i != 6],
    )
    (violation,) = MultiAHGraph(g).check()
    assert violation.element == "v7"
    assert "v7, v8, v9" in violation.message
    big = AnnotatedGraph(
        [Vertex(f"v{i}") for i in range(20)],
        [Edge(f"e{i}", f"v{i}", f"v{i + 1}") for i in range(19) if i not in (2, 9)],
    )
    messages = [v.message for v in MultiAHGraph(big).check()]
    assert any("and 2 more" in msg for msg in messages)


def test_violation_is_a_value() -> None:
    v = Violation("plan", 2, "w0", "supervertex 'w0' has no subvertex")
    assert v == Violation("plan", 2, "w0", "supervertex 'w0' has no subvertex")
    assert str(v) == "hierarchy 'plan', level 2: supervertex 'w0' has no subvertex"
    assert str(Violation(None, 0, "a", "x")) == "ground: x"


@PROPERTY
@given(graphs(connected=True), st.data())
def test_complete_covered_hierarchies_over_a_connected_ground_are_cvagraphs(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    a = Hierarchy("a", "planning", data.draw(chain_over(g, prefix="a", complete_covered=True)))
    b = Hierarchy(
        "b",
        "communication",
        data.draw(chain_over(g, prefix="b", complete_covered=True)),
        owner="Person",
    )
    assert MultiAHGraph(g, [a, b]).check() == []


def _expected_violations(m: MultiAHGraph) -> Counter[tuple[str | None, int, str]]:
    """Every violation, computed from the definitions (not from check())."""
    out: Counter[tuple[str | None, int, str]] = Counter()

    def components(hierarchy: str | None, level: int, graph: AnnotatedGraph) -> None:
        if len(graph) == 0:
            out[hierarchy, level, ""] += 1
        comps = sorted(
            nx.weakly_connected_components(graph.to_networkx()), key=lambda c: (-len(c), min(c))
        )
        for comp in comps[1:]:
            out[hierarchy, level, min(comp)] += 1

    components(None, 0, m.ground)
    for h in m.hierarchies.values():
        for i, a in enumerate(h.abstractions, start=1):
            for v in a.lower.vertices:
                if a.supervertex(v) is None:
                    out[h.name, i, v] += 1
            for z, e in a.lower.edges.items():
                ni, nt = a.supervertex(e.ini), a.supervertex(e.ter)
                if ni is not None and nt is not None and ni != nt and a.superedge(z) is None:
                    out[h.name, i, z] += 1
            for b in a.upper.vertices:
                if not a.subvertices(b):
                    out[h.name, i, b] += 1
            for y in a.upper.edges:
                if not a.subedges(y):
                    out[h.name, i, y] += 1
            components(h.name, i, a.upper)
    return out


@PROPERTY
@given(graphs(), st.data())
def test_check_lists_every_violation_of_random_models(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    a = Hierarchy("a", "planning", data.draw(chain_over(g, prefix="a")))
    b = Hierarchy("b", "planning", data.draw(chain_over(g, prefix="b", complete_covered=True)))
    m = MultiAHGraph(g, [a, b])
    found = Counter((v.hierarchy, v.level, v.element) for v in m.check())
    assert found == _expected_violations(m)
    assert m.is_cvagraph() == (not found)
