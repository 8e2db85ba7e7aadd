"""The automatic planning hierarchy (planning/construct.py, ground_units.py, clustering.py,
tuning.py): CVAGraph*, bounds, types, order."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multihier.errors import HierarchyError
from multihier.model import AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.planning.clustering import cluster, project
from multihier.planning.construct import (
    DOOR_TYPES,
    NAV_TYPES,
    OBJECT_EDGE_TYPES,
    build_planning_hierarchy,
    with_planning_hierarchy,
)
from multihier.planning.ground_units import IndexedGround, level_one_units
from multihier.planning.tuning import tune_planning_hierarchy
from multihier.world import World, list_examples, load_example
from multihier.world.generate import generate_building
from strategies import PROPERTY, graphs

NAV = "nav"


# -- helpers -------------------------------------------------------------------------------


def nav_vertices(graph: AnnotatedGraph) -> set[str]:
    """The vertices with at least one nav edge."""
    out: set[str] = set()
    for e in graph.edges.values():
        if e.type == NAV:
            out.update(e.ends)
    return out


def groupings(h: Hierarchy) -> list[list[frozenset[str]]]:
    """For each abstraction, its groups as sets of subvertex ids (order of the level)."""
    return [[a.subvertices(s) for s in a.upper.vertices] for a in h.abstractions]


def assert_bounded(h: Hierarchy, max_children: int, top_size: int) -> None:
    """Level-1 groups hold <= max_children nav vertices, higher groups <= max_children symbols,
    and the top level has at most top_size symbols."""
    navs = nav_vertices(h.ground)
    for i, a in enumerate(h.abstractions, start=1):
        for s in a.upper.vertices:
            members = a.subvertices(s)
            assert members, f"{s} has no subvertex"
            counted = [m for m in members if m in navs] if i == 1 else list(members)
            assert len(counted) <= max_children, (i, s, sorted(members))
    assert len(h.levels[-1]) <= top_size


def assert_objects_with_their_place(h: Hierarchy) -> None:
    """Every person, key box and key shares its level-1 symbol with the place it is at/in."""
    g = h.ground
    a1 = h.abstractions[0]
    place_of: dict[str, str] = {}
    for e in g.edges.values():
        if e.type == "at":
            place_of[e.ini] = e.ter
    for e in g.edges.values():
        if e.type == "in" and e.ter in place_of:
            place_of[e.ini] = place_of[e.ter]
        if e.type == "holds" and e.ini in place_of:
            place_of[e.ter] = place_of[e.ini]
    assert place_of, "the world has objects"
    for obj, place in place_of.items():
        assert a1.supervertex(obj) == a1.supervertex(place), (obj, place)


def chain_world(n: int, *, prefix: str = "p") -> AnnotatedGraph:
    """A corridor of ``n`` places joined by nav edges both ways."""
    vertices = [Vertex(f"{prefix}{i}", position=(float(i), 0.0)) for i in range(n)]
    edges: list[Edge] = []
    for i in range(n - 1):
        a, b = f"{prefix}{i}", f"{prefix}{i + 1}"
        edges += [Edge(f"{a}->{b}", a, b), Edge(f"{b}->{a}", b, a)]
    return AnnotatedGraph(vertices, edges)


def both(a: str, b: str, weight: float = 1.0) -> list[Edge]:
    return [Edge(f"{a}->{b}", a, b, NAV, weight), Edge(f"{b}->{a}", b, a, NAV, weight)]


def reordered(g: AnnotatedGraph) -> AnnotatedGraph:
    """The same graph, vertices and edges given in the reverse order."""
    return AnnotatedGraph(
        reversed(list(g.vertices.values())), reversed(list(g.edges.values())), name=g.name
    )


# -- generated buildings -------------------------------------------------------------------


@pytest.mark.parametrize(("places", "seed"), [(100, 0), (100, 1), (100, 2), (1000, 0), (1000, 3)])
def test_generated_buildings_get_a_cvagraph_hierarchy(places: int, seed: int) -> None:
    world = generate_building(places, seed)
    h = build_planning_hierarchy(world.model.ground)
    model = with_planning_hierarchy(world, h).model
    assert model.check() == []
    assert h.kind.value == "planning"
    assert h.height >= 1
    assert_bounded(h, 8, 8)
    assert_objects_with_their_place(h)


def test_a_building_of_10000_places_gets_a_cvagraph_hierarchy() -> None:
    world = generate_building(10_000, 5)
    h = build_planning_hierarchy(world.model.ground, max_children=8, top_size=8)
    assert with_planning_hierarchy(world, h).model.check() == []
    assert_bounded(h, 8, 8)
    assert_objects_with_their_place(h)
    # the levels shrink geometrically: no level keeps more than a third of the one below
    sizes = [len(level) for level in h.levels]
    assert all(upper * 3 <= lower for lower, upper in itertools.pairwise(sizes)), sizes


@pytest.mark.parametrize(("max_children", "top_size"), [(2, 1), (4, 4), (16, 8), (32, 3)])
def test_the_parameters_bound_the_groups_and_the_top(max_children: int, top_size: int) -> None:
    world = generate_building(400, 7)
    h = build_planning_hierarchy(world.model.ground, max_children=max_children, top_size=top_size)
    assert MultiAHGraph(world.model.ground, [h]).check() == []
    assert_bounded(h, max_children, top_size)


def test_rooms_are_kept_whole_with_their_doors_and_objects() -> None:
    world = generate_building(1000, 2)
    g = world.model.ground
    a1 = build_planning_hierarchy(g).abstractions[0]
    rooms = world.model.hierarchy("occupant").abstractions[0]
    checked = 0
    for room in rooms.upper:
        if room.type != "room":
            continue
        members = rooms.subvertices(room.id)
        assert any(g.vertices[m].type == "door" for m in members)
        assert len({a1.supervertex(m) for m in members}) == 1, sorted(members)
        checked += 1
    assert checked > 100


def test_the_same_ground_gives_the_same_hierarchy_in_any_order() -> None:
    g = generate_building(600, 4).model.ground
    h1 = build_planning_hierarchy(g)
    h2 = build_planning_hierarchy(g)
    h3 = build_planning_hierarchy(reordered(g))
    assert groupings(h1) == groupings(h2) == groupings(h3)
    assert [list(level.vertices) for level in h1.levels[1:]] == [
        list(level.vertices) for level in h3.levels[1:]
    ]
    assert h1.abstractions == h2.abstractions


# -- the shipped worlds --------------------------------------------------------------------


@pytest.mark.parametrize("name", ["office", "wheelchair"])
def test_shipped_worlds_get_a_cvagraph_hierarchy(name: str) -> None:
    if name not in list_examples():
        pytest.skip(f"the shipped world {name!r} is not there")
    world = load_example(name)
    h = build_planning_hierarchy(world.model.ground, name="auto")
    model = with_planning_hierarchy(world, h).model
    assert model.check() == []
    assert_bounded(h, 8, 8)
    if any(v.type in {"person", "key", "keybox"} for v in world.model.ground):
        assert_objects_with_their_place(h)


def test_the_wheelchair_rooms_are_whole_and_keys_go_with_their_holders() -> None:
    if "wheelchair" not in list_examples():
        pytest.skip("the shipped wheelchair world is not there")
    world = load_example("wheelchair")
    a1 = build_planning_hierarchy(world.model.ground).abstractions[0]
    for k in range(1, 19):
        assert a1.supervertex(f"d{k}") == a1.supervertex(f"r{k}"), k
    assert a1.supervertex("desk") == a1.supervertex("r9")
    assert a1.supervertex("key4") == a1.supervertex("keybox") == a1.supervertex("r7")
    assert a1.supervertex("key3") == a1.supervertex("peter") == a1.supervertex("r1")


def test_with_planning_hierarchy_replaces_the_one_of_the_same_name() -> None:
    world = generate_building(100, 0)
    h = build_planning_hierarchy(world.model.ground)
    w1 = with_planning_hierarchy(world, h)
    assert set(w1.model.hierarchies) == {"occupant", "planning"}
    assert "planning" not in world.model.hierarchies  # the original is unchanged
    h2 = build_planning_hierarchy(world.model.ground, max_children=3, top_size=2)
    w2 = with_planning_hierarchy(w1, h2)
    assert set(w2.model.hierarchies) == {"occupant", "planning"}
    assert w2.model.hierarchy("planning") is h2
    assert isinstance(w2, World)
    assert (w2.name, w2.robot, w2.domain) == (world.name, world.robot, world.domain)


# -- small graphs ----------------------------------------------------------------------------


def test_a_corridor_is_cut_into_connected_pieces() -> None:
    g = chain_world(50)
    h = build_planning_hierarchy(g, max_children=5, top_size=2)
    assert MultiAHGraph(g, [h]).check() == []
    assert_bounded(h, 5, 2)
    for group in groupings(h)[0]:
        assert g.subgraph(group).is_connected()
    assert len(h.levels[1]) <= 50 // 5 + 2


def test_a_hall_with_many_dead_ends_still_shrinks() -> None:
    # one hall, 60 rooms of two places each: a star the groups cannot all be connected in
    vertices = [Vertex("hall")]
    edges: list[Edge] = []
    for k in range(60):
        vertices += [Vertex(f"d{k}", "door", annotations={"state": "open"}), Vertex(f"r{k}")]
        edges += both("hall", f"d{k}") + both(f"d{k}", f"r{k}")
    g = AnnotatedGraph(vertices, edges)
    h = build_planning_hierarchy(g, max_children=8, top_size=4)
    assert MultiAHGraph(g, [h]).check() == []
    assert_bounded(h, 8, 4)
    a1 = h.abstractions[0]
    for k in range(60):
        assert a1.supervertex(f"d{k}") == a1.supervertex(f"r{k}")
    assert h.height <= 3


def test_a_door_on_a_loop_closes_no_room() -> None:
    # a ring of 12 places; one of them is a door: removing it cuts nothing off
    ring = [f"w{i}" for i in range(12)]
    vertices = [Vertex(v, "door" if v == "w0" else "place") for v in ring]
    edges = [e for i in range(12) for e in both(ring[i], ring[(i + 1) % 12])]
    g = AnnotatedGraph(vertices, edges)
    h = build_planning_hierarchy(g, max_children=4, top_size=2)
    assert MultiAHGraph(g, [h]).check() == []
    assert_bounded(h, 4, 2)


def test_parts_joined_only_by_objects_are_joined_higher_up() -> None:
    # two corridors with no nav edge between them; a key in one opens a door in the other
    a, b = chain_world(6, prefix="a"), chain_world(6, prefix="b")
    vertices = [*a.vertices.values(), *b.vertices.values(), Vertex("key", "key")]
    edges = [
        *a.edges.values(),
        *b.edges.values(),
        Edge("at:key->a0", "key", "a0", "at", 0.0),
        Edge("opens:key->b5", "key", "b5", "opens", 0.0),
    ]
    g = AnnotatedGraph(vertices, edges)
    h = build_planning_hierarchy(g, max_children=3, top_size=1)
    assert MultiAHGraph(g, [h]).check() == []
    assert len(h.levels[-1]) == 1
    a1 = h.abstractions[0]
    assert a1.supervertex("key") == a1.supervertex("a0")


def test_symbol_ids_never_clash_with_ground_ids() -> None:
    g = chain_world(20, prefix="a")  # a0 ... a19: the ids level 1 would take
    h = build_planning_hierarchy(g, max_children=4, top_size=2)
    assert MultiAHGraph(g, [h]).check() == []
    ground_ids = set(g.vertices)
    for level in h.levels[1:]:
        assert not ground_ids & set(level.vertices)
    assert all(s.startswith("a_") for s in h.levels[1].vertices)
    assert all(v.type == "region" for level in h.levels[1:] for v in level)


def test_bad_parameters_are_refused() -> None:
    g = chain_world(3)
    with pytest.raises(HierarchyError, match="max_children"):
        build_planning_hierarchy(g, max_children=1)
    with pytest.raises(HierarchyError, match="top_size"):
        build_planning_hierarchy(g, top_size=0)
    with pytest.raises(HierarchyError, match="no vertex"):
        build_planning_hierarchy(AnnotatedGraph([]))


@settings(PROPERTY, max_examples=50)
@given(graphs(min_vertices=1, max_vertices=30, max_edges=40, connected=True), st.integers(2, 6))
def test_any_connected_graph_gets_a_cvagraph_hierarchy(g: AnnotatedGraph, k: int) -> None:
    h = build_planning_hierarchy(g, max_children=k, top_size=2)
    assert MultiAHGraph(g, [h]).check() == []
    assert_bounded(h, k, 2)
    assert groupings(build_planning_hierarchy(reordered(g), max_children=k, top_size=2)) == (
        groupings(h)
    )


# -- the parts: level-1 units and the grouping of one level -------------------------------


def test_level_one_units_keep_a_room_with_its_door_and_its_objects() -> None:
    g = AnnotatedGraph(
        [Vertex("a"), Vertex("b"), Vertex("d", "door"), Vertex("r"), Vertex("k", "key")],
        [*both("a", "b"), *both("b", "d"), *both("d", "r"), Edge("kr", "k", "r", "at", 0)],
    )
    indexed = IndexedGround(g, NAV_TYPES, OBJECT_EDGE_TYPES, DOOR_TYPES)
    units, sizes, kinds = level_one_units(indexed, 8)
    named = [{indexed.ids[i] for i in unit} for unit in units]
    assert {"d", "r", "k"} in named  # door, room and the key in it: one unit
    assert sizes[named.index({"d", "r", "k"})] == 2  # the key does not count
    assert kinds[named.index({"d", "r", "k"})] == 1  # a room
    assert sorted(i for unit in units for i in unit) == list(range(len(g)))


@given(st.integers(2, 40), st.integers(2, 9))
@settings(max_examples=40)
def test_cluster_partitions_a_path_into_bounded_connected_groups(n: int, capacity: int) -> None:
    adj = [[j for j in (i - 1, i + 1) if 0 <= j < n] for i in range(n)]
    groups = cluster(adj, [1] * n, [0] * n, capacity)
    assert sorted(v for grp in groups for v in grp) == list(range(n))
    assert all(len(grp) <= capacity for grp in groups)
    for grp in groups:  # on a path, no group is a bundle of dead ends: each is an interval
        assert max(grp) - min(grp) == len(grp) - 1
    group_of = [0] * n
    for k, grp in enumerate(groups):
        for v in grp:
            group_of[v] = k
    above = project(adj, group_of, len(groups))
    assert all(len(nbrs) <= 2 for nbrs in above)
    assert sum(len(nbrs) for nbrs in above) == 2 * (len(groups) - 1)


# -- tuning --------------------------------------------------------------------------------


def symbols_on_the_way(h: Hierarchy, task: tuple[str, str]) -> float:
    """A stand-in for a planner's cost: symbols HPWA would see, top level plus refinements."""
    top = len(h.levels[-1])
    start, goal = task
    seen = 0
    for level in range(1, h.height + 1):
        covers: Iterable[str] = h.cover([start, goal], level)
        seen += sum(len(h.subvertices(s)) for s in covers)
    return float(top + seen)


