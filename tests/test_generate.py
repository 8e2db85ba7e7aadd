"""The building generator (world/generate.py): size, determinism, solvability, the layout."""

from __future__ import annotations

import math
import re
from collections import Counter

import networkx as nx
import pytest

from multihier.errors import MultihierError
from multihier.model import AnnotatedGraph
from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.world import World, dump_world, loads_world
from multihier.world.generate import LIFT_COST, STAIRS_COST, generate_building, sample_tasks

SMALL = [(100, 0), (100, 1), (100, 2), (250, 3), (1000, 0), (1000, 1)]


# -- helpers -------------------------------------------------------------------------------


def nav_graph(g: AnnotatedGraph) -> nx.DiGraph[str]:
    """The nav part of the ground graph, as networkx sees it."""
    out: nx.DiGraph[str] = nx.DiGraph()
    out.add_nodes_from(v.id for v in g if any(e.type == "nav" for e in g.out_edges(v.id)))
    out.add_edges_from((e.ini, e.ter) for e in g.edges.values() if e.type == "nav")
    return out


def doors(g: AnnotatedGraph, state: str) -> list[str]:
    return [v.id for v in g if v.type == "door" and v.annotations.get("state") == state]


def key_places(g: AnnotatedGraph) -> dict[str, str]:
    """For each locked door, the place where its key is (in a key box there, or held there)."""
    at = {e.ini: e.ter for e in g.edges.values() if e.type == "at"}
    where: dict[str, str] = {}
    for e in g.edges.values():
        if e.type == "in":
            where[e.ini] = at[e.ter]
        elif e.type == "holds":
            where[e.ter] = at[e.ini]
    opens = {e.ter: e.ini for e in g.edges.values() if e.type == "opens"}
    return {d: where[opens[d]] for d in doors(g, "locked")}


# -- size and determinism ------------------------------------------------------------------


@pytest.mark.parametrize(("places", "seed"), [*SMALL, (3000, 2), (7000, 5)])
def test_the_size_is_within_ten_percent(places: int, seed: int) -> None:
    world = generate_building(places, seed)
    n = len(world.model.ground)
    assert abs(n - places) <= places // 10, n


def test_the_same_seed_gives_the_same_world() -> None:
    a, b = generate_building(500, 11), generate_building(500, 11)
    assert a == b
    assert dump_world(a) == dump_world(b)
    assert generate_building(500, 12) != a


def test_sizes_outside_the_range_are_refused() -> None:
    for places in (99, 100_001, -5):
        with pytest.raises(MultihierError, match="places"):
            generate_building(places)


# -- solvability ---------------------------------------------------------------------------


@pytest.mark.parametrize(("places", "seed"), SMALL)
def test_each_key_is_reachable_without_passing_its_door(places: int, seed: int) -> None:
    world = generate_building(places, seed)
    g = world.model.ground
    nav = nav_graph(g)
    keys = key_places(g)
    assert keys, "every generated building has a locked door"
    for door, place in keys.items():
        without = nav.copy()
        without.remove_node(door)
        assert nx.has_path(without, world.robot, place), (door, place)


@pytest.mark.parametrize(("places", "seed"), [*SMALL, (5000, 4)])
def test_every_locked_door_can_be_opened_in_some_order(places: int, seed: int) -> None:
    world = generate_building(places, seed)
    g = world.model.ground
    nav = nav_graph(g)
    keys = key_places(g)
    locked = set(keys)
    opened: set[str] = set()
    while True:
        reach = nx.descendants(nav.subgraph(set(nav) - (locked - opened)), world.robot)
        reach.add(world.robot)
        new = {d for d in locked - opened if keys[d] in reach}
        if not new:
            break
        opened |= new
    assert opened == locked
    assert reach == set(nav)  # then every place of the building is reachable


def test_buildings_have_every_kind_of_door_and_key() -> None:
    world = generate_building(1000, 0)
    g = world.model.ground
    assert len(doors(g, "open")) > len(doors(g, "closed")) > 0
    assert doors(g, "locked")
    kinds = {e.type for e in g.edges.values()}
    assert {"nav", "at", "in", "holds", "opens"} <= kinds
    assert any(v.type == "keybox" for v in g)
    assert any(v.type == "person" for v in g)
    # some key lies behind another locked door
    rooms = world.model.hierarchy("occupant").abstractions[0]
    door_of = {rooms.supervertex(d): d for d in doors(g, "locked")}
    behind = [d for d, place in key_places(g).items() if rooms.supervertex(place) in door_of]
    assert behind
    # and never behind its own door
    assert all(door_of.get(rooms.supervertex(p)) != d for d, p in key_places(g).items())


# -- layout, weights, labels ---------------------------------------------------------------


