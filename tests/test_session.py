"""The session: state, history, undo, storing, the person's operations (interaction/session.py),
and the goal rule (interaction/goal.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.interaction.commands import Verb
from multihier.interaction.goal import GoalError, distances, goal_candidates
from multihier.interaction.operations import handlers
from multihier.interaction.planner import MemoPlanner
from multihier.interaction.session import Session, SessionError
from multihier.interaction.state import Reply, SessionState
from multihier.model import AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.model.abstraction import Abstraction
from multihier.planning.planners import PlannerResult, PlannerStatus
from multihier.world import World, load_example


@pytest.fixture(scope="module")
def office() -> World:
    return load_example("office")


@pytest.fixture(scope="module")
def planned(office: World) -> Session:
    """A session that has planned "go to Sam's Office" (do not change it in tests)."""
    session = Session(office)
    assert session.apply("go to Sam's Office").ok
    return session


def fresh(session: Session) -> Session:
    """A copy of ``session`` through its JSON form."""
    return Session.from_json(session.world, json.loads(json.dumps(session.to_json())))


# -- people, hierarchies ---------------------------------------------------------------------


def test_the_person_is_found_or_taken_as_the_only_one(office: World) -> None:
    assert Session(office).person.name == "employee"
    assert Session(office, "employee").person.owner == "employee"
    with pytest.raises(UnknownSymbolError) as err:
        Session(office, "Sam")
    assert "employee" in err.value.suggestions


def test_several_people_must_be_named(office: World) -> None:
    other = Hierarchy(
        "visitor",
        "communication",
        office.model.hierarchy("employee").abstractions,
        owner="visitor",
    )
    world = World(office.name, "", office.model.with_hierarchy(other), "indoor", office.robot)
    with pytest.raises(SessionError) as err:
        Session(world)
    assert "employee" in str(err.value)
    assert "visitor" in str(err.value)
    assert Session(world, "visitor").person.name == "visitor"


# -- bad commands change nothing -------------------------------------------------------------


def test_nothing_but_a_goal_before_a_goal(office: World) -> None:
    session = Session(office)
    for text in ("another", "avoid Hall", "finish", "detail"):
        reply = session.apply(text)
        assert not reply.ok
        assert "no plan yet" in reply.message
    assert session.state == SessionState(level=3, shown=1)
    assert [r.command for r in session.history] == ["another", "avoid Hall", "finish", "detail"]
    assert session.apply("show").ok
    assert "help" in session.apply("help").message


def test_a_bad_command_says_why_and_changes_nothing(planned: Session) -> None:
    session = fresh(planned)
    before = session.state
    for text, why in (
        ("go to Narnia", "unknown symbol 'Narnia'"),
        ("go to Room 5", "did you mean"),
        ("explode", "unknown command"),
        ("avoid Hall's desk", "the robot is there"),
        ("avoid Sam's Office", "holds the goal"),
        ("choose", "needs"),
    ):
        reply = session.apply(text)
        assert not reply.ok, text
        assert why in reply.message, (text, reply.message)
        assert reply.report is None
        assert session.state == before
    assert len(session.undo_stack) == len(planned.undo_stack)


def test_a_corrected_typo_is_said(office: World) -> None:
    session = Session(office)
    reply = session.apply("go to Sam's Ofice")
    assert reply.ok
    assert 'read "Sam\'s Ofice" as "Sam\'s Office"' in reply.message


# -- the state after a goal -------------------------------------------------------------------


def test_a_goal_is_refined_and_planned_at_the_top(planned: Session) -> None:
    state = planned.state
    assert (state.goal_words, state.goal_symbol, state.goal) == (
        "Sam's Office",
        "sams-office",
        "l2",
    )
    assert state.level == 3
    assert state.shown == 1
    (option,) = state.options
    assert option.plan.symbols() == {"c1", "c2"}
    report = planned.report()
    assert report is not None
    assert report.plan == "(GO c1 c2)"


def test_detail_shows_the_same_plan_in_more_detailed_words(planned: Session) -> None:
    session = fresh(planned)
    reply = session.apply("detail")
    assert reply.ok
    assert reply.report is not None
    assert reply.report.level == 0
    assert reply.report.plan == "(GO c1 c2)"
    assert "Hall's desk" in reply.message
    again = session.apply("detail")
    assert not again.ok
    assert "deeper" in again.message


def test_deeper_plans_one_level_lower(planned: Session) -> None:
    session = fresh(planned)
    reply = session.apply("deeper")
    assert reply.ok
    assert session.state.level == 2
    assert reply.report is not None
    assert reply.report.planning_level == 2
    assert reply.report.plan == "(GO b1 b2) (GO b2 b3)"


def test_undo_goes_back_one_change_at_a_time(planned: Session) -> None:
    session = fresh(planned)
    start = session.state
    assert session.apply("deeper").ok
    deeper = session.state
    assert session.apply("detail").ok
    assert session.apply("show").ok  # shows change nothing: nothing to undo for them
    assert session.apply("undo").ok
    assert session.state == deeper
    reply = session.apply("undo")
    assert reply.ok
    assert session.state == start
    assert reply.report is not None
    assert reply.report.plan == "(GO c1 c2)"
    assert session.apply("undo").ok  # back to before the goal
    assert not session.state.has_plan
    nothing = session.apply("undo")
    assert not nothing.ok
    assert "nothing to undo" in nothing.message


def test_accept_refines_to_the_ground_and_finish_ends_the_talk(planned: Session) -> None:
    session = fresh(planned)
    reply = session.apply("accept")
    assert reply.ok
    assert session.state.accepted
    assert reply.report is not None
    assert reply.report.planning_level == 0
    assert reply.report.actions[-1].args[-1] == "l2"
    final = session.apply("finish")
    assert final.ok
    assert final.report is not None
    assert final.report.final
    assert "Step by step:" in final.message
    refused = session.apply("another")
    assert not refused.ok
    assert "final" in refused.message
    assert session.apply("table").ok
    assert session.apply("undo").ok
    assert not session.state.finished


def test_choose_needs_a_possibility(planned: Session) -> None:
    session = fresh(planned)
    reply = session.apply("choose Hall's desk")
    assert not reply.ok
    assert "no possibility" in reply.message


def test_choose_on_one_abstract_plan_keeps_what_has_the_symbol(planned: Session) -> None:
    session = fresh(planned)
    assert session.apply("deeper").ok  # (GO b1 b2) (GO b2 b3)
    reply = session.apply("choose Room 3")
    assert reply.ok, reply.message
    assert reply.report is not None
    assert reply.report.planning_level == 0
    assert session.state.chosen is not None
    assert "r3" in session.state.chosen


# -- storing ------------------------------------------------------------------------------------


def test_a_session_round_trips_through_json(planned: Session) -> None:
    session = fresh(planned)
    assert session.apply("avoid West Corridor, Room 2").ok
    data = json.loads(json.dumps(session.to_json()))
    assert data["format"] == "multihier-session/1"
    again = Session.from_json(session.world, data)
    assert again.state == session.state
    assert again.undo_stack == session.undo_stack
    assert [r.to_json() for r in again.history] == [r.to_json() for r in session.history]
    assert again.report() == session.report()
    assert again.apply("undo").ok
    assert again.state == planned.state


def test_another_goes_on_by_cost_and_says_when_there_is_no_other(planned: Session) -> None:
    session = fresh(planned)
    first = session.apply("another")
    assert first.ok
    assert first.report is not None
    assert first.report.planning_level == 0  # reported from its ground plan
    second = session.apply("another")
    assert second.ok
    assert second.report is not None
    assert first.report.cost is not None
    assert second.report.cost is not None
    assert second.report.cost > first.report.cost
    assert texts_of(second) != texts_of(first)
    state = session.state
    calls = session.planner.calls
    third = session.apply("another")
    assert not third.ok
    assert "no other plan" in third.message
    assert session.state == state
    assert session.planner.calls == calls  # the search is kept: nothing planned again
    assert session.apply("undo").ok
    assert session.apply("another").message == second.message


def texts_of(reply: Reply) -> list[str]:
    assert reply.report is not None
    return [step.text for step in reply.report.view().reading]


def test_the_planner_of_a_session_can_be_replaced(office: World) -> None:
    session = Session(office)
    counting = CountingPlanner()
    session.planner = MemoPlanner(counting)
    session.apply("go to Sam's Office")
    assert counting.calls > 0
    assert session.plans.planner is session.planner


def test_every_command_word_but_undo_has_its_operation() -> None:
    assert set(handlers()) == set(Verb) - {Verb.UNDO}


def test_a_session_of_another_world_is_refused(planned: Session) -> None:
    data = planned.to_json()
    with pytest.raises(SessionError):
        Session.from_json(load_example("wheelchair"), data)
    with pytest.raises(SessionError):
        Session.from_json(planned.world, {**data, "format": "other"})


# -- the planner, remembered ------------------------------------------------------------------


class CountingPlanner:
    name = "counting"

    def __init__(self) -> None:
        self.calls = 0

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:  # noqa: ARG002
        self.calls += 1
        status = PlannerStatus.TIMEOUT if "slow" in problem_pddl else PlannerStatus.SOLVED
        return PlannerResult(status, (), 0.0, 1.0, self.name)


def test_the_memo_planner_answers_a_known_problem_from_memory() -> None:
    inner = CountingPlanner()
    memo = MemoPlanner(inner, size=2)
    first = memo.solve("d", "p", 1.0)
    again = memo.solve("d", "p", 1.0)
    assert inner.calls == 1
    assert first.status is again.status is PlannerStatus.SOLVED
    assert again.seconds == 0.0
    memo.solve("d", "slow", 1.0)
    memo.solve("d", "slow", 1.0)
    assert inner.calls == 3  # a timeout is not remembered
    memo.solve("d", "q", 1.0)
    memo.solve("d", "r", 1.0)
    memo.solve("d", "p", 1.0)
    assert inner.calls == 6  # forgotten beyond the size


# -- the goal rule ------------------------------------------------------------------------------


def test_the_goal_rule_on_the_shipped_worlds(office: World) -> None:
    employee = office.model.hierarchy("employee")
    ground = office.model.ground
    sams = goal_candidates(
        ground, employee.ground_vertices("sams-office"), robot="h1", person=employee
    )
    assert sams[0] == "l2"  # goal: true, as in the text
    assert set(sams) == {"l1", "l2", "l3"}
    west = goal_candidates(ground, employee.ground_vertices("west"), robot="h1", person=employee)
    assert west[0] in {"r1", "r2"}  # a room's inside, not the corridor
    assert west.index("r2") < west.index("r1")  # the cheaper to reach first
    wheelchair = load_example("wheelchair")
    user = wheelchair.model.hierarchy("user")
    room9 = goal_candidates(
        wheelchair.model.ground, user.ground_vertices("room9"), robot="r6", person=user
    )
    assert room9 == ["desk", "r9", "d9"]
    mary = goal_candidates(wheelchair.model.ground, {"mary"}, robot="r6", person=user)
    assert mary == ["r12"]  # where she is


def small_world() -> tuple[AnnotatedGraph, Hierarchy]:
    """a - b (robot at a), and a room {c, x}: x is only joined to c by a non-nav edge."""
    ground = AnnotatedGraph(
        [
            Vertex("a"),
            Vertex("b", label="entrance of the room"),
            Vertex("c", label="corner"),
            Vertex("x", label="desk", annotations={"goal": True}),
        ],
        [
            Edge("ab", "a", "b"),
            Edge("ba", "b", "a"),
            Edge("bc", "b", "c"),
            Edge("cb", "c", "b"),
            Edge("xc", "x", "c", type="seen-from", weight=0),
        ],
    )
    a = Abstraction.from_grouping(ground, {"hall": ["a"], "room": ["b", "c", "x"]})
    person = Hierarchy("p", "communication", [a], owner="p")
    MultiAHGraph(ground, [person])
    return ground, person


def test_an_unreachable_place_is_no_candidate_and_doors_come_last() -> None:
    ground, person = small_world()
    found = goal_candidates(ground, person.ground_vertices("room"), robot="a", person=person)
    assert found == ["c", "b"]  # the desk cannot be reached; the entrance is a doorway
    assert distances(ground, "a") == {"a": 0.0, "b": 1.0, "c": 2.0}
    with pytest.raises(GoalError):
        goal_candidates(ground, {"x"}, robot="a", person=person)
    assert issubclass(GoalError, MultihierError)


def test_the_robot_stays_where_it_is_when_its_place_qualifies(office: World) -> None:
    ground, person = small_world()
    assert goal_candidates(ground, {"a", "c"}, robot="a", person=person) == ["a", "c"]
    assert goal_candidates(ground, {"a", "b"}, robot="b", person=person) == ["a", "b"]
    session = Session(office)
    reply = session.apply("go to Hall")  # the robot is at Hall's desk
    assert reply.ok
    assert session.state.goal == "h1"
    assert reply.report is not None
    assert reply.report.plan == "{}"
    assert "nothing to do" in reply.message


# -- the command line: talk, session, demo -------------------------------------------------------


def cli_app() -> typer.Typer:
    from multihier.cli.talk import register

    app = typer.Typer()
    register(app)

    @app.callback()
    def main() -> None:
        """multihier (test)."""

    return app


def test_session_plays_a_script(tmp_path: Path) -> None:
    script = tmp_path / "talk.txt"
    script.write_text(
        "# the mail clerk\ngo to Sam's Office\n\navoid West Corridor, Room 2\nfinish\n",
        encoding="utf-8",
    )
    result = CliRunner().invoke(
        cli_app(), ["session", "--example", "office", "--script", str(script)]
    )
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert out.count("you> ") == 3
    assert "(GO b1 b2) (GO b2 b3)" in out
    assert "Sam's Office Entrance B" in out


def test_session_json_has_one_entry_per_command(tmp_path: Path) -> None:
    script = tmp_path / "talk.txt"
    script.write_text("go to Sam's Office\ngo to Narnia\ntable\n", encoding="utf-8")
    result = CliRunner().invoke(
        cli_app(), ["session", "--example", "office", "--script", str(script), "--json"]
    )
    assert result.exit_code == 2  # one command failed
    assert "1 of 3 commands failed" in result.stderr
    entries = json.loads(result.stdout)
    assert [e["command"] for e in entries] == ["go to Sam's Office", "go to Narnia", "table"]
    assert [e["ok"] for e in entries] == [True, False, True]
    first = entries[0]
    level1 = first["report"]["views"][1]
    assert level1["schemas"][0]["name"] == "go"
    assert "Hall" in level1["schemas"][0]["args"][0]
    assert first["plan"]["level"] == 3
    assert first["plan"]["plan"][0]["args"] == ["c1", "c2"]
    assert entries[1]["report"] is None
    assert entries[1]["plan"] is None


def test_session_needs_a_readable_script(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        cli_app(), ["session", "--example", "office", "--script", str(tmp_path / "none.txt")]
    )
    assert result.exit_code == 2
    assert "cannot read" in result.stderr


def test_talk_answers_each_line_until_quit() -> None:
    result = CliRunner().invoke(
        cli_app(), ["talk", "--example", "office"], input="help\ngo to Sam's Office\nquit\n"
    )
    assert result.exit_code == 0, result.output
    assert "go to X" in result.stdout
    assert "(GO c1 c2)" in result.stdout


def test_completion_of_command_words_and_labels(office: World) -> None:
    from multihier.cli.talk import Completer
    from multihier.interaction.commands import Vocabulary

    completer = Completer(Vocabulary(office.model, office.model.hierarchy("employee")))
    assert "another" in completer.candidates("ano")
    assert "go to Sam's Office" in completer.candidates("go to Sam")
    assert " East Corridor" in completer.candidates("via Hall, East")
    assert completer.complete("acc", 0) == "accept"
    assert completer.complete("acc", 1) is None
