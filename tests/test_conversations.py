"""The paper's two conversations, scripted: the acceptance tests of interactive planning.

Office (Sec. III-B): "go to Sam's Office", the abstract plan and its translations (Fig. 7);
"avoid West Corridor, Room 2", the plan of the text at L2; "via Hall, East Corridor, Sam's
Office" and "finish", the final plan from Hall's desk to Sam's Office Entrance B.

Wheelchair (Sec. IV): from office 6, "go to Room 9" (locked), via the KeyBox of Room 7; another,
via Peter in Room 1; another, Mark or Mary (one schema); choose Mary, the refined plan passes
Door 11; avoid Door 11, round by the entrances of the text; finish, a valid ground plan.
"""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from multihier.interaction.conversations import OFFICE, WHEELCHAIR
from multihier.interaction.report import Report, Step
from multihier.interaction.session import Session
from multihier.planning.domain import resolve_domain
from multihier.planning.pddl_text import validate_plan
from multihier.planning.problem import build_problem
from multihier.world import World, load_example


def texts(steps: Sequence[Step]) -> list[str]:
    return [s.text for s in steps]


def sets(report: Report, level: int) -> list[list[set[str]]]:
    out = []
    for action in report.view(level).actions:
        assert action is not None
        out.append([set(a) for a in action.args])
    return out


def entrances(path: Sequence[str]) -> list[str]:
    return [v for v in path if v[0] == "e" and v[1:].isdigit()]


def ground_path(report: Report) -> list[str]:
    """The places the robot goes through, in order, from a ground report."""
    go = [a for a in report.actions if a.name == "go"]
    return [go[0].args[0], *(a.args[1] for a in go)]


def assert_valid(world: World, report: Report) -> None:
    """The ground plan of ``report`` is valid for the ground problem (UP's PlanValidator)."""
    domain = resolve_domain(world)
    goal = f"(robot-at {report.actions[-1].args[-1]})" if report.actions else ()
    problem = build_problem(
        world.model.ground, domain, robot=world.robot, goal=goal, facts=world.facts
    )
    steps = [(a.name, [problem.names.name(x) for x in a.args]) for a in report.actions]
    check = validate_plan(problem, steps)
    assert check.valid, check.reason


# -- office ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def office_replies() -> tuple[World, list[Report]]:
    world = load_example(OFFICE.world)
    session = Session(world, OFFICE.person)
    reports = []
    for command in OFFICE.commands:
        reply = session.apply(command)
        assert reply.ok, (command, reply.message)
        assert reply.report is not None
        reports.append(reply.report)
    return world, reports


def test_office_first_plan_is_the_abstract_plan_of_fig7(
    office_replies: tuple[World, list[Report]],
) -> None:
    _, (first, table, *_) = office_replies
    assert (first.planning_level, first.plan) == (3, "(GO c1 c2)")
    assert first.level == 1  # Sam's Office is a symbol of the clerk's first level
    assert sets(first, 1) == [
        [
            {"Hall", "East Corridor", "West Corridor", "Room 3"},
            {"Sam's Office", "East Corridor", "West Corridor", "Room 1", "Room 2", "Room 4"},
        ]
    ]
    assert sets(first, 2) == [[{"West", "Middle", "East"}, {"West", "Middle", "East"}]]
    assert first.view(3).schema_text() == "N/A"
    assert (table.plan, table.views) == (first.plan, first.views)  # the same plan


def test_office_avoiding_west_corridor_and_room2_gives_the_texts_plan(
    office_replies: tuple[World, list[Report]],
) -> None:
    _, reports = office_replies
    avoided = reports[2]
    assert (avoided.planning_level, avoided.plan) == (2, "(GO b1 b2) (GO b2 b3)")
    assert sets(avoided, 1) == [
        [{"Hall", "East Corridor"}, {"East Corridor", "Room 3"}],
        [{"East Corridor", "Room 3"}, {"East Corridor", "Sam's Office"}],
    ]


def test_office_final_plan_is_the_texts(office_replies: tuple[World, list[Report]]) -> None:
    world, reports = office_replies
    final = reports[-1]
    assert final.final
    assert ground_path(final) == ["h1", "h2", "ec1", "ec2", "ec3", "ec4", "ec5", "l2"]
    labels = [final.actions[0].labels[0], *(a.labels[1] for a in final.actions)]
    assert labels == [
        "Hall's desk",
        "Hall's door",
        "Hall connection to the East Corridor",
        "Room3's door",
        "Corner of the East Corridor",
        "Room4's door",
        "Sam's Office door B",
        "Sam's Office Entrance B",
    ]
    assert texts(final.steps)[0] == '(GO "Hall\'s desk" to "Hall\'s door")'
    assert_valid(world, final)


def test_office_via_plans_only_over_what_it_embraces(
    office_replies: tuple[World, list[Report]],
) -> None:
    _, reports = office_replies
    via = reports[3]
    words = {w for action in sets(via, 1) for s in action for w in s}
    assert words <= {"Hall", "East Corridor", "Sam's Office"}


