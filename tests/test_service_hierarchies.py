"""Building a communication hierarchy step by step through the service (Sec. II-C): ground
symbols created at places, relations, groups, renames and ungroups, each checked against
CVAGraph* and refused (409 or 422, with the reason) with nothing written; then a session in
the hierarchy so built goes to the symbol the person created."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient

from multihier.planning.domain import resolve_domain
from multihier.planning.pddl_text import validate_plan
from multihier.planning.problem import build_problem
from multihier.service import create_app, store
from multihier.service.auth import add_person
from multihier.world import example_path, loads_world
from multihier.world import hierarchy_edit as edit

OFFICE = example_path("office").read_text(encoding="utf-8")
YAML = {"Content-Type": "application/yaml"}
DOOR = "the-door-of-my-workplace"


def auth(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


class Service:
    """An app over a fresh SQLite file with an admin, ann and bob, and the office world."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.client = TestClient(create_app(url), raise_server_exceptions=False)
        engine = store.make_engine(url)
        with store.transaction(engine) as conn:
            _, self.admin = add_person(conn, "admin", admin=True)
            _, self.ann = add_person(conn, "ann")
            _, self.bob = add_person(conn, "bob")
        engine.dispose()
        r = self.client.post("/worlds", content=OFFICE, headers={**YAML, **auth(self.admin)})
        assert r.status_code == 201, r.text

    def new(self, token: str, name: str = "mine") -> int:
        """A hierarchy with no levels over the office; its id."""
        r = self.client.post(
            "/hierarchies", json={"world": "office", "name": name}, headers=auth(token)
        )
        assert r.status_code == 201, r.text
        return int(r.json()["id"])

    def get(self, token: str, hid: int) -> dict[str, Any]:
        r = self.client.get(f"/hierarchies/{hid}", headers=auth(token))
        assert r.status_code == 200, r.text
        data: dict[str, Any] = r.json()
        return data

    def post(self, token: str, hid: int, what: str, body: dict[str, Any]) -> Any:
        return self.client.post(f"/hierarchies/{hid}/{what}", json=body, headers=auth(token))

    def ok(self, token: str, hid: int, what: str, body: dict[str, Any]) -> dict[str, Any]:
        r = self.post(token, hid, what, body)
        assert r.status_code == 201, r.text
        data: dict[str, Any] = r.json()
        return data


@pytest.fixture
def service(tmp_path: Path) -> Iterator[Service]:
    s = Service(f"sqlite:///{tmp_path / 'service.db'}")
    yield s
    s.client.close()


def groups(h: dict[str, Any], level: int) -> dict[str, dict[str, Any]]:
    return {g["id"]: g for g in h["levels"][level - 1]["groups"]}


def build_workplace(s: Service, hid: int) -> dict[str, Any]:
    """The door of my workplace at Sam's Office Entrance A, my workplace, the Hall, Middle."""
    h = s.ok(s.ann, hid, "symbols", {"label": "the door of my workplace", "at": "l1"})
    assert h["ground"]["vertices"][0]["id"] == DOOR
    h = s.ok(
        s.ann,
        hid,
        "groups",
        {"level": 0, "members": ["l1", "l3", "l2", DOOR], "label": "my workplace"},
    )
    h = s.ok(
        s.ann, hid, "groups", {"level": "ground", "members": ["h1", "h2", "h3"], "label": "Hall"}
    )
    return s.ok(
        s.ann,
        hid,
        "groups",
        {"level": "L1", "members": ["my-workplace", "hall"], "label": "Middle"},
    )


# -- the person's hierarchy built from nothing, then used ----------------------------------------


