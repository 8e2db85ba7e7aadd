"""`multihier solve`: Ψ read backwards (pddl_graph), HPWA on PDDL (hpwa_pddl and the modules
it is made of: segments, support, shortening), the command, and the Taskography benchmark's
cache of flat runs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from multihier.bench_taskography import FlatCache, FlatRun, run_problem
from multihier.cli.common import guarded
from multihier.cli.solve import solve
from multihier.errors import MultihierError
from multihier.planning.hpwa_pddl import pddl_hierarchy, solve_pddl
from multihier.planning.pddl_abstract import abstract_domain, level_problem
from multihier.planning.pddl_graph import TINY_DOMAIN, TINY_PROBLEM, pddl_graph, read_pddl
from multihier.planning.pddl_segments import segment_plan
from multihier.planning.pddl_shorten import shorten
from multihier.planning.pddl_support import Support
from multihier.planning.planners import (
    GroundAction,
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
        ("taskographyv2tiny10", 3),
        ("taskographyv3tiny10bagslots3", 4),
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


def test_ten_items_are_refined_segment_by_segment_over_narrow_problems() -> None:
    domain_text, problem_text = _taskography("taskographyv2tiny10", 0)
    result = solve_pddl(domain_text, problem_text, timeout=120)
    assert result.solved, result.message
    assert not result.fell_back_flat
    assert (
        PddlTask(domain_text, problem_text).replay((a.name, a.args) for a in result.actions) is None
    )
    ground = result.levels[-1]
    segments = [b for b in ground.backtracking if b.startswith("segments:")]
    assert segments
    assert int(segments[0].split(":")[1]) >= 5  # ten goal atoms, several per segment at most
    total = len(read_pddl(domain_text, problem_text).objects)
    assert ground.objects * 3 < total  # the largest segment problem: under a third of it
    # flat lama-first needs 232 steps here; the segments give far fewer
    assert len(result.actions) < 232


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


# -- segments, support and shortening ---------------------------------------------------------

# Items x and y in r1, z in r3, two bag slots that no fact mentions: load both, carry them.
BAG_DOMAIN = """(define (domain bag) (:requirements :typing)
  (:types room item slot agent)
  (:predicates (conn ?a ?b - room) (at ?i - item ?r - room) (in ?i - item ?s - slot)
    (bot ?a - agent ?r - room))
  (:action move :parameters (?a - agent ?from ?to - room)
    :precondition (and (bot ?a ?from) (conn ?from ?to))
    :effect (and (not (bot ?a ?from)) (bot ?a ?to)))
  (:action load :parameters (?a - agent ?i - item ?s - slot ?r - room)
    :precondition (and (bot ?a ?r) (at ?i ?r))
    :effect (and (not (at ?i ?r)) (in ?i ?s)))
  (:action unload :parameters (?a - agent ?i - item ?s - slot ?r - room)
    :precondition (and (bot ?a ?r) (in ?i ?s))
    :effect (and (at ?i ?r) (not (in ?i ?s)))))"""

BAG_PROBLEM = """(define (problem bag1) (:domain bag)
  (:objects r1 r2 r3 - room x y z - item s1 s2 - slot b - agent)
  (:init (conn r1 r2) (conn r2 r1) (conn r2 r3) (conn r3 r2) (at x r1) (at y r1) (at z r3)
    (bot b r1))
  (:goal (and (at x r2) (at y r3) (at z r3))))"""


def _steps(text: str) -> list[GroundAction]:
    return [GroundAction.parse(line) for line in text.strip().splitlines()]


def test_segments_cut_where_goals_first_hold_with_subgoals_of_own_objects() -> None:
    task = PddlTask(BAG_DOMAIN, BAG_PROBLEM)
    plan = _steps(
        """(load b x s1 r1)
        (load b y s2 r1)
        (move b r1 r2)
        (unload b x s1 r2)
        (move b r2 r3)
        (unload b y s2 r3)"""
    )
    goals = [("at", "x", "r2"), ("at", "y", "r3"), ("at", "z", "r3")]
    identity = {o: o for o in ("r1", "r2", "r3", "x", "y", "z", "s1", "s2", "b")}
    own = {o: o for o in ("x", "y", "z", "s1", "s2", "b")}
    segments = segment_plan(task, plan, goals, kappa=identity, nu=identity, own=own)
    assert [len(s.steps) for s in segments] == [4, 2]
    assert segments[0].goals == (0,)
    # y rides along in its slot: the first segment must leave it there
    assert segments[0].subgoals == (("in", "y", "s2"),)
    # z is in r3 from the start: it joins the first segment that names r3
    assert segments[1].goals == (1, 2)
    assert segments[1].subgoals == ()


def test_bag_problem_is_solved_and_valid_through_segments() -> None:
    result = solve_pddl(BAG_DOMAIN, BAG_PROBLEM, max_children=2, top_size=2)
    assert result.solved, result.message
    assert (
        PddlTask(BAG_DOMAIN, BAG_PROBLEM).replay((a.name, a.args) for a in result.actions) is None
    )
    assert {"s1", "s2"} <= set(result.levels[-1].symbols)  # global objects, kept


# Three rooms in a row; k2 has a door place d2 (location ld2) and a table place t2 (locations
# lt2, its main one, and lt2b). Moving between rooms goes through door places only.
HOUSE_DOMAIN = """(define (domain house) (:requirements :typing)
  (:types agent room place location)
  (:predicates (conn ?a ?b - room) (placein ?p - place ?r - room) (door ?p - place ?r - room)
    (locin ?l - location ?p - place) (mainloc ?l - location ?p - place)
    (at ?a - agent ?l - location) (inroom ?a - agent ?r - room))
  (:action gotoroom
    :parameters (?a - agent ?r1 ?r2 - room ?p1 ?p2 - place ?l1 ?l2 - location)
    :precondition (and (inroom ?a ?r1) (at ?a ?l1) (conn ?r1 ?r2) (door ?p1 ?r1)
      (mainloc ?l1 ?p1) (door ?p2 ?r2) (mainloc ?l2 ?p2))
    :effect (and (not (inroom ?a ?r1)) (inroom ?a ?r2) (not (at ?a ?l1)) (at ?a ?l2)))
  (:action gotoloc :parameters (?a - agent ?r - room ?p ?q - place ?l ?m - location)
    :precondition (and (inroom ?a ?r) (at ?a ?l) (placein ?p ?r) (placein ?q ?r)
      (locin ?l ?p) (mainloc ?m ?q))
    :effect (and (not (at ?a ?l)) (at ?a ?m))))"""

HOUSE_PROBLEM = """(define (problem house1) (:domain house)
  (:objects k1 k2 k3 - room d1 d2 t2 d3 - place ld1 ld2 lt2 lt2b ld3 - location bot - agent)
  (:init (conn k1 k2) (conn k2 k1) (conn k2 k3) (conn k3 k2)
    (placein d1 k1) (door d1 k1) (placein d2 k2) (door d2 k2) (placein t2 k2)
    (placein d3 k3) (door d3 k3)
    (locin ld1 d1) (mainloc ld1 d1) (locin ld2 d2) (mainloc ld2 d2)
    (locin lt2 t2) (mainloc lt2 t2) (locin lt2b t2) (locin ld3 d3) (mainloc ld3 d3)
    (inroom bot k1) (at bot ld1))
  (:goal (inroom bot k3)))"""


def test_support_gives_gateways_supports_regions_and_where_things_are() -> None:
    support = Support(read_pddl(HOUSE_DOMAIN, HOUSE_PROBLEM))
    assert support.navigation == {"k1", "k2", "k3"}
    assert support.gateways("k2") == {"d2", "ld2"}  # not the table place t2
    assert support.support("lt2b") == {"t2"}
    assert support.support("t2") == {"lt2", "lt2b"}
    assert support.closure({"k2"}) == {"k2", "d2", "ld2"}
    assert support.region(["k1"], ["k3"]) == {"k1", "k2", "k3"}
    assert support.region(["k1"], ["k3"], allowed={"k1"}) == {"k1", "k2", "k3"}  # else any
    state = support.problem_state()
    assert support.where("bot", state) == "k1"
    assert support.where("lt2b", state) == "k2"
    assert support.homes()["ld3"] == "k3"


def test_house_is_solved_over_gateways_only() -> None:
    result = solve_pddl(HOUSE_DOMAIN, HOUSE_PROBLEM, max_children=2, top_size=2)
    assert result.solved, result.message
    assert [a.name for a in result.actions] == ["gotoroom", "gotoroom"]


def test_shorten_removes_detours_and_keeps_the_plan_valid() -> None:
    task = PddlTask(TINY_DOMAIN, TINY_PROBLEM)
    there = GroundAction("move", ("bot", "r1", "r2"))
    back = GroundAction("move", ("bot", "r2", "r1"))
    assert shorten(task, [there, back, there, back, there]) == (there,)
    assert shorten(task, [there]) == (there,)
    assert shorten(task, [back, there]) == (back, there)  # fails at once: left as it is


# -- the Taskography benchmark's cache of flat runs ----------------------------------------


def test_flat_cache_keeps_runs_per_text_search_and_cap(tmp_path: Path) -> None:
    cache = FlatCache(tmp_path / "flat.json")
    run = FlatRun("solved", 12.5, 19, True)
    digest = FlatCache.digest("d", "p")
    cache.put("dom/problem0.pddl", "lama-first", 120.0, digest, run)
    again = FlatCache(tmp_path / "flat.json")  # read back from the file
    found = again.get("dom/problem0.pddl", "lama-first", 120.0, digest)
    assert found is not None
    assert (found.status, found.seconds, found.length, found.valid) == ("solved", 12.5, 19, True)
    assert found.cached
    assert found.measured_at  # when it was measured
    assert again.get("dom/problem0.pddl", "lama-first", 60.0, digest) is None
    assert again.get("dom/problem0.pddl", "other", 120.0, digest) is None
    assert again.get("dom/problem0.pddl", "lama-first", 120.0, FlatCache.digest("d", "q")) is None
    (tmp_path / "bad.json").write_text("[1]", encoding="utf-8")
    with pytest.raises(MultihierError, match=r"bad\.json"):
        FlatCache(tmp_path / "bad.json")


def test_run_problem_reuses_cached_flat_runs(tmp_path: Path) -> None:
    domain_text, problem_text = _taskography("taskographyv2tiny1", 3)
    cache = FlatCache(tmp_path / "flat.json")
    digest = FlatCache.digest(domain_text, problem_text)
    key = "taskographyv2tiny1/problem3.pddl"
    for search, seconds in (("lama-first", 2.0), ("lazy_greedy([ff()], preferred=[ff()])", 2.1)):
        cache.put(key, search, 60.0, digest, FlatRun("solved", seconds, 17, True))
    row = run_problem(key, domain_text, problem_text, 60.0, cache=cache)
    assert (row.lama.seconds, row.default.seconds) == (2.0, 2.1)  # no flat run was made
    assert row.lama.cached
    assert row.default.cached
    assert row.hpwa.status == "solved"
    assert row.hpwa.valid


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