def test_tuning_picks_the_cheapest_candidate() -> None:
    g = generate_building(500, 1).model.ground
    tasks = [("f1-hall", "f1A-e3"), ("f1-hall", "f1B-e20")]
    candidates = [(2, 2), (8, 8), (16, 4)]
    tuning = tune_planning_hierarchy(g, tasks, symbols_on_the_way, candidates=candidates)
    assert [(s.max_children, s.top_size) for s in tuning.scores] == candidates
    assert tuning.best.cost == min(s.cost for s in tuning.scores)
    assert tuning.best in tuning.scores
    expected = build_planning_hierarchy(
        g, max_children=tuning.best.max_children, top_size=tuning.best.top_size
    )
    assert groupings(tuning.hierarchy) == groupings(expected)
    for s in tuning.scores:
        assert len(s.costs) == len(tasks)
        assert math.isclose(s.cost, sum(s.costs) / len(s.costs))
    gain = tuning.gain((8, 8))
    assert gain is not None
    assert gain >= 1.0


def test_tuning_prefers_the_first_on_ties_and_counts_failures() -> None:
    g = chain_world(30)
    tuning = tune_planning_hierarchy(
        g, ["x"], lambda _h, _task: 1.0, candidates=[(4, 2), (3, 2)], aggregate=max
    )
    assert (tuning.best.max_children, tuning.best.top_size) == (4, 2)
    failing = tune_planning_hierarchy(
        g,
        ["x", "y"],
        lambda h, task: math.inf if h.height > 2 and task == "y" else 1.0,
        candidates=[(2, 1), (8, 2)],
    )
    assert failing.best.max_children == 8
    assert failing.gain((2, 1)) == math.inf
    assert failing.gain((5, 5)) is None


def test_tuning_needs_candidates_and_tasks() -> None:
    g = chain_world(5)
    with pytest.raises(HierarchyError, match="candidate"):
        tune_planning_hierarchy(g, ["x"], lambda _h, _t: 0.0, candidates=[])
    with pytest.raises(HierarchyError, match="task"):
        tune_planning_hierarchy(g, [], lambda _h, _t: 0.0)
