"""Reports: plans in the person's words (interaction/report.py), on the paper's own plans."""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence

import pytest

from multihier.interaction.report import Report, SchemaView, Step, plan_json, render
from multihier.interaction.reporter import Reporter, slot_candidates
from multihier.planning.domain import Domain, resolve_domain
from multihier.planning.plan import Action, Plan
from multihier.planning.state import Fact, psi_o
from multihier.world import World, load_example


def reporter(world: World, person: str) -> Reporter:
    domain = resolve_domain(world)
    init = set(psi_o(world.model.ground, domain)) | {Fact("robot-at", (world.robot,))}
    return Reporter(world.model.ground, world.model.hierarchy(person), domain, init)


def walk(path: str) -> list[Action]:
    """GO actions along a path of ground vertex ids written with spaces."""
    v = path.split()
    return [Action("go", (a, b)) for a, b in itertools.pairwise(v)]


def sets(view: SchemaView | None) -> list[set[str]]:
    assert view is not None
    return [set(a) for a in view.args]


def texts(steps: Sequence[Step]) -> list[str]:
    return [s.text for s in steps]


@pytest.fixture(scope="module")
def office() -> World:
    return load_example("office")


@pytest.fixture(scope="module")
def wheelchair() -> World:
    return load_example("wheelchair")


@pytest.fixture(scope="module")
def employee(office: World) -> Reporter:
    return reporter(office, "employee")


@pytest.fixture(scope="module")
def user(wheelchair: World) -> Reporter:
    return reporter(wheelchair, "user")


# -- Fig. 7 ------------------------------------------------------------------------------------


def test_the_first_abstract_plan_reads_as_fig7(office: World, employee: Reporter) -> None:
    plan = Plan((Action("go", ("c1", "c2")),))
    report = employee.report(plan, office.model.hierarchy("planning"), 3, start="h1", level=1)
    assert report.level == 1
    assert sets(report.view(1).actions[0]) == [
        {"Hall", "East Corridor", "West Corridor", "Room 3"},
        {"Sam's Office", "East Corridor", "West Corridor", "Room 1", "Room 2", "Room 4"},
    ]
    assert sets(report.view(2).actions[0]) == [{"West", "Middle", "East"}] * 2
    assert report.view(3).actions == (None,)
    assert report.view(3).schema_text() == "N/A"
    first = report.view(1).actions[0]
    assert first is not None
    assert first.count == 24
    assert report.view(1).possibilities == 6  # the reading names the destinations only
    # Symbols are listed in the order of the person's level, as the paper lists them.
    assert str(report.view(1).actions[0]).startswith("(GO {Hall, East Corridor, West Corridor")
    table = render(report, table=True)
    assert "Level 3  N/A" in table
    assert "{West, Middle, East}" in table


def test_the_plan_that_avoids_west_corridor_and_room2(office: World, employee: Reporter) -> None:
    from multihier.planning.region import restrict_hierarchy

    planning = office.model.hierarchy("planning")
    gone = office.model.hierarchy("employee").ground_vertices("west-corridor") | {"r2"}
    restricted = restrict_hierarchy(planning, set(office.model.ground.vertices) - gone)
    plan = Plan((Action("go", ("b1", "b2")), Action("go", ("b2", "b3"))))
    report = employee.report(plan, restricted, 2, start="h1", level=1)
    first, second = report.view(1).actions
    assert sets(first) == [{"Hall", "East Corridor"}, {"East Corridor", "Room 3"}]
    assert sets(second) == [{"East Corridor", "Room 3"}, {"East Corridor", "Sam's Office"}]


def test_the_final_office_plan_in_the_texts_labels(office: World, employee: Reporter) -> None:
    plan = Plan(tuple(walk("h1 h2 ec1 ec2 ec3 ec4 ec5 l2")))
    report = employee.report(
        plan, office.model.hierarchy("planning"), 0, start="h1", level=1, final=True
    )
    assert texts(report.steps) == [
        '(GO "Hall\'s desk" to "Hall\'s door")',
        '(GO "Hall\'s door" to "Hall connection to the East Corridor")',
        '(GO "Hall connection to the East Corridor" to "Room3\'s door")',
        '(GO "Room3\'s door" to "Corner of the East Corridor")',
        '(GO "Corner of the East Corridor" to "Room4\'s door")',
        '(GO "Room4\'s door" to "Sam\'s Office door B")',
        '(GO "Sam\'s Office door B" to "Sam\'s Office Entrance B")',
    ]
    assert texts(report.view(1).reading) == [
        "GO to East Corridor",
        "GO to Sam's Office",
    ]
    assert "Step by step:" in render(report)


# -- the wheelchair ----------------------------------------------------------------------------

KEYBOX_L1 = Plan(
    (
        Action("go", ("a6", "a20")),
        Action("go", ("a20", "a7")),
        Action("take", ("a7", "a7", "a7")),
        Action("go", ("a7", "a20")),
        Action("go", ("a20", "a19")),
        Action("unlock", ("a9", "a7", "a19")),
        Action("go", ("a19", "a9")),
    )
)


