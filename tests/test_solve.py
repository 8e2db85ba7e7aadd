"""`multihier solve`: Ψ read backwards (pddl_graph), HPWA on PDDL (hpwa_pddl), the command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from multihier.cli.common import guarded
from multihier.cli.solve import solve
from multihier.errors import MultihierError
from multihier.planning.hpwa_pddl import pddl_hierarchy, solve_pddl
from multihier.planning.pddl_abstract import abstract_domain, level_problem
from multihier.planning.pddl_graph import pddl_graph, read_pddl
from multihier.planning.planners import (
    PddlTask,
    PlannerResult,
    PlannerStatus,
    get_planner,
)

HERE = Path(__file__).parent
TASKOGRAPHY = HERE.parent.parent / "shared" / "benchmarks" / "taskography"

# Four rooms in a row (r1 - r2 - r3 - r4), a box in r3 with a cup in it, a tray in r4 and a
# charger that no fact relates to anything.
DOMAIN = """(define (domain fetch) (:requirements :typing :negative-preconditions)
  (:types room box item agent charger)
  (:predicates (conn ?a ?b - room) (boxin ?x - box ?r - room) (inbox ?i - item ?x - box)
    (botin ?b - agent ?r - room) (holding ?b - agent ?i - item) (free ?b - agent) (heavy ?x - box)
    (onto ?i - item ?r - room))
  (:action move :parameters (?b - agent ?from ?to - room)
    :precondition (and (botin ?b ?from) (conn ?from ?to))
    :effect (and (not (botin ?b ?from)) (botin ?b ?to)))
  (:action take :parameters (?b - agent ?i - item ?x - box ?r - room)
    :precondition (and (botin ?b ?r) (boxin ?x ?r) (inbox ?i ?x) (free ?b))
    :effect (and (not (inbox ?i ?x)) (holding ?b ?i) (not (free ?b))))
  (:action drop :parameters (?b - agent ?i - item ?r - room)
    :precondition (and (botin ?b ?r) (holding ?b ?i))
    :effect (and (not (holding ?b ?i)) (onto ?i ?r) (free ?b))))"""

PROBLEM = """(define (problem fetch1) (:domain fetch)
  (:objects R1 r2 r3 r4 - room Box3 - box Cup - item Bot - agent Plug - charger)
  (:init (conn R1 r2) (conn r2 R1) (conn r2 r3) (conn r3 r2) (conn r3 r4) (conn r4 r3)
    (boxin Box3 r3) (heavy Box3) (inbox Cup Box3) (botin Bot R1) (free Bot))
  (:goal (onto Cup r4)))"""


def _app() -> typer.Typer:
    app = typer.Typer()
    app.command()(guarded(solve))

    @app.callback()
    def main() -> None:
        """The test application."""

    return app


def _invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(_app(), ["solve", *args])
    return result.exit_code, result.stdout, result.stderr


# -- pddl_graph --------------------------------------------------------------------------------


def test_static_and_navigation_predicates_are_found() -> None:
    p = read_pddl(DOMAIN, PROBLEM)
    assert p.static == {"conn", "boxin", "heavy"}
    assert p.navigation == {"conn"}
    assert p.agents == {"bot"}
    assert p.goal_objects() == {"cup", "r4"}
    assert p.agent_objects() == {"bot", "r1"}
    assert p.spelled("box3") == "Box3"
    assert p.spelled("move") == "move"


def test_graph_has_objects_typed_relations_as_edges_and_unary_facts_as_annotations() -> None:
    g = pddl_graph(read_pddl(DOMAIN, PROBLEM))
    assert {v.id: v.type for v in g} == {
        "r1": "room",
        "r2": "room",
        "r3": "room",
        "r4": "room",
        "box3": "box",
        "cup": "item",
        "bot": "agent",
        "plug": "charger",
    }
    edges = {(e.type, e.ini, e.ter): dict(e.annotations) for e in g.edges.values()}
    assert edges[("conn", "r1", "r2")] == {}
    assert edges[("boxin", "box3", "r3")] == {}
    assert edges[("inbox", "cup", "box3")] == {"dynamic": True}
    assert edges[("botin", "bot", "r1")] == {"dynamic": True}
    assert len(edges) == 9  # six conn, boxin, inbox, botin; unary facts give no edge
    assert g.vertex("box3").annotations["heavy"] is True
    assert g.vertex("bot").annotations["dynamic"] == ("free",)
    assert g.vertex("plug").annotations["isolated"] is True
    assert g.vertex("box3").label == "Box3"


def test_hierarchy_groups_objects_with_their_room() -> None:
    p = read_pddl(DOMAIN, PROBLEM)
    h = pddl_hierarchy(p, max_children=2, top_size=2)
    assert h.height >= 1
    nu = h.abstraction(0, 1).nu
    assert nu["box3"] == nu["r3"]
    assert nu["cup"] == nu["r3"]
    assert nu["bot"] == nu["r1"]
    assert nu["plug"] not in {nu[r] for r in ("r1", "r2", "r3", "r4")}


def test_abstract_domain_and_level_problem_are_untyped_and_mapped() -> None:
    p = read_pddl(DOMAIN, PROBLEM)
    domain = abstract_domain(p)
    assert "- room" not in domain
    assert "(:types" not in domain
    assert "(conn ?a ?b)" in domain
    kappa = {o: "s1" if o in ("r1", "r2") else "s2" for o in p.objects}
    text = level_problem(p, kappa, {"s1"})
    assert "(:objects s1)" in text
    assert "(conn s1 s1)" in text
    assert "s2" not in text.split("(:goal")[0]
    assert "(:goal (onto s2 s2))" in text
    ground = level_problem(p, None, {"r1", "r2", "bot", "cup", "r4"})
    assert "r3" not in ground.split("(:goal")[0]
    assert "cup - item" in ground


@pytest.mark.parametrize(
    ("problem", "fragment"),
    [
        ("(define (problem x) (:domain fetch) (:objects a - room)", "unbalanced"),
        (PROBLEM.replace("(free Bot)", "(free Nobody)"), "unknown object 'nobody'"),
        (PROBLEM.replace("(free Bot)", "(fly Bot)"), "unknown predicate 'fly'"),
        (PROBLEM.replace("Plug - charger", "Plug - lamp"), "undeclared type 'lamp'"),
    ],
)
def test_malformed_problems_raise_one_line_errors_naming_the_file(
    problem: str, fragment: str
) -> None:
    with pytest.raises(MultihierError, match=fragment) as info:
        read_pddl(DOMAIN, problem, problem_source="p.pddl")
    assert str(info.value).startswith("p.pddl: ")
    assert "\n" not in str(info.value)


def test_malformed_domain_names_the_domain_file() -> None:
    with pytest.raises(MultihierError, match=r"^d\.pddl: "):
        read_pddl("(define (problem oops))", PROBLEM, domain_source="d.pddl")


# -- HPWA on PDDL ------------------------------------------------------------------------------


def test_solve_finds_a_valid_plan_and_reports_every_level() -> None:
    result = solve_pddl(DOMAIN, PROBLEM, max_children=2, top_size=2, variant="levels")
    assert result.solved, result.message
    assert result.validated
    assert not result.fell_back_flat
    steps = [(a.name, a.args) for a in result.actions]
    assert PddlTask(DOMAIN, PROBLEM).replay(steps) is None
    assert result.cost == len(steps)
    assert [r.level for r in result.levels] == sorted(
        (r.level for r in result.levels), reverse=True
    )
    assert result.levels[-1].level == 0
    assert "plug" in result.levels[-1].symbols  # a global object is kept everywhere
    data = result.to_json()
    assert data["status"] == "solved"
    take = next(s for s in data["plan"] if s["action"] == "take")
    assert take["labels"] == ["Bot", "Cup", "Box3", "r3"]
    assert take["pddl"] == "(take Bot Cup Box3 r3)"
    assert take["args"] == ["bot", "cup", "box3", "r3"]
    assert take["performer"] == "robot"


def test_solve_validates_with_unified_planning() -> None:
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.engines.results import ValidationResultStatus
    from unified_planning.io import PDDLReader

    result = solve_pddl(DOMAIN, PROBLEM)
    assert result.solved
    reader = PDDLReader()
    up_problem = reader.parse_problem_string(DOMAIN, PROBLEM)
    plan = reader.parse_plan_string(
        up_problem, "\n".join(s["pddl"] for s in result.to_json()["plan"])
    )
    with SequentialPlanValidator() as validator:
        assert validator.validate(up_problem, plan).status is ValidationResultStatus.VALID


# Eight rooms in a row: the goal needs r1..r4 only.
LONG = """(define (problem fetch8) (:domain fetch)
  (:objects R1 r2 r3 r4 r5 r6 r7 r8 - room Box3 - box Cup - item Bot - agent Plug - charger)
  (:init (conn R1 r2) (conn r2 R1) (conn r2 r3) (conn r3 r2) (conn r3 r4) (conn r4 r3)
    (conn r4 r5) (conn r5 r4) (conn r5 r6) (conn r6 r5) (conn r6 r7) (conn r7 r6)
    (conn r7 r8) (conn r8 r7)
    (boxin Box3 r3) (heavy Box3) (inbox Cup Box3) (botin Bot R1) (free Bot))
  (:goal (onto Cup r4)))"""


class _NeedsRoom:
    """Fast Downward, except that it calls unsolvable a ground problem without ``room``."""

    name = "needs-room"

    def __init__(self, room: str) -> None:
        self.inner = get_planner("fast-downward")
        self.room = room
        self.calls: list[str] = []

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        ground = "- room" in problem_pddl
        self.calls.append("ground" if ground else "abstract")
        if ground and f" {self.room} - room" not in problem_pddl:
            return PlannerResult(PlannerStatus.UNSOLVABLE, (), None, 0.0, self.name, "no")
        return self.inner.solve(domain_pddl, problem_pddl, timeout)


def test_a_region_that_cannot_be_refined_is_widened_to_a_valid_plan() -> None:
    planner = _NeedsRoom("r5")
    result = solve_pddl(DOMAIN, LONG, planner=planner, max_children=2, top_size=2)
    assert result.solved, result.message
    assert PddlTask(DOMAIN, LONG).replay((a.name, a.args) for a in result.actions) is None
    ground = result.levels[-1]
    assert ground.level == 0
    assert not result.fell_back_flat
    assert "r5" in ground.symbols
    assert "r8" not in ground.symbols
    assert any(b.startswith("widen:") for b in ground.backtracking)
    assert planner.calls.count("ground") >= 2


def test_a_region_that_never_works_falls_back_to_flat() -> None:
    planner = _NeedsRoom("r5")
    result = solve_pddl(DOMAIN, PROBLEM, planner=planner, max_children=2, top_size=2)
    # r5 does not exist: every restricted and the flat problem are refused alike
    assert result.status is PlannerStatus.UNSOLVABLE
    assert result.fell_back_flat


def test_unsolvable_problem_is_reported_unsolvable() -> None:
    folder = HERE / "pddl" / "unsolvable"
    result = solve_pddl((folder / "domain.pddl").read_text(), (folder / "problem.pddl").read_text())
    assert result.status is PlannerStatus.UNSOLVABLE
    assert result.actions == ()
    assert not result.validated


def _taskography(domain: str, number: int) -> tuple[str, str]:
    folder = TASKOGRAPHY / domain
    if not folder.is_dir():
        pytest.skip(f"no Taskography problems at {folder}")
    return (folder / "domain.pddl").read_text(), (folder / f"problem{number}.pddl").read_text()


@pytest.mark.parametrize(
    ("domain", "number"),
    [
        ("taskographyv2tiny1", 2),
        ("taskographyv2medium1", 3),
        pytest.param("taskographyv3tiny10bagslots3", 4, marks=pytest.mark.slow),
    ],
)
def test_solve_taskography_problems(domain: str, number: int) -> None:
    domain_text, problem_text = _taskography(domain, number)
    result = solve_pddl(domain_text, problem_text, timeout=120)
    assert result.solved, result.message
    task = PddlTask(domain_text, problem_text)
    assert task.replay((a.name, a.args) for a in result.actions) is None
    ground = result.levels[-1]
    assert ground.level == 0
    if not result.fell_back_flat:
        total = len(read_pddl(domain_text, problem_text).objects)
        assert ground.objects < total  # HPWA planned the ground over a part of it


@pytest.mark.slow
def test_taskography_plan_validates_with_unified_planning() -> None:
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.engines.results import ValidationResultStatus
    from unified_planning.io import PDDLReader

    domain_text, problem_text = _taskography("taskographyv2tiny1", 2)
    result = solve_pddl(domain_text, problem_text, timeout=120)
    assert result.solved
    reader = PDDLReader()
    up_problem = reader.parse_problem_string(domain_text, problem_text)
    plan = reader.parse_plan_string(
        up_problem, "\n".join(s["pddl"] for s in result.to_json()["plan"])
    )
    with SequentialPlanValidator() as validator:
        assert validator.validate(up_problem, plan).status is ValidationResultStatus.VALID


# -- the command -------------------------------------------------------------------------------


def _write(tmp_path: Path, domain: str = DOMAIN, problem: str = PROBLEM) -> tuple[str, str]:
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    return str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")


def test_cli_prints_the_plan_in_the_problems_names(tmp_path: Path) -> None:
    code, out, _ = _invoke(*_write(tmp_path))
    assert code == 0
    assert "(take Bot Cup Box3 r3)" in out.splitlines()


def test_cli_json_is_the_plan_json_with_levels(tmp_path: Path) -> None:
    code, out, _ = _invoke(*_write(tmp_path), "--json", "--flat")
    assert code == 0
    data = json.loads(out)
    assert set(data) >= {"status", "plan", "cost", "seconds", "planner", "levels"}
    assert data["status"] == "solved"
    assert data["planner"].startswith("fast-downward")
    assert {"action", "args", "labels", "performer", "pddl"} <= set(data["plan"][0])
    assert [r["level"] for r in data["levels"]] == [0]


def test_cli_missing_file_is_one_line(tmp_path: Path) -> None:
    code, out, err = _invoke(str(tmp_path / "nope.pddl"), _write(tmp_path)[1])
    assert code == 2
    assert err.strip().splitlines() == [
        f"error: domain file {tmp_path / 'nope.pddl'} does not exist"
    ]
    assert out == ""


def test_cli_malformed_pddl_is_one_line(tmp_path: Path) -> None:
    domain, problem = _write(tmp_path, problem=PROBLEM[:-3])
    code, _, err = _invoke(domain, problem)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"error: {problem}: unbalanced")


def test_cli_unsolvable_exits_1_with_the_status(tmp_path: Path) -> None:
    folder = HERE / "pddl" / "unsolvable"
    code, out, err = _invoke(str(folder / "domain.pddl"), str(folder / "problem.pddl"), "--json")
    assert code == 1
    assert json.loads(out)["status"] == "unsolvable"
    assert err.strip().startswith("unsolvable")


def test_cli_unknown_planner_is_one_line(tmp_path: Path) -> None:
    code, _, err = _invoke(*_write(tmp_path), "--planner", "fast-downwards")
    assert code == 2
    assert "fast-downward" in err
    assert len(err.strip().splitlines()) == 1


def test_cli_out_of_time_exits_1_with_the_status(tmp_path: Path) -> None:
    code, out, err = _invoke(*_write(tmp_path), "--timeout", "0")
    assert code == 1
    assert out == ""
    assert err.strip().splitlines() == ["timeout: out of time"]