# -- wheelchair --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def wheelchair_replies() -> tuple[World, Session, list[Report]]:
    world = load_example(WHEELCHAIR.world)
    session = Session(world, WHEELCHAIR.person)
    reports = []
    for command in WHEELCHAIR.commands:
        reply = session.apply(command)
        assert reply.ok, (command, reply.message)
        assert reply.report is not None
        reports.append(reply.report)
    return world, session, reports


@pytest.mark.slow
def test_wheelchair_first_plan_takes_a_key_from_the_keybox(
    wheelchair_replies: tuple[World, Session, list[Report]],
) -> None:
    _, session, reports = wheelchair_replies
    first = reports[0]
    assert session.history[0].report == first
    reading = texts(first.view(1).reading)
    assert reading[:3] == ["GO to Corridor 2", "GO to Room 7", "TAKE a Key from the KeyBox"]
    assert reading[-1] == "GO to Room 9"
    assert "GO to Corridor 2" in reading[3:]
    assert first.planning_level > 0  # an abstract plan, in the user's words


@pytest.mark.slow
def test_wheelchair_another_asks_peter(
    wheelchair_replies: tuple[World, Session, list[Report]],
) -> None:
    _, _, reports = wheelchair_replies
    reading = texts(reports[1].view(1).reading)
    assert reading[:4] == [
        "GO to Corridor 2",
        "GO to Corridor 1",
        "GO to Room 1",
        "ASK Peter for a Key",
    ]
    assert reading[4:6] == ["GO to Corridor 1", "GO to Corridor 2"]
    assert reading[-1] == "GO to Room 9"
    assert reports[1].cost is not None
    assert reports[0].cost is None or reports[1].cost > reports[0].cost


@pytest.mark.slow
def test_wheelchair_third_plan_is_one_schema_with_four_possibilities(
    wheelchair_replies: tuple[World, Session, list[Report]],
) -> None:
    _, _, reports = wheelchair_replies
    third = reports[2]
    view = third.view(1)
    reading = texts(view.reading)
    assert "GO to Corridor 3" in reading
    assert "GO to {Room 11, Room 12}" in reading
    assert "ASK {Mark, Mary} for a Key" in reading
    assert view.possibilities == 4
    assert third.options == 2
    assert reading.index("GO to {Room 11, Room 12}") < reading.index("ASK {Mark, Mary} for a Key")


@pytest.mark.slow
def test_wheelchair_choosing_mary_refines_past_door_11(
    wheelchair_replies: tuple[World, Session, list[Report]],
) -> None:
    _, _, reports = wheelchair_replies
    chosen = reports[3]
    assert chosen.planning_level == 0
    asks = [a for a in chosen.actions if a.name == "ask"]
    assert [a.args[0] for a in asks] == ["mary"]
    assert "door11" in ground_path(chosen)
    assert "ASK Mary for key1" in texts(chosen.reading)


@pytest.mark.slow
def test_wheelchair_avoiding_door_11_goes_round_by_the_texts_entrances(
    wheelchair_replies: tuple[World, Session, list[Report]],
) -> None:
    _, _, reports = wheelchair_replies
    avoided = reports[4]
    path = ground_path(avoided)
    assert "door11" not in path
    to_mary = path[: path.index("r12") + 1]
    assert entrances(to_mary) == [f"e{k}" for k in (6, 7, 8, 9, 18, 17, 16, 15, 14, 13, 12)]
    assert [a.args[0] for a in avoided.actions if a.name == "ask"] == ["mary"]


@pytest.mark.slow
def test_wheelchair_final_plan_reads_as_the_text_and_is_valid(
    wheelchair_replies: tuple[World, Session, list[Report]],
) -> None:
    world, _, reports = wheelchair_replies
    final = reports[-1]
    assert final.final
    assert texts(final.reading) == [
        "GO out through door of office 6",
        "GO to entrance offices 7, 8, 9, 18, 17, 16, 15, 14, 13, 12",
        "GO in through door of office 12",
        "ASK Mary for key1",
        "GO out through door of office 12",
        "GO to entrance offices 13, 14, 15, 16, 17, 18, 9",
        "UNLOCK door of office 9",
        "GO in through door of office 9",
        "GO to Desk",
    ]
    people = [s.text for s in final.reading if s.performer == "person"]
    assert people == ["ASK Mary for key1", "UNLOCK door of office 9"]
    assert ground_path(final)[-1] == "desk"
    assert_valid(world, final)


@pytest.mark.slow
def test_demo_plays_both_conversations() -> None:
    import typer
    from typer.testing import CliRunner

    from multihier.cli.talk import register

    app = typer.Typer()
    register(app)

    @app.callback()
    def main() -> None:
        """multihier (test)."""

    result = CliRunner().invoke(app, ["demo"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    out = result.stdout
    for conversation in (OFFICE, WHEELCHAIR):
        assert conversation.title in out
        for command in conversation.commands:
            assert f"{conversation.person}> {command}" in out
    assert "(GO {Hall, East Corridor} {East Corridor, Room 3})" in out
    assert "ASK {Mark, Mary} for a Key" in out
    assert "GO to entrance offices 7, 8, 9, 18, 17, 16, 15, 14, 13, 12" in out
    assert "error" not in out.lower()
