"""Embedded planners: the registry, each installed planner on small PDDL fixtures, timeouts.

Every plan a planner returns is replayed on the fixture (``PddlTask.replay``): preconditions
must hold at each step and the goal at the end.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import os
import re
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from grids import grid_problem
from multihier.errors import MultihierError, UnknownSymbolError
from multihier.planning.planners import (
    FastDownwardPlanner,
    GroundAction,
    PddlTask,
    PddlTextError,
    Planner,
    PlannerError,
    PlannerMissingError,
    PlannerResult,
    PlannerStatus,
    PyperplanPlanner,
    fd_inprocess,
    get_planner,
    planner_names,
    register_planner,
    unregister_planner,
)
from multihier.planning.planners.deadline import Failed, Finished, Stopped, run_with_deadline
from multihier.planning.planners.fast_downward import exit_status, find_driver, parse_sas_plan
from multihier.planning.planners.process import run_process_group
from multihier.planning.planners.pyperplan_search import strips_for_pyperplan

FIXTURES = Path(__file__).parent / "pddl"
TIMEOUT = 60.0


def fixture(name: str) -> tuple[str, str]:
    """Return the domain and problem text of ``tests/pddl/<name>``."""
    folder = FIXTURES / name
    return (
        (folder / "domain.pddl").read_text(encoding="utf-8"),
        (folder / "problem.pddl").read_text(encoding="utf-8"),
    )


def steps(result: PlannerResult) -> list[tuple[str, tuple[str, ...]]]:
    return [(action.name, action.args) for action in result.actions]


def live_processes_in(folder: Path) -> list[int]:
    """Return the ids of processes (zombies excepted) whose working folder is inside ``folder``."""
    psutil: Any
    try:
        psutil = importlib.import_module("psutil")
    except ImportError:
        psutil = None
    found = []
    if psutil is not None:
        for process in psutil.process_iter():
            try:
                if process.status() != psutil.STATUS_ZOMBIE and process.cwd().startswith(
                    str(folder)
                ):
                    found.append(process.pid)
            except (psutil.Error, OSError):
                continue
        return found
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cwd = os.readlink(entry / "cwd")
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z" and cwd.startswith(str(folder)):
            found.append(int(entry.name))
    return found


@pytest.fixture
def private_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Make the planners' temporary folders live under this test's own folder."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    return tmp_path


def installed(name: str) -> Planner:
    """Return the planner ``name``, or skip the test saying which package is missing."""
    try:
        return get_planner(name)
    except PlannerMissingError as error:
        pytest.skip(str(error))


# --- every planner on the fixtures ---------------------------------------------------------


# Through unified-planning, a first call imports it and all its engines: seconds.
_SLOW = pytest.mark.slow


@pytest.mark.parametrize(
    "name",
    [
        "fast-downward",
        "pyperplan",
        pytest.param("enhsp", marks=_SLOW),
        pytest.param("up:pyperplan", marks=_SLOW),
        pytest.param("up:tamer", marks=_SLOW),
        pytest.param("up:lpg", marks=_SLOW),
    ],
)
def test_installed_planner_solves_the_trivial_problem(name: str) -> None:
    planner = installed(name)
    domain, problem = fixture("trivial")
    result = planner.solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.SOLVED, result.message
    assert result.planner == name
    assert result.seconds > 0
    assert PddlTask(domain, problem).replay(steps(result)) is None
    assert result.actions == (GroundAction("go", ("a", "b")), GroundAction("go", ("b", "c")))
    assert result.cost == 2


@pytest.mark.parametrize("name", ["fast-downward", "pyperplan"])
def test_unsolvable_problem_is_reported_unsolvable(name: str) -> None:
    domain, problem = fixture("unsolvable")
    result = get_planner(name).solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.UNSOLVABLE
    assert result.actions == ()
    assert result.cost is None
    assert result.message


@pytest.mark.parametrize("name", ["fast-downward", "pyperplan", pytest.param("enhsp", marks=_SLOW)])
def test_negative_preconditions_are_honoured(name: str) -> None:
    planner = installed(name)
    domain, problem = fixture("negative")
    result = planner.solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.SOLVED, result.message
    assert PddlTask(domain, problem).replay(steps(result)) is None
    names = [action.name for action in result.actions]
    # d1 must be opened before going through it; d2 unlocked with the key from the office
    assert names.index("open") < names.index("go", 1)
    assert names.index("take") < names.index("unlock")


def test_fast_downward_reports_the_action_costs_of_its_plan() -> None:
    domain, problem = fixture("costs")
    task = PddlTask(domain, problem)
    for search in ("lazy_greedy([ff()], preferred=[ff()])", "lama-first"):
        result = FastDownwardPlanner(search).solve(domain, problem, TIMEOUT)
        assert result.status is PlannerStatus.SOLVED
        assert task.replay(steps(result)) is None
        assert result.cost == task.plan_cost(steps(result))


def test_fast_downward_search_is_configurable() -> None:
    domain, problem = fixture("costs")
    result = FastDownwardPlanner("astar(lmcut())").solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.SOLVED
    assert result.cost == 30  # the detour a-b-c-d, optimal
    assert [a.args[1] for a in result.actions] == ["b", "c", "d"]


def test_pyperplan_ignores_action_costs_and_says_so() -> None:
    domain, problem = fixture("costs")
    result = get_planner("pyperplan").solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.SOLVED
    assert "ignores action costs" in result.message
    task = PddlTask(domain, problem)
    assert task.replay(steps(result)) is None
    assert result.cost == task.plan_cost(steps(result))


def test_pyperplan_without_costs_has_no_message() -> None:
    domain, problem = fixture("trivial")
    result = PyperplanPlanner(search="bfs").solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.SOLVED
    assert result.message == ""
    assert len(result.actions) == 2


def test_goal_that_holds_already_gives_an_empty_plan() -> None:
    domain, problem = fixture("trivial")
    problem = problem.replace("(:goal (robot-at c))", "(:goal (robot-at a))")
    for name in ("fast-downward", "pyperplan"):
        result = get_planner(name).solve(domain, problem, TIMEOUT)
        assert result.status is PlannerStatus.SOLVED
        assert result.actions == ()
        assert result.cost == 0


def test_malformed_pddl_gives_an_error_result() -> None:
    domain, problem = fixture("trivial")
    broken = problem.replace("(nav a b)", "(nav a zzz)")
    for name in ("fast-downward", "pyperplan"):
        result = get_planner(name).solve(domain, broken, TIMEOUT)
        assert result.status is PlannerStatus.ERROR, name
        assert result.message


# --- timeouts leave nothing running --------------------------------------------------------


def test_fast_downward_timeout_kills_every_process(private_tmp: Path) -> None:
    domain, _ = fixture("trivial")
    result = get_planner("fast-downward").solve(domain, grid_problem(100), 1.0)
    assert result.status is PlannerStatus.TIMEOUT
    assert result.actions == ()
    assert live_processes_in(private_tmp) == []
    assert list(private_tmp.iterdir()) == []  # the temporary folder is gone too


def test_pyperplan_timeout_stops_its_thread() -> None:
    domain, _ = fixture("trivial")
    result = get_planner("pyperplan").solve(domain, grid_problem(30), 0.3)
    assert result.status is PlannerStatus.TIMEOUT
    assert "still unwinding" not in result.message
    assert not [t for t in threading.enumerate() if t.name == "multihier-pyperplan"]


def test_deadline_stops_work_that_swallows_exceptions() -> None:
    def busy() -> int:
        while True:
            try:
                sum(range(1000))
            except Exception:  # must not catch the stop
                continue

    outcome = run_with_deadline(busy, 0.2, name="multihier-test-busy")
    assert outcome == Stopped(alive=False)
    assert run_with_deadline(lambda: 42, 5.0) == Finished(42)
    failed = run_with_deadline(lambda: 1 // 0, 5.0)
    assert isinstance(failed, Failed)
    assert isinstance(failed.error, ZeroDivisionError)


def test_process_group_is_killed_with_its_grandchildren(tmp_path: Path) -> None:
    command = ["sh", "-c", "sleep 30 & sleep 30"]
    outcome = run_process_group(command, tmp_path, 0.3)
    assert outcome.timed_out
    assert live_processes_in(tmp_path) == []


def test_process_exit_code_and_output_are_kept(tmp_path: Path) -> None:
    outcome = run_process_group([sys.executable, "-c", "print('hi'); exit(3)"], tmp_path, 30)
    assert outcome.returncode == 3
    assert outcome.last_line() == "hi"


def test_non_positive_timeout_times_out_at_once() -> None:
    domain, problem = fixture("trivial")
    result = get_planner("pyperplan").solve(domain, problem, 0)
    assert result.status is PlannerStatus.TIMEOUT
    assert result.planner == "pyperplan"


# --- Fast Downward's exit codes and plan files ---------------------------------------------


@pytest.mark.parametrize(
    ("code", "status"),
    [
        (10, PlannerStatus.UNSOLVABLE),
        (11, PlannerStatus.UNSOLVABLE),
        (12, PlannerStatus.UNSOLVABLE),
        (21, PlannerStatus.TIMEOUT),
        (23, PlannerStatus.TIMEOUT),
        (22, PlannerStatus.ERROR),
        (31, PlannerStatus.ERROR),
        (35, PlannerStatus.ERROR),
        (0, PlannerStatus.ERROR),  # success without a plan file
        (-9, PlannerStatus.ERROR),
    ],
)
def test_fast_downward_exit_codes_are_mapped(code: int, status: PlannerStatus) -> None:
    mapped, message = exit_status(code, "last line")
    assert mapped is status
    assert message


def test_sas_plan_is_parsed_with_its_cost() -> None:
    actions, cost = parse_sas_plan("(GO a b)\n\n(take k2 kb office)\n; cost = 310 (general cost)\n")
    assert actions == (GroundAction("go", ("a", "b")), GroundAction("take", ("k2", "kb", "office")))
    assert cost == 310


def test_unknown_fast_downward_search_name_is_an_error_result() -> None:
    domain, problem = fixture("trivial")
    result = FastDownwardPlanner("no-such-alias").solve(domain, problem, TIMEOUT)
    assert result.status is PlannerStatus.ERROR
    assert "exit code" in result.message


# --- the registry ----------------------------------------------------------------------------


class StubPlanner:
    """A planner that returns a fixed result or raises, to test the registry's plumbing."""

    def __init__(self, result: PlannerResult | None = None, error: Exception | None = None):
        self.name = "inner-name"
        self.result = result
        self.error = error
        self.calls: list[float] = []

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:  # noqa: ARG002
        self.calls.append(timeout)
        if self.error is not None:
            raise self.error
        assert self.result is not None
        return self.result


