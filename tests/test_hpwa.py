"""HPWA (planning/hpwa.py, levels.py, region.py, alternatives.py): plans that validate on the
ground with unified-planning's validator, backtracking, forbidden and allowed regions, stop
levels and alternatives."""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import pytest

import multihier.planning.hpwa as hpwa_module
from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.planning.alternatives import alternatives, signature
from multihier.planning.construct import build_planning_hierarchy, with_planning_hierarchy
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import HPWAResult, HPWAStatus, flat_plan, hpwa, plan_cost
from multihier.planning.levels import Levels
from multihier.planning.plan import Plan
from multihier.planning.planners import GroundAction, PlannerResult, PlannerStatus
from multihier.planning.problem import (
    build_problem,
    parse_goal,
    to_unified_planning,
    validate_plan,
)
from multihier.planning.region import (
    RegionCache,
    ground_of,
    isolate,
    region,
    restrict_hierarchy,
)
from multihier.planning.state import Fact
from multihier.planning.validate import check_plan
from multihier.world import World, load_example
from multihier.world.generate import generate_building, sample_tasks

FAST = "pyperplan"  # in process: a few milliseconds per small problem


@functools.cache
def _example(name: str) -> World:
    return load_example(name)


def _up_valid(world: World, goal: str | Sequence[Fact], result: HPWAResult) -> None:
    """Assert that unified-planning's validator accepts the plan on the whole ground problem."""
    assert result.status is HPWAStatus.SOLVED, result.message
    assert result.plan is not None
    assert result.level == 0
    assert result.validated
    domain = resolve_domain(world)
    facts = parse_goal(world, goal) if isinstance(goal, str) else tuple(goal)
    problem = build_problem(
        world.model.ground, domain, robot=world.robot, goal=facts, facts=world.facts
    )
    names = problem.names
    steps = [(a.name, [names.name(x) for x in a.args]) for a in result.plan]
    verdict = validate_plan(problem, steps, to_unified_planning(problem))
    assert verdict.valid, (verdict.reason, str(result.plan))


# -- shipped worlds -------------------------------------------------------------------------------


def test_wheelchair_with_fast_downward_goes_down_every_level() -> None:
    w = _example("wheelchair")
    r = hpwa(w, "desk")
    _up_valid(w, "desk", r)
    assert [rec.level for rec in r.levels] == [3, 2, 1, 0]
    assert r.planner == "fast-downward"
    assert not r.fell_back_flat
    # the key is fetched from the KeyBox of office 7, the nearest one
    assert "(TAKE key4 keybox r7)" in str(r.plan)
    assert r.cost == pytest.approx(plan_cost(w.model.ground, r.plan or Plan(), resolve_domain(w)))
    level1 = r.levels[2]
    assert level1.plan.symbols() <= set(w.model.hierarchy("planning").symbols(1))
    assert level1.symbols < set(w.model.hierarchy("planning").symbols(1))
    assert r.levels[-1].symbols < set(w.model.ground.vertices)  # refined, not flat
    assert all(rec.facts > 0 and rec.attempts >= 1 for rec in r.levels)


def test_office_world_plan_validates() -> None:
    w = _example("office")
    r = hpwa(w, "Sam's Office", planner=FAST)
    _up_valid(w, "Sam's Office", r)
    assert [rec.level for rec in r.levels] == [3, 2, 1, 0]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "goals"),
    [
        ("wheelchair", ["desk", "r14", "r18", "e13", "Room 1"]),
        ("office", ["Sam's Office", "r3", "l2", "wc2", "h1"]),
    ],
)
def test_shipped_worlds_plans_validate(name: str, goals: list[str]) -> None:
    w = _example(name)
    for goal in goals:
        _up_valid(w, goal, hpwa(w, goal, planner=FAST))


def test_a_goal_that_holds_already_gives_the_empty_plan() -> None:
    w = _example("wheelchair")
    r = hpwa(w, w.robot, planner=FAST)
    assert r.solved
    assert r.plan == Plan()
    assert r.cost == 0.0
    assert r.validated


