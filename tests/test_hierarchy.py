"""Hierarchies: chains of abstractions from the ground up (Sec. II-A, II-B, II-C)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from multihier.errors import HierarchyError, MultihierError, UnknownSymbolError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, HierarchyKind, Vertex
from strategies import PROPERTY, chains


def _ground() -> AnnotatedGraph:
    """Six places in a line, p0 - p1 - ... - p5, navigable both ways; p2 labelled."""
    vertices = [Vertex(f"p{i}", label="kitchen" if i == 2 else None) for i in range(6)]
    edges = [Edge(f"f{i}", f"p{i}", f"p{i + 1}") for i in range(5)]
    edges += [Edge(f"b{i}", f"p{i + 1}", f"p{i}") for i in range(5)]
    return AnnotatedGraph(vertices, edges, name="ground")


def _three_levels(ground: AnnotatedGraph | None = None) -> list[Abstraction]:
    """rooms r0={p0,p1}, r1={p2,p3}, r2={p4,p5}; wings w0={r0,r1}, w1={r2}; the top t."""
    g = ground or _ground()
    a1 = Abstraction.from_grouping(
        g,
        {"r0": ["p0", "p1"], "r1": ["p2", "p3"], "r2": ["p4", "p5"]},
        labels={"r1": "Sam's office"},
    )
    a2 = Abstraction.from_grouping(a1.upper, {"w0": ["r0", "r1"], "w1": ["r2"]})
    a3 = Abstraction.from_grouping(a2.upper, {"t": ["w0", "w1"]}, labels={"t": "building"})
    return [a1, a2, a3]


def _hierarchy(**kwargs: object) -> Hierarchy:
    return Hierarchy("plan", "planning", _three_levels(), **kwargs)  # type: ignore[arg-type]


# -- construction ----------------------------------------------------------------------------


def test_levels_height_and_ground() -> None:
    chain = _three_levels()
    h = Hierarchy("plan", HierarchyKind.PLANNING, chain)
    assert h.kind is HierarchyKind.PLANNING
    assert h.height == 3
    assert h.ground is chain[0].lower
    assert h.levels == (chain[0].lower, chain[0].upper, chain[1].upper, chain[2].upper)
    assert h.abstractions == tuple(chain)
    assert h.symbols(1) == ("r0", "r1", "r2")
    assert h.symbols("L3") == ("t",)


def test_a_hierarchy_of_the_ground_alone() -> None:
    g = _ground()
    h = Hierarchy("flat", "planning", [], ground=g)
    assert h.height == 0
    assert h.levels == (g,)
    assert h.abstraction(0, 0) == Abstraction.identity(g)
    with pytest.raises(HierarchyError, match="neither abstractions nor a ground"):
        Hierarchy("empty", "planning", [])


def test_malformed_hierarchies_are_refused() -> None:
    chain = _three_levels()
    with pytest.raises(HierarchyError, match="non-empty name"):
        Hierarchy("", "planning", chain)
    with pytest.raises(HierarchyError, match=r"hierarchy 'h': kind must be .* got 'social'"):
        Hierarchy("h", "social", chain)
    with pytest.raises(HierarchyError, match=r"'h': the abstraction to level 2 does not start"):
        Hierarchy("h", "planning", [chain[0], chain[2]])
    with pytest.raises(HierarchyError, match=r"abstraction to level 1 does not start at level 0"):
        Hierarchy("h", "planning", chain[1:], ground=chain[0].lower)
    assert issubclass(HierarchyError, MultihierError)


def test_communication_hierarchy_needs_an_owner() -> None:
    with pytest.raises(HierarchyError, match="communication hierarchy 'sam' needs an owner"):
        Hierarchy("sam", "communication", _three_levels())
    with pytest.raises(HierarchyError, match="needs an owner"):
        Hierarchy("sam", HierarchyKind.COMMUNICATION, _three_levels(), owner="")
    h = Hierarchy("sam", "communication", _three_levels(), owner="Sam")
    assert h.kind is HierarchyKind.COMMUNICATION
    assert h.owner == "Sam"
    assert "Sam" in repr(h)
    assert Hierarchy("plan", "planning", _three_levels()).owner is None


def test_duplicate_symbol_ids_across_levels_are_refused() -> None:
    g = _ground()
    a1 = Abstraction.from_grouping(g, {"r0": ["p0", "p1", "p2"], "p3": ["p3", "p4", "p5"]})
    with pytest.raises(HierarchyError, match=r"symbol 'p3' is on level 0 and again on level 1"):
        Hierarchy("h", "planning", [a1])
    a2 = Abstraction.from_grouping(a1.upper, {"r0": ["r0", "p3"]})
    with pytest.raises(HierarchyError, match=r"symbol '(p3|r0)' is on level"):
        Hierarchy("h", "planning", [a1, a2])
    ok = Abstraction.from_grouping(g, {"r0": ["p0", "p1", "p2"], "r1": ["p3", "p4", "p5"]})
    top = Abstraction.from_grouping(ok.upper, {"r2": ["r0", "r1"]})
    with pytest.raises(HierarchyError, match=r"symbol 'r0' is on level 1 and again on level 2"):
        Hierarchy("h", "planning", [ok, Abstraction.from_grouping(ok.upper, {"r0": ["r0"]})])
    assert Hierarchy("h", "planning", [ok, top]).level_of("r2") == 2


# -- level names -----------------------------------------------------------------------------


def test_default_level_names() -> None:
    h = _hierarchy()
    assert h.level_names == ("ground", "L1", "L2", "L3")
    assert h.level_index("ground") == 0
    assert h.level_index("L2") == 2
    assert h.level_index(3) == 3
    assert h.level_index("1") == 1
    assert h.level("L1") is h.levels[1]


def test_custom_level_names() -> None:
    h = _hierarchy(level_names=["places", "rooms", "wings", "building"])
    assert h.level_names == ("places", "rooms", "wings", "building")
    assert h.level_index("wings") == 2
    assert h.symbols("rooms") == ("r0", "r1", "r2")
    assert h.abstraction("places", "building") == h.abstraction(0, 3)
    with pytest.raises(UnknownSymbolError, match=r"'L1' in the levels of hierarchy 'plan'"):
        h.level_index("L1")


def test_level_names_must_match_levels_and_be_distinct() -> None:
    with pytest.raises(HierarchyError, match=r"'plan': 2 level names for 4 levels"):
        _hierarchy(level_names=["ground", "rooms"])
    with pytest.raises(HierarchyError, match=r"levels 1 and 3 are both named 'rooms'"):
        _hierarchy(level_names=["ground", "rooms", "wings", "rooms"])
    with pytest.raises(HierarchyError, match=r"level 2 has an empty name"):
        _hierarchy(level_names=["ground", "rooms", "", "top"])


def test_levels_out_of_range_or_unknown() -> None:
    h = _hierarchy()
    with pytest.raises(HierarchyError, match=r"levels 0\.\.3, not 4"):
        h.level_index(4)
    with pytest.raises(HierarchyError, match=r"not -1"):
        h.level(-1)
    with pytest.raises(UnknownSymbolError) as info:
        h.level_index("L9")
    assert info.value.suggestions == h.level_names


# -- abstraction(i, j) and symbols -----------------------------------------------------------


def test_abstraction_between_levels_is_the_composition() -> None:
    a1, a2, a3 = chain = _three_levels()
    h = Hierarchy("plan", "planning", chain)
    assert h.abstraction(0, 1) is a1
    assert h.abstraction(0, 2) == a2 @ a1
    assert h.abstraction(1, 3) == a3 @ a2
    assert h.abstraction(0, 3) == a3 @ (a2 @ a1)
    assert h.abstraction(2, 2) == Abstraction.identity(a2.upper)
    with pytest.raises(HierarchyError, match=r"no abstraction goes down, from level 2 to 1"):
        h.abstraction(2, 1)


@PROPERTY
@given(chains(min_length=1, max_length=4), st.data())
def test_abstraction_i_j_equals_the_explicit_composition(
    chain: list[Abstraction], data: st.DataObject
) -> None:
    h = Hierarchy("h", "planning", chain)
    i = data.draw(st.integers(0, h.height))
    j = data.draw(st.integers(i, h.height))
    explicit = Abstraction.identity(h.levels[i])
    for a in chain[i:j]:
        explicit = a @ explicit
    assert h.abstraction(i, j) == explicit
    assert h.abstraction(i, j).lower == h.levels[i]
    assert h.abstraction(i, j).upper == h.levels[j]


def test_supervertex_at_any_level() -> None:
    h = _hierarchy()
    assert h.supervertex("p3", 0) == "p3"
    assert h.supervertex("p3", 1) == "r1"
    assert h.supervertex("p3", 2) == "w0"
    assert h.supervertex("p4", "L2") == "w1"
    assert h.supervertex("p4", 3) == "t"
    assert h.supervertex("r2", 2) == "w1"
    assert h.supervertex("w0", 3) == "t"
    with pytest.raises(HierarchyError, match=r"'w0' is on level 2, above level 1"):
        h.supervertex("w0", 1)
    with pytest.raises(UnknownSymbolError, match=r"'zz' in hierarchy 'plan'"):
        h.supervertex("zz", 1)


@PROPERTY
@given(chains(min_length=1, max_length=4), st.data())
def test_supervertex_is_nu_iterated(chain: list[Abstraction], data: st.DataObject) -> None:
    h = Hierarchy("h", "planning", chain)
    level = data.draw(st.integers(0, h.height))
    symbol = data.draw(st.sampled_from(sorted(h.levels[level].vertices)))
    top = data.draw(st.integers(level, h.height))
    expected: str | None = symbol
    for a in chain[level:top]:
        expected = None if expected is None else a.supervertex(expected)
    assert h.supervertex(symbol, top) == expected


def test_ground_vertices_and_subvertices() -> None:
    h = _hierarchy()
    assert h.ground_vertices("p1") == frozenset({"p1"})
    assert h.ground_vertices("r1") == frozenset({"p2", "p3"})
    assert h.ground_vertices("w0") == frozenset({"p0", "p1", "p2", "p3"})
    assert h.ground_vertices("t") == frozenset(h.ground.vertices)
    assert h.subvertices("w0") == frozenset({"r0", "r1"})
    assert h.subvertices("p0") == frozenset()


@PROPERTY
@given(chains(min_length=1, max_length=4), st.data())
def test_ground_vertices_is_the_union_over_subvertices(
    chain: list[Abstraction], data: st.DataObject
) -> None:
    h = Hierarchy("h", "planning", chain)
    level = data.draw(st.integers(1, h.height))
    symbol = data.draw(st.sampled_from(sorted(h.levels[level].vertices)))
    union: frozenset[str] = frozenset()
    for sub in h.subvertices(symbol):
        union |= h.ground_vertices(sub)
    assert h.ground_vertices(symbol) == union
    assert h.subvertices(symbol) == chain[level - 1].subvertices(symbol)
    assert all(h.supervertex(g, level) == symbol for g in union)
    assert h.level_of(symbol) == level


def test_labels_find_and_ground_labels() -> None:
    h = Hierarchy(
        "sam",
        "communication",
        _three_levels(),
        owner="Sam",
        ground_labels={"p3": "my desk", "p0": "the door"},
        level_names=["ground", "rooms", "wings", "all"],
    )
    assert h.label("r1") == "Sam's office"
    assert h.label("p3") == "my desk"
    assert h.label("p2") == "kitchen"  # the ground vertex's own label is the default
    assert h.label("p1") == "p1"  # no label: the id
    assert h.label("t") == "building"
    assert h.ground_labels == {"p3": "my desk", "p0": "the door"}
    assert h.find("my desk") == ("p3",)
    assert h.find("Sam's office") == ("r1",)
    assert h.find("w1") == ("w1",)
    assert h.find("nowhere") == ()
    assert "r1" in h
    assert "zz" not in h
    with pytest.raises(UnknownSymbolError, match=r"'zz' in the ground labels of hierarchy 'x'"):
        Hierarchy("x", "communication", _three_levels(), owner="S", ground_labels={"zz": "?"})
    with pytest.raises(UnknownSymbolError, match=r"'zz' in hierarchy 'sam'"):
        h.label("zz")


def test_cover() -> None:
    h = _hierarchy()
    assert h.cover(["p0", "p3"], 1) == frozenset({"r0", "r1"})
    assert h.cover(["p0", "p3"], 2) == frozenset({"w0"})
    assert h.cover(["p5"], "L3") == frozenset({"t"})
    assert h.cover([], 1) == frozenset()
    assert h.cover(["p1"], 0) == frozenset({"p1"})


def test_cover_skips_ground_vertices_without_supervertex() -> None:
    g = _ground()
    a = Abstraction.from_grouping(g, {"r0": ["p0", "p1"]})
    h = Hierarchy("partial", "planning", [a])
    assert h.cover(["p1", "p4"], 1) == frozenset({"r0"})
    assert h.supervertex("p4", 1) is None
