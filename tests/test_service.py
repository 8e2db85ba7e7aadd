"""The planning service through TestClient: every resource, its error paths, durability
(a second app on the same SQLite file), serialised concurrent operations, and privacy."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import sqlalchemy as sa
from fastapi import FastAPI
from fastapi.testclient import TestClient

from multihier.service import create_app, store
from multihier.service.auth import add_person, hash_token
from multihier.world import example_path

OFFICE = example_path("office").read_text(encoding="utf-8")
YAML = {"Content-Type": "application/yaml"}

# The employee's hierarchy of the office world, as levels of the world file's shape.
EMPLOYEE_L1 = [
    {"id": "hall", "label": "Hall", "members": ["h3", "h1", "h2"]},
    {"id": "east", "label": "East Corridor", "members": ["ec1", "ec2", "ec3", "ec4", "ec5"]},
    {"id": "west", "label": "West Corridor", "members": ["wc1", "wc2", "wc3", "wc4", "wc5"]},
    {"id": "rooms-west", "label": "West Rooms", "members": ["r1", "r2"]},
    {"id": "rooms-east", "label": "East Rooms", "members": ["r3", "r4"]},
    {"id": "sam", "label": "Sam's Office", "members": ["l1", "l3", "l2"]},
]


def auth(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def make_person(url: str, name: str, admin: bool = False) -> str:
    engine = store.make_engine(url)
    store.migrate(engine)
    with store.transaction(engine) as conn:
        _, token = add_person(conn, name, admin=admin)
    engine.dispose()
    return token


class Service:
    """An app over a fresh SQLite file, with an admin, two people and the office world."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.app: FastAPI = create_app(url)
        self.client = TestClient(self.app, raise_server_exceptions=False)
        self.admin = make_person(url, "admin", admin=True)
        self.ann = make_person(url, "ann")
        self.bob = make_person(url, "bob")
        r = self.client.post("/worlds", content=OFFICE, headers={**YAML, **auth(self.admin)})
        assert r.status_code == 201, r.text

    def start(self, token: str, goal: str = "Sam's Office", **extra: Any) -> dict[str, Any]:
        body = {"world": "office", "goal": goal, "person": "employee", **extra}
        r = self.client.post("/sessions", json=body, headers=auth(token))
        assert r.status_code == 201, r.text
        data: dict[str, Any] = r.json()
        return data

    def op(self, token: str, sid: int, text: str) -> dict[str, Any]:
        r = self.client.post(
            f"/sessions/{sid}/operations", json={"text": text}, headers=auth(token)
        )
        assert r.status_code == 200, r.text
        data: dict[str, Any] = r.json()
        return data


@pytest.fixture
def db_url(tmp_path: Path) -> str:
    return f"sqlite:///{tmp_path / 'service.db'}"


@pytest.fixture
def service(db_url: str) -> Iterator[Service]:
    s = Service(db_url)
    yield s
    s.client.close()


# -- database ---------------------------------------------------------------------------------


def test_migrations_bring_an_older_database_to_the_latest_version(db_url: str) -> None:
    engine = store.make_engine(db_url)
    assert store.migrate(engine, upto=1) == 1
    with store.transaction(engine) as conn:
        add_person(conn, "old", admin=True)
    engine.dispose()
    create_app(db_url)
    engine = store.make_engine(db_url)
    with store.transaction(engine) as conn:
        assert store.current_version(conn) == store.LATEST
        indexes = {i["name"] for i in sa.inspect(conn).get_indexes("sessions")}
        names = conn.execute(sa.select(store.people.c.name)).scalars().all()
    engine.dispose()
    assert "ix_sessions_owner" in indexes
    assert names == ["old"]


def test_tokens_are_stored_hashed(service: Service) -> None:
    engine = store.make_engine(service.url)
    with store.transaction(engine) as conn:
        hashes = conn.execute(sa.select(store.people.c.token_hash)).scalars().all()
    engine.dispose()
    assert service.ann not in hashes
    assert hash_token(service.ann) in hashes


# -- auth, errors and limits --------------------------------------------------------------------


def test_a_request_without_a_known_token_is_401(service: Service) -> None:
    assert service.client.get("/worlds").status_code == 401
    r = service.client.get("/worlds", headers=auth("nobody's"))
    assert r.status_code == 401
    assert r.json() == {"detail": "unknown token"}


