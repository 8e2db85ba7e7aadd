"""The web page through TestClient: the page and its files with their content types, the map
of a world (the wheelchair world's ground and every hierarchy's levels), a session's view
(the rejected symbols), and who may see them."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from multihier.service import create_app, store
from multihier.service.auth import add_person
from multihier.service.routes.web import WEB_DIR
from multihier.world import example_path, load_world

WHEELCHAIR = example_path("wheelchair").read_text(encoding="utf-8")
YAML = {"Content-Type": "application/yaml"}


def auth(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


class Service:
    """An app over a fresh SQLite file with an admin, two people and the wheelchair world."""

    def __init__(self, url: str) -> None:
        self.client = TestClient(create_app(url), raise_server_exceptions=False)
        engine = store.make_engine(url)
        with store.transaction(engine) as conn:
            self.admin = add_person(conn, "admin", admin=True)[1]
            self.ann = add_person(conn, "ann")[1]
            self.bob = add_person(conn, "bob")[1]
        engine.dispose()
        r = self.client.post("/worlds", content=WHEELCHAIR, headers={**YAML, **auth(self.admin)})
        assert r.status_code == 201, r.text

    def get(self, path: str, token: str | None) -> Any:
        return self.client.get(path, headers={} if token is None else auth(token))


@pytest.fixture
def service(tmp_path: Path) -> Iterator[Service]:
    s = Service(f"sqlite:///{tmp_path / 'web.db'}")
    yield s
    s.client.close()


def _hierarchy_body(name: str) -> dict[str, Any]:
    """A hierarchy of the wheelchair world's ground: the west and east halves of the ring."""
    world = load_world(example_path("wheelchair"))
    ground = world.model.ground
    xs = {v.id: (v.position or (0.0, 0.0))[0] for v in ground.vertices.values()}
    west = sorted(v for v, x in xs.items() if x < 18)
    east = sorted(v for v, x in xs.items() if x >= 18)
    groups = [
        {"id": "west", "label": "My West", "members": west},
        {"id": "east", "label": "My East", "members": east},
    ]
    return {"world": "wheelchair", "name": name, "levels": [{"name": "halves", "groups": groups}]}


# -- the page ---------------------------------------------------------------------------------


def test_the_page_is_served_at_the_root_and_names_its_scripts(service: Service) -> None:
    r = service.get("/", None)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/html")
    assert "default-src 'self'" in r.headers["content-security-policy"]
    html = r.text
    assert '<script type="module" src="/static/app.js"></script>' in html
    assert 'href="/static/style.css"' in html
    assert 'id="map"' in html
    assert 'id="transcript"' in html
    for op in ("another", "detail", "deeper", "accept", "finish", "undo"):
        assert f'data-op="{op}"' in html


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("app.js", "text/javascript"),
        ("map.js", "text/javascript"),
        ("api.js", "text/javascript"),
        ("style.css", "text/css"),
        ("index.html", "text/html"),
    ],
)
def test_the_pages_files_are_served_with_their_content_types(
    service: Service, name: str, kind: str
) -> None:
    r = service.get(f"/static/{name}", None)
    assert r.status_code == 200
    assert r.headers["content-type"].split(";")[0] == kind
    assert r.content == (WEB_DIR / name).read_bytes()


def test_every_module_the_scripts_import_is_served(service: Service) -> None:
    for script in WEB_DIR.glob("*.js"):
        for found in re.findall(r'from "\./([\w.-]+)"', script.read_text(encoding="utf-8")):
            assert service.get(f"/static/{found}", None).status_code == 200, (script, found)


@pytest.mark.parametrize(
    "path", ["/static/nothing.js", "/static/..%2Fapp.py", "/static/__init__.py", "/static/.x.js"]
)
def test_anything_else_under_static_is_404(service: Service, path: str) -> None:
    r = service.get(path, None)
    assert r.status_code == 404
    assert "detail" in r.json()


def test_the_scripts_load_nothing_from_elsewhere() -> None:
    for path in WEB_DIR.iterdir():
        text = path.read_text(encoding="utf-8")
        assert not re.search(r"https?://(?!www\.w3\.org/2000/svg)", text), path.name


# -- the map ----------------------------------------------------------------------------------


