"""The shipped worlds: the office of Sec. III-B (Figs. 5-7) and the wheelchair of Sec. IV.

Each world must be a CVAGraph* multi-AH-graph, and the plans that the paper's text reports must
be plans of the world: the covers, adjacencies and cheapest routes are checked here with plain
Dijkstra (networkx) on the ground and abstract levels.
"""

from __future__ import annotations

import importlib.util
import itertools
import math
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from types import ModuleType

import networkx as nx
import pytest

from multihier.model import AnnotatedGraph, Hierarchy, MultiAHGraph
from multihier.world import World, example_path, list_examples, load_example

EXAMPLES = ("office", "wheelchair")
RELATIONS = {
    "at": ({"person", "keybox"}, {"place"}),
    "holds": ({"person"}, {"key"}),
    "in": ({"key"}, {"keybox"}),
    "opens": ({"key"}, {"door"}),
}


# -- helpers -------------------------------------------------------------------------------


def nav_graph(graph: AnnotatedGraph, without: Iterable[str] = ()) -> nx.DiGraph[str]:
    """The navigable part of ``graph`` (nav edges only), less the vertices ``without``."""
    drop = set(without)
    g: nx.DiGraph[str] = nx.DiGraph()
    g.add_nodes_from(v for v in graph.vertices if v not in drop)
    for e in graph.edges.values():
        if e.type == "nav" and e.ini not in drop and e.ter not in drop:
            g.add_edge(e.ini, e.ter, weight=e.weight)
    return g


def route(g: nx.DiGraph[str], source: str, target: str) -> list[str]:
    """The cheapest route (vertex ids) from ``source`` to ``target``; fails if it is not unique."""
    best = nx.dijkstra_path_length(g, source, target)
    paths = list(nx.all_shortest_paths(g, source, target, weight="weight"))
    assert len(paths) == 1, f"{len(paths)} cheapest routes {source} -> {target}: {paths}"
    path: list[str] = paths[0]
    assert math.isclose(cost(g, path), best)
    return path


def cost(g: nx.DiGraph[str], path: Sequence[str]) -> float:
    """The sum of the weights along ``path``."""
    return float(sum(g[a][b]["weight"] for a, b in itertools.pairwise(path)))


def labels(h: Hierarchy, symbols: Iterable[str]) -> set[str]:
    """The labels of ``symbols`` in ``h``."""
    return {h.label(s) for s in symbols}


def symbol(h: Hierarchy, label: str) -> str:
    """The one symbol of ``h`` labelled ``label``."""
    found = h.find(label)
    assert len(found) == 1, f"{label!r} names {found} in {h.name!r}"
    return found[0]


def ground_of(h: Hierarchy, *labelled: str) -> frozenset[str]:
    """The ground vertices under the symbols of ``h`` with these labels."""
    out: frozenset[str] = frozenset()
    for label in labelled:
        out |= h.ground_vertices(symbol(h, label))
    return out


def regions(h: Hierarchy, path: Sequence[str], level: int = 1) -> list[str]:
    """The labels of the symbols at ``level`` that ``path`` passes, repeats collapsed."""
    out: list[str] = []
    for v in path:
        sup = h.supervertex(v, level)
        assert sup is not None
        name = h.label(sup)
        if not out or out[-1] != name:
            out.append(name)
    return out


def adjacent(graph: AnnotatedGraph, a: str, b: str) -> bool:
    """Whether a nav edge joins ``a`` and ``b`` (either direction)."""
    return any(e.type == "nav" and {e.ini, e.ter} == {a, b} for e in graph.edges.values())


# -- both worlds ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def office() -> World:
    return load_example("office")


@pytest.fixture(scope="module")
def wheelchair() -> World:
    return load_example("wheelchair")


def test_both_worlds_are_listed() -> None:
    assert set(EXAMPLES) <= set(list_examples())
    for name in EXAMPLES:
        assert example_path(name).name == f"{name}.yaml"


@pytest.mark.parametrize("name", EXAMPLES)
def test_world_is_a_cvagraph(name: str) -> None:
    world = load_example(name)
    assert world.name == name
    assert world.domain == "indoor"
    assert world.model.check() == []
    assert world.robot in world.model.ground.vertices
    assert {h.kind.value for h in world.model.hierarchies.values()} == {
        "planning",
        "communication",
    }