def test_an_unexpected_error_is_a_500_with_a_generic_line(service: Service) -> None:
    def boom() -> None:
        raise RuntimeError("secret internals at /some/path")

    service.app.add_api_route("/boom", boom)
    r = service.client.get("/boom")
    assert r.status_code == 500
    assert "secret" not in r.text
    assert "Traceback" not in r.text
    assert list(r.json()) == ["detail"]


def test_a_multihier_error_is_a_4xx_with_one_line(service: Service) -> None:
    from multihier.errors import HierarchyError

    def bad() -> None:
        raise HierarchyError("level 'L9' of hierarchy 'x' has a gap\nsecond line")

    service.app.add_api_route("/bad", bad)
    r = service.client.get("/bad")
    assert r.status_code == 422
    assert r.json() == {"detail": "level 'L9' of hierarchy 'x' has a gap second line"}


def test_large_bodies_are_refused_with_413(service: Service) -> None:
    big = "x" * (2 * 1024 * 1024 + 1)
    r = service.client.post("/worlds", content=big, headers={**YAML, **auth(service.admin)})
    assert r.status_code == 413
    sid = service.start(service.ann)["id"]
    r = service.client.post(
        f"/sessions/{sid}/operations", json={"text": "a" * 17000}, headers=auth(service.ann)
    )
    assert r.status_code == 413
    assert "too large" in r.json()["detail"]
    assert (
        len(
            service.client.get(f"/sessions/{sid}/history", headers=auth(service.ann)).json()[
                "steps"
            ]
        )
        == 1
    )


# -- worlds -------------------------------------------------------------------------------------


def test_worlds_list_get_and_delete(service: Service) -> None:
    listed = service.client.get("/worlds", headers=auth(service.ann)).json()
    assert [w["name"] for w in listed] == ["office"]
    assert listed[0]["hierarchies"] == {"planning": "planning", "employee": "communication"}
    got = service.client.get("/worlds/office", headers=auth(service.ann)).json()
    assert got["yaml"] == OFFICE
    assert got["robot"] == "h1"
    assert (
        service.client.get(f"/worlds/{got['id']}", headers=auth(service.ann)).json()["name"]
        == "office"
    )
    assert service.client.delete("/worlds/office", headers=auth(service.ann)).status_code == 403
    assert service.client.delete("/worlds/office", headers=auth(service.admin)).status_code == 204
    assert service.client.get("/worlds/office", headers=auth(service.ann)).status_code == 404


def test_only_admins_upload_worlds_and_a_name_is_taken_once(service: Service) -> None:
    r = service.client.post("/worlds", content=OFFICE, headers={**YAML, **auth(service.ann)})
    assert r.status_code == 403
    r = service.client.post("/worlds", content=OFFICE, headers={**YAML, **auth(service.admin)})
    assert r.status_code == 409


def test_a_bad_world_file_answers_422_with_every_problem(service: Service) -> None:
    bad = "format: multihier-world/1\nname: x\nvertice: []\n"
    r = service.client.post("/worlds", content=bad, headers={**YAML, **auth(service.admin)})
    assert r.status_code == 422
    problems = r.json()["problems"]
    assert len(problems) == 3
    assert all(p.startswith("<upload>:") for p in problems)
    assert "initial" in r.json()["detail"]


# -- people -------------------------------------------------------------------------------------


def test_admins_make_people_who_read_themselves(service: Service) -> None:
    r = service.client.post("/people", json={"name": "cy"}, headers=auth(service.admin))
    assert r.status_code == 201
    cy = r.json()
    me = service.client.get("/people/me", headers=auth(cy["token"])).json()
    assert me == {"id": cy["id"], "name": "cy", "admin": False}
    assert service.client.get(f"/people/{cy['id']}", headers=auth(cy["token"])).status_code == 200
    ann = service.client.get("/people/me", headers=auth(service.ann)).json()
    assert service.client.get(f"/people/{ann['id']}", headers=auth(cy["token"])).status_code == 404
    assert service.client.get(f"/people/{cy['id']}", headers=auth(service.admin)).status_code == 200
    assert service.client.get("/people", headers=auth(cy["token"])).status_code == 403
    assert len(service.client.get("/people", headers=auth(service.admin)).json()) == 4


def test_people_are_made_by_admins_only_and_names_are_unique(service: Service) -> None:
    assert (
        service.client.post("/people", json={"name": "dee"}, headers=auth(service.ann)).status_code
        == 403
    )
    assert (
        service.client.post(
            "/people", json={"name": "ann"}, headers=auth(service.admin)
        ).status_code
        == 409
    )
    assert (
        service.client.post("/people", json={"name": ""}, headers=auth(service.admin)).status_code
        == 422
    )