def test_a_hierarchy_built_step_by_step_serves_a_session_to_the_persons_symbol(
    service: Service,
) -> None:
    s = service
    hid = s.new(s.ann, "workplace")
    assert s.get(s.ann, hid)["levels"] == []
    h = build_workplace(s, hid)
    assert [lv["name"] for lv in h["levels"]] == ["L1", "L2"]
    assert groups(h, 1)["my-workplace"]["members"] == ["l1", "l3", "l2", DOOR]
    assert groups(h, 1)["r1.L1"]["annotations"] == {"carried": True}
    assert groups(h, 2)["middle"]["members"] == ["my-workplace", "hall"]
    # relate the door to the desk, rename the workplace and the door, ungroup the Hall
    h = s.ok(s.ann, hid, "relations", {"from": DOOR, "to": "l3"})
    assert {"between": [DOOR, "l3"]} in h["ground"]["edges"]
    r = s.client.put(
        f"/hierarchies/{hid}/symbols/my-workplace",
        json={"label": "Sam's room"},
        headers=auth(s.ann),
    )
    assert r.status_code == 200, r.text
    assert groups(r.json(), 1)["my-workplace"]["label"] == "Sam's room"
    r = s.client.put(
        f"/hierarchies/{hid}/symbols/{DOOR}",
        json={"label": "the door of my workplace"},
        headers=auth(s.ann),
    )
    assert r.json()["ground"]["vertices"][0]["label"] == "the door of my workplace"
    r = s.client.delete(f"/hierarchies/{hid}/groups/hall", headers=auth(s.ann))
    assert r.status_code == 200, r.text
    h = r.json()
    assert "hall" not in groups(h, 1)
    assert groups(h, 2)["middle"]["members"] == ["my-workplace", "h1.L1", "h2.L1", "h3.L1"]
    # the world is not changed: the person's symbol is in the person's view only
    world = s.client.get("/worlds/office", headers=auth(s.ann)).json()
    assert world["yaml"] == OFFICE
    assert world["vertices"] == len(loads_world(OFFICE).model.ground)

    body = {"world": "office", "hierarchy": hid, "goal": "the door of my workplace"}
    r = s.client.post("/sessions", json=body, headers=auth(s.ann))
    assert r.status_code == 201, r.text
    sid = r.json()["id"]
    r = s.client.post(f"/sessions/{sid}/operations", json={"text": "finish"}, headers=auth(s.ann))
    assert r.status_code == 200, r.text
    done = r.json()
    assert done["ok"], done["message"]
    plan = done["plan"]
    assert plan["level"] == 0
    assert plan["plan"][-1]["action"] == "go"
    assert plan["plan"][-1]["args"][-1] == DOOR
    assert plan["plan"][-1]["labels"][-1] == "the door of my workplace"
    # the ground plan is valid in the session's world (the person's view of the office)
    engine = store.make_engine(s.url)
    with store.transaction(engine) as conn:
        text = conn.execute(
            sa.select(store.sessions.c.world_text).where(store.sessions.c.id == sid)
        ).scalar_one()
    engine.dispose()
    world_of_session = loads_world(text)
    assert DOOR in world_of_session.model.ground.vertices
    domain = resolve_domain(world_of_session)
    problem = build_problem(
        world_of_session.model.ground,
        domain,
        robot=world_of_session.robot,
        goal=f"(robot-at {DOOR})",
        facts=world_of_session.facts,
    )
    steps = [(a["action"], [problem.names.name(x) for x in a["args"]]) for a in plan["plan"]]
    verdict = validate_plan(problem, steps)
    assert verdict.valid, verdict.reason


def test_a_hierarchy_may_start_with_ground_labels_only(service: Service) -> None:
    s = service
    r = s.client.post(
        "/hierarchies",
        json={"world": "office", "name": "labels", "ground_labels": {"h1": "my desk"}},
        headers=auth(s.ann),
    )
    assert r.status_code == 201, r.text
    assert r.json()["levels"] == []
    assert r.json()["ground"] == {"vertices": [], "edges": []}
    body = {"world": "office", "hierarchy": r.json()["id"], "goal": "Sam's desk"}
    assert s.client.post("/sessions", json=body, headers=auth(s.ann)).status_code == 201


# -- refusals: nothing is written ---------------------------------------------------------------


def test_ids_and_relations_that_exist_already_are_409(service: Service) -> None:
    s = service
    hid = s.new(s.ann)
    build_workplace(s, hid)
    before = s.get(s.ann, hid)
    for what, body, named in (
        ("symbols", {"id": "h1", "label": "x", "at": "h2"}, "'h1'"),  # a world vertex
        ("symbols", {"id": "a1", "label": "x", "at": "h2"}, "'a1'"),  # a planning group
        ("symbols", {"id": DOOR, "label": "x", "at": "h2"}, repr(DOOR)),
        ("groups", {"members": ["r1"], "label": "x", "id": "hall"}, "'hall'"),
        ("relations", {"from": "l1", "to": DOOR}, "already"),
    ):
        r = s.post(s.ann, hid, what, body)
        assert r.status_code == 409, (what, body, r.text)
        assert named in r.json()["detail"]
    assert s.get(s.ann, hid) == before