def test_flat_plan_is_one_ground_level() -> None:
    w = _example("wheelchair")
    r = flat_plan(w, "desk", planner=FAST)
    _up_valid(w, "desk", r)
    assert [rec.level for rec in r.levels] == [0]
    assert r.levels[0].symbols == frozenset(w.model.ground.vertices)
    assert not r.fell_back_flat


# -- generated buildings ------------------------------------------------------------------------


def _generated(places: int, seed: int) -> World:
    w = generate_building(places, seed)
    return with_planning_hierarchy(w, build_planning_hierarchy(w.model.ground))


def test_a_small_generated_building_validates() -> None:
    w = _generated(100, 7)
    goal = sample_tasks(w, 1, 7)[0]
    _up_valid(w, goal, hpwa(w, goal, planner=FAST))


@pytest.mark.slow
@pytest.mark.parametrize(("places", "seed"), [(100, 1), (150, 2), (200, 3), (250, 4), (300, 5)])
def test_seeded_sweep_of_generated_buildings(places: int, seed: int) -> None:
    w = _generated(places, seed)
    for goal in sample_tasks(w, 2, seed):  # one of them behind a locked door
        _up_valid(w, goal, hpwa(w, goal, planner=FAST))


@pytest.mark.slow
def test_generated_building_with_fast_downward() -> None:
    w = _generated(300, 11)
    for goal in sample_tasks(w, 3, 11):
        r = hpwa(w, goal)
        _up_valid(w, goal, r)
        f = flat_plan(w, goal)
        assert f.solved
        assert r.cost is not None
        assert f.cost is not None


# -- a world whose first abstract plan cannot be refined ----------------------------------------


def _locked_room_world(*, key: bool = True) -> World:
    """A corridor S-c1-...-c8; off c3 a room region R = {e, d (locked), r, g} entered through
    its corridor place e (so R is not sealed and its door's state is dropped at level 1); the
    door's key lies in a key box at the far end k, out of reach of two rings of widening."""
    corridor = ["S", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "k"]
    vertices = [Vertex(v, position=(float(i), 0.0)) for i, v in enumerate(corridor)]
    vertices += [
        Vertex("e", position=(3.0, 1.0)),
        Vertex("d", "door", annotations={"state": "locked"}, position=(3.0, 2.0)),
        Vertex("r", position=(3.0, 3.0)),
        Vertex("g", label="goal", position=(3.0, 4.0)),
    ]
    pairs = list(itertools.pairwise(corridor))
    pairs += [("c3", "e"), ("e", "d"), ("d", "r"), ("r", "g")]
    edges = [Edge(f"{a}>{b}", a, b) for a, b in pairs] + [Edge(f"{b}>{a}", b, a) for a, b in pairs]
    if key:
        vertices += [Vertex("box", "keybox"), Vertex("key", "key")]
        edges += [
            Edge("box@k", "box", "k", "at", 0.0),
            Edge("key@box", "key", "box", "in", 0.0),
            Edge("key>d", "key", "d", "opens", 0.0),
        ]
    ground = AnnotatedGraph(vertices, edges, name="ground")
    groups1 = {
        "A": ["S", "c1"],
        "B": ["c2", "c3"],
        "R": ["e", "d", "r", "g"],
        "C": ["c4", "c5"],
        "D": ["c6", "c7"],
        "E": ["c8", "k", *(["box", "key"] if key else [])],
    }
    a1 = Abstraction.from_grouping(ground, groups1, name="L1")
    a2 = Abstraction.from_grouping(a1.upper, {"X": ["A", "B", "R"], "Y": ["C", "D", "E"]})
    h = Hierarchy("planning", "planning", [a1, a2])
    return World("locked", "a locked room", MultiAHGraph(ground, [h]), "indoor", "S")


