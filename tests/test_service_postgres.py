"""The service on PostgreSQL (a throwaway cluster of tests/pg_server.py; skipped, saying what to
install, when PostgreSQL's server or the psycopg driver is missing): migrations from empty and
from an older version, the wheelchair world, people and tokens, a hierarchy built step by step,
the paper's wheelchair conversation and its history, privacy, requests racing on one session
from one and from two processes (none lost, none written twice), names taken at once, what
PostgreSQL cannot hold, and restarts."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from typing import Any

import httpx
import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient
from sqlalchemy.dialects import postgresql

from multihier.interaction import Reply, Session
from multihier.interaction.conversations import WHEELCHAIR as CONVERSATION
from multihier.service import create_app, store
from multihier.service.auth import add_person, hash_token
from multihier.world import example_path, loads_world
from pg_server import free_port, pg_cluster, pg_url  # noqa: F401 (fixtures)
from test_service import YAML, Service, _serve, _wait_until_up, auth, make_person

pytestmark = pytest.mark.slow

WHEELCHAIR = example_path("wheelchair").read_text(encoding="utf-8")
GOAL = CONVERSATION.commands[0].removeprefix("go to ")  # Room 9, behind a locked door
SPOT = "my-parking-spot"

Call = Callable[[], httpx.Response]


class PgService(Service):
    """An app over a fresh PostgreSQL database with an admin, ann and bob, the office world
    and the wheelchair world (its summary in ``wheelchair``)."""

    def __init__(self, url: str) -> None:
        super().__init__(url)
        r = self.client.post("/worlds", content=WHEELCHAIR, headers={**YAML, **auth(self.admin)})
        assert r.status_code == 201, r.text
        self.wheelchair: dict[str, Any] = r.json()

    def start_wheelchair(self, token: str, goal: str = GOAL, **extra: Any) -> int:
        """A session of the wheelchair user going to ``goal``; its id."""
        body = {"world": "wheelchair", "person": "user", **extra}
        return int(self.start(token, goal, **body)["id"])

    def history(self, token: str, sid: int) -> list[dict[str, Any]]:
        r = self.client.get(f"/sessions/{sid}/history", headers=auth(token))
        assert r.status_code == 200, r.text
        steps: list[dict[str, Any]] = r.json()["steps"]
        return steps


@pytest.fixture
def db_url(pg_url: str) -> str:  # noqa: F811 (the fixture imported above)
    """The URL of a fresh, empty PostgreSQL database."""
    return pg_url


@pytest.fixture
def service(db_url: str) -> Iterator[PgService]:
    s = PgService(db_url)
    yield s
    s.client.close()


def _at_once(calls: list[Call]) -> list[httpx.Response]:
    """The answers of ``calls``, each made in its own thread, all started together."""
    answers: list[httpx.Response | None] = [None] * len(calls)
    errors: list[BaseException] = []
    start = threading.Barrier(len(calls))

    def run(i: int) -> None:
        try:
            start.wait(timeout=60)
            answers[i] = calls[i]()
        except BaseException as error:  # reported below, in the main thread
            errors.append(error)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(calls))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    return [a for a in answers if a is not None]


# -- the database -------------------------------------------------------------------------------


def _make_ids_32_bit(engine: sa.Engine) -> None:
    """Make the id columns and their sequences INTEGER, as versions 1 and 2 made them."""
    with store.transaction(engine) as conn:
        inspector = sa.inspect(conn)
        for table in inspector.get_table_names():
            columns = inspector.get_columns(table)
            for column in columns:
                if isinstance(column["type"], sa.BigInteger):
                    conn.exec_driver_sql(
                        f"ALTER TABLE {table} ALTER COLUMN {column['name']} TYPE INTEGER"
                    )
            if "id" not in {c["name"] for c in columns}:
                continue
            sequence = conn.execute(sa.select(sa.func.pg_get_serial_sequence(table, "id")))
            name = sequence.scalar()
            if name is not None:
                conn.exec_driver_sql(f"ALTER SEQUENCE {name} AS INTEGER")


def test_migrations_make_an_empty_database_and_bring_an_older_one_to_the_latest(
    db_url: str,
) -> None:
    engine = store.make_engine(db_url)
    assert store.migrate(engine, upto=1) == 1
    with store.transaction(engine) as conn:
        old = add_person(conn, "old")[0].id
    _make_ids_32_bit(engine)
    engine.dispose()
    create_app(db_url)
    engine = store.make_engine(db_url)
    with store.reading(engine) as conn:
        assert store.current_version(conn) == store.LATEST
        inspector = sa.inspect(conn)
        indexes = {i["name"] for t in ("sessions", "hierarchies") for i in inspector.get_indexes(t)}
        types = {
            (t, c["name"]): type(c["type"])
            for t in ("people", "sessions", "session_steps")
            for c in inspector.get_columns(t)
        }
        names = conn.execute(sa.select(store.people.c.name)).scalars().all()
    assert {"ix_sessions_owner", "ix_hierarchies_owner"} <= indexes
    assert names == ["old"]
    assert types[("people", "id")] is sa.BIGINT
    assert types[("sessions", "owner_id")] is sa.BIGINT
    assert types[("session_steps", "session_id")] is sa.BIGINT
    # the sequence of ids goes beyond 32 bits now
    with store.transaction(engine) as conn:
        sequence = sa.select(sa.func.pg_get_serial_sequence("people", "id")).scalar_subquery()
        conn.execute(sa.select(sa.func.setval(sa.cast(sequence, postgresql.REGCLASS), 2**40)))
        big = add_person(conn, "big")[0].id
    assert big == 2**40 + 1
    assert old == 1
    assert store.migrate(engine) == store.LATEST  # nothing left to do
    engine.dispose()


def test_several_processes_migrating_an_empty_database_at_once_make_it_once(
    db_url: str,
) -> None:
    engines = [store.make_engine(db_url) for _ in range(4)]
    versions: list[int] = []
    errors: list[BaseException] = []
    start = threading.Barrier(len(engines))

    def run(engine: sa.Engine) -> None:
        try:
            start.wait(timeout=60)
            versions.append(store.migrate(engine))
        except BaseException as error:  # reported below, in the main thread
            errors.append(error)

    threads = [threading.Thread(target=run, args=(e,)) for e in engines]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    with store.reading(engines[0]) as conn:
        applied = conn.execute(sa.select(store.schema_version.c.version)).scalars().all()
    for engine in engines:
        engine.dispose()
    assert errors == []
    assert versions == [store.LATEST] * len(engines)
    assert sorted(applied) == list(range(1, store.LATEST + 1))


# -- worlds, people and tokens ------------------------------------------------------------------


def test_the_wheelchair_world_people_and_tokens(service: PgService) -> None:
    s = service
    world = loads_world(WHEELCHAIR)
    assert s.wheelchair["vertices"] == len(world.model.ground.vertices)
    assert s.wheelchair["edges"] == len(world.model.ground.edges)
    assert s.wheelchair["hierarchies"] == {"planning": "planning", "user": "communication"}
    assert s.wheelchair["robot"] == "r6"
    listed = s.client.get("/worlds", headers=auth(s.ann)).json()
    assert [w["name"] for w in listed] == ["office", "wheelchair"]
    got = s.client.get("/worlds/wheelchair", headers=auth(s.bob)).json()
    assert got["yaml"] == WHEELCHAIR  # the text comes back as uploaded
    assert s.client.get(f"/worlds/{got['id']}", headers=auth(s.bob)).json()["name"] == "wheelchair"
    r = s.client.post("/worlds", content=WHEELCHAIR, headers={**YAML, **auth(s.admin)})
    assert r.status_code == 409
    r = s.client.post("/people", json={"name": "cy"}, headers=auth(s.admin))
    assert r.status_code == 201, r.text
    cy = r.json()
    me = s.client.get("/people/me", headers=auth(cy["token"])).json()
    assert me == {"id": cy["id"], "name": "cy", "admin": False}
    assert s.client.post("/people", json={"name": "cy"}, headers=auth(s.admin)).status_code == 409
    assert s.client.post(
        "/people", json={"name": "dee"}, headers=auth(cy["token"])
    ).status_code == (403)
    assert s.client.get("/people/me", headers=auth("nobody's")).status_code == 401
    engine = store.make_engine(s.url)
    with store.reading(engine) as conn:
        hashes = conn.execute(sa.select(store.people.c.token_hash)).scalars().all()
    engine.dispose()
    assert len(hashes) == 4
    assert hash_token(cy["token"]) in hashes
    assert cy["token"] not in hashes


# -- a hierarchy built step by step, and a session in it ----------------------------------------


def test_a_hierarchy_built_step_by_step_serves_a_session(service: PgService) -> None:
    s = service
    r = s.client.post(
        "/hierarchies", json={"world": "wheelchair", "name": "mine"}, headers=auth(s.ann)
    )
    assert r.status_code == 201, r.text
    hid = r.json()["id"]
    url = f"/hierarchies/{hid}"

    def ok(what: str, body: dict[str, Any]) -> dict[str, Any]:
        r = s.client.post(f"{url}/{what}", json=body, headers=auth(s.ann))
        assert r.status_code == 201, r.text
        data: dict[str, Any] = r.json()
        return data

    h = ok("symbols", {"label": "my parking spot", "at": "e9"})
    assert [v["id"] for v in h["ground"]["vertices"]] == [SPOT]
    taken = {"label": "a second spot", "at": "e8", "id": SPOT}
    assert s.client.post(f"{url}/symbols", json=taken, headers=auth(s.ann)).status_code == 409
    ok("groups", {"level": 0, "members": ["d9", "r9", "desk"], "label": "the meeting room"})
    ok("groups", {"level": "ground", "members": ["w4", "e9", "e8", SPOT], "label": "my corridor"})
    h = ok("groups", {"level": "L1", "members": ["the-meeting-room", "my-corridor"], "label": "C"})
    assert [lv["name"] for lv in h["levels"]] == ["L1", "L2"]
    h = ok("relations", {"from": SPOT, "to": "e8"})
    assert {"between": [SPOT, "e8"]} in h["ground"]["edges"]
    r = s.client.put(
        f"{url}/symbols/the-meeting-room",
        json={"label": "the room of meetings"},
        headers=auth(s.ann),
    )
    assert r.status_code == 200, r.text
    r = s.client.delete(f"{url}/groups/my-corridor", headers=auth(s.ann))
    assert r.status_code == 200, r.text
    top = {g["id"]: g for g in r.json()["levels"][1]["groups"]}
    assert top["c"]["members"] == ["the-meeting-room", "w4.L1", "e9.L1", "e8.L1", f"{SPOT}.L1"]
    assert s.client.get(url, headers=auth(s.bob)).status_code == 404
    assert s.client.get(url, headers=auth(s.ann)).json() == r.json()  # as committed

    sid = s.start(s.ann, "the room of meetings", world="wheelchair", person=None, hierarchy=hid)[
        "id"
    ]
    assert s.op(s.ann, sid, "another")["ok"]
    done = s.op(s.ann, sid, "finish")
    assert done["ok"], done["message"]
    assert done["report"]["final"]
    assert done["plan"]["level"] == 0
    assert done["plan"]["plan"][-1]["args"][-1] == "desk"
    assert [st["command"] for st in s.history(s.ann, sid)] == [
        "go to the room of meetings",
        "another",
        "finish",
    ]
    engine = store.make_engine(s.url)
    with store.reading(engine) as conn:
        text = conn.execute(
            sa.select(store.sessions.c.world_text).where(store.sessions.c.id == sid)
        ).scalar_one()
    engine.dispose()
    assert SPOT in loads_world(text).model.ground.vertices  # the session's own world


# -- the paper's conversation, its history and privacy ------------------------------------------


def test_the_wheelchair_conversation_keeps_its_whole_history_and_is_private(
    service: PgService,
) -> None:
    s = service
    sid = s.start_wheelchair(s.ann)
    replies = [s.op(s.ann, sid, text) for text in CONVERSATION.commands[1:]]
    assert all(r["ok"] for r in replies), [r["message"] for r in replies if not r["ok"]]
    assert [r["step"] for r in replies] == list(range(2, len(CONVERSATION.commands) + 1))
    final = replies[-1]
    assert final["report"]["final"]
    steps = [(a["action"], a["args"]) for a in final["plan"]["plan"]]
    assert ("ask", ["mary", "key1", "r12"]) in steps  # Mary was chosen
    assert all("door11" not in args for _, args in steps)  # Door 11 was avoided
    assert steps[-1] == ("go", ["r9", "desk"])
    history = s.history(s.ann, sid)
    assert [h["command"] for h in history] == list(CONVERSATION.commands)
    assert [h["step"] for h in history] == list(range(1, len(CONVERSATION.commands) + 1))
    assert history[-1]["plan"] == final["plan"]
    got = s.client.get(f"/sessions/{sid}", headers=auth(s.ann)).json()
    assert got["finished"]
    assert got["steps"] == len(CONVERSATION.commands)
    for path in (f"/sessions/{sid}", f"/sessions/{sid}/report", f"/sessions/{sid}/history"):
        r = s.client.get(path, headers=auth(s.bob))
        assert r.status_code == 404
        assert r.json() == {"detail": f"no session {sid}"}
    r = s.client.post(f"/sessions/{sid}/operations", json={"text": "undo"}, headers=auth(s.bob))
    assert r.status_code == 404
    assert s.client.get("/sessions", headers=auth(s.bob)).json() == []
    assert len(s.history(s.ann, sid)) == len(CONVERSATION.commands)


# -- requests racing on one session -------------------------------------------------------------


def test_two_requests_at_once_in_one_process_both_succeed_in_turn(service: PgService) -> None:
    s = service
    sid = s.start_wheelchair(s.ann)

    def post(text: str) -> Call:
        return lambda: s.client.post(
            f"/sessions/{sid}/operations", json={"text": text}, headers=auth(s.ann)
        )

    answers = _at_once([post("another"), post("table")])
    assert [a.status_code for a in answers] == [200, 200]
    by_step = {a.json()["step"]: a.json()["command"] for a in answers}
    assert sorted(by_step) == [2, 3]
    history = s.history(s.ann, sid)
    assert [(h["step"], h["command"]) for h in history[1:]] == sorted(by_step.items())


def test_two_processes_racing_on_one_session_lose_no_step_and_write_none_twice(
    service: PgService, monkeypatch: pytest.MonkeyPatch
) -> None:
    s = service
    other = TestClient(create_app(s.url), raise_server_exceptions=False)  # a second process
    sid = s.start_wheelchair(s.ann)
    original = Session.apply
    both_planned = threading.Barrier(2)

    def apply_when_both_have_read(self: Session, text: str) -> Reply:
        both_planned.wait(timeout=60)  # both requests read step 1 before either writes
        return original(self, text)

    def post(client: TestClient, text: str) -> Call:
        return lambda: client.post(
            f"/sessions/{sid}/operations", json={"text": text}, headers=auth(s.ann)
        )

    monkeypatch.setattr(Session, "apply", apply_when_both_have_read)
    answers = _at_once([post(s.client, "another"), post(other, "table")])
    monkeypatch.setattr(Session, "apply", original)
    assert sorted(a.status_code for a in answers) == [200, 409]
    won = next(a for a in answers if a.status_code == 200).json()
    lost = next(a for a in answers if a.status_code == 409)
    assert "changed meanwhile" in lost.json()["detail"]
    assert won["step"] == 2
    assert [(h["step"], h["command"]) for h in s.history(s.ann, sid)] == [
        (1, f"go to {GOAL}"),
        (2, won["command"]),
    ]
    again = s.op(s.ann, sid, "table" if won["command"] == "another" else "another")
    assert again["step"] == 3
    # rounds of both processes posting at once: each request either succeeds or is 409
    done = {2: won["command"], 3: again["command"]}
    for round_ in range(5):
        answers = _at_once([post(s.client, "show"), post(other, f"avoid Room {round_ + 1}")])
        assert all(a.status_code in (200, 409) for a in answers), [a.text for a in answers]
        for a in answers:
            if a.status_code == 200:
                assert a.json()["step"] not in done
                done[a.json()["step"]] = a.json()["command"]
    other.close()
    history = s.history(s.ann, sid)
    assert [h["step"] for h in history] == list(range(1, len(history) + 1))
    assert {h["step"]: h["command"] for h in history[1:]} == done
    got = s.client.get(f"/sessions/{sid}", headers=auth(s.ann)).json()
    assert got["steps"] == len(history)


def test_a_name_taken_by_several_processes_at_once_is_taken_once(service: PgService) -> None:
    s = service
    other = TestClient(create_app(s.url), raise_server_exceptions=False)
    clients = [s.client, other] * 3

    def post(client: TestClient, path: str, body: dict[str, Any], token: str) -> Call:
        return lambda: client.post(path, json=body, headers=auth(token))

    people = _at_once([post(c, "/people", {"name": "dee"}, s.admin) for c in clients])
    body = {"world": "wheelchair", "name": "same"}
    hierarchies = _at_once([post(c, "/hierarchies", body, s.ann) for c in clients])
    other.close()
    for answers in (people, hierarchies):
        assert sorted(a.status_code for a in answers) == [201] + [409] * (len(clients) - 1)
    names = [p["name"] for p in s.client.get("/people", headers=auth(s.admin)).json()]
    assert names.count("dee") == 1
    assert len(s.client.get("/hierarchies", headers=auth(s.ann)).json()) == 1


# -- what PostgreSQL cannot hold ----------------------------------------------------------------


def test_what_postgresql_cannot_hold_is_refused_with_4xx(service: PgService) -> None:
    s = service
    sid = s.start_wheelchair(s.ann)
    r = s.client.post(f"/sessions/{sid}/operations", json={"text": "sh\x00ow"}, headers=auth(s.ann))
    assert r.status_code == 422
    assert "NUL" in r.json()["detail"]
    assert len(s.history(s.ann, sid)) == 1
    assert s.op(s.ann, sid, "show")["step"] == 2  # the session goes on
    r = s.client.post("/people", json={"name": "d\x00ee"}, headers=auth(s.admin))
    assert r.status_code == 422
    assert len(s.client.get("/people", headers=auth(s.admin)).json()) == 3
    long_name = WHEELCHAIR.replace("name: wheelchair", "name: " + "w" * (store.MAX_NAME + 1), 1)
    r = s.client.post("/worlds", content=long_name, headers={**YAML, **auth(s.admin)})
    assert r.status_code == 422
    for path in (
        f"/people/{store.MAX_ID}",
        f"/sessions/{store.MAX_ID}",
        f"/hierarchies/{store.MAX_ID}",
        f"/worlds/{store.MAX_ID}",
        f"/worlds/{10**30}",
    ):
        assert s.client.get(path, headers=auth(s.admin)).status_code == 404, path
    body = {"world": "wheelchair", "hierarchy": store.MAX_ID, "goal": GOAL}
    assert s.client.post("/sessions", json=body, headers=auth(s.ann)).status_code == 404


# -- restarts -----------------------------------------------------------------------------------


def test_a_second_app_on_the_database_serves_every_session_with_its_whole_history(
    service: PgService,
) -> None:
    s = service
    a = s.start_wheelchair(s.ann)
    s.op(s.ann, a, "another")
    b = s.start_wheelchair(s.bob, goal="Room 12")
    s.op(s.bob, b, "finish")
    before = {(t, sid): s.history(t, sid) for t, sid in ((s.ann, a), (s.bob, b))}
    s.client.close()
    again = TestClient(create_app(s.url))
    for (token, sid), history in before.items():
        got = again.get(f"/sessions/{sid}/history", headers=auth(token)).json()["steps"]
        assert got == history
        assert len(got) == 2
    r = again.post(f"/sessions/{a}/operations", json={"text": "finish"}, headers=auth(s.ann))
    assert r.json()["ok"]
    assert r.json()["step"] == 3
    assert again.get(f"/sessions/{b}/report", headers=auth(s.bob)).json()["report"]["final"]
    again.close()


def test_a_server_killed_with_sigkill_serves_every_session_again(db_url: str) -> None:
    token = make_person(db_url, "admin", admin=True)
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    headers = auth(token)
    server = _serve(db_url, port)
    try:
        _wait_until_up(base)
        r = httpx.post(f"{base}/worlds", content=WHEELCHAIR, headers={**YAML, **headers})
        assert r.status_code == 201
        body = {"world": "wheelchair", "person": "user", "goal": GOAL}
        sid = httpx.post(f"{base}/sessions", json=body, headers=headers, timeout=60).json()["id"]
        for text in ("another", "finish"):
            r = httpx.post(
                f"{base}/sessions/{sid}/operations",
                json={"text": text},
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
        after = httpx.get(f"{base}/sessions/{sid}/history", headers=headers).json()
    finally:
        server.send_signal(signal.SIGKILL)
        server.wait()
    assert after == before
    assert [st["command"] for st in after["steps"]] == [f"go to {GOAL}", "another", "finish"]