# -- hierarchies --------------------------------------------------------------------------------


def make_hierarchy(service: Service, token: str, name: str = "mine") -> dict[str, Any]:
    body = {
        "world": "office",
        "name": name,
        "levels": [
            {"name": "rooms", "groups": EMPLOYEE_L1},
            {
                "name": "building",
                "groups": [
                    {"id": "all", "label": "Building", "members": [g["id"] for g in EMPLOYEE_L1]}
                ],
            },
        ],
    }
    r = service.client.post("/hierarchies", json=body, headers=auth(token))
    assert r.status_code == 201, r.text
    data: dict[str, Any] = r.json()
    return data


def test_a_hierarchy_is_made_read_renamed_and_deleted(service: Service) -> None:
    h = make_hierarchy(service, service.ann)
    assert h["owner"] == "ann"
    assert h["world"] == "office"
    assert [level["name"] for level in h["levels"]] == ["rooms", "building"]
    url = f"/hierarchies/{h['id']}"
    r = service.client.put(
        f"{url}/symbols/sam", json={"label": "The Boss"}, headers=auth(service.ann)
    )
    assert r.status_code == 200
    assert any(g["label"] == "The Boss" for g in r.json()["levels"][0]["groups"])
    r = service.client.put(
        f"{url}/symbols/h1", json={"label": "the desk"}, headers=auth(service.ann)
    )
    assert r.json()["ground_labels"] == {"h1": "the desk"}
    r = service.client.put(f"{url}/symbols/nowhere", json={"label": "x"}, headers=auth(service.ann))
    assert r.status_code == 404
    assert [
        x["id"] for x in service.client.get("/hierarchies", headers=auth(service.ann)).json()
    ] == [h["id"]]
    assert service.client.get("/hierarchies", headers=auth(service.bob)).json() == []
    assert service.client.get(url, headers=auth(service.bob)).status_code == 404
    assert service.client.delete(url, headers=auth(service.bob)).status_code == 404
    assert service.client.delete(url, headers=auth(service.ann)).status_code == 204
    assert service.client.get(url, headers=auth(service.ann)).status_code == 404


def test_a_hierarchy_breaking_cvagraph_is_refused_with_the_violations(service: Service) -> None:
    groups = [dict(g) for g in EMPLOYEE_L1]
    groups[3] = {"id": "rooms-west", "label": "West Rooms", "members": ["r1"]}  # r2 in no group
    groups.append({"id": "twice", "label": "Twice", "members": ["r4"]})  # r4 in two groups
    body = {"world": "office", "name": "broken", "levels": [{"name": "rooms", "groups": groups}]}
    r = service.client.post("/hierarchies", json=body, headers=auth(service.ann))
    assert r.status_code == 422
    data = r.json()
    assert data["problems"], data
    assert any("'r2'" in p for p in data["problems"]), data
    assert any("'r4'" in p for p in data["problems"]), data
    assert all("<hierarchy>" not in p for p in data["problems"])
    assert service.client.get("/hierarchies", headers=auth(service.ann)).json() == []


def test_a_hierarchy_needs_a_world_and_a_fresh_name(service: Service) -> None:
    make_hierarchy(service, service.ann)
    body = {"world": "nowhere", "name": "x", "levels": [{"name": "a", "groups": EMPLOYEE_L1}]}
    assert (
        service.client.post("/hierarchies", json=body, headers=auth(service.ann)).status_code == 404
    )
    body["world"], body["name"] = "office", "mine"
    assert (
        service.client.post("/hierarchies", json=body, headers=auth(service.ann)).status_code == 409
    )
    body["name"] = "planning"  # the name of the world's planning hierarchy
    assert (
        service.client.post("/hierarchies", json=body, headers=auth(service.ann)).status_code == 422
    )


# -- sessions -----------------------------------------------------------------------------------


