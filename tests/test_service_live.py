"""Live sessions of the service (multihier.service.live): the planner memory shared by the
sessions of a world, and live sessions that are used only when they are the stored one."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient

from multihier.interaction import Session
from multihier.planning.planners import PlannerResult, PlannerStatus
from multihier.service import create_app, store
from multihier.service.auth import add_person
from multihier.service.live import LiveSessions, SharedMemo
from multihier.world import example_path, load_example

OFFICE = example_path("office").read_text(encoding="utf-8")


class CountingPlanner:
    """A planner that counts its calls and, when told, waits for ``release`` first."""

    name = "counting"

    def __init__(self, release: threading.Event | None = None) -> None:
        self.release = release
        self.solved: list[str] = []
        self._lock = threading.Lock()

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:  # noqa: ARG002
        if self.release is not None:
            self.release.wait(timeout)
        with self._lock:
            self.solved.append(problem_pddl)
        return PlannerResult(PlannerStatus.SOLVED, (), 1.0, 0.1, self.name)


def test_a_shared_memo_solves_a_problem_asked_at_once_by_many_threads_once() -> None:
    release = threading.Event()
    inner = CountingPlanner(release)
    memo = SharedMemo(inner, size=8)
    results: list[PlannerResult] = []

    def ask() -> None:
        results.append(memo.solve("(domain)", "(problem)", 30.0))

    threads = [threading.Thread(target=ask) for _ in range(8)]
    for t in threads:
        t.start()
    for _ in range(500):  # until every thread has asked (a bound, not a timing assertion)
        if memo.calls == len(threads):
            break
        time.sleep(0.01)
    release.set()
    for t in threads:
        t.join()
    assert memo.calls == 8
    assert inner.solved == ["(problem)"]
    assert len(results) == 8
    assert all(r.status is PlannerStatus.SOLVED for r in results)
    assert memo.hits == 7


def test_a_shared_memo_is_bounded_and_forgets_the_least_recently_used() -> None:
    inner = CountingPlanner()
    memo = SharedMemo(inner, size=2)
    for problem in ("a", "b", "a", "c", "a"):
        memo.solve("(domain)", problem, 10.0)
    assert len(memo) == 2
    assert inner.solved == ["a", "b", "c"]  # "a" was used last, "b" went
    memo.solve("(domain)", "b", 10.0)
    assert inner.solved == ["a", "b", "c", "b"]


def test_sessions_of_one_world_share_its_world_and_planner_memory() -> None:
    live = LiveSessions()
    first = live.new_session(OFFICE, "employee")
    second = live.new_session(OFFICE, "employee")
    assert first.world is second.world
    assert first.planner is second.planner
    first.apply("go to Sam's Office")
    memo = first.planner
    calls, hits = memo.calls, memo.hits
    reply = second.apply("go to Sam's Office")
    assert reply.ok
    assert memo.calls > calls
    assert memo.hits - hits == memo.calls - calls  # every problem was known


def test_a_live_session_is_handed_out_once_and_only_at_its_step_count() -> None:
    live = LiveSessions(size=2)
    session = live.new_session(OFFICE, "employee")
    live.keep(7, 3, session)
    assert live.take(7, 4) is None  # another step count: rebuild
    assert live.take(7, 3) is None  # the mismatch dropped it
    live.keep(7, 3, session)
    assert live.take(7, 3) is session
    assert live.take(7, 3) is None  # taken: whoever took it owns it
    live.keep(7, 5, session)
    live.keep(7, 4, session)  # an older one does not replace a newer one
    assert live.steps_of(7) == 5
    for sid in (8, 9):
        live.keep(sid, 1, live.new_session(OFFICE, "employee"))
    assert len(live) == 2
    assert live.steps_of(7) is None  # the least recently used went


# -- through the app ------------------------------------------------------------------------------


def _admin(url: str) -> str:
    engine = store.make_engine(url)
    store.migrate(engine)
    with store.transaction(engine) as conn:
        _, token = add_person(conn, "admin", admin=True)
    engine.dispose()
    return token


def _op(client: TestClient, token: str, sid: int, text: str) -> dict[str, Any]:
    r = client.post(
        f"/sessions/{sid}/operations",
        json={"text": text},
        headers={"Authorization": f"Bearer {token}"},
    )
    assert r.status_code == 200, r.text
    data: dict[str, Any] = r.json()
    return data


@pytest.fixture
def two_apps(tmp_path: Path) -> tuple[TestClient, TestClient, str]:
    url = f"sqlite:///{tmp_path / 'service.db'}"
    token = _admin(url)
    a = TestClient(create_app(url))
    b = TestClient(create_app(url))  # as another process over the same database
    r = a.post(
        "/worlds",
        content=OFFICE,
        headers={"Authorization": f"Bearer {token}", "Content-Type": "application/yaml"},
    )
    assert r.status_code == 201, r.text
    return a, b, token


def test_a_session_another_process_wrote_is_rebuilt_not_taken_from_the_cache(
    two_apps: tuple[TestClient, TestClient, str],
) -> None:
    a, b, token = two_apps
    body = {"world": "office", "person": "employee", "goal": "Sam's Office"}
    r = a.post("/sessions", json=body, headers={"Authorization": f"Bearer {token}"})
    sid = r.json()["id"]
    _op(a, token, sid, "avoid West Corridor")  # a keeps its live session at step 2
    _op(b, token, sid, "detail")  # b writes step 3
    undone = _op(a, token, sid, "undo")  # a must undo the detail, not the avoid
    assert undone["step"] == 4
    expected = Session(load_example("office"), "employee")
    for text in ("go to Sam's Office", "avoid West Corridor", "detail"):
        expected.apply(text)
    assert undone["message"] == expected.apply("undo").message
    report = a.get(f"/sessions/{sid}/report", headers={"Authorization": f"Bearer {token}"})
    assert report.json()["text"] == expected.apply("show").message


def test_a_step_lost_to_a_race_leaves_no_live_session(
    two_apps: tuple[TestClient, TestClient, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    a, _b, token = two_apps
    body = {"world": "office", "person": "employee", "goal": "Sam's Office"}
    sid = a.post("/sessions", json=body, headers={"Authorization": f"Bearer {token}"}).json()["id"]
    live = a.app.state.context.live  # type: ignore[attr-defined]
    assert live.steps_of(sid) == 1
    original = Session.apply
    engine = a.app.state.context.engine  # type: ignore[attr-defined]

    def apply_while_another_writes(self: Session, text: str) -> Any:
        with store.transaction(engine) as conn:
            conn.execute(
                sa.update(store.sessions).where(store.sessions.c.id == sid).values(steps=2)
            )
        return original(self, text)

    monkeypatch.setattr(Session, "apply", apply_while_another_writes)
    r = a.post(
        f"/sessions/{sid}/operations",
        json={"text": "avoid West Corridor"},
        headers={"Authorization": f"Bearer {token}"},
    )
    assert r.status_code == 409
    assert live.steps_of(sid) is None


def test_twenty_concurrent_writers_all_commit(two_apps: tuple[TestClient, TestClient, str]) -> None:
    a, b, token = two_apps
    headers = {"Authorization": f"Bearer {token}"}
    body = {"world": "office", "person": "employee", "goal": "Room 1"}
    sids = [a.post("/sessions", json=body, headers=headers).json()["id"] for _ in range(20)]
    statuses: list[int] = []

    def write(k: int, sid: int) -> None:
        client = (a, b)[k % 2]  # two apps: two processes' worth of connections
        for text in ("show", "detail", "undo", "table"):
            r = client.post(f"/sessions/{sid}/operations", json={"text": text}, headers=headers)
            statuses.append(r.status_code)

    threads = [threading.Thread(target=write, args=(k, sid)) for k, sid in enumerate(sids)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert statuses == [200] * 80
    for sid in sids:
        steps = a.get(f"/sessions/{sid}/history", headers=headers).json()["steps"]
        assert [s["step"] for s in steps] == [1, 2, 3, 4, 5]
        assert [s["command"] for s in steps[1:]] == ["show", "detail", "undo", "table"]
