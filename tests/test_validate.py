"""The in-process plan simulator and relaxed reachability (planning/validate.py), checked
against unified-planning's plan validator where it matters."""

from __future__ import annotations

import functools
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multihier.model import AnnotatedGraph, Edge, Vertex
from multihier.planning.domain import builtin_domain
from multihier.planning.plan import Action, Plan
from multihier.planning.problem import (
    PlanningProblem,
    build_problem,
    to_unified_planning,
    validate_plan,
)
from multihier.planning.state import Fact
from multihier.planning.validate import check_plan, relaxed_reachability
from multihier.world import load_example

INDOOR = builtin_domain("indoor")


def _corridor(*, key: bool, state: str = "locked") -> PlanningProblem:
    """a - b - d(door) - r, a key box at a holding the door's key when ``key``."""
    vertices = [
        Vertex("a"),
        Vertex("b"),
        Vertex("d", "door", annotations={"state": state}),
        Vertex("r"),
    ]
    edges = [Edge(f"{x}{y}", x, y, weight=2.0) for x, y in ("ab", "ba", "bd", "db", "dr", "rd")]
    if key:
        vertices += [Vertex("box", "keybox"), Vertex("k", "key")]
        edges += [
            Edge("at", "box", "a", "at", 0.0),
            Edge("in", "k", "box", "in", 0.0),
            Edge("opens", "k", "d", "opens", 0.0),
        ]
    graph = AnnotatedGraph(vertices, edges)
    return build_problem(graph, INDOOR, robot="a", goal="(robot-at r)")


def _plan(text: str) -> Plan:
    return Plan(tuple(Action(w[0], tuple(w[1:])) for w in (s.split() for s in text.split(";"))))


FETCH = "take k box a; go a b; unlock d k b; go b d; go d r"


def test_a_valid_plan_checks_and_reaches_the_goal() -> None:
    check = check_plan(_corridor(key=True), _plan(FETCH))
    assert check.valid, check.message
    assert check.step is None
    assert Fact.of("robot-at", "r") in check.state
    assert Fact.of("locked", "d") not in check.state
    assert Fact.of("holding", "k") in check.state


@pytest.mark.parametrize(
    ("plan", "step", "words"),
    [
        ("go a b; go b d", 2, "precondition (not (closed d)) does not hold"),
        ("go a d", 1, "precondition (nav a d) does not hold"),
        ("take k box b", 1, "precondition (robot-at b) does not hold"),
        ("take k box a; take k box a", 2, "precondition (in k box) does not hold"),
        ("fly a r", 1, "no operator 'fly'"),
        ("go a", 1, "go takes 2 argument(s), not 1"),
        ("go a nowhere", 1, "'nowhere' is no object of the problem"),
        ("take k box a; go a b; open d b", 3, "precondition (not (locked d)) does not hold"),
    ],
)
def test_the_first_failing_step_is_named(plan: str, step: int, words: str) -> None:
    check = check_plan(_corridor(key=True), _plan(plan))
    assert not check.valid
    assert check.step == step
    assert words in check.message
    assert check.message.startswith(f"step {step} (")


def test_a_plan_that_stops_short_fails_on_the_goal() -> None:
    check = check_plan(_corridor(key=True), _plan("take k box a; go a b"))
    assert not check.valid
    assert check.step is None
    assert check.message == "goal (robot-at r) does not hold after the plan"


def test_arguments_must_have_the_operators_types() -> None:
    graph = AnnotatedGraph([Vertex("a"), Vertex("b")], [Edge("ab", "a", "b")])
    problem = build_problem(graph, INDOOR, robot="a", goal="(robot-at b)")
    typed = PlanningProblem(
        problem.name,
        problem.domain,
        {"a": "place", "b": "object"},  # b of a type outside `symbol`
        problem.init,
        problem.goal,
        problem.costs,
        problem.names,
        problem.robot,
    )
    check = check_plan(typed, _plan("go a b"))
    assert not check.valid
    assert "is not of type symbol" in check.message


def test_deletes_come_before_adds() -> None:
    graph = AnnotatedGraph([Vertex("a"), Vertex("b")], [Edge("ab", "a", "b"), Edge("ba", "b", "a")])
    problem = build_problem(graph, INDOOR, robot="a", goal="(robot-at a)")
    # going a -> b -> a ends at a with (robot-at b) deleted
    check = check_plan(problem, _plan("go a b; go b a"))
    assert check.valid
    assert Fact.of("robot-at", "b") not in check.state


