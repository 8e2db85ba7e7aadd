"""``multihier user add`` and ``multihier world add``: the service's database prepared from the
command line, with the same checks as the API (a bad file or a name taken changes nothing)."""

from __future__ import annotations

from pathlib import Path

import sqlalchemy as sa
from fastapi.testclient import TestClient
from typer.testing import CliRunner, Result

from multihier.cli import app
from multihier.service import create_app, store


def run(*args: str) -> Result:
    return CliRunner().invoke(app, list(args), env={"COLUMNS": "200"})


def world_names(url: str) -> list[str]:
    engine = store.make_engine(url)
    try:
        with store.reading(engine) as conn:
            return [str(r.name) for r in conn.execute(sa.select(store.worlds.c.name)).all()]
    finally:
        engine.dispose()


def test_world_add_then_the_service_serves_it(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'service.db'}"
    added = run("world", "add", "--example", "wheelchair", "--db", url)
    assert added.exit_code == 0, added.output
    assert "world 'wheelchair' added" in added.output
    made = run("user", "add", "ann", "--db", url)
    assert made.exit_code == 0, made.output
    token = made.output.strip()
    with TestClient(create_app(url)) as client:
        r = client.get("/worlds/wheelchair", headers={"Authorization": f"Bearer {token}"})
        assert r.status_code == 200, r.text
        assert r.json()["vertices"] == 68


def test_world_add_refuses_a_name_taken_and_a_bad_file(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'service.db'}"
    assert run("world", "add", "--example", "office", "--db", url).exit_code == 0
    again = run("world", "add", "--example", "office", "--db", url)
    assert again.exit_code == 2
    assert "world 'office' exists already" in again.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: multihier-world/1\nname: bad\n", encoding="utf-8")
    refused = run("world", "add", str(bad), "--db", url)
    assert refused.exit_code == 2
    assert f"{bad}:" in refused.output
    assert "missing required key" in refused.output
    assert "Traceback" not in refused.output
    assert world_names(url) == ["office"]
