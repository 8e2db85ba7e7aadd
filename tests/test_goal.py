"""The goal rule (planning/goal.py): one ranking for ``plan --goal`` and the session."""

from __future__ import annotations

import pytest

from multihier.interaction import goal as session_goal
from multihier.interaction.goal import distances, goal_candidates
from multihier.model import AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.model.abstraction import Abstraction
from multihier.model.hierarchy import HierarchyKind
from multihier.planning import goal as plan_goal
from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.planning.goal import GoalError, rank_goal_places, refine_symbol, robot_distances
from multihier.world import World, list_examples, load_example
from multihier.world.generate import generate_building


def _worlds() -> list[tuple[str, World]]:
    out = [(name, load_example(name)) for name in list_examples()]
    for places, seed in ((100, 0), (200, 1), (300, 2)):
        world = generate_building(places, seed)
        planning = build_planning_hierarchy(world.model.ground)
        out.append((f"building {places}/{seed}", with_planning_hierarchy(world, planning)))
    return out


WORLDS = _worlds()


def _symbols(world: World) -> list[tuple[str, frozenset[str]]]:
    """Every symbol of every level of every hierarchy and of the ground whose id names it alone,
    with its ground vertices."""
    model = world.model
    found: dict[str, list[frozenset[str]]] = {v: [frozenset([v])] for v in model.ground.vertices}
    for h in model.hierarchies.values():
        for level in h.levels[1:]:
            for s in level.vertices:
                found.setdefault(s, []).append(h.ground_vertices(s))
    return [(s, m[0]) for s, m in sorted(found.items()) if len(m) == 1]


@pytest.mark.parametrize(("name", "world"), WORLDS, ids=[n for n, _ in WORLDS])
def test_plan_goal_and_the_session_agree_on_every_symbol(name: str, world: World) -> None:
    model = world.model
    people = [h for h in model.hierarchies.values() if h.kind is HierarchyKind.COMMUNICATION]
    assert people, name
    symbols = _symbols(world)
    assert len(symbols) > len(model.ground)  # the upper levels are compared too
    reach = distances(model.ground, world.robot)
    for person in people:
        for symbol, members in symbols:
            session = goal_candidates(
                model.ground, members, robot=world.robot, person=person, reach=reach
            )
            assert refine_symbol(world, symbol, person=person) == session[0], (name, symbol)
            if len(people) == 1:
                assert refine_symbol(world, symbol) == session[0], (name, symbol)


def test_the_shipped_worlds_go_where_the_texts_go() -> None:
    office = load_example("office")
    assert refine_symbol(office, "Sam's Office") == "l2"  # goal: true
    assert refine_symbol(office, "East") in {"r3", "r4"}  # a room, not the corridor
    wheelchair = load_example("wheelchair")
    assert refine_symbol(wheelchair, "Room 9") == "desk"
    assert refine_symbol(wheelchair, "mary") == "r12"  # a person: where she is


def test_the_robot_is_an_optional_tie_break() -> None:
    world = generate_building(100, 0)
    room = "room-f1A-1"  # door d1, then place 1; places 2, 3, 4 equally deep behind it
    members = world.model.hierarchy("occupant").ground_vertices(room)
    # with the robot (a World): the cheapest of the deepest; without (a model): the least id
    assert refine_symbol(world, room) == "f1A-r1-3"
    assert refine_symbol(world.model, room) == "f1A-r1-2"
    ranked = rank_goal_places(world.model.ground, members)
    assert ranked[:3] == ["f1A-r1-2", "f1A-r1-3", "f1A-r1-4"]
    assert ranked[-1] == "f1A-d1"  # doors last
    near = rank_goal_places(world.model.ground, members, robot=world.robot)
    assert near[0] == "f1A-r1-3"
    # the robot's own place comes first within its tier: it is there already
    assert rank_goal_places(world.model.ground, members, robot="f1A-r1-1")[0] == "f1A-r1-1"


def _model() -> tuple[MultiAHGraph, Hierarchy]:
    """A corridor a - b - c with a room c - d - e behind it; a key k in a box x at e; an
    isolated place z. The person calls {a, b} "West Corridor"."""
    nav = [("a", "b"), ("b", "c"), ("c", "d"), ("d", "e")]
    edges = [Edge(f"{u}{v}", u, v) for u, v in nav] + [Edge(f"{v}{u}", v, u) for u, v in nav]
    edges += [Edge("kx", "k", "x", "in", 0), Edge("xe", "x", "e", "at", 0)]
    ground = AnnotatedGraph(
        [
            Vertex("a", label="west end"),
            Vertex("b", label="middle"),
            Vertex("c", "door", "the door"),
            Vertex("d"),
            Vertex("e", label="inner desk"),
            Vertex("k", "key", "the key"),
            Vertex("x", "keybox", "the box"),
            Vertex("z", label="nowhere", annotations={"goal": True}),
        ],
        edges,
    )
    groups = {"west": ["a", "b"], "room": ["c", "d", "e", "k", "x", "z"]}
    a = Abstraction.from_grouping(ground, groups, labels={"west": "West Corridor"})
    person = Hierarchy("p", "communication", [a], owner="p")
    return MultiAHGraph(ground, [person]), person


def test_the_tiers_depth_and_reach() -> None:
    model, person = _model()
    ground = model.ground
    everything = frozenset(ground.vertices)
    room = person.ground_vertices("room")
    # goal: true first; then a place that is no corridor nor door, deepest first; doors last
    assert rank_goal_places(ground, room) == ["z", "e", "d", "c"]
    # no boundary, no depth: labelled places first, then by id
    assert rank_goal_places(ground, everything) == ["z", "a", "b", "e", "d", "c"]
    # the person's word "West Corridor" makes a and b corridor places, after d and e
    assert rank_goal_places(ground, {"a", "b", "d"}, people=[person]) == ["d", "a", "b"]
    assert rank_goal_places(ground, {"a", "b", "d"})[0] == "a"  # b borders the door: a is deeper
    # with the robot: nearest first where depth ties, the unreachable z is no candidate, and
    # the robot's place comes first within its tier
    assert rank_goal_places(ground, everything, robot="c") == ["b", "d", "a", "e", "c"]
    assert rank_goal_places(ground, everything, robot="a") == ["a", "b", "d", "e", "c"]
    assert refine_symbol(model, "room") == "z"  # no robot, no reach
    assert robot_distances(ground, "a", without=frozenset({"c"})) == {"a": 0.0, "b": 1.0}
    with pytest.raises(GoalError, match="reached"):
        goal_candidates(ground, {"z"}, robot="a", person=person)


def test_objects_stand_for_where_they_are() -> None:
    model, person = _model()
    assert rank_goal_places(model.ground, {"x"}) == ["e"]
    assert rank_goal_places(model.ground, {"k"}) == ["e"]  # in the box, the box at e
    assert refine_symbol(model, "the key") == "e"
    assert goal_candidates(model.ground, {"k"}, robot="a", person=person) == ["e"]
    assert rank_goal_places(model.ground, {"k"}, forbidden=frozenset({"x"})) == []


def test_one_goal_error() -> None:
    assert session_goal.GoalError is plan_goal.GoalError
    ground = AnnotatedGraph([Vertex("a"), Vertex("o", "person")], [])
    with pytest.raises(GoalError, match="'o'"):
        refine_symbol(ground, "o")
