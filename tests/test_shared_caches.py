"""What sessions of one process share (ground tasks, relaxed reachability, restricted regions)
is shared only between equal inputs, and gives what a fresh computation gives."""

from __future__ import annotations

from multihier.interaction import Session
from multihier.interaction.conversations import WHEELCHAIR
from multihier.planning import validate
from multihier.planning.domain import builtin_domain
from multihier.planning.ground_task import GroundTask, shared_ground_task
from multihier.planning.problem import build_problem
from multihier.planning.state import Fact
from multihier.planning.validate import relaxed_reachability
from multihier.world import load_example


def test_one_ground_task_per_world_and_initial_state() -> None:
    world = load_example("wheelchair")
    domain = builtin_domain("indoor")
    init = frozenset({Fact.of("robot-at", world.robot)})
    first = shared_ground_task(world, domain, init)
    assert isinstance(first, GroundTask)
    assert shared_ground_task(world, domain, init) is first
    other = frozenset({Fact.of("robot-at", "e5")})
    assert shared_ground_task(world, domain, other) is not first
    # another world object with the same contents gets its own task
    assert shared_ground_task(load_example("wheelchair"), domain, init) is not first


def test_relaxed_reachability_is_remembered_and_equal_to_a_fresh_one() -> None:
    world = load_example("wheelchair")
    domain = builtin_domain("indoor")
    problem = build_problem(world.model.ground, domain, robot=world.robot, goal="(robot-at e5)")
    first = relaxed_reachability(problem)
    assert relaxed_reachability(problem) is first
    validate._RELAXED.clear()
    fresh = relaxed_reachability(problem)
    assert fresh is not first
    assert fresh == first
    assert fresh.goal_reachable


def test_two_sessions_of_one_world_answer_alike() -> None:
    """The second session meets every shared cache warm; its answers are the first's."""
    world = load_example("wheelchair")
    answers = []
    for _ in range(2):
        session = Session(world, WHEELCHAIR.person)
        answers.append([session.apply(line).message for line in WHEELCHAIR.commands[:4]])
    assert answers[0] == answers[1]
    assert all(answers[0])