def test_every_vertex_has_coordinates_and_nav_weights_are_distances() -> None:
    world = generate_building(2000, 6)
    g = world.model.ground
    assert all(v.position is not None and len(v.position) == 3 for v in g)
    floors = {v.position[2] for v in g if v.position is not None}
    assert len(floors) >= 2
    fixed = 0
    for e in g.edges.values():
        if e.type != "nav":
            assert e.weight == 0.0
            continue
        a, b = g.vertices[e.ini].position, g.vertices[e.ter].position
        assert a is not None
        assert b is not None
        if e.label in {"stairs", "lift"}:
            assert e.weight == (STAIRS_COST if e.label == "stairs" else LIFT_COST)
            fixed += 1
        else:
            assert a[2] == b[2]
            assert math.isclose(e.weight, math.dist(a, b)), e.id
    assert fixed == 4 * (len(floors) - 1)
    # nav edges come in pairs
    pairs = {(e.ini, e.ter) for e in g.edges.values() if e.type == "nav"}
    assert all((b, a) in pairs for a, b in pairs)


def test_labels_read_like_a_building() -> None:
    g = generate_building(1000, 1).model.ground
    labels = [v.label or "" for v in g]
    assert any(re.fullmatch(r"Floor \d+ / Wing [A-D] / Room \d+ / place \d", s) for s in labels)
    assert any(re.fullmatch(r"corridor [A-D]\d+(\.\d+)? waypoint \d+", s) for s in labels)
    assert any(re.fullmatch(r"door of room [A-D]\d+-\d+", s) for s in labels)
    assert any(re.fullmatch(r"entrance of room [A-D]\d+-\d+", s) for s in labels)
    assert all(v.label for v in g)


def test_rooms_are_dead_ends_with_one_to_four_places() -> None:
    world = generate_building(800, 2)
    g = world.model.ground
    nav = nav_graph(g).to_undirected()
    all_doors = doors(g, "open") + doors(g, "closed") + doors(g, "locked")
    rest = nav.copy()
    rest.remove_nodes_from(all_doors)
    part_of = {v: k for k, part in enumerate(nx.connected_components(rest)) for v in part}
    main = part_of[world.robot]
    sizes = Counter(part_of.values())
    rooms: dict[int, list[str]] = {}
    for d in all_doors:
        parts = {part_of[x] for x in nav.neighbors(d)}
        assert len(parts) == 2, d
        assert main in parts, d
        (room,) = parts - {main}
        rooms.setdefault(room, []).append(d)
        assert 1 <= sizes[room] <= 4, d
    assert all(len(ds) == 1 for ds in rooms.values())  # one door per room
    assert len(rooms) == len(sizes) - 1  # every part but the corridors is a room


# -- the occupant's hierarchy --------------------------------------------------------------


def test_the_occupant_hierarchy_has_rooms_wings_and_floors() -> None:
    world = generate_building(3000, 3)
    occupant = world.model.hierarchy("occupant")
    assert occupant.kind.value == "communication"
    assert occupant.owner == "occupant"
    assert occupant.level_names == ("ground", "rooms", "wings", "floors")
    assert world.model.check() == []
    assert set(world.model.hierarchies) == {"occupant"}  # no planning hierarchy
    types = {v.type for v in occupant.levels[1]}
    assert types == {"room", "corridor", "hall"}
    floors = occupant.levels[3]
    assert [v.label for v in floors] == [f"Floor {f}" for f in range(1, len(floors) + 1)]
    assert len(floors) >= 2
    (room,) = occupant.find("Floor 1 / Wing A / Room 1")
    assert occupant.level_of(room) == 1
    ground = occupant.ground_vertices(room)
    assert any(world.model.ground.vertices[v].type == "door" for v in ground)
    assert occupant.label(occupant.supervertex(room, 2) or "") == "Floor 1 / Wing A"


# -- files and tasks -----------------------------------------------------------------------


def test_a_generated_world_survives_a_round_trip() -> None:
    world = generate_building(150, 8)
    planned = with_planning_hierarchy(world, build_planning_hierarchy(world.model.ground))
    for w in (world, planned):
        back = loads_world(dump_world(w))
        assert isinstance(back, World)
        assert back == w
        assert back.model.check() == []


def test_sample_tasks_are_places_some_behind_locked_doors() -> None:
    world = generate_building(1000, 0)
    g = world.model.ground
    tasks = sample_tasks(world, 12, seed=3)
    assert len(tasks) == len(set(tasks)) == 12
    assert all(g.vertices[t].type == "place" for t in tasks)
    assert world.robot not in tasks
    nav = nav_graph(g)
    nav.remove_nodes_from(doors(g, "locked"))
    free = nx.descendants(nav, world.robot)
    behind = [t for t in tasks if t not in free]
    assert 1 <= len(behind) < len(tasks)
    assert sample_tasks(world, 12, seed=3) == tasks
    assert sample_tasks(world, 12, seed=4) != tasks
    assert sample_tasks(world, 0) == []
    everything = sample_tasks(world, 10**6)
    assert len(everything) == sum(1 for v in g if v.type == "place") - 1


@pytest.mark.slow
def test_the_largest_building() -> None:
    world = generate_building(100_000, 0)
    assert abs(len(world.model.ground) - 100_000) <= 10_000
    h = build_planning_hierarchy(world.model.ground)
    assert with_planning_hierarchy(world, h).model.check() == []
    assert len(h.levels[-1]) <= 8