@pytest.mark.parametrize("name", EXAMPLES)
def test_world_follows_the_modelling_conventions(name: str) -> None:
    ground = load_example(name).model.ground
    for v in ground:
        assert v.position is not None, v.id
        assert len(v.position) == 2, v.id
        assert v.label, v.id
        if v.type == "door":
            assert v.annotations.get("state") in {"open", "closed", "locked"}, v.id
    for e in ground.edges.values():
        ini, ter = ground.vertices[e.ini], ground.vertices[e.ter]
        if e.type == "nav":
            assert {ini.type, ter.type} <= {"place", "door"}, e.id
            assert ini.position is not None
            assert ter.position is not None
            assert math.isclose(e.weight, math.dist(ini.position, ter.position)), e.id
            back = [r for r in ground.out_edges(e.ter) if r.ter == e.ini and r.type == "nav"]
            assert [r.weight for r in back] == [e.weight], e.id
        else:
            sources, targets = RELATIONS[e.type]
            assert ini.type in sources, e.id
            assert ter.type in targets, e.id
            assert e.weight == 0.0, e.id


@pytest.mark.parametrize("name", EXAMPLES)
def test_planning_symbols_are_connected_inside(name: str) -> None:
    model = load_example(name).model
    plan = model.hierarchy("planning")
    for level in range(1, plan.height + 1):
        for sym in plan.symbols(level):
            inside = model.ground.subgraph(plan.ground_vertices(sym))
            assert inside.is_connected(), f"{sym} on level {level}"


# -- office (Sec. III-B, Figs. 5-7) --------------------------------------------------------

OFFICE_TEXT_LABELS = {
    "h1": "Hall's desk",
    "h2": "Hall's door",
    "ec1": "Hall connection to the East Corridor",
    "ec2": "Room3's door",
    "ec3": "Corner of the East Corridor",
    "ec4": "Room4's door",
    "ec5": "Sam's Office door B",
    "l2": "Sam's Office Entrance B",
    "wc1": "Hall connection to the West Corridor",
    "l1": "Sam's Office Entrance A",
}


def test_office_ground_holds_the_papers_places(office: World) -> None:
    ground = office.model.ground
    for vid, label in OFFICE_TEXT_LABELS.items():
        assert ground.vertices[vid].label == label
    assert office.robot == "h1"


def test_office_communication_hierarchy(office: World) -> None:
    emp = office.model.hierarchy("employee")
    assert emp.kind.value == "communication"
    assert emp.owner == "employee"
    assert labels(emp, emp.symbols(1)) == {
        "Hall",
        "East Corridor",
        "West Corridor",
        "Room 1",
        "Room 2",
        "Room 3",
        "Room 4",
        "Sam's Office",
    }
    l2 = {emp.label(b): labels(emp, emp.subvertices(b)) for b in emp.symbols(2)}
    assert l2 == {
        "West": {"West Corridor", "Room 1", "Room 2"},
        "Middle": {"Hall", "Sam's Office"},
        "East": {"East Corridor", "Room 3", "Room 4"},
    }
    assert labels(emp, emp.symbols(3)) == {"Office"}
    # A single symbol on L3 and no edge: GO cannot be abstracted there (Fig. 7's "N/A").
    assert len(emp.level(3).edges) == 0
    for vid, label in (("ec1", "East Corridor"), ("wc1", "West Corridor"), ("l1", "Sam's Office")):
        assert emp.label(emp.supervertex(vid, 1) or "") == label
    for vid in ("ec2", "ec3", "ec4", "ec5"):
        assert emp.label(emp.supervertex(vid, 1) or "") == "East Corridor"
    assert emp.label(emp.supervertex("l2", 1) or "") == "Sam's Office"


def test_office_planning_hierarchy_contents(office: World) -> None:
    plan = office.model.hierarchy("planning")
    emp = office.model.hierarchy("employee")
    assert plan.kind.value == "planning"
    assert set(plan.symbols(2)) == {"b1", "b2", "b3", "b4", "b5"}
    assert set(plan.symbols(3)) == {"c1", "c2"}
    assert plan.subvertices("c1") == {"b1", "b2"}
    assert plan.subvertices("c2") == {"b3", "b4", "b5"}
    g = plan.ground_vertices
    room3 = ground_of(emp, "Room 3")
    assert {"h1", "h2", "ec1", "wc1"} <= g("b1")
    assert not g("b1") & room3
    assert g("b2") == {"ec2"} | room3
    assert g("b3") == {"ec3", "ec4", "ec5", "l2"}
    assert g("b4") <= ground_of(emp, "West Corridor", "Room 2")
    assert ground_of(emp, "Room 1", "Room 4") | {"l1"} <= g("b5")


