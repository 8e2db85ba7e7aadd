"""Planning problems: the name map, building problems from any graph, the PDDL text and who
reads it (the pddl package, pyperplan, Fast Downward, unified-planning), goals."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multihier.errors import UnknownSymbolError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.planning.domain import builtin_domain
from multihier.planning.goal import GoalError
from multihier.planning.problem import (
    NameMap,
    PlanningProblem,
    ProblemError,
    build_problem,
    check_facts,
    parse_goal,
    pddl_base_name,
    refine_symbol,
    to_pddl,
    to_unified_planning,
    validate_plan,
)
from multihier.planning.state import Fact, FactSyntaxError, psi_a, psi_o

F = Fact.of
LEGAL = re.compile(r"[a-z][a-z0-9_-]*\Z")
INDOOR = builtin_domain("indoor")


# -- the name map -------------------------------------------------------------------------------


def test_name_map_examples() -> None:
    names = NameMap(["Sam's Office", "e1", "Room 3", "3", "Ölraum", "a--b "])
    assert names.name("Sam's Office") == "sams_office"
    assert names.name("e1") == "e1"
    assert names.name("Room 3") == "room_3"
    assert names.name("3") == "v3"
    assert names.name("Ölraum") == "olraum"
    assert names.name("a--b ") == "a--b"
    assert names.vertex("ROOM_3") == "Room 3"


def test_name_map_collisions_and_reserved_words_get_suffixes() -> None:
    names = NameMap(["Room 3", "room_3", "ROOM-3", "at", "Go"], reserved=INDOOR.reserved_names)
    assert names.name("room_3") == "room_3"  # already legal: keeps its name
    assert {names.name("Room 3"), names.name("ROOM-3")} == {"room_3-2", "room-3"}
    assert names.name("at") == "at-2"  # a predicate of the domain
    assert names.name("Go") == "go-2"  # an action of the domain
    with pytest.raises(UnknownSymbolError) as err:
        names.name("Room 4")
    assert "Room 3" in err.value.suggestions
    with pytest.raises(UnknownSymbolError):
        names.vertex("room_4")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.text(min_size=1, max_size=12), max_size=25, unique=True), st.randoms())
def test_name_map_is_legal_unique_invertible_and_deterministic(ids: list[str], rnd: Any) -> None:
    names = NameMap(ids, reserved=INDOOR.reserved_names)
    written = [names.name(v) for v in ids]
    assert all(LEGAL.match(n) for n in written)
    assert len(set(written)) == len(written)
    assert not set(written) & INDOOR.reserved_names
    assert all(names.vertex(names.name(v)) == v for v in ids)
    shuffled = list(ids)
    rnd.shuffle(shuffled)
    again = NameMap(shuffled, reserved=INDOOR.reserved_names)
    assert all(again.name(v) == names.name(v) for v in ids)


@given(st.text(min_size=1, max_size=20))
def test_base_names_are_legal(text: str) -> None:
    assert LEGAL.match(pddl_base_name(text))


# -- building problems --------------------------------------------------------------------------


def _nav(a: str, b: str, w: float = 1.0) -> list[Edge]:
    return [Edge(f"{a}->{b}", a, b, "nav", w), Edge(f"{b}->{a}", b, a, "nav", w)]


def _small_world() -> AnnotatedGraph:
    """Hall - entrance e9 - locked door d9 - office r9 - desk; Hall - r7 with a key box (key4
    opens d9); Peter at the Hall holds key3."""
    vertices = [
        Vertex("Hall", label="Hall"),
        Vertex("e9", label="entrance office 9"),
        Vertex("d9", "door", "door of office 9", {"state": "locked"}),
        Vertex("r9", label="office 9"),
        Vertex("desk", label="Desk"),
        Vertex("r7", label="office 7"),
        Vertex("KeyBox", "keybox", "KeyBox"),
        Vertex("key4", "key"),
        Vertex("Peter", "person", "Peter"),
        Vertex("key3", "key"),
    ]
    edges = [
        *_nav("Hall", "e9", 2.0),
        *_nav("e9", "d9", 1.0),
        *_nav("d9", "r9", 1.0),
        *_nav("r9", "desk", 0.5),
        *_nav("Hall", "r7", 3.0),
        Edge("kb", "KeyBox", "r7", "at", 0.0),
        Edge("k4", "key4", "KeyBox", "in", 0.0),
        Edge("o4", "key4", "d9", "opens", 0.0),
        Edge("pa", "Peter", "Hall", "at", 0.0),
        Edge("ph", "Peter", "key3", "holds", 0.0),
    ]
    return AnnotatedGraph(vertices, edges, name="small world")


GOOD_PLAN = [
    ("go", ["hall", "r7"]),
    ("take", ["key4", "keybox-2", "r7"]),
    ("go", ["r7", "hall"]),
    ("go", ["hall", "e9"]),
    ("unlock", ["d9", "key4", "e9"]),
    ("go", ["e9", "d9"]),
    ("go", ["d9", "r9"]),
    ("go", ["r9", "desk"]),
]


def _ground_problem(**kw: Any) -> PlanningProblem:
    g = _small_world()
    return build_problem(g, INDOOR, robot="Hall", goal="(robot-at desk)", **kw)


def test_ground_problem_objects_init_goal_costs() -> None:
    g = _small_world()
    p = _ground_problem(facts=["(holding key3)"])
    assert p.name == "small_world"
    assert dict(p.objects) == {
        "Hall": "place",
        "e9": "place",
        "d9": "door",
        "r9": "place",
        "desk": "place",
        "r7": "place",
        "KeyBox": "keybox",
        "key4": "key",
        "Peter": "person",
        "key3": "key",
    }
    assert p.init == psi_o(g, INDOOR) | {F("robot-at", "Hall"), F("holding", "key3")}
    assert p.goal == (F("robot-at", "desk"),)
    assert p.robot == "Hall"
    assert p.costs[F("dist", "Hall", "e9")] == 200
    assert p.costs[F("dist", "r9", "desk")] == 50
    assert len(p.costs) == 10
    assert p.names.name("KeyBox") == "keybox-2"  # "keybox" is a type of the domain


def test_abstract_level_problem_objects_are_supervertices() -> None:
    g = _small_world()
    a = Abstraction.from_grouping(
        g,
        {
            "A": ["Hall", "e9", "Peter", "key3"],
            "B": ["d9", "r9", "desk"],
            "C": ["r7", "KeyBox", "key4"],
        },
    )
    p = build_problem(a.upper, INDOOR, robot="Hall", goal="(robot-at desk)", ground=a)
    assert dict(p.objects) == {"A": "region", "B": "region", "C": "region"}
    assert p.robot == "A"
    assert p.goal == (F("robot-at", "B"),)
    assert p.init == {
        F("robot-at", "A"),
        F("nav", "A", "B"),
        F("nav", "B", "A"),
        F("nav", "A", "C"),
        F("nav", "C", "A"),
        F("closed", "B"),
        F("locked", "B"),
        F("at", "A", "A"),
        F("holds", "A", "A"),
        F("at", "C", "C"),
        F("in", "C", "C"),
        F("opens", "C", "B"),
    }
    assert p.costs == {
        F("dist", "A", "B"): 100,
        F("dist", "B", "A"): 100,
        F("dist", "A", "C"): 300,
        F("dist", "C", "A"): 300,
    }
    # the same through a precomputed state abstraction
    again = build_problem(
        a.upper, INDOOR, robot="Hall", goal="(robot-at desk)", ground=psi_a(a, INDOOR)
    )
    assert again.init == p.init


def test_single_vertex_level_has_no_navigation() -> None:
    g = _small_world()
    a = Abstraction.from_grouping(g, {"all": list(g.vertices)})
    p = build_problem(a.upper, INDOOR, robot="Hall", goal="(robot-at desk)", ground=a)
    assert not [f for f in p.init if f.predicate == "nav"]
    assert p.goal == (F("robot-at", "all"),)
    assert dict(p.objects) == {"all": "region"}


def test_subgraph_problem_leaves_out_facts_outside_and_refuses_goals_outside() -> None:
    g = _small_world()
    part = g.subgraph(["Hall", "e9", "d9", "r9", "desk", "Peter", "key3"])
    p = build_problem(part, INDOOR, robot="Hall", goal="(robot-at desk)", facts=["(holding key4)"])
    assert "key4" not in p.objects
    assert F("holding", "key4") not in p.init
    assert F("nav", "Hall", "r7") not in p.init
    with pytest.raises(ProblemError, match="'r7', which is not in the graph"):
        build_problem(part, INDOOR, robot="Hall", goal="(robot-at r7)")
    with pytest.raises(ProblemError, match="robot place 'r7'"):
        build_problem(part, INDOOR, robot="r7", goal="(robot-at desk)")


def test_check_facts_names_unknown_predicates_and_wrong_arity() -> None:
    assert check_facts("(robot-at a) (holding k)", INDOOR) == (
        F("robot-at", "a"),
        F("holding", "k"),
    )
    with pytest.raises(UnknownSymbolError) as err:
        check_facts(["(holdin k)"], INDOOR)
    assert err.value.suggestions[0] == "holding"
    with pytest.raises(FactSyntaxError, match="takes 1 argument"):
        check_facts([F("robot-at", "a", "b")], INDOOR, where="goal")


# -- the PDDL text and its readers --------------------------------------------------------------


def _pddl_package() -> Any:
    # imported by name: tests/pddl (PDDL fixtures) would shadow the package for mypy
    return importlib.import_module("pddl")


def _write(tmp_path: Path, texts: tuple[str, str], tag: str) -> tuple[Path, Path]:
    d, p = tmp_path / f"{tag}-domain.pddl", tmp_path / f"{tag}-problem.pddl"
    d.write_text(texts[0])
    p.write_text(texts[1])
    return d, p


def test_action_costs_text_is_the_domain_text_and_integer_costs() -> None:
    p = _ground_problem()
    domain_text, problem_text = to_pddl(p)
    assert domain_text == INDOOR.text
    assert "(= (dist hall e9) 200)" in problem_text
    assert "(= (total-cost) 0)" in problem_text
    assert "(:metric minimize (total-cost))" in problem_text
    assert "keybox-2 - keybox" in problem_text
    assert to_pddl(p) == p.to_pddl()  # deterministic, and the method agrees
    strips_domain, strips_problem = to_pddl(p, "strips")
    assert "total-cost" not in strips_domain + strips_problem
    preconditions = [ln for ln in strips_domain.splitlines() if ":precondition" in ln]
    assert len(preconditions) == 5
    assert not [ln for ln in preconditions if "(not " in ln]  # negation compiled away
    assert "(not-closed hall)" in strips_problem
    assert "(not-closed d9)" not in strips_problem


@pytest.mark.parametrize("dialect", ["numeric-fluents", "strips"])
def test_the_pddl_package_reads_the_text(tmp_path: Path, dialect: Any) -> None:
    pddl = _pddl_package()
    p = _ground_problem()
    d, q = _write(tmp_path, to_pddl(p, dialect), dialect)
    domain = pddl.parse_domain(d)
    problem = pddl.parse_problem(q)
    assert {a.name for a in domain.actions} == {"go", "open", "unlock", "take", "ask"}
    assert {o.name for o in problem.objects} == {p.names.name(v) for v in p.objects}
    atoms = {str(a) for a in problem.init}
    assert "(robot-at hall)" in atoms
    assert "(opens key4 d9)" in atoms


def test_pyperplan_reads_and_solves_the_strips_text(tmp_path: Path) -> None:
    from pyperplan.heuristics.relaxation import hFFHeuristic
    from pyperplan.planner import search_plan
    from pyperplan.search import greedy_best_first_search

    p = _ground_problem()
    d, q = _write(tmp_path, to_pddl(p, "strips"), "strips")
    solution = search_plan(str(d), str(q), greedy_best_first_search, hFFHeuristic)
    assert solution is not None
    steps = [op.name.strip("()").split() for op in solution]
    plan = [(s[0], s[1:]) for s in steps]
    assert plan[-1] == ("go", ["r9", "desk"])
    assert validate_plan(p, plan).valid


def _fast_downward() -> str | None:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        return None
    driver = Path(spec.origin).parent / "downward" / "fast-downward.py"
    return str(driver) if driver.exists() else None


def _fd_plan(tmp_path: Path, texts: tuple[str, str]) -> list[tuple[str, list[str]]]:
    driver = _fast_downward()
    if driver is None:
        pytest.skip("Fast Downward is not installed: pip install up-fast-downward")
    d, q = _write(tmp_path, texts, "fd")
    search = "lazy_greedy([ff()], preferred=[ff()])"
    run = subprocess.run(
        [sys.executable, driver, d.name, q.name, "--search", search],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stdout[-2000:]
    lines = (tmp_path / "sas_plan").read_text().splitlines()
    return [
        (parts[0], parts[1:])
        for parts in (line.strip("()").split() for line in lines if not line.startswith(";"))
    ]


def test_fast_downward_reads_and_solves_the_action_costs_text(tmp_path: Path) -> None:
    p = _ground_problem()
    plan = _fd_plan(tmp_path, to_pddl(p))
    assert plan == GOOD_PLAN
    check = validate_plan(p, plan)
    assert check.valid
    assert check.cost == 1052  # 2 + 1 + 1 + 0.5 + 3 + 3 metres, and take and unlock at 1


def test_fast_downward_solves_an_abstract_level(tmp_path: Path) -> None:
    g = _small_world()
    a = Abstraction.from_grouping(
        g,
        {
            "A": ["Hall", "e9", "Peter", "key3"],
            "B": ["d9", "r9", "desk"],
            "C": ["r7", "KeyBox", "key4"],
        },
    )
    p = build_problem(a.upper, INDOOR, robot="Hall", goal="(robot-at desk)", ground=a)
    plan = _fd_plan(tmp_path, to_pddl(p))
    assert plan == [
        ("go", ["a", "c"]),
        ("take", ["c", "c", "c"]),
        ("go", ["c", "a"]),
        ("unlock", ["b", "c", "a"]),
        ("go", ["a", "b"]),
    ]


def test_unified_planning_reads_the_text_and_validates_plans() -> None:
    p = _ground_problem()
    up_problem = to_unified_planning(p)
    assert {o.name for o in up_problem.all_objects} == {p.names.name(v) for v in p.objects}
    assert {a.name for a in up_problem.actions} == {"go", "open", "unlock", "take", "ask"}
    assert validate_plan(p, GOOD_PLAN, up_problem).cost == 1052
    skipped_key = validate_plan(p, GOOD_PLAN[3:], up_problem)
    assert not skipped_key.valid
    assert "inapplicable action" in skipped_key.reason
    assert validate_plan(p, GOOD_PLAN[:-1], up_problem).reason == "unsatisfied goals"
    assert "no action 'fly'" in validate_plan(p, [("fly", ["hall"])], up_problem).reason
    assert "no object 'mars'" in validate_plan(p, [("go", ["hall", "mars"])], up_problem).reason


# -- the shipped worlds -------------------------------------------------------------------------


def _example(name: str) -> Any:
    world = pytest.importorskip("multihier.world", reason="the world loader is not there yet")
    return world.load_example(name)


@pytest.mark.parametrize(("name", "goal"), [("office", "Sam's Office"), ("wheelchair", "Room 9")])
def test_shipped_worlds_export_ground_problems_every_reader_reads(
    tmp_path: Path, name: str, goal: str
) -> None:
    pddl = _pddl_package()
    from multihier.planning.domain import resolve_domain

    w = _example(name)
    domain = resolve_domain(w)
    ground = w.model.ground
    p = build_problem(ground, domain, robot=w.robot, goal=parse_goal(w, goal), facts=w.facts)
    assert len(p.objects) == len(ground)
    assert p.init >= psi_o(ground, domain)
    for dialect in ("numeric-fluents", "strips"):
        d, q = _write(tmp_path, to_pddl(p, dialect), dialect)
        parsed = pddl.parse_problem(q)
        assert len(parsed.objects) == len(ground)
        assert pddl.parse_domain(d).name == "indoor"
    up_problem = to_unified_planning(p)
    assert len(up_problem.all_objects) == len(ground)
    plan = _fd_plan(tmp_path, to_pddl(p))
    assert validate_plan(p, plan, up_problem).valid


def test_wheelchair_goal_room_9_goes_to_the_desk_behind_the_locked_door() -> None:
    w = _example("wheelchair")
    assert parse_goal(w, "Room 9") == (F("robot-at", "desk"),)
    assert parse_goal(w, "Desk") == (F("robot-at", "desk"),)
    assert parse_goal(w, "(robot-at desk) (holding key1)") == (
        F("robot-at", "desk"),
        F("holding", "key1"),
    )
    assert parse_goal(w, "Mark") == (F("robot-at", "r11"),)  # where Mark is
    with pytest.raises(UnknownSymbolError) as err:
        parse_goal(w, "Room 99")
    assert err.value.suggestions


def test_office_goals_in_the_employees_words() -> None:
    w = _example("office")
    hall = w.model.hierarchy("employee").find("Hall")
    assert hall
    (vertex,) = parse_goal(w, "Hall")
    assert vertex.predicate == "robot-at"
    chosen = w.model.ground.vertex(vertex.args[0])
    assert chosen.id in w.model.hierarchy("employee").ground_vertices(hall[0])
    assert "door" not in (chosen.label or "").lower()
    assert "entrance" not in (chosen.label or "").lower()
    assert parse_goal(w, '(robot-at "Room3\'s door")') == (F("robot-at", "ec2"),)
    with pytest.raises(UnknownSymbolError) as err:
        parse_goal(w, "Sams Office")
    assert "Sam's Office" in err.value.suggestions


# -- goals on hand-built models -----------------------------------------------------------------


def _rooms_model() -> MultiAHGraph:
    """A corridor c (entrance e) and a room: door d, inside i, desk k (deeper than i)."""
    g = AnnotatedGraph(
        [
            Vertex("c", label="corridor"),
            Vertex("e", label="entrance of the room"),
            Vertex("d", "door", "the door", {"state": "open"}),
            Vertex("i", label="inside"),
            Vertex("k", label="my desk"),
            Vertex("p", "person", "Ann"),
        ],
        [
            *_nav("c", "e"),
            *_nav("e", "d"),
            *_nav("d", "i"),
            *_nav("i", "k"),
            Edge("at", "p", "i", "at", 0),
        ],
        name="rooms",
    )
    a = Abstraction.from_grouping(
        g, {"corr": ["c", "e"], "room": ["d", "i", "k", "p"]}, labels={"room": "my workplace"}
    )
    top = Abstraction.from_grouping(
        a.upper, {"all": ["corr", "room"]}, labels={"all": "everything"}
    )
    comm = Hierarchy(
        "person", "communication", [a, top], owner="ann", ground_labels={"c": "hallway"}
    )
    return MultiAHGraph(g, [comm])


def test_refine_symbol_prefers_the_deepest_place_that_is_no_door_nor_entrance() -> None:
    m = _rooms_model()
    assert refine_symbol(m, "my workplace") == "k"  # deeper than "inside"
    assert refine_symbol(m, "room") == "k"
    assert refine_symbol(m, "corr") == "c"  # "entrance of the room" is passed through
    assert refine_symbol(m, "everything") in {"c", "i", "k"}  # no boundary: any place
    assert refine_symbol(m, "hallway") == "c"  # the owner's own word for a ground vertex
    assert refine_symbol(m, "the door") == "d"  # a ground vertex stands for itself
    assert refine_symbol(m, "Ann") == "i"  # a person stands for where she is
    assert refine_symbol(m, "MY WORKPLACE") == "k"  # case is ignored when nothing else fits


def test_parse_goal_errors() -> None:
    m = _rooms_model()
    with pytest.raises(GoalError, match="empty"):
        parse_goal(m, "  ")
    with pytest.raises(UnknownSymbolError) as err:
        parse_goal(m, "my workplac")
    assert err.value.suggestions[0] == "my workplace"
    with pytest.raises(UnknownSymbolError) as err2:
        parse_goal(m, "(robot-att k)")
    assert "robot-at" in err2.value.suggestions
    with pytest.raises(GoalError, match="takes 1 argument"):
        parse_goal(m, "(robot-at k c)")
    with pytest.raises(GoalError, match="stands for 4 ground vertices"):
        parse_goal(m, "(holding room)")
    assert parse_goal(m.ground, "(robot-at my desk)".replace("my desk", '"my desk"')) == (
        F("robot-at", "k"),
    )


def test_the_text_does_not_depend_on_the_hash_seed() -> None:
    """Two builds of one problem write the same text, in this process and in another one
    with another hash seed (no set order reaches the text)."""
    assert to_pddl(_ground_problem(), "strips") == to_pddl(_ground_problem(), "strips")
    env = dict(os.environ, PYTHONHASHSEED="123")
    code = (
        f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r});"
        "from test_problem import _ground_problem; from multihier.planning.problem import to_pddl;"
        "print(to_pddl(_ground_problem())[1], end='')"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert run.stdout == to_pddl(_ground_problem())[1]