def test_the_map_of_the_wheelchair_world_matches_the_world(service: Service) -> None:
    world = load_world(example_path("wheelchair"))
    ground = world.model.ground
    r = service.get("/worlds/wheelchair/map", service.ann)
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["world"] == "wheelchair"
    assert data["robot"] == world.robot
    assert len(data["vertices"]) == len(ground.vertices)
    assert len(data["edges"]) == len(ground.edges)
    by_id = {v["id"]: v for v in data["vertices"]}
    for v in ground.vertices.values():
        assert v.position is not None
        assert (by_id[v.id]["x"], by_id[v.id]["y"]) == v.position[:2]
        assert by_id[v.id]["type"] == v.type
        assert by_id[v.id]["label"] == v.name
    assert by_id["d9"]["annotations"] == {"state": "locked"}
    assert {(e["ini"], e["ter"], e["type"]) for e in data["edges"]} == {
        (e.ini, e.ter, e.type) for e in ground.edges.values()
    }
    assert [h["name"] for h in data["hierarchies"]] == list(world.model.hierarchies)
    for out in data["hierarchies"]:
        h = world.model.hierarchies[out["name"]]
        assert out["kind"] == h.kind.value
        assert out["owner"] == h.owner
        assert [lv["name"] for lv in out["levels"]] == list(h.level_names[1:])
        for lv in out["levels"]:
            assert [s["id"] for s in lv["symbols"]] == list(h.symbols(lv["level"]))
            for s in lv["symbols"]:
                assert set(s["members_ground"]) == h.ground_vertices(s["id"])
                assert s["label"] == h.label(s["id"])
    user = data["hierarchies"][1]["levels"]
    room9 = next(s for s in user[0]["symbols"] if s["id"] == "room9")
    assert room9 == {"id": "room9", "label": "Room 9", "members_ground": ["d9", "desk", "r9"]}


def test_the_map_shows_a_world_file_person_or_a_persons_own_hierarchy(service: Service) -> None:
    data = service.get("/worlds/wheelchair/map?person=user", service.ann).json()
    assert [h["name"] for h in data["hierarchies"]] == ["planning", "user"]
    r = service.client.post("/hierarchies", json=_hierarchy_body("mine"), headers=auth(service.ann))
    assert r.status_code == 201, r.text
    hid = r.json()["id"]
    data = service.get(f"/worlds/wheelchair/map?hierarchy={hid}", service.ann).json()
    assert [h["name"] for h in data["hierarchies"]] == ["planning", "mine"]
    mine = data["hierarchies"][1]
    assert mine["owner"] == "ann"
    assert [s["label"] for s in mine["levels"][0]["symbols"]] == ["My West", "My East"]
    assert service.get("/worlds/wheelchair/map?person=nobody", service.ann).status_code == 404
    both = f"/worlds/wheelchair/map?person=user&hierarchy={hid}"
    assert service.get(both, service.ann).status_code == 422


def test_the_map_needs_a_token(service: Service) -> None:
    r = service.get("/worlds/wheelchair/map", None)
    assert r.status_code == 401
    assert service.get("/worlds/wheelchair/map", "not-a-token").status_code == 401
    assert service.get("/worlds/nowhere/map", service.ann).status_code == 404


def test_anothers_hierarchy_is_404_on_the_map(service: Service) -> None:
    r = service.client.post("/hierarchies", json=_hierarchy_body("mine"), headers=auth(service.ann))
    hid = r.json()["id"]
    r = service.get(f"/worlds/wheelchair/map?hierarchy={hid}", service.bob)
    assert r.status_code == 404
    assert r.json()["detail"] == f"no hierarchy {hid}"


# -- a session's view and map -----------------------------------------------------------------


def test_a_sessions_view_holds_the_rejected_symbols(service: Service) -> None:
    body = {"world": "wheelchair", "person": "user", "goal": "Room 9"}
    r = service.client.post("/sessions", json=body, headers=auth(service.ann))
    assert r.status_code == 201, r.text
    sid = r.json()["id"]
    view = service.get(f"/sessions/{sid}/view", service.ann).json()
    assert view["goal_words"] == "Room 9"
    assert view["goal"] == "desk"
    assert view["robot"] == "r6"
    assert view["person"] == "user"
    assert view["avoiding"] == {"words": [], "ground": []}
    assert view["via"] == {"words": [], "ground": None}
    assert not view["finished"]
    r = service.client.post(
        f"/sessions/{sid}/operations", json={"text": "avoid Room 7"}, headers=auth(service.ann)
    )
    assert r.json()["ok"], r.json()["message"]
    view = service.get(f"/sessions/{sid}/view", service.ann).json()
    assert view["avoiding"] == {"words": ["Room 7"], "ground": ["d7", "r7"]}
    r = service.client.post(
        f"/sessions/{sid}/operations", json={"text": "finish"}, headers=auth(service.ann)
    )
    assert service.get(f"/sessions/{sid}/view", service.ann).json()["finished"]
    session_map = service.get(f"/sessions/{sid}/map", service.ann).json()
    assert [h["name"] for h in session_map["hierarchies"]] == ["planning", "user"]
    for path in (f"/sessions/{sid}/view", f"/sessions/{sid}/map"):
        assert service.get(path, service.bob).status_code == 404
        assert service.get(path, None).status_code == 401