def test_office_translations_of_fig7(office: World) -> None:
    model: MultiAHGraph = office.model
    emp = model.hierarchy("employee")

    def up(sym: str, level: int) -> set[str]:
        return labels(emp, model.translate(sym, "planning", "employee", level))

    assert up("b1", 1) == {"Hall", "East Corridor", "West Corridor"}
    assert up("b2", 1) == {"East Corridor", "Room 3"}
    assert up("b3", 1) == {"East Corridor", "Sam's Office"}
    assert up("c1", 1) == {"Hall", "East Corridor", "West Corridor", "Room 3"}
    assert up("c2", 1) == {
        "Sam's Office",
        "East Corridor",
        "West Corridor",
        "Room 1",
        "Room 2",
        "Room 4",
    }
    assert up("c1", 2) == up("c2", 2) == {"West", "Middle", "East"}
    assert up("c1", 3) == up("c2", 3) == {"Office"}


def test_office_avoiding_west_corridor_and_room2_discards_exactly_b4(office: World) -> None:
    plan = office.model.hierarchy("planning")
    emp = office.model.hierarchy("employee")
    avoided = ground_of(emp, "West Corridor", "Room 2")
    inside = {b for b in plan.symbols(2) if plan.ground_vertices(b) <= avoided}
    assert inside == {"b4"}


def test_office_abstract_adjacencies(office: World) -> None:
    plan = office.model.hierarchy("planning")
    l2, l3 = plan.level(2), plan.level(3)
    assert adjacent(l2, "b1", "b2")
    assert adjacent(l2, "b2", "b3")
    assert not adjacent(l2, "b1", "b3")
    assert adjacent(l3, "c1", "c2")
    # With b4 discarded, the only (so the shortest) L2 route from b1 to b3 is b1, b2, b3.
    assert route(nav_graph(l2, without={"b4"}), "b1", "b3") == ["b1", "b2", "b3"]
    assert nx.has_path(nav_graph(l2, without={"b2"}), "b1", "b3")  # round the West


def test_office_final_plan_via_hall_east_corridor_sams_office(office: World) -> None:
    emp = office.model.hierarchy("employee")
    ground = office.model.ground
    allowed = ground_of(emp, "Hall", "East Corridor", "Sam's Office")
    g = nav_graph(ground, without=set(ground.vertices) - allowed)
    expected = ["h1", "h2", "ec1", "ec2", "ec3", "ec4", "ec5", "l2"]
    assert route(g, "h1", "l2") == expected
    # It is also the cheapest route in the whole office (the West is longer).
    assert route(nav_graph(ground), "h1", "l2") == expected
    assert [ground.vertices[v].label for v in expected[-2:]] == [
        "Sam's Office door B",
        "Sam's Office Entrance B",
    ]


# -- wheelchair (Sec. IV, Figs. 9-10) ------------------------------------------------------

RING_ENTRANCES = [6, 5, 4, 3, 2, 1, 10, 11, 12, 13, 14, 15, 16, 17, 18, 9, 8, 7]
CORRIDOR_ENTRANCES = {
    "Corridor 1": range(1, 5),
    "Corridor 2": range(5, 10),
    "Corridor 3": range(10, 13),
    "Corridor 4": range(13, 19),
}
KEY_SOURCES = {  # who or what has a key -> (key, office)
    "keybox": ("key4", 7),
    "peter": ("key3", 1),
    "mark": ("key2", 11),
    "mary": ("key1", 12),
}


def entrances(path: Sequence[str]) -> list[str]:
    """The entrances of offices and Door 11 along ``path``."""
    return [v for v in path if v == "door11" or (v[0] == "e" and v[1:].isdigit())]


def test_wheelchair_ground(wheelchair: World) -> None:
    ground = wheelchair.model.ground
    assert wheelchair.robot == "r6"
    for k in range(1, 19):
        e, d, r = (ground.vertices[f"{p}{k}"] for p in "edr")
        assert (e.type, e.label) == ("place", f"entrance office {k}")
        assert (d.type, d.label) == ("door", f"door of office {k}")
        assert (r.type, r.label) == ("place", f"office {k}")
        assert adjacent(ground, e.id, d.id)
        assert adjacent(ground, d.id, r.id)
        expected = {9: "locked", 14: "closed"}.get(k, "open")
        assert d.annotations["state"] == expected
    assert ground.vertices["desk"].label == "Desk"
    assert adjacent(ground, "r9", "desk")
    door11 = ground.vertices["door11"]
    assert (door11.type, door11.label, door11.annotations["state"]) == ("door", "Door 11", "open")
    # The desk lies behind the locked door.
    assert not nx.has_path(nav_graph(ground, without={"d9"}), "r6", "desk")


