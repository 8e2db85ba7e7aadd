"""Alternatives and the bounds that keep their search short (planning/alternatives.py,
planning/bound.py), HPWA's region and isolated vertices, and ``another`` in a session."""

from __future__ import annotations

import functools
import itertools
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multihier.interaction.session import Session
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.planning.alternatives import AlternativeSearch, signature
from multihier.planning.bound import INF, CostBound, GroundTask
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import HPWAStatus, flat_plan, hpwa
from multihier.planning.problem import parse_goal
from multihier.planning.region import RegionCache, keep_of
from multihier.planning.state import Fact
from multihier.world import World, load_example

FAST = "pyperplan"  # in process: a few milliseconds per small problem


@functools.cache
def _example(name: str) -> World:
    return load_example(name)


def _locked_room(*, key_at: str = "k") -> World:
    """A corridor S-c1-...-c8-k (edges of weight 1); off c3 a room e-d-r-g behind the locked
    door d, whose key lies in a key box at ``key_at``."""
    corridor = ["S", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "k"]
    vertices = [Vertex(v) for v in corridor]
    vertices += [
        Vertex("e"),
        Vertex("d", "door", annotations={"state": "locked"}),
        Vertex("r"),
        Vertex("g"),
        Vertex("box", "keybox"),
        Vertex("key", "key"),
    ]
    pairs = [*itertools.pairwise(corridor), ("c3", "e"), ("e", "d"), ("d", "r"), ("r", "g")]
    edges = [Edge(f"{a}>{b}", a, b) for a, b in pairs] + [Edge(f"{b}>{a}", b, a) for a, b in pairs]
    edges += [
        Edge("box@", "box", key_at, "at", 0.0),
        Edge("key@box", "key", "box", "in", 0.0),
        Edge("key>d", "key", "d", "opens", 0.0),
    ]
    ground = AnnotatedGraph(vertices, edges, name="ground")
    groups = {
        "A": ["S", "c1", "c2", "c3"],
        "R": ["e", "d", "r", "g"],
        "B": ["c4", "c5", "c6", "c7", "c8", "k", "box", "key"],
    }
    h = Hierarchy("planning", "planning", [Abstraction.from_grouping(ground, groups)])
    return World("locked", "", MultiAHGraph(ground, [h]), "indoor", "S")


def _goal(world: World, text: str) -> tuple[Fact, ...]:
    return parse_goal(world, text)


# -- the bound ----------------------------------------------------------------------------------


def test_the_bound_of_a_task_behind_a_locked_door_counts_the_way_to_the_key() -> None:
    w = _locked_room()
    bound = CostBound(w, _goal(w, "g"))
    # S to k (9), back to c3 (6), into the room (4): the key's detour is part of the bound
    assert bound.bound() == pytest.approx(19.0)
    assert bound.opened == {"d"}  # the door HPWA would have to isolate
    # the key nearer: the same bound shrinks
    near = CostBound(_locked_room(key_at="c4"), _goal(w, "g"))
    assert near.bound() == pytest.approx(3 + 1 + 1 + 4)


def test_the_bound_is_infinite_without_a_way_or_without_the_key() -> None:
    w = _locked_room()
    bound = CostBound(w, _goal(w, "g"))
    assert bound.bound({"c3"}) == INF  # cut on the navigation graph
    assert bound.bound({"k"}) == INF  # the key box's place gone: no plan at all
    assert bound.bound({"S"}) == INF  # the robot's place
    assert bound.opened == frozenset()
    assert flat_plan(w, "g", planner=FAST, forbidden={"k"}).status is HPWAStatus.UNSOLVABLE


def test_a_bound_cut_short_is_still_a_lower_bound() -> None:
    w = _locked_room()
    exact = CostBound(w, _goal(w, "g")).bound()
    short = CostBound(w, _goal(w, "g"), expansions=3).bound()
    assert 7.0 <= short <= exact  # at least the way on the graph, at most the optimum


@pytest.mark.parametrize(
    ("avoid", "solvable"),
    [
        (frozenset(), True),
        (frozenset({"r7", "d7"}), True),
        (frozenset({"r1", "d1", "r7", "d7"}), True),
        (frozenset({"e5", "e6", "e7", "e8", "e9", "w4"}), False),
    ],
)
def test_the_bound_never_exceeds_what_hpwa_finds_on_the_wheelchair_world(
    avoid: frozenset[str], solvable: bool
) -> None:
    w = _example("wheelchair")
    goal = _goal(w, "desk")
    bound = CostBound(w, goal).bound(avoid)
    r = hpwa(w, goal, planner=FAST, forbidden=avoid)
    assert r.solved is solvable
    if solvable:
        assert r.cost is not None
        assert bound <= r.cost + 1e-9
    else:
        assert bound == INF


@settings(max_examples=12)
@given(st.sets(st.sampled_from(["c1", "c5", "c6", "c8", "e", "r", "box"]), max_size=3))
def test_the_bound_is_a_lower_bound_of_every_plan_found(gone: set[str]) -> None:
    w = _locked_room(key_at="c6")
    bound = CostBound(w, _goal(w, "g")).bound(gone)
    r = flat_plan(w, "g", planner=FAST, forbidden=gone)
    if r.solved:
        assert r.cost is not None
        assert bound <= r.cost + 1e-9
    else:
        assert r.status is HPWAStatus.UNSOLVABLE
        assert bound == INF