@pytest.fixture
def stub_name() -> Iterator[str]:
    yield "stub"
    unregister_planner("stub")


def test_stub_result_gets_the_registry_name_and_call_time(stub_name: str) -> None:
    stub = StubPlanner(PlannerResult(PlannerStatus.ERROR, (), None, -1.0, "inner", "bad input"))
    register_planner(stub_name, lambda: stub, package="stub-package")
    assert stub_name in planner_names()
    result = get_planner(stub_name).solve("(define)", "(define)", 7.5)
    assert stub.calls == [7.5]
    assert result.status is PlannerStatus.ERROR
    assert result.message == "bad input"
    assert result.planner == stub_name
    assert result.seconds >= 0


def test_stub_that_raises_gives_an_error_result(stub_name: str) -> None:
    register_planner(stub_name, lambda: StubPlanner(error=RuntimeError("boom\nmore")), package="x")
    result = get_planner(stub_name).solve("", "", 5)
    assert result.status is PlannerStatus.ERROR
    assert result.message == "planner 'stub' failed: RuntimeError: boom"
    assert result.actions == ()


def test_stub_that_raises_a_multihier_error_lets_it_through(stub_name: str) -> None:
    register_planner(stub_name, lambda: StubPlanner(error=PddlTextError("bad text")), package="x")
    with pytest.raises(PddlTextError, match="bad text"):
        get_planner(stub_name).solve("", "", 5)