def test_type_filtered_plandown_separates_key_box_and_place(
    wheelchair: World, user: Reporter
) -> None:
    planning = wheelchair.model.hierarchy("planning")
    schema = user.ground_schema(KEYBOX_L1, planning, 1)
    take = schema.actions[2]
    assert [set(s) for s in take.args] == [{"key4"}, {"keybox"}, {"r7"}]
    unlock = schema.actions[5]
    assert [set(s) for s in unlock.args][:2] == [{"d9"}, {"key4"}]
    go = schema.actions[0]
    assert set(go.args[0]) == {"d6", "r6"}  # no object can be where the robot goes


def test_slot_candidates_come_from_facts_no_action_adds(wheelchair: World) -> None:
    domain: Domain = resolve_domain(wheelchair)
    slots = slot_candidates(domain, psi_o(wheelchair.model.ground, domain))
    assert slots[("ask", 0)] == {"peter", "mark", "mary"}  # at ∩ holds: people
    assert slots[("ask", 1)] == {"key1", "key2", "key3"}
    assert slots[("take", 1)] == {"keybox"}
    assert slots[("unlock", 0)] == {"d9"}  # the locked doors
    assert ("go", 0) in slots
    assert "peter" not in slots[("go", 1)]
    assert ("unlock", 1) in slots  # opens
    # robot-at and holding are added by actions: they say nothing about the ground.
    assert all(domain.operators[op].parameters for op, _ in slots)


def test_the_first_wheelchair_report_reads_as_the_text(wheelchair: World, user: Reporter) -> None:
    report = user.report(KEYBOX_L1, wheelchair.model.hierarchy("planning"), 1, start="r6", level=1)
    reading = texts(report.view(1).reading)
    assert reading == [
        "GO to Corridor 2",
        "GO to Room 7",
        "TAKE a Key from the KeyBox",
        "GO to Corridor 2",
        "UNLOCK Room 9",
        "GO to Room 9",
    ]
    performers = [s.performer for s in report.view(1).reading]
    assert performers == ["robot", "robot", "person", "robot", "person", "robot"]
    assert str(report.view(1).actions[2]) == "(TAKE key4 KeyBox Room 7)"


def final_wheelchair_plan() -> Plan:
    actions = walk("r6 d6 e6 e7 e8 e9 w4 e18 e17 e16 e15 e14 w3 e13 e12 d12 r12")
    actions.append(Action("ask", ("mary", "key1", "r12")))
    actions += walk("r12 d12 e12 e13 w3 e14 e15 e16 e17 e18 w4 e9")
    actions.append(Action("unlock", ("d9", "key1", "e9")))
    actions += walk("e9 d9 r9 desk")
    return Plan(tuple(actions))


def test_the_final_wheelchair_plan_is_abbreviated_as_the_text(
    wheelchair: World, user: Reporter
) -> None:
    report = user.report(
        final_wheelchair_plan(),
        wheelchair.model.hierarchy("planning"),
        0,
        start="r6",
        level=1,
        final=True,
    )
    assert texts(report.reading) == [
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
    assert [s.performer for s in report.reading if s.text.startswith(("ASK", "UNLOCK"))] == [
        "person",
        "person",
    ]
    assert len(report.steps) == len(final_wheelchair_plan())
    level1 = texts(report.view(1).reading)
    assert level1[:4] == [
        "GO to Corridor 2",
        "GO to Corridor 4",
        "GO to Corridor 3",
        "GO to Room 12",
    ]
    assert "ASK Mary for a Key" in level1  # above the ground a key is "a Key"


def test_door_11_stays_in_the_reading(wheelchair: World, user: Reporter) -> None:
    plan = Plan(tuple(walk("r6 d6 e6 e5 w1 e4 e3 e2 e1 w2 e10 door11 e11 e12 d12 r12")))
    report = user.report(plan, wheelchair.model.hierarchy("planning"), 0, start="r6", level=1)
    assert texts(report.reading) == [
        "GO out through door of office 6",
        "GO to entrance offices 5, 4, 3, 2, 1, 10, Door 11, entrance offices 11, 12",
        "GO in through door of office 12",
    ]


def test_reports_round_trip_through_json(wheelchair: World, user: Reporter) -> None:
    report = user.report(
        final_wheelchair_plan(),
        wheelchair.model.hierarchy("planning"),
        0,
        start="r6",
        level=1,
        cost=136.0,
        notes=("a note",),
        final=True,
    )
    data = json.loads(json.dumps(report.to_json()))
    again = Report.from_json(data)
    assert again == report
    assert render(again) == render(report)
    plan = plan_json(report)
    assert plan["level"] == 0
    ask = next(a for a in plan["plan"] if a["action"] == "ask")
    assert ask == {
        "action": "ask",
        "args": ["mary", "key1", "r12"],
        "labels": ["Mary", "key1", "office 12"],
        "performer": "person",
        "pddl": "(ask mary key1 r12)",
    }
    assert plan["status"] == "solved"


def test_an_empty_plan_says_there_is_nothing_to_do(office: World, employee: Reporter) -> None:
    report = employee.report(Plan(), office.model.hierarchy("planning"), 3, start="h1", level=1)
    assert report.view(1).schema_text() == "{} (nothing to do)"
    assert "nothing to do" in render(report)