def test_wheelchair_corridor_ring_order(wheelchair: World) -> None:
    user = wheelchair.model.hierarchy("user")
    corridor = ground_of(wheelchair.model.hierarchy("user"), *CORRIDOR_ENTRANCES)
    g = nav_graph(wheelchair.model.ground, without=set(wheelchair.model.ground.vertices) - corridor)
    assert all(g.out_degree(v) == 2 for v in g)  # a simple cycle
    walk = ["e6", "e5"]
    while True:
        (nxt,) = set(g.successors(walk[-1])) - {walk[-2]}
        if nxt == "e6":
            break
        walk.append(nxt)
    assert len(walk) == len(corridor)
    assert entrances(walk) == [f"e{k}" for k in RING_ENTRANCES[:7]] + ["door11"] + [
        f"e{k}" for k in RING_ENTRANCES[7:]
    ]
    for label, ks in CORRIDOR_ENTRANCES.items():
        assert {f"e{k}" for k in ks} <= ground_of(user, label)
    assert "door11" in ground_of(user, "Corridor 3")


def test_wheelchair_objects(wheelchair: World) -> None:
    ground = wheelchair.model.ground
    rel = {(e.type, e.ini, e.ter) for e in ground.edges.values() if e.type != "nav"}
    assert rel == {
        ("at", "keybox", "r7"),
        ("in", "key4", "keybox"),
        ("at", "peter", "r1"),
        ("holds", "peter", "key3"),
        ("at", "mark", "r11"),
        ("holds", "mark", "key2"),
        ("at", "mary", "r12"),
        ("holds", "mary", "key1"),
        *(("opens", f"key{i}", "d9") for i in range(1, 5)),
    }
    names = {v: ground.vertices[v].label for v in ("keybox", "peter", "mark", "mary")}
    assert names == {"keybox": "KeyBox", "peter": "Peter", "mark": "Mark", "mary": "Mary"}
    assert all(ground.vertices[f"key{i}"].label == f"key{i}" for i in range(1, 5))


def test_wheelchair_user_hierarchy(wheelchair: World) -> None:
    user = wheelchair.model.hierarchy("user")
    assert (user.kind.value, user.owner) == ("communication", "user")
    rooms = {f"Room {k}" for k in range(1, 19)}
    # The people and things the user talks about are level-1 symbols of their own, so that
    # PlanUp keeps them: "TAKE a Key from the KeyBox", "ASK Peter for a Key".
    west_objects = {"Peter", "key3", "KeyBox", "key4"}
    east_objects = {"Mark", "key2", "Mary", "key1"}
    objects = west_objects | east_objects
    assert labels(user, user.symbols(1)) == rooms | set(CORRIDOR_ENTRANCES) | objects
    for k in range(1, 19):
        extra = {"desk"} if k == 9 else set()
        assert ground_of(user, f"Room {k}") == {f"d{k}", f"r{k}"} | extra
    for s in user.symbols(1):
        if user.label(s) in objects:
            (vertex,) = user.ground_vertices(s)
            assert user.label(vertex) == user.label(s)
    # The derived superedges tie each object to its room: Peter at Room 1, key3 held by Peter.
    level1 = user.level(1)
    relations = {
        (e.type, user.label(e.ini), user.label(e.ter))
        for e in level1.edges.values()
        if e.type != "nav"
    }
    assert {
        ("at", "Peter", "Room 1"),
        ("holds", "Peter", "key3"),
        ("at", "KeyBox", "Room 7"),
        ("in", "key4", "KeyBox"),
        ("at", "Mary", "Room 12"),
        ("opens", "key1", "Room 9"),
    } <= relations
    wings = {user.label(b): labels(user, user.subvertices(b)) for b in user.symbols(2)}
    assert wings == {
        "West Wing": {"Corridor 1", "Corridor 2"}
        | {f"Room {k}" for k in range(1, 10)}
        | west_objects,
        "East Wing": {"Corridor 3", "Corridor 4"}
        | {f"Room {k}" for k in range(10, 19)}
        | east_objects,
    }


def test_goal_annotations_mark_the_places_one_goes_to() -> None:
    # "go to Sam's Office" ends at Entrance B in the text; "GO to Room 9" at the Desk.
    for name, vertex in (("office", "l2"), ("wheelchair", "desk")):
        ground = load_example(name).model.ground
        marked = {v.id for v in ground if v.annotations.get("goal") is True}
        assert marked == {vertex}, name