def test_missing_planner_names_its_package(stub_name: str) -> None:
    def factory() -> Planner:
        import multihier_no_such_planner  # type: ignore[import-not-found]

        return multihier_no_such_planner.Planner()  # type: ignore[no-any-return]

    register_planner(stub_name, factory, package="no-such-planner")
    with pytest.raises(PlannerMissingError) as caught:
        get_planner(stub_name)
    assert str(caught.value) == "planner 'stub' is not installed: pip install no-such-planner"
    assert caught.value.package == "no-such-planner"
    assert isinstance(caught.value, MultihierError)


def test_missing_unified_planning_engine_names_its_package() -> None:
    if importlib.util.find_spec("up_fmap") is not None:
        pytest.skip("up-fmap is installed")
    with pytest.raises(PlannerMissingError, match="pip install up-fmap"):
        get_planner("up:fmap")


def test_unknown_planner_suggests_close_names() -> None:
    with pytest.raises(UnknownSymbolError) as caught:
        get_planner("fast-downwrd")
    assert caught.value.symbol == "fast-downwrd"
    assert "fast-downward" in caught.value.suggestions


def test_unknown_unified_planning_engine_suggests_close_names() -> None:
    with pytest.raises(UnknownSymbolError) as caught:
        get_planner("up:tamr")
    assert "up:tamer" in caught.value.suggestions