def test_a_ground_task_is_made_once_per_world_and_cache() -> None:
    w = _locked_room()
    cache = RegionCache()
    first = CostBound(w, _goal(w, "g"), cache=cache).task
    assert CostBound(w, _goal(w, "r"), cache=cache).task is first
    task = GroundTask(w, resolve_domain(w))
    assert CostBound(w, _goal(w, "g"), task=task).task is task
    assert task.distances_to("g")["S"] == pytest.approx(7.0)


# -- HPWA's region and isolated vertices --------------------------------------------------------


def test_hpwa_tells_the_region_it_planned_over_and_what_it_isolated() -> None:
    w = _locked_room()
    whole = hpwa(w, "g", planner=FAST)
    assert whole.solved
    assert whole.keep is None
    tags = [t for rec in whole.levels for t in rec.backtracking if t.startswith("isolate:")]
    named = {v for t in tags for v in t.removeprefix("isolate:").split(",")}
    assert whole.isolated == named == {"d"}
    part = hpwa(w, "g", planner=FAST, forbidden={"c8"})
    assert part.keep == frozenset(w.model.ground.vertices) - {"c8"}
    assert part.keep == keep_of(
        w.model, resolve_domain(w), robot="S", goal=_goal(w, "g"), forbidden={"c8"}
    )


def test_hpwa_isolating_from_the_start_needs_no_restart() -> None:
    w = _locked_room()
    r = hpwa(w, "g", planner=FAST, isolated={"d"})
    assert r.solved
    assert r.validated
    assert r.isolated == {"d"}
    assert not any(t.startswith("isolate:") for rec in r.levels for t in rec.backtracking)
    assert r.cost == hpwa(w, "g", planner=FAST).cost


# -- the search ---------------------------------------------------------------------------------


def _plans(search: AlternativeSearch, k: int) -> tuple[list[float], list[list[str]]]:
    found = search.take(k, max_searches=200)
    costs = [round(r.cost or 0.0, 6) for r in found]
    sigs = sorted(
        sorted(signature(search.world, r.plan, search.level_of, goal=search.goal))
        for r in found
        if r.plan is not None
    )
    return costs, sigs


def test_bounds_change_how_many_hpwa_runs_not_the_plans_in_the_office() -> None:
    w = _example("office")
    goal = _goal(w, "l2")

    def search(bounds: bool) -> AlternativeSearch:
        return AlternativeSearch(
            w, goal, level_of=("employee", 0), planner=FAST, cache=RegionCache(64), bounds=bounds
        )

    eager, lazy = search(False), search(True)
    assert _plans(lazy, 4) == _plans(eager, 4)
    assert lazy.searches < eager.searches / 2


@pytest.mark.slow
def test_bounds_change_how_many_hpwa_runs_not_the_plans_in_the_wheelchair_world() -> None:
    w = _example("wheelchair")
    goal = _goal(w, "desk")

    def search(bounds: bool) -> AlternativeSearch:
        return AlternativeSearch(
            w, goal, level_of=("user", 1), planner=FAST, cache=RegionCache(64), bounds=bounds
        )

    eager, lazy = search(False), search(True)
    costs, sigs = _plans(lazy, 5)
    assert (costs, sigs) == _plans(eager, 5)
    assert costs == sorted(costs)
    assert len({tuple(s) for s in sigs}) == len(sigs) == 5
    assert lazy.searches < eager.searches


def test_the_search_goes_on_where_it_stopped() -> None:
    w = _example("wheelchair")
    goal = _goal(w, "desk")
    kept = AlternativeSearch(w, goal, level_of=("user", 1), planner=FAST, cache=RegionCache(64))
    first = kept.take(2)
    runs = kept.searches
    assert kept.take(2) == first
    assert kept.searches == runs  # nothing searched again
    third = kept.get(2)
    assert third is not None
    assert third.cost is not None
    assert kept.bound(2) == third.cost
    fresh = AlternativeSearch(w, goal, level_of=("user", 1), planner=FAST, cache=RegionCache(64))
    assert [r.plan for r in fresh.take(3)] == [r.plan for r in [*first, third]]
    assert kept.bound(3) >= third.cost


# -- another, in a session ----------------------------------------------------------------------


@pytest.mark.slow
def test_a_second_another_goes_on_with_the_search_of_the_first() -> None:
    session = Session(_example("wheelchair"))
    assert session.apply("go to Room 9").ok
    assert session.apply("another").ok
    state = session.state
    search = session.plans.alternatives(state, (session.person.name, state.shown))
    runs = search.searches
    assert runs >= 2
    second = session.apply("another")
    assert second.ok
    assert session.plans.alternatives(state, (session.person.name, state.shown)) is search
    assert search.searches > runs  # it went on; the first plans were not searched again
    assert second.report is not None
    assert second.report.options == 2  # Mark's and Mary's plans, as one
    # a session restored from its JSON (no search kept) answers the same
    restored = Session.from_json(session.world, json.loads(json.dumps(session.to_json())))
    restored.state = session.undo_stack[-1]
    again = restored.apply("another")
    assert again.message == second.message