def test_a_session_starts_answers_operations_and_keeps_its_history(service: Service) -> None:
    started = service.start(service.ann)
    assert started["steps"] == 1
    assert started["person"] == "employee"
    first = started["reply"]
    assert first["ok"]
    assert first["report"] is not None
    assert first["plan"]["status"] == "solved"
    sid = started["id"]
    before = service.client.get(f"/sessions/{sid}/report", headers=auth(service.ann)).json()
    assert before["report"]["plan"] == first["report"]["plan"]
    assert before["text"]
    bad = service.op(service.ann, sid, "avoid Nowhere-land")
    assert bad["ok"] is False
    assert bad["step"] == 2
    assert "Nowhere-land" in bad["message"]
    after = service.client.get(f"/sessions/{sid}/report", headers=auth(service.ann)).json()
    assert after == before  # the bad operation changed nothing
    done = service.op(service.ann, sid, "finish")
    assert done["ok"]
    assert done["report"]["final"]
    assert done["plan"]["level"] == 0
    history = service.client.get(f"/sessions/{sid}/history", headers=auth(service.ann)).json()
    assert [s["command"] for s in history["steps"]] == [
        "go to Sam's Office",
        "avoid Nowhere-land",
        "finish",
    ]
    assert [s["step"] for s in history["steps"]] == [1, 2, 3]
    got = service.client.get(f"/sessions/{sid}", headers=auth(service.ann)).json()
    assert got["finished"]
    assert got["steps"] == 3
    assert [s["id"] for s in service.client.get("/sessions", headers=auth(service.ann)).json()] == [
        sid
    ]


def test_a_session_in_a_persons_own_hierarchy(service: Service) -> None:
    h = make_hierarchy(service, service.ann)
    body = {"world": "office", "hierarchy": h["id"], "goal": "The Boss"}
    assert service.client.post("/sessions", json=body, headers=auth(service.ann)).status_code == 422
    service.client.put(
        f"/hierarchies/{h['id']}/symbols/sam", json={"label": "The Boss"}, headers=auth(service.ann)
    )
    r = service.client.post("/sessions", json=body, headers=auth(service.ann))
    assert r.status_code == 201, r.text
    assert r.json()["person"] == "mine"
    view = r.json()["reply"]["report"]["views"][1]
    assert "The Boss" in view["text"] or any("The Boss" in s["text"] for s in view["reading"])
    # another's hierarchy is not found
    body_bob = {"world": "office", "hierarchy": h["id"], "goal": "Hall"}
    assert (
        service.client.post("/sessions", json=body_bob, headers=auth(service.bob)).status_code
        == 404
    )


def test_a_session_that_cannot_start_is_not_made(service: Service) -> None:
    body = {"world": "office", "person": "employee", "goal": "the moon"}
    r = service.client.post("/sessions", json=body, headers=auth(service.ann))
    assert r.status_code == 422
    assert "\n" not in r.json()["detail"]
    body = {"world": "office", "person": "nobody", "goal": "Hall"}
    assert service.client.post("/sessions", json=body, headers=auth(service.ann)).status_code == 422
    assert service.client.get("/sessions", headers=auth(service.ann)).json() == []


def test_a_person_cannot_read_or_change_anothers_session(service: Service) -> None:
    sid = service.start(service.ann)["id"]
    for path in (f"/sessions/{sid}", f"/sessions/{sid}/report", f"/sessions/{sid}/history"):
        r = service.client.get(path, headers=auth(service.bob))
        assert r.status_code == 404
        assert r.json() == {"detail": f"no session {sid}"}
    r = service.client.post(
        f"/sessions/{sid}/operations", json={"text": "finish"}, headers=auth(service.bob)
    )
    assert r.status_code == 404
    assert service.client.get("/sessions", headers=auth(service.bob)).json() == []
    assert service.client.get(f"/sessions/{sid}", headers=auth(service.ann)).json()["steps"] == 1


def test_sessions_survive_a_restart_with_their_whole_history(service: Service) -> None:
    a = service.start(service.ann)["id"]
    service.op(service.ann, a, "detail")
    b = service.start(service.bob, goal="Room 1")["id"]
    service.op(service.bob, b, "finish")
    before = {
        (t, s): service.client.get(f"/sessions/{s}/history", headers=auth(t)).json()
        for t, s in ((service.ann, a), (service.bob, b))
    }
    service.client.close()
    # a second app over the same file, as after the first was killed
    again = TestClient(create_app(service.url))
    for (token, sid), history in before.items():
        got = again.get(f"/sessions/{sid}/history", headers=auth(token)).json()
        assert got == history
        assert len(got["steps"]) == 2
    r = again.post(f"/sessions/{a}/operations", json={"text": "finish"}, headers=auth(service.ann))
    assert r.json()["ok"]
    assert r.json()["step"] == 3
    report = again.get(f"/sessions/{b}/report", headers=auth(service.bob)).json()
    assert report["report"]["final"]