def test_registry_lists_the_default_first_and_refuses_duplicates(stub_name: str) -> None:
    names = planner_names()
    assert names[0] == "fast-downward"
    assert {"pyperplan", "enhsp"} <= set(names)
    register_planner(stub_name, StubPlanner, package="x")
    with pytest.raises(PlannerError, match="already registered"):
        register_planner(stub_name, StubPlanner, package="x")
    with pytest.raises(PlannerError, match="reserved"):
        register_planner("up:mine", StubPlanner, package="x")


# --- the PDDL text layer ---------------------------------------------------------------------


def test_strips_rewrite_compiles_negations_and_drops_costs() -> None:
    domain, problem = strips_for_pyperplan(*fixture("negative"))
    assert "(not-closed ?to)" in domain
    assert "(not (closed ?to))" not in domain
    assert ":negative-preconditions" not in domain
    # the complement holds initially exactly for the symbols that are not closed
    assert "(not-closed hall)" in problem
    assert "(not-closed d1)" not in problem
    assert "(not-locked d1)" in problem
    assert "(not-locked d2)" not in problem
    domain, problem = strips_for_pyperplan(*fixture("costs"))
    assert "total-cost" not in domain
    assert "total-cost" not in problem
    assert "dist" not in problem


def test_replay_reports_the_first_failing_step() -> None:
    task = PddlTask(*fixture("negative"))
    fault = task.replay([("go", ("hall", "d1"))])
    assert fault == "step 1 (go hall d1): precondition not (closed d1) fails"
    assert task.replay([]) == "goal (robot-at lab) does not hold at the end"
    assert task.replay([("fly", ("hall",))]) == "step 1 (fly hall): unknown action 'fly'"


def test_plan_cost_uses_the_distances() -> None:
    task = PddlTask(*fixture("costs"))
    assert task.has_action_costs
    assert task.plan_cost([("go", ("a", "d"))]) == 100
    assert task.plan_cost([("go", ("a", "b")), ("go", ("b", "c"))]) == 20
    assert PddlTask(*fixture("trivial")).plan_cost([("go", ("a", "b"))]) == 1