@pytest.mark.parametrize("planner", [FAST, "fast-downward"])
def test_a_first_abstract_plan_that_cannot_be_refined_still_gives_a_valid_plan(
    planner: str,
) -> None:
    w = _locked_room_world()
    r = hpwa(w, "g", planner=planner)
    _up_valid(w, "g", r)
    assert not r.fell_back_flat
    assert any(t.startswith("isolate:d") for t in r.levels[0].backtracking)
    text = str(r.plan)
    assert "(TAKE key box k)" in text
    assert "(UNLOCK d key e)" in text
    # the level-1 plan after isolation fetches the key too
    assert r.levels[1].level == 1
    assert "TAKE" in str(r.levels[1].plan)


def test_without_isolation_hpwa_backtracks_to_a_whole_level(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(hpwa_module, "MAX_ISOLATION_ROUNDS", 0)
    w = _locked_room_world()
    r = hpwa(w, "g", planner=FAST)
    _up_valid(w, "g", r)
    tags = [t for rec in r.levels for t in rec.backtracking]
    assert "widen:1" in tags
    assert "flat" in tags or "whole-level" in tags


def test_hpwa_says_unsolvable_only_when_flat_planning_does() -> None:
    w = _locked_room_world(key=False)
    r = hpwa(w, "g", planner=FAST)
    f = flat_plan(w, "g", planner=FAST)
    assert f.status is HPWAStatus.UNSOLVABLE
    assert r.status is HPWAStatus.UNSOLVABLE
    assert r.fell_back_flat
    assert r.plan is None
    # a reachable goal of the same world is solved
    _up_valid(w, "c8", hpwa(w, "c8", planner=FAST))


def test_forbidding_every_key_makes_it_unsolvable_for_flat_planning_too() -> None:
    w = _example("wheelchair")
    forbidden = ground_of(w, ["Room 7", "Room 1", "Corridor 3"], "user")  # Mark, Mary cut off
    r = hpwa(w, "desk", planner=FAST, forbidden=forbidden)
    f = flat_plan(w, "desk", planner=FAST, forbidden=forbidden)
    assert r.status is HPWAStatus.UNSOLVABLE
    assert f.status is HPWAStatus.UNSOLVABLE


def test_a_goal_off_the_navigation_graph_is_unsolvable_without_a_planner() -> None:
    w = _locked_room_world()
    cut = ground_of(w, ["C"], "planning")  # the corridor beyond c3: the key is out of reach
    r = hpwa(w, "c8", planner=FAST, forbidden=cut)
    assert r.status is HPWAStatus.UNSOLVABLE
    assert "cannot be reached" in r.message
    assert r.levels == ()


# -- forbidden symbols and suggestions ---------------------------------------------------------


def test_forbidden_symbols_never_appear_in_a_returned_plan() -> None:
    w = _example("wheelchair")
    cases = ((["Room 7"], "user"), (["Room 7", "Room 1", "Corridor 4"], "user"), (["a7"], None))
    for words, hierarchy in cases:
        forbidden = ground_of(w, words, hierarchy)
        r = hpwa(w, "desk", planner=FAST, forbidden=forbidden)
        assert r.solved, r.message
        assert r.validated
        assert r.plan is not None
        assert not (r.plan.symbols() & forbidden)
        for rec in r.levels:
            assert rec.level != 0 or not (rec.symbols & forbidden)
    _up_valid(w, "desk", r)


@pytest.mark.slow
def test_with_a_key_forbidden_fast_downward_fetches_the_next_nearest() -> None:
    w = _example("wheelchair")
    for words, who in ((["Room 7"], "peter"), (["Room 7", "Room 1"], "mar")):
        r = hpwa(w, "desk", forbidden=ground_of(w, words, "user"))
        _up_valid(w, "desk", r)
        assert f"(ASK {who}" in str(r.plan)  # Peter, then Mark or Mary


def test_forbidding_the_robots_place_or_the_goal_is_an_error() -> None:
    w = _example("wheelchair")
    r = hpwa(w, "desk", planner=FAST, forbidden={"r6"})
    assert r.status is HPWAStatus.ERROR
    assert "robot's place 'r6'" in r.message
    r = hpwa(w, "desk", planner=FAST, forbidden=ground_of(w, ["Room 9"], "user"))
    assert r.status is HPWAStatus.ERROR
    assert "goal 'desk'" in r.message
    with pytest.raises(UnknownSymbolError):
        hpwa(w, "desk", planner=FAST, forbidden={"no-such-vertex"})


def test_a_suggested_region_is_respected() -> None:
    w = _example("wheelchair")
    words = ["Room 6", "Corridor 2", "Corridor 1", "Room 1", "Room 9"]
    suggested = ground_of(w, words, "user")
    r = hpwa(w, "desk", planner=FAST, allowed=suggested)
    _up_valid(w, "desk", r)
    assert r.plan is not None
    objects = {"peter", "key3"}  # Peter is at r1, in the region: he and his key come along
    assert r.plan.symbols() <= suggested | objects
    assert "(ASK peter key3 r1)" in str(r.plan)
    for rec in r.levels:
        assert rec.level != 0 or rec.symbols <= suggested | objects


def test_a_suggested_region_without_a_key_is_unsolvable() -> None:
    w = _example("wheelchair")
    suggested = ground_of(w, ["Room 6", "Corridor 2", "Room 9"], "user")
    r = hpwa(w, "desk", planner=FAST, allowed=suggested)
    assert r.status is HPWAStatus.UNSOLVABLE
    assert r.fell_back_flat  # only flat planning may say so
    tight = hpwa(w, "desk", planner=FAST, allowed=ground_of(w, ["Corridor 2"], "user"))
    assert tight.status is HPWAStatus.UNSOLVABLE
    assert "cannot be reached" in tight.message  # the robot cannot even leave Room 6


def test_ground_of_resolves_ids_and_labels_of_any_hierarchy() -> None:
    w = _example("wheelchair")
    user, planning = w.model.hierarchy("user"), w.model.hierarchy("planning")
    assert ground_of(w, ["r6"]) == {"r6"}
    assert ground_of(w, ["Room 7"]) == user.ground_vertices("room7")  # a label
    assert ground_of(w, ["room7"], "user") == user.ground_vertices("room7")  # an id
    assert ground_of(w, ["a7"]) == planning.ground_vertices("a7") >= {"d7", "r7", "keybox"}
    assert ground_of(w, ["b2", "r9"]) == planning.ground_vertices("b2") | {"r9"}
    assert ground_of(w, ["KeyBox"]) == {"keybox"}
    with pytest.raises(UnknownSymbolError) as err:
        ground_of(w, ["Room 77"], "user")
    assert "Room 7" in err.value.suggestions
    with pytest.raises(UnknownSymbolError):
        ground_of(w, ["Room 7"], "planning")  # not a word of the planning hierarchy


# -- regions ----------------------------------------------------------------------------------


def test_restricting_a_hierarchy_filters_groups_and_rederives_superedges() -> None:
    w = _example("wheelchair")
    h = w.model.hierarchy("planning")
    gone = ground_of(w, ["a7", "a24"], "planning")
    keep = frozenset(w.model.ground.vertices) - gone
    r = restrict_hierarchy(h, keep)
    assert set(r.ground.vertices) == keep
    assert "a7" not in r.level(1)
    assert "a24" not in r.level(1)
    assert set(r.level(1).vertices) == set(h.level(1).vertices) - {"a7", "a24"}
    assert r.level(1).vertices["a9"].type == h.level(1).vertices["a9"].type
    # door11 (a24) was the only way between a23 and a25: no superedge joins them any more
    assert not [e for e in r.level(1).edges.values() if {e.ini, e.ter} & {"a24"}]
    b5_out = {e.ter for e in r.level(2).out_edges("b5")}
    assert "b6" not in b5_out
    assert "b6" in {e.ter for e in h.level(2).out_edges("b5")}
    assert restrict_hierarchy(h, w.model.ground.vertices) is h


def test_regions_are_cached_per_restriction() -> None:
    w = _example("wheelchair")
    cache = RegionCache(size=2)
    domain = resolve_domain(w)
    one = region(w.model, domain, "planning", frozenset({"r6", "d6", "e6"}), cache=cache)
    assert region(w.model, domain, "planning", frozenset({"r6", "d6", "e6"}), cache=cache) is one
    region(w.model, domain, "planning", None, cache=cache)
    region(w.model, domain, None, None, cache=cache)
    assert len(cache) == 2
    assert (
        region(w.model, domain, "planning", frozenset({"r6", "d6", "e6"}), cache=cache) is not one
    )


def test_isolating_a_door_makes_the_room_behind_it_a_symbol_entered_through_it() -> None:
    w = _locked_room_world()
    h = w.model.hierarchy("planning")
    iso = isolate(h, ["d"], {"nav"})
    for level in (1, 2):
        door = iso.supervertex("d", level)
        room = iso.supervertex("g", level)
        assert door is not None
        assert room is not None
        assert iso.ground_vertices(door) == {"d"}
        assert iso.ground_vertices(room) == {"r", "g"}
        into_room = {e.ini for e in iso.level(level).in_edges(room) if e.type == "nav"}
        assert into_room == {door}
    assert iso.supervertex("g", 1) == "R"  # the largest part keeps the group's id
    assert iso.supervertex("e", 1) not in ("R", iso.supervertex("d", 1))
    assert isolate(h, [], {"nav"}) is h


def test_door_states_are_carried_up_only_to_sealed_symbols() -> None:
    w = _example("wheelchair")
    domain = resolve_domain(w)
    goal = parse_goal(w, "desk")
    levels = Levels(
        region(w.model, domain, "planning", None), domain, robot="r6", goal=goal, facts=()
    )
    one, two = levels.lifted(1), levels.lifted(2)
    assert Fact.of("locked", "a9") in one
    assert Fact.of("closed", "a9") in one
    assert Fact.of("closed", "a14") in one  # office 14's door is closed
    assert not [f for f in two if f.predicate in ("locked", "closed")]  # regions with corridors
    assert Fact.of("opens", "a7", "a9") in one  # local relations go up with their objects


# -- stop level, top level, timeouts, planner failures ---------------------------------------


def test_a_stop_level_returns_an_abstract_plan() -> None:
    w = _example("wheelchair")
    h = w.model.hierarchy("planning")
    r = hpwa(w, "desk", planner=FAST, stop_level=1)
    assert r.solved
    assert r.level == 1
    assert not r.validated
    assert r.plan is not None
    assert r.plan.symbols() <= set(h.symbols(1))
    assert [rec.level for rec in r.levels] == [3, 2, 1]
    assert "(UNLOCK a9 a7 a19)" in str(r.plan)
    ground = hpwa(w, "desk", planner=FAST)
    assert ground.plan is not None
    assert h.cover(ground.plan.symbols(), 1) >= r.plan.symbols()


def test_planning_can_start_below_the_top() -> None:
    w = _example("wheelchair")
    r = hpwa(w, "desk", planner=FAST, top_level=1)
    _up_valid(w, "desk", r)
    assert [rec.level for rec in r.levels] == [1, 0]
    with pytest.raises(HierarchyError):
        hpwa(w, "desk", planner=FAST, top_level=1, stop_level=2)


def test_no_time_gives_a_timeout() -> None:
    w = _example("wheelchair")
    r = hpwa(w, "desk", planner=FAST, timeout=0.0)
    assert r.status is HPWAStatus.TIMEOUT
    assert r.plan is None


@dataclass
class _Stub:
    """A planner that answers with a fixed result."""

    answer: PlannerResult
    name: str = "stub"

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:  # noqa: ARG002
        return self.answer


def test_a_planner_error_is_reported() -> None:
    w = _example("wheelchair")
    stub = _Stub(PlannerResult(PlannerStatus.ERROR, (), None, 0.0, "stub", "it broke"))
    r = hpwa(w, "desk", planner=stub)
    assert r.status is HPWAStatus.ERROR
    assert r.message == "it broke"


def test_a_wrong_plan_never_leaves_hpwa() -> None:
    w = _example("wheelchair")
    wrong = (GroundAction("go", ("r6", "d6")), GroundAction("go", ("d6", "e6")))
    stub = _Stub(PlannerResult(PlannerStatus.SOLVED, wrong, 2.0, 0.0, "stub"))
    r = flat_plan(w, "desk", planner=stub)
    assert r.status is HPWAStatus.ERROR
    assert "goal (robot-at desk) does not hold" in r.message
    assert r.plan is None
    assert not r.validated


# -- alternatives ------------------------------------------------------------------------------


@pytest.mark.slow
def test_alternatives_on_the_wheelchair_world() -> None:
    w = _example("wheelchair")
    level = ("user", 1)
    goal = parse_goal(w, "desk")
    found = alternatives(w, goal, 3, level_of=level, planner=FAST)
    assert len(found) == 3
    sigs = [signature(w, r.plan or Plan(), level, goal=goal) for r in found]
    assert len(set(sigs)) == 3  # distinct at the requested level
    costs = [r.cost or 0.0 for r in found]
    assert costs == sorted(costs)  # ordered by cost
    assert "room7" in sigs[0]  # the KeyBox
    assert {"corridor1", "room1"} <= sigs[1]
    assert "room7" not in sigs[1]
    assert "corridor3" in sigs[2]
    assert sigs[2] & {"room11", "room12"}
    for r in found:
        _up_valid(w, goal, r)
    assert "Room 7" in found[1].message


def test_alternatives_on_a_generated_building_differ_and_are_ordered() -> None:
    w = _generated(100, 3)
    goal = sample_tasks(w, 1, 3)[0]
    level = ("occupant", 1)
    found = alternatives(w, goal, 3, level_of=level, planner=FAST, max_searches=8)
    assert found
    goal_facts = parse_goal(w, goal)
    sigs = [signature(w, r.plan or Plan(), level, goal=goal_facts) for r in found]
    assert len(set(sigs)) == len(sigs)
    costs = [r.cost or 0.0 for r in found]
    assert costs == sorted(costs)


def test_no_alternatives_asked_none_given() -> None:
    assert alternatives(_example("wheelchair"), "desk", 0, level_of=("user", 1)) == []


@pytest.mark.slow
def test_a_chain_of_locked_doors_is_isolated_at_once() -> None:
    """The Fig. 3 building's task behind five locked doors, each key behind the next door:
    HPWA isolates the whole chain before its first pass, goes down every level and never
    falls back to planning flat. (The plan is checked on the ground by the project's own
    validator: unified-planning's takes minutes on a 10,000-place problem; the smaller worlds
    above go through it.)"""
    w = _generated(10_000, 0)
    goals = sample_tasks(w, 5, 0)
    goal = next(g for g in goals if "f3D-r56-4" in str(g))
    result = hpwa(w, goal, planner="fast-downward")
    assert result.status is HPWAStatus.SOLVED, result.message
    assert result.plan is not None
    assert result.level == 0
    problem = build_problem(
        w.model.ground,
        resolve_domain(w),
        robot=w.robot,
        goal=parse_goal(w, goal) if isinstance(goal, str) else tuple(goal),
        facts=w.facts,
    )
    check = check_plan(problem, result.plan)
    assert check.valid, check.message
    assert not result.fell_back_flat
    tags = [t for r in result.levels for t in r.backtracking if t.startswith("isolate:")]
    assert tags
    assert len(tags[0].removeprefix("isolate:").split(",")) >= 2
