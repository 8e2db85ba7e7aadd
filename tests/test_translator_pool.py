"""Fast Downward's translator in a pool of worker processes: the same results as in process,
concurrent calls, timeouts and dead workers replaced, shutdown; the service with the pool."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from grids import grid_problem
from multihier.planning.planners import (
    FastDownwardPlanner,
    PddlTask,
    PlannerError,
    PlannerResult,
    PlannerStatus,
    fd_inprocess,
)
from multihier.planning.planners.translator_pool import TranslatorPool

FIXTURES = Path(__file__).parent / "pddl"
TIMEOUT = 60.0


def ground_problem(world: str, goal: str) -> tuple[str, str]:
    """Return the domain and the ground problem of a shipped world to ``goal`` as PDDL."""
    from multihier.cli.planning import export_problem
    from multihier.world import load_example

    return export_problem(load_example(world), goal).to_pddl()


def fixture(name: str) -> tuple[str, str]:
    folder = FIXTURES / name
    return (
        (folder / "domain.pddl").read_text(encoding="utf-8"),
        (folder / "problem.pddl").read_text(encoding="utf-8"),
    )


def bin_folder() -> Path:
    return fd_inprocess.build_folder(FastDownwardPlanner().driver)


def write_task(folder: Path, domain: str, problem: str) -> tuple[Path, Path, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "domain.pddl").write_text(domain, encoding="utf-8")
    (folder / "problem.pddl").write_text(problem, encoding="utf-8")
    return folder / "domain.pddl", folder / "problem.pddl", folder / fd_inprocess.SAS_FILE


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return not stat.is_file() or stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"


def wait_gone(pid: int, seconds: float = 5.0) -> bool:
    deadline = time.monotonic() + seconds
    while alive(pid) and time.monotonic() < deadline:
        time.sleep(0.01)
    return not alive(pid)


@pytest.fixture
def pool() -> Iterator[TranslatorPool]:
    with TranslatorPool(bin_folder(), 2) as made:
        yield made


@pytest.fixture
def pooled() -> Iterator[TranslatorPool]:
    """The pool turned on for every Fast Downward planner of this process."""
    made = fd_inprocess.use_translator_pool(2)
    assert made is not None
    try:
        yield made
    finally:
        fd_inprocess.use_translator_pool(0)


def key(result: PlannerResult) -> tuple[object, ...]:
    return (result.status, result.actions, result.cost)


@pytest.mark.parametrize(
    ("world", "goal"),
    [("office", "Sam's Office"), ("wheelchair", "Desk"), ("wheelchair", "Room 9")],
)
def test_pool_gives_the_plans_of_the_in_process_translator(
    pooled: TranslatorPool, world: str, goal: str
) -> None:
    domain, problem = ground_problem(world, goal)
    planner = FastDownwardPlanner()
    assert planner.inprocess(domain, problem)
    through_pool = planner.solve(domain, problem, TIMEOUT)
    assert pooled.started >= 1
    fd_inprocess.use_translator_pool(0)
    assert fd_inprocess.translator_pool() is None
    here = planner.solve(domain, problem, TIMEOUT)
    assert through_pool.status is PlannerStatus.SOLVED
    assert key(through_pool) == key(here)
    steps = [(action.name, action.args) for action in through_pool.actions]
    assert PddlTask(domain, problem).replay(steps) is None


def test_pool_writes_the_same_sas_file(pool: TranslatorPool, tmp_path: Path) -> None:
    domain, problem = ground_problem("office", "Sam's Office")
    files = write_task(tmp_path / "pool", domain, problem)
    outcome = pool.translate(*files, timeout=TIMEOUT)
    assert outcome is not None
    assert outcome.returncode == 0, outcome
    translator = fd_inprocess.load_translator(bin_folder())
    here = write_task(tmp_path / "here", domain, problem)
    reference = fd_inprocess.translate(translator, *here)
    assert reference is not None
    assert reference.returncode == 0
    assert files[2].read_text() == here[2].read_text()
    assert "Done!" in outcome.stdout


def test_translator_errors_come_back_with_the_drivers_codes(pooled: TranslatorPool) -> None:
    domain, problem = fixture("trivial")
    planner = FastDownwardPlanner()
    unparsable = planner.solve(domain, "(define (problem", TIMEOUT)
    assert unparsable.status is PlannerStatus.ERROR
    assert "exit code 31" in unparsable.message
    unknown = FastDownwardPlanner(translate_options=["--no-such-option"])
    assert "--no-such-option" in unknown.solve(domain, problem, TIMEOUT).message
    assert planner.solve(domain, problem, TIMEOUT).solved  # the workers still serve
    assert len(pooled.pids()) <= pooled.size


def test_concurrent_calls_from_threads_are_all_correct(pooled: TranslatorPool) -> None:
    tasks = [
        ground_problem("office", "Sam's Office"),
        ground_problem("office", "Room 4"),
        ground_problem("wheelchair", "Room 9"),
        ground_problem("wheelchair", "Room 12"),
    ]
    planner = FastDownwardPlanner()
    fd_inprocess.use_translator_pool(0)
    expected = [key(planner.solve(d, p, TIMEOUT)) for d, p in tasks]
    assert all(k[0] is PlannerStatus.SOLVED for k in expected)
    pool = fd_inprocess.use_translator_pool(2)
    assert pool is not None
    got: dict[int, tuple[object, ...]] = {}
    errors: list[BaseException] = []

    def client(index: int) -> None:
        try:
            d, p = tasks[index % len(tasks)]
            got[index] = key(planner.solve(d, p, TIMEOUT))
        except BaseException as error:  # reported below
            errors.append(error)

    threads = [threading.Thread(target=client, args=(i,)) for i in range(12)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(TIMEOUT)
    assert errors == []
    assert got == {i: expected[i % len(tasks)] for i in range(12)}
    assert len(pool.pids()) <= 2
    assert pool.started == 2  # no worker was replaced


def test_timeout_kills_the_worker_and_a_fresh_one_serves(
    pool: TranslatorPool, tmp_path: Path
) -> None:
    domain, _problem = fixture("trivial")
    big = write_task(tmp_path / "big", domain, grid_problem(60))
    small = write_task(tmp_path / "small", *fixture("trivial"))
    warm = pool.translate(*small, timeout=TIMEOUT)  # the worker is up
    assert warm is not None
    assert warm.returncode == 0
    (worker,) = pool.pids()
    start = time.perf_counter()
    assert pool.translate(*big, timeout=0.3) is None
    assert time.perf_counter() - start < 5.0  # not the translation's seconds
    assert wait_gone(worker)
    after = pool.translate(*small, timeout=TIMEOUT)
    assert after is not None
    assert after.returncode == 0
    assert worker not in pool.pids()
    assert pool.started == 2


def test_planner_timeout_through_the_pool_is_a_timeout_result(pooled: TranslatorPool) -> None:
    domain, _problem = fixture("trivial")
    planner = FastDownwardPlanner(inprocess_limit=10**9)
    result = planner.solve(domain, grid_problem(60), 0.5)
    assert result.status is PlannerStatus.TIMEOUT
    assert result.seconds < 5.0
    assert planner.solve(*fixture("trivial"), TIMEOUT).solved


def test_dead_idle_worker_is_replaced(pool: TranslatorPool, tmp_path: Path) -> None:
    small = write_task(tmp_path, *fixture("trivial"))
    first = pool.translate(*small, timeout=TIMEOUT)
    assert first is not None
    assert first.returncode == 0
    (worker,) = pool.pids()
    os.kill(worker, signal.SIGKILL)
    assert wait_gone(worker)
    again = pool.translate(*small, timeout=TIMEOUT)
    assert again is not None
    assert again.returncode == 0
    assert pool.started == 2
    assert worker not in pool.pids()


def fake_pool(script: str, size: int = 1) -> TranslatorPool:
    """A pool whose workers run ``script`` (a fake translator speaking the protocol)."""
    return TranslatorPool(Path("unused"), size, command=[sys.executable, "-c", script])


READY = "import json, os, sys\nprint(json.dumps({'ready': True, 'pid': os.getpid()}), flush=True)\n"


def test_worker_dying_during_a_call_answers_a_critical_error(tmp_path: Path) -> None:
    files = write_task(tmp_path, *fixture("trivial"))
    with fake_pool(READY + "sys.stdin.readline()\nos._exit(3)\n") as pool:
        outcome = pool.translate(*files, timeout=TIMEOUT)
        assert outcome is not None
        assert outcome.returncode == fd_inprocess.TRANSLATE_CRITICAL_ERROR
        assert "translator worker" in outcome.stderr
        assert "exit code 3" in outcome.stderr
        again = pool.translate(*files, timeout=TIMEOUT)  # a fresh worker, which dies too
        assert again is not None
        assert again.returncode == fd_inprocess.TRANSLATE_CRITICAL_ERROR
        assert pool.started == 2


def test_worker_killed_during_a_call_is_a_planner_error(pooled: TranslatorPool) -> None:
    domain, _problem = fixture("trivial")
    planner = FastDownwardPlanner(inprocess_limit=10**9)
    pooled.start()
    pids = pooled.pids()

    def kill_all() -> None:
        for pid in pids:
            os.kill(pid, signal.SIGKILL)

    killer = threading.Timer(0.5, kill_all)
    killer.start()
    try:
        result = planner.solve(domain, grid_problem(60), TIMEOUT)
    finally:
        killer.join()
    assert result.status is PlannerStatus.ERROR
    assert "exit code 30" in result.message
    assert "killed by signal 9" in result.message
    assert planner.solve(*fixture("trivial"), TIMEOUT).solved


def test_worker_that_cannot_import_the_translator_raises_import_error(tmp_path: Path) -> None:
    files = write_task(tmp_path, *fixture("trivial"))
    with TranslatorPool(tmp_path / "no-build", 1) as pool, pytest.raises(ImportError):
        pool.translate(*files, timeout=TIMEOUT)


def test_garbled_answer_is_a_critical_error_not_a_hang(tmp_path: Path) -> None:
    files = write_task(tmp_path, *fixture("trivial"))
    with fake_pool(READY + "sys.stdin.readline()\nprint('oops', flush=True)\n") as pool:
        outcome = pool.translate(*files, timeout=TIMEOUT)
    assert outcome is not None
    assert outcome.returncode == fd_inprocess.TRANSLATE_CRITICAL_ERROR
    assert "not JSON" in outcome.stderr


def test_silent_worker_times_out(tmp_path: Path) -> None:
    files = write_task(tmp_path, *fixture("trivial"))
    with fake_pool("import time\ntime.sleep(60)\n") as pool:
        start = time.perf_counter()
        assert pool.translate(*files, timeout=0.3) is None
        assert time.perf_counter() - start < 5.0
        assert pool.pids() == []


def test_callers_beyond_the_size_wait_for_a_free_worker(tmp_path: Path) -> None:
    files = write_task(tmp_path, *fixture("trivial"))
    slow = READY + (
        "import time\nfor line in sys.stdin:\n    time.sleep(0.5)\n"
        "    print(json.dumps({'returncode': 0, 'stdout': '', 'stderr': ''}), flush=True)\n"
    )
    with fake_pool(slow) as pool:
        hold = threading.Thread(target=pool.translate, args=files, kwargs={"timeout": TIMEOUT})
        hold.start()
        time.sleep(0.2)
        assert pool.translate(*files, timeout=0.05) is None  # the only worker is busy
        hold.join()
        done = pool.translate(*files, timeout=TIMEOUT)
        assert done is not None
        assert done.returncode == 0
        assert pool.started == 1


def test_pool_shuts_down(tmp_path: Path) -> None:
    files = write_task(tmp_path, *fixture("trivial"))
    pool = TranslatorPool(bin_folder(), 2)
    pool.start()
    pids = pool.pids()
    assert len(pids) == 2
    assert pool.translate(*files, timeout=TIMEOUT) is not None
    pool.close()
    assert all(wait_gone(pid) for pid in pids)
    assert pool.pids() == []
    with pytest.raises(PlannerError, match="shut down"):
        pool.translate(*files, timeout=TIMEOUT)


def test_use_translator_pool_switches_and_keeps_a_pool() -> None:
    first = fd_inprocess.use_translator_pool(1, start=False)
    try:
        assert first is not None
        assert fd_inprocess.translator_pool() is first
        assert fd_inprocess.use_translator_pool(1, start=False) is first
        second = fd_inprocess.use_translator_pool(2, start=False)
        assert second is not first
        assert first.closed
    finally:
        fd_inprocess.use_translator_pool(0)
    assert fd_inprocess.translator_pool() is None
    with pytest.raises(PlannerError):
        TranslatorPool(bin_folder(), 0)


def test_service_turns_the_pool_on_while_it_serves(tmp_path: Path) -> None:
    from multihier.service import create_app

    app = create_app(f"sqlite:///{tmp_path / 'service.db'}", translators=2)
    assert fd_inprocess.translator_pool() is None
    with TestClient(app) as client:
        pool = fd_inprocess.translator_pool()
        assert pool is not None
        assert pool.size == 2
        pids = pool.pids()
        assert len(pids) == 2
        assert client.get("/openapi.json").status_code == 200
    assert fd_inprocess.translator_pool() is None
    assert all(wait_gone(pid) for pid in pids)
    with TestClient(create_app(f"sqlite:///{tmp_path / 'other.db'}", translators=0)):
        assert fd_inprocess.translator_pool() is None


def test_translators_environment_variable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from multihier.errors import MultihierError
    from multihier.service.app import TRANSLATORS_ENV, create_app, translators_from_environment

    monkeypatch.setenv(TRANSLATORS_ENV, "1")
    assert translators_from_environment() == 1
    with TestClient(create_app(f"sqlite:///{tmp_path / 'a.db'}")):
        pool = fd_inprocess.translator_pool()
        assert pool is not None
        assert pool.size == 1
    monkeypatch.setenv(TRANSLATORS_ENV, "two")
    with pytest.raises(MultihierError, match=TRANSLATORS_ENV):
        create_app(f"sqlite:///{tmp_path / 'b.db'}")
    monkeypatch.delenv(TRANSLATORS_ENV)
    assert translators_from_environment() is None
