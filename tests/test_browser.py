"""The web page in a real browser (Debian's chromium driven by playwright) against a real
server: sign in, talk about the wheelchair world's task, and see the final plan in the
transcript and drawn on the map. Saves a screenshot to out/browser/wheelchair.png."""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from multihier.service import store
from multihier.service.auth import add_person
from multihier.world import example_path

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SHOTS = Path(__file__).resolve().parents[1] / "out" / "browser"

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        not CHROMIUM.exists(),
        reason=f"no browser at {CHROMIUM}: install it with `apt-get install chromium`",
    ),
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


class Server:
    """A uvicorn server of the service over ``url`` on a free loopback port, in a process."""

    def __init__(self, url: str) -> None:
        self.port = _free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        code = (
            "import sys, uvicorn\n"
            "from multihier.service import create_app\n"
            "uvicorn.run(create_app(sys.argv[1]), host='127.0.0.1', port=int(sys.argv[2]),"
            " log_level='warning')\n"
        )
        self.process = subprocess.Popen([sys.executable, "-c", code, url, str(self.port)])
        for _ in range(300):
            try:
                httpx.get(f"{self.base}/openapi.json", timeout=1.0)
                return
            except httpx.TransportError:
                time.sleep(0.1)
        self.stop()
        raise AssertionError(f"the service at {self.base} did not start")

    def stop(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


@pytest.fixture
def served(tmp_path: Path) -> Iterator[tuple[str, str]]:
    """The server's address and the token of a person, with the wheelchair world uploaded."""
    url = f"sqlite:///{tmp_path / 'browser.db'}"
    engine = store.make_engine(url)
    store.migrate(engine)
    with store.transaction(engine) as conn:
        admin = add_person(conn, "admin", admin=True)[1]
    engine.dispose()
    server = Server(url)
    try:
        headers = {"Authorization": f"Bearer {admin}"}
        text = example_path("wheelchair").read_text(encoding="utf-8")
        r = httpx.post(
            f"{server.base}/worlds",
            content=text,
            headers={**headers, "Content-Type": "application/yaml"},
        )
        assert r.status_code == 201, r.text
        r = httpx.post(f"{server.base}/people", json={"name": "sena user"}, headers=headers)
        assert r.status_code == 201, r.text
        yield server.base, str(r.json()["token"])
    finally:
        server.stop()


def _gos(plan: dict[str, Any]) -> int:
    return sum(1 for step in plan["plan"] if step["action"].lower() == "go")


def test_the_wheelchair_conversation_in_a_browser(served: tuple[str, str]) -> None:
    sync_api = pytest.importorskip("playwright.sync_api")
    base, token = served
    problems: list[str] = []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1440, "height": 900})
            page.set_default_timeout(60_000)
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.on(
                "console",
                lambda m: problems.append(f"console: {m.text}") if m.type == "error" else None,
            )
            page.goto(base + "/")
            page.fill("#token", token)
            page.click("#signin button")
            page.wait_for_selector("#who-name:has-text('sena user')")
            page.wait_for_selector("#world option[value='wheelchair']", state="attached")
            page.wait_for_selector("#ground circle.place", state="attached")
            assert page.input_value("#person") == "p:user"
            assert page.locator("#ground .vertex").count() == 68
            page.fill("#goal", "Room 9")
            page.click("#start")
            turns = page.locator("#transcript .turn")
            turns.first.wait_for()
            page.wait_for_selector("#plan-route line.route-seg", state="attached", timeout=15000)
            for k, op in enumerate(["another", "another", "finish"], start=2):
                page.click(f"#quick button[data-op='{op}']")
                turns.nth(k - 1).wait_for()
            page.wait_for_selector("#quick button[data-op='undo']:not([disabled])")
            texts = [t.text_content() or "" for t in page.locator("#transcript .you").all()]
            final = page.locator("#transcript .answer").last.text_content() or ""
            segments = page.locator("#plan-route line.route-seg").count()
            legend = page.locator("#legend").text_content() or ""
            SHOTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(SHOTS / "wheelchair.png"))
        finally:
            browser.close()

    headers = {"Authorization": f"Bearer {token}"}
    (session,) = httpx.get(f"{base}/sessions", headers=headers).json()
    history = httpx.get(f"{base}/sessions/{session['id']}/history", headers=headers).json()
    last = history["steps"][-1]
    assert texts == ["go to Room 9", "another", "another", "finish"]
    assert [s["command"] for s in history["steps"]] == texts
    assert last["ok"]
    assert last["report"]["final"]
    assert "Final plan, in your words:" in final
    assert final == last["message"]
    assert segments == _gos(last["plan"]) > 0
    assert "final plan" in legend
    assert not problems, problems