def test_an_empty_plan_is_valid_when_the_goal_holds() -> None:
    graph = AnnotatedGraph([Vertex("a"), Vertex("b")], [Edge("ab", "a", "b")])
    problem = build_problem(graph, INDOOR, robot="a", goal="(robot-at a)")
    assert check_plan(problem, Plan()).valid
    assert not check_plan(_corridor(key=True), Plan()).valid


# -- relaxed reachability -------------------------------------------------------------------------


def test_relaxed_reachability_sees_a_locked_door_without_key() -> None:
    without = relaxed_reachability(_corridor(key=False))
    assert not without.goal_reachable
    assert Fact.of("locked", "d") in without.kept(_corridor(key=False).init)
    assert Fact.of("robot-at", "b") in without.facts
    assert Fact.of("robot-at", "r") not in without.facts
    with_key = relaxed_reachability(_corridor(key=True))
    assert with_key.goal_reachable
    assert Fact.of("locked", "d") in with_key.deleted
    assert Fact.of("locked", "d") not in with_key.kept(_corridor(key=True).init)


def test_relaxed_reachability_lets_a_closed_door_be_opened() -> None:
    relaxed = relaxed_reachability(_corridor(key=False, state="closed"))
    assert relaxed.goal_reachable
    assert Fact.of("closed", "d") in relaxed.deleted


def test_relaxed_facts_hold_every_state_a_valid_plan_reaches() -> None:
    problem = _corridor(key=True)
    relaxed = relaxed_reachability(problem)
    actions = _plan(FETCH).actions
    for n in range(len(actions) + 1):
        state = check_plan(problem, Plan(actions[:n])).state
        assert state <= relaxed.facts


# -- agreement with unified-planning's validator ----------------------------------------------


@functools.cache
def _wheelchair() -> tuple[PlanningProblem, Any]:
    w = load_example("wheelchair")
    problem = build_problem(w.model.ground, INDOOR, robot=w.robot)  # no goal: applicability
    return problem, to_unified_planning(problem)


def _candidates(problem: PlanningProblem, state: frozenset[Fact]) -> list[Action]:
    """Actions worth trying in ``state``: every GO from the robot's place, and the person
    actions on what lies around (applicable or not)."""
    (here,) = [f.args[0] for f in state if f.predicate == "robot-at"]
    out = [Action("go", f.args) for f in problem.init if f.predicate == "nav" and f.args[0] == here]
    for f in problem.init:
        if f.predicate == "nav" and f.args[0] == here and problem.objects[f.args[1]] == "door":
            out.append(Action("open", (f.args[1], here)))
            for k in ("key4", "key3"):
                out.append(Action("unlock", (f.args[1], k, here)))
    out += [Action("take", ("key4", "keybox", here)), Action("ask", ("peter", "key3", here))]
    return sorted(out)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(min_value=0, max_value=50), min_size=0, max_size=12))
def test_the_simulator_agrees_with_unified_planning(choices: list[int]) -> None:
    problem, up_problem = _wheelchair()
    actions: list[Action] = []
    state = problem.init
    for c in choices:
        options = _candidates(problem, state)
        actions.append(options[c % len(options)])
        check = check_plan(problem, Plan(tuple(actions)))
        if check.step is not None:
            break
        state = check.state
    mine = check_plan(problem, Plan(tuple(actions)))
    names = problem.names
    theirs = validate_plan(
        problem, [(a.name, [names.name(x) for x in a.args]) for a in actions], up_problem
    )
    assert mine.valid == theirs.valid, (str(Plan(tuple(actions))), mine.message, theirs.reason)


def test_unified_planning_agrees_on_a_valid_and_a_broken_plan() -> None:
    problem, up_problem = _wheelchair()
    names = problem.names
    good = _plan("go r6 d6; go d6 e6; go e6 e7; go e7 d7; go d7 r7; take key4 keybox r7")
    bad = _plan("go r6 d6; go d6 e6; go e6 e7; go e7 e8; go e8 e9; go e9 d9")
    for plan, valid in ((good, True), (bad, False)):
        steps = [(a.name, [names.name(x) for x in a.args]) for a in plan]
        assert check_plan(problem, plan).valid is valid
        assert validate_plan(problem, steps, up_problem).valid is valid