@pytest.mark.parametrize(
    ("text", "fragment"),
    [("(define (domain x)", "unbalanced '('"), ("(a))", "unbalanced ')'"), ("(a) (b)", "one")],
)
def test_malformed_text_is_a_pddl_text_error(text: str, fragment: str) -> None:
    with pytest.raises(PddlTextError, match=re.escape(fragment)):
        PddlTask(text, text)


def test_unified_planning_engine_that_is_not_a_planner_is_refused() -> None:
    with pytest.raises(PlannerError, match="not a planner"):
        get_planner("up:sequential_plan_validator")


# --- Fast Downward's translator in process -------------------------------------------------


def bits_problem(bits: int) -> tuple[str, str]:
    """Return a task that translates at once and whose blind search needs 2**bits states."""
    domain = (
        "(define (domain bits) (:requirements :strips :typing) (:types bit)"
        " (:predicates (on ?b - bit))"
        " (:action set :parameters (?b - bit) :precondition (not (on ?b)) :effect (on ?b))"
        " (:action clear :parameters (?b - bit) :precondition (on ?b) :effect (not (on ?b))))"
    ).replace(":strips :typing", ":strips :typing :negative-preconditions")
    names = " ".join(f"b{i}" for i in range(bits))
    goal = " ".join(f"(on b{i})" for i in range(bits))
    problem = (
        f"(define (problem bits-{bits}) (:domain bits) (:objects {names} - bit) (:init)"
        f" (:goal (and {goal})))"
    )
    return domain, problem


def wheelchair_problem() -> tuple[str, str]:
    """Return the ground problem of the shipped wheelchair world (to the desk) as PDDL."""
    from multihier.cli.planning import export_problem
    from multihier.world import load_example

    return export_problem(load_example("wheelchair"), "Desk").to_pddl()


def same_result(first: PlannerResult, second: PlannerResult) -> bool:
    return (first.status, first.actions, first.cost) == (second.status, second.actions, second.cost)


@pytest.mark.parametrize("name", ["trivial", "costs", "negative", "unsolvable", "wheelchair"])
@pytest.mark.parametrize(
    "search", ["lazy_greedy([ff()], preferred=[ff()])", "lama-first", "astar(lmcut())"]
)
def test_in_process_translation_gives_the_plans_of_the_driver(name: str, search: str) -> None:
    domain, problem = wheelchair_problem() if name == "wheelchair" else fixture(name)
    here = FastDownwardPlanner(search)
    driver = FastDownwardPlanner(search, inprocess_limit=0)
    assert here.inprocess(domain, problem)
    assert not driver.inprocess(domain, problem)
    fast, reference = here.solve(domain, problem, TIMEOUT), driver.solve(domain, problem, TIMEOUT)
    assert same_result(fast, reference), (fast, reference)
    expected = PlannerStatus.UNSOLVABLE if name == "unsolvable" else PlannerStatus.SOLVED
    assert fast.status is expected


def test_small_tasks_are_translated_in_process_and_large_ones_by_the_driver(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    calls: list[Path] = []
    original = fd_inprocess.translate

    def spy(translator: Any, domain: Path, *args: Any, **kwargs: Any) -> Any:
        calls.append(domain)
        return original(translator, domain, *args, **kwargs)

    monkeypatch.setattr(fd_inprocess, "translate", spy)
    domain, problem = fixture("trivial")
    planner = FastDownwardPlanner(inprocess_limit=len(domain) + len(problem))
    assert planner.solve(domain, problem, TIMEOUT).solved
    assert len(calls) == 1
    longer = problem.replace("(nav a b)", "(nav a b) (nav a b)")
    assert not planner.inprocess(domain, longer)
    assert planner.solve(domain, longer, TIMEOUT).solved
    assert len(calls) == 1  # the driver translated it


def test_aliases_other_than_lama_first_go_through_the_driver() -> None:
    domain, problem = fixture("costs")
    planner = FastDownwardPlanner("seq-opt-bjolp")
    assert not planner.inprocess(domain, problem)
    result = planner.solve(domain, problem, TIMEOUT)
    assert result.solved
    assert result.cost == 30


def test_lama_first_expression_is_the_drivers() -> None:
    aliases = find_driver().parent / "driver" / "aliases.py"
    tree = ast.parse(aliases.read_text(encoding="utf-8"))
    found = [
        ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.targets[0], ast.Subscript)
        and ast.literal_eval(node.targets[0].slice) == "lama-first"
    ]
    assert found == [["--search", fd_inprocess.SEARCH_ALIASES["lama-first"]]]