def test_two_threads_posting_to_one_session_are_both_recorded_in_order(service: Service) -> None:
    sid = service.start(service.ann)["id"]
    answers: list[dict[str, Any]] = []
    errors: list[BaseException] = []

    def post(text: str) -> None:
        try:
            answers.append(service.op(service.ann, sid, text))
        except BaseException as error:  # reported below, in the main thread
            errors.append(error)

    threads = [threading.Thread(target=post, args=(t,)) for t in ("table", "show")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert sorted(a["step"] for a in answers) == [2, 3]
    steps = service.client.get(f"/sessions/{sid}/history", headers=auth(service.ann)).json()[
        "steps"
    ]
    assert [s["step"] for s in steps] == [1, 2, 3]
    by_step = {a["step"]: a["command"] for a in answers}
    assert [s["command"] for s in steps[1:]] == [by_step[2], by_step[3]]
    assert sorted(by_step.values()) == ["show", "table"]


def test_the_openapi_description_names_every_resource(service: Service) -> None:
    paths = service.client.get("/openapi.json").json()["paths"]
    for path in (
        "/worlds",
        "/people",
        "/hierarchies",
        "/sessions",
        "/sessions/{session_id}/operations",
    ):
        assert path in paths


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def _serve(url: str, port: int) -> Any:
    import subprocess
    import sys

    code = (
        "import sys, uvicorn\n"
        "from multihier.service import create_app\n"
        "uvicorn.run(create_app(sys.argv[1]), host='127.0.0.1', port=int(sys.argv[2]),"
        " log_level='warning')\n"
    )
    return subprocess.Popen([sys.executable, "-c", code, url, str(port)])


def _wait_until_up(base: str) -> None:
    import time

    import httpx

    for _ in range(200):
        try:
            httpx.get(f"{base}/openapi.json", timeout=1.0)
            return
        except httpx.TransportError:
            time.sleep(0.1)
    raise AssertionError(f"the service at {base} did not start")


@pytest.mark.slow
def test_a_server_killed_with_sigkill_serves_every_session_again(db_url: str) -> None:
    import signal

    import httpx

    token = make_person(db_url, "admin", admin=True)
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    server = _serve(db_url, port)
    try:
        _wait_until_up(base)
        headers = auth(token)
        r = httpx.post(f"{base}/worlds", content=OFFICE, headers={**YAML, **headers})
        assert r.status_code == 201
        body = {"world": "office", "person": "employee", "goal": "Sam's Office"}
        sid = httpx.post(f"{base}/sessions", json=body, headers=headers, timeout=60).json()["id"]
        r = httpx.post(
            f"{base}/sessions/{sid}/operations",
            json={"text": "finish"},
            headers=headers,
            timeout=60,
        )
        assert r.json()["ok"]
        before = httpx.get(f"{base}/sessions/{sid}/history", headers=headers).json()
    finally:
        server.send_signal(signal.SIGKILL)
        server.wait()
    server = _serve(db_url, port)
    try:
        _wait_until_up(base)
        after = httpx.get(f"{base}/sessions/{sid}/history", headers=auth(token)).json()
    finally:
        server.send_signal(signal.SIGKILL)
        server.wait()
    assert after == before
    assert [s["command"] for s in after["steps"]] == ["go to Sam's Office", "finish"]


def test_a_step_raced_by_another_process_is_refused_not_written_twice(
    service: Service, monkeypatch: pytest.MonkeyPatch
) -> None:
    from multihier.interaction import Reply, Session

    sid = service.start(service.ann)["id"]
    original = Session.apply

    def apply_while_another_writes(self: Session, text: str) -> Reply:
        # another process commits a step of this session meanwhile
        engine = store.make_engine(service.url)
        with store.transaction(engine) as conn:
            conn.execute(
                sa.update(store.sessions).where(store.sessions.c.id == sid).values(steps=2)
            )
        engine.dispose()
        return original(self, text)

    monkeypatch.setattr(Session, "apply", apply_while_another_writes)
    r = service.client.post(
        f"/sessions/{sid}/operations", json={"text": "show"}, headers=auth(service.ann)
    )
    assert r.status_code == 409
    monkeypatch.setattr(Session, "apply", original)
    steps = service.client.get(f"/sessions/{sid}/history", headers=auth(service.ann)).json()
    assert [s["step"] for s in steps["steps"]] == [1]