def test_wheelchair_planning_hierarchy(wheelchair: World) -> None:
    plan = wheelchair.model.hierarchy("planning")
    assert plan.height == 3
    assert 2 <= len(plan.symbols(3)) <= 3
    assert len(plan.symbols(1)) > len(plan.symbols(2)) > len(plan.symbols(3))
    # Rooms 11 and 12, with Mark, Mary and their keys, under one L2 symbol: ASK {Mark, Mary}.
    (b,) = {plan.supervertex(v, 2) for v in ("r11", "r12", "mark", "mary", "key1", "key2")}
    assert b is not None
    assert plan.supervertex("mark", 1) != plan.supervertex("mary", 1)
    # Door 11 is a symbol of its own on L1, so rejecting it leaves the rest of the corridor.
    door11 = plan.supervertex("door11", 1)
    assert door11 is not None
    assert plan.ground_vertices(door11) == {"door11"}


def key_trip(g: nx.DiGraph[str], office: int) -> tuple[float, list[str], list[str]]:
    """The cost and the two legs of the trip r6 -> inside ``office`` (the key) -> desk."""
    out = route(g, "r6", f"r{office}")
    back = route(g, f"r{office}", "desk")
    return cost(g, out) + cost(g, back), out, back


def test_wheelchair_key_orderings(wheelchair: World) -> None:
    g = nav_graph(wheelchair.model.ground)
    user = wheelchair.model.hierarchy("user")
    trips = {who: key_trip(g, office) for who, (_, office) in KEY_SOURCES.items()}
    c = {who: trip[0] for who, trip in trips.items()}
    # The KeyBox in Room 7 first, then Peter in Room 1, then Mark and Mary (equal or nearly).
    assert c["keybox"] < c["peter"] < min(c["mark"], c["mary"])
    assert math.isclose(c["mark"], c["mary"], rel_tol=0.02)
    legs = {who: (regions(user, t[1]), regions(user, t[2])) for who, t in trips.items()}
    assert legs["keybox"] == (
        ["Room 6", "Corridor 2", "Room 7"],
        ["Room 7", "Corridor 2", "Room 9"],
    )
    assert legs["peter"] == (
        ["Room 6", "Corridor 2", "Corridor 1", "Room 1"],
        ["Room 1", "Corridor 1", "Corridor 2", "Room 9"],
    )
    for who, room in (("mark", "Room 11"), ("mary", "Room 12")):
        assert legs[who] == (
            ["Room 6", "Corridor 2", "Corridor 1", "Corridor 3", room],
            [room, "Corridor 3", "Corridor 4", "Corridor 2", "Room 9"],
        )
    closed = "d14"
    assert all(closed not in leg for t in trips.values() for leg in t[1:])


def test_wheelchair_routes_round_door11(wheelchair: World) -> None:
    ground = wheelchair.model.ground
    g = nav_graph(ground)
    ring = [f"e{k}" for k in (6, 5, 4, 3, 2, 1, 10)] + ["door11", "e11", "e12"]
    assert entrances(route(g, "e6", "e12")) == ring
    other_way = [f"e{k}" for k in (6, 7, 8, 9, 18, 17, 16, 15, 14, 13, 12)]
    assert entrances(route(nav_graph(ground, without={"door11"}), "e6", "e12")) == other_way
    back = [f"e{k}" for k in (12, 13, 14, 15, 16, 17, 18, 9)]
    assert entrances(route(g, "e12", "e9")) == back
    # The paper's final plan: out by 7, 8, 9, 18..13 to office 12, back by 13..18 to 9.
    g_no11 = nav_graph(ground, without={"door11"})
    out, home = route(g_no11, "r6", "r12"), route(g_no11, "r12", "desk")
    assert out[:3] == ["r6", "d6", "e6"]
    assert out[-2:] == ["d12", "r12"]
    assert home[-4:] == ["e9", "d9", "r9", "desk"]
    assert entrances(home) == back


def test_wheelchair_file_is_what_the_generator_writes(monkeypatch: pytest.MonkeyPatch) -> None:
    script = Path(__file__).resolve().parent.parent / "scripts" / "make_wheelchair.py"
    if not script.exists():
        pytest.skip("the generator script is not part of an installed package")
    spec = importlib.util.spec_from_file_location("make_wheelchair", script)
    assert spec is not None
    assert spec.loader is not None
    module: ModuleType = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)
    spec.loader.exec_module(module)
    assert module.render() == example_path("wheelchair").read_text(encoding="utf-8")