def test_in_process_translation_prints_nothing(capfd: pytest.CaptureFixture[str]) -> None:
    domain, problem = fixture("trivial")
    assert FastDownwardPlanner().solve(domain, problem, TIMEOUT).solved
    captured = capfd.readouterr()
    assert (captured.out, captured.err) == ("", "")


def test_in_process_translator_errors_are_error_results() -> None:
    domain, problem = fixture("trivial")
    broken = problem.replace("(nav a b)", "(nav a zzz)")
    for planner in (FastDownwardPlanner(), FastDownwardPlanner(inprocess_limit=0)):
        result = planner.solve(domain, broken, TIMEOUT)
        assert result.status is PlannerStatus.ERROR
        assert "exit code" in result.message
    unparsable = FastDownwardPlanner().solve(domain, "(define (problem", TIMEOUT)
    assert unparsable.status is PlannerStatus.ERROR
    assert "exit code 31" in unparsable.message


def test_unknown_translator_option_is_an_error_result() -> None:
    domain, problem = fixture("trivial")
    result = FastDownwardPlanner(translate_options=["--no-such-option"]).solve(
        domain, problem, TIMEOUT
    )
    assert result.status is PlannerStatus.ERROR
    assert "--no-such-option" in result.message
    # a known option still works afterwards: the translator's options are set per call
    again = FastDownwardPlanner(translate_options=["--invariant-generation-max-candidates", "0"])
    assert again.solve(domain, problem, TIMEOUT).solved


def test_in_process_search_timeout_kills_the_search(private_tmp: Path) -> None:
    domain, problem = bits_problem(24)
    planner = FastDownwardPlanner("astar(blind())")
    assert planner.inprocess(domain, problem)
    result = planner.solve(domain, problem, 1.0)
    assert result.status is PlannerStatus.TIMEOUT
    assert live_processes_in(private_tmp) == []
    assert list(private_tmp.iterdir()) == []


def test_busy_translator_lock_gives_a_timeout() -> None:
    domain, problem = fixture("trivial")
    planner = FastDownwardPlanner()
    planner.solve(domain, problem, TIMEOUT)  # imports the translator
    with fd_inprocess._LOCK:
        result = planner.solve(domain, problem, 0.05)
    assert result.status is PlannerStatus.TIMEOUT
    assert planner.solve(domain, problem, TIMEOUT).solved


def test_concurrent_calls_get_their_own_plans() -> None:
    tasks = {name: fixture(name) for name in ("trivial", "costs", "negative")}
    planner = FastDownwardPlanner()
    expected = {name: planner.solve(*task, TIMEOUT) for name, task in tasks.items()}
    results: dict[tuple[str, int], PlannerResult] = {}

    def work(name: str, index: int) -> None:
        results[name, index] = planner.solve(*tasks[name], TIMEOUT)

    threads = [threading.Thread(target=work, args=(n, i)) for n in tasks for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(results) == 9
    for (name, _), result in results.items():
        assert same_result(result, expected[name]), name


def test_translator_that_cannot_be_imported_falls_back_to_the_driver(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def missing(folder: Path) -> Any:
        raise ImportError(f"no translator in {folder}")

    monkeypatch.setattr(fd_inprocess, "load_translator", missing)
    domain, problem = fixture("costs")
    planner = FastDownwardPlanner()
    result = planner.solve(domain, problem, TIMEOUT)
    assert result.solved
    assert not planner.inprocess(domain, problem)