def test_refused_changes_are_422_with_the_reason_and_write_nothing(service: Service) -> None:
    s = service
    hid = s.new(s.ann)
    build_workplace(s, hid)
    s.ok(s.ann, hid, "groups", {"level": "L1", "members": ["r1.L1", "wc4.L1"], "label": "West"})
    before = s.get(s.ann, hid)
    for what, body, reason in (
        ("symbols", {"label": "x", "at": "nowhere"}, "unknown symbol 'nowhere'"),
        ("symbols", {"label": "x", "at": "h1", "type": "person"}, "no type of place"),
        ("relations", {"from": "h1", "to": "r1"}, "only an admin"),
        ("relations", {"from": DOOR, "to": "h1", "type": "sees"}, "'sees' is not used"),
        ("groups", {"members": ["l3", "r1"], "label": "x"}, "different groups at level 'L2'"),
        ("groups", {"level": 0, "members": ["h1", "hall"], "label": "x"}, "'hall' is at level 1"),
        ("groups", {"level": "L9", "members": ["h1"], "label": "x"}, "unknown symbol 'L9'"),
        ("groups", {"members": ["h1"]}, "label"),  # the body lacks the label
    ):
        r = s.post(s.ann, hid, what, body)
        assert r.status_code == 422, (what, body, r.text)
        assert reason in r.json()["detail"], r.json()
    r = s.client.delete(f"/hierarchies/{hid}/groups/r2.L1", headers=auth(s.ann))
    assert r.status_code == 422
    assert "carried up" in r.json()["detail"]
    r = s.client.delete(f"/hierarchies/{hid}/groups/h1", headers=auth(s.ann))
    assert r.status_code == 422
    assert "ground symbol" in r.json()["detail"]
    assert s.get(s.ann, hid) == before


def test_a_change_breaking_cvagraph_is_refused_with_every_violation(
    service: Service, monkeypatch: pytest.MonkeyPatch
) -> None:
    s = service
    hid = s.new(s.ann)
    build_workplace(s, hid)
    before = s.get(s.ann, hid)
    original = edit.group

    def losing_a_group(spec: dict[str, Any], world: Any, **kw: Any) -> dict[str, Any]:
        out = original(spec, world, **kw)
        out["levels"][0]["groups"] = [
            g for g in out["levels"][0]["groups"] if g["id"] not in ("hall", "r1.L1")
        ]
        return out

    monkeypatch.setattr(edit, "group", losing_a_group)
    r = s.post(s.ann, hid, "groups", {"members": ["r2"], "label": "Room 2"})
    assert r.status_code == 422
    data = r.json()
    assert data["detail"].startswith("hierarchy 'mine' is refused:")
    assert any("'r1'" in p for p in data["problems"]), data
    assert any("'h1'" in p for p in data["problems"]), data
    monkeypatch.setattr(edit, "group", original)
    assert s.get(s.ann, hid) == before


def test_unknown_symbols_in_the_path_are_404(service: Service) -> None:
    s = service
    hid = s.new(s.ann)
    build_workplace(s, hid)
    r = s.client.delete(f"/hierarchies/{hid}/groups/nothing", headers=auth(s.ann))
    assert r.status_code == 404
    assert r.json() == {"detail": "no symbol 'nothing' in hierarchy 'mine'"}
    r = s.client.put(
        f"/hierarchies/{hid}/symbols/nothing", json={"label": "x"}, headers=auth(s.ann)
    )
    assert r.status_code == 404


# -- privacy ------------------------------------------------------------------------------------


def test_another_persons_hierarchy_is_404_and_no_token_is_401(service: Service) -> None:
    s = service
    hid = s.new(s.ann)
    build_workplace(s, hid)
    before = s.get(s.ann, hid)
    calls: list[tuple[str, str, dict[str, Any] | None]] = [
        ("POST", f"/hierarchies/{hid}/symbols", {"label": "x", "at": "h1"}),
        ("POST", f"/hierarchies/{hid}/relations", {"from": DOOR, "to": "h1"}),
        ("POST", f"/hierarchies/{hid}/groups", {"members": ["r1"], "label": "x"}),
        ("DELETE", f"/hierarchies/{hid}/groups/hall", None),
        ("PUT", f"/hierarchies/{hid}/symbols/hall", {"label": "x"}),
    ]
    for method, path, body in calls:
        r = s.client.request(method, path, json=body, headers=auth(s.bob))
        assert r.status_code == 404, (method, path, r.text)
        assert r.json() == {"detail": f"no hierarchy {hid}"}
        r = s.client.request(method, path, json=body)
        assert r.status_code == 401, (method, path, r.text)
    assert s.get(s.ann, hid) == before


def test_the_openapi_description_names_the_new_routes(service: Service) -> None:
    paths = service.client.get("/openapi.json").json()["paths"]
    assert "post" in paths["/hierarchies/{hierarchy_id}/symbols"]
    assert "post" in paths["/hierarchies/{hierarchy_id}/relations"]
    assert "post" in paths["/hierarchies/{hierarchy_id}/groups"]
    assert "delete" in paths["/hierarchies/{hierarchy_id}/groups/{symbol}"]
