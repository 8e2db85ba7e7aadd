"""The service under load, over loopback: a real ``multihier serve`` process, 20 concurrent
sessions of 10 steps each on the shipped worlds (benchmarks/service_load.py plays them).

Asserts that no request fails (no 5xx, no ``database is locked`` in the server's log), no
reply belongs to another session (each carries its own step number, command and goal), every
history is complete and in order, and another's session is 404. No timing is asserted; the
benchmark reports the latencies.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import httpx
import pytest

BENCHMARK = Path(__file__).resolve().parent.parent / "benchmarks" / "service_load.py"

CLIENTS = 20
STEPS = 10


def _benchmark() -> ModuleType:
    spec = importlib.util.spec_from_file_location("service_load", BENCHMARK)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while they are made
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_twenty_concurrent_sessions_answer_every_step_in_order(tmp_path: Path) -> None:
    load = _benchmark()
    db_url = f"sqlite:///{tmp_path / 'service.db'}"
    admin = load.add_admin(db_url)
    with load.serve(db_url, log=tmp_path / "server.log") as server:
        summary: dict[str, Any] = load.run_load(server.base, admin, CLIENTS, STEPS)
        headers = {"Authorization": f"Bearer {admin}"}
        people = httpx.get(f"{server.base}/people", headers=headers, timeout=30).json()
    assert summary["faults"] == []
    assert summary["overall"]["errors"] == 0
    kinds = summary["kinds"]
    assert kinds["start"]["count"] == CLIENTS
    steps = sum(f["count"] for k, f in kinds.items() if k not in ("history", "list", "foreign"))
    assert steps == CLIENTS * STEPS
    assert kinds["history"]["count"] == CLIENTS
    assert kinds["foreign"]["count"] == 2 * CLIENTS
    sessions = [s["session"] for s in summary["sessions"].values()]
    assert len(set(sessions)) == CLIENTS
    assert {s["world"] for s in summary["sessions"].values()} == {"office", "wheelchair"}
    assert len({s["goal"] for s in summary["sessions"].values()}) >= 8
    assert len(people) == CLIENTS + 1
    # most steps plan something (a few answer ok: false, as a conversation may)
    assert summary["ok_replies"] >= CLIENTS * STEPS * 3 // 4
    log = (tmp_path / "server.log").read_text(encoding="utf-8")
    assert "database is locked" not in log
    assert "Traceback" not in log
