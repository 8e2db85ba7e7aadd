"""The service fuzzed from its own OpenAPI description (schemathesis): no operation answers
a server error (5xx), whatever the schema allows in its path, query and body.

The app runs over a fresh SQLite file with an admin (whose token every request carries), the
office world uploaded, a session of the admin's and a hierarchy of the admin's; half of the
generated path parameters are replaced by those that exist, so that the operations reach past
"not found" into the routes.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from schemathesis.checks import not_a_server_error

from multihier.service import create_app, store
from multihier.service.auth import add_person
from multihier.world import example_path

OFFICE = example_path("office").read_text(encoding="utf-8")

#: Examples per operation: enough to go past the obvious, bounded so the run stays short.
EXAMPLES = 20

# A communication hierarchy of the office world: the employee's level 1.
ROOMS = [
    {"id": "hall", "label": "Hall", "members": ["h3", "h1", "h2"]},
    {"id": "east", "label": "East Corridor", "members": ["ec1", "ec2", "ec3", "ec4", "ec5"]},
    {"id": "west", "label": "West Corridor", "members": ["wc1", "wc2", "wc3", "wc4", "wc5"]},
    {"id": "rooms-west", "label": "West Rooms", "members": ["r1", "r2"]},
    {"id": "rooms-east", "label": "East Rooms", "members": ["r3", "r4"]},
    {"id": "sam", "label": "Sam's Office", "members": ["l1", "l3", "l2"]},
]


def _auth(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


# The app is made when the module is imported (schemathesis reads its OpenAPI description
# then); what it holds is made by the fixture ``existing``, when the test runs.
_FOLDER = tempfile.TemporaryDirectory(prefix="multihier-fuzz-")
APP = create_app(f"sqlite:///{Path(_FOLDER.name) / 'service.db'}")
EXISTING: dict[str, Any] = {}


@pytest.fixture(scope="module")
def existing() -> dict[str, Any]:
    """An admin (``token``), the office world, a session and a hierarchy of the admin's."""
    if EXISTING:
        return EXISTING
    engine = APP.state.context.engine
    with store.transaction(engine) as conn:
        person, admin = add_person(conn, "admin", admin=True)
    with TestClient(APP) as client:
        headers = _auth(admin)
        r = client.post(
            "/worlds", content=OFFICE, headers={**headers, "Content-Type": "application/yaml"}
        )
        assert r.status_code == 201, r.text
        body = {"world": "office", "person": "employee", "goal": "Sam's Office"}
        r = client.post("/sessions", json=body, headers=headers)
        assert r.status_code == 201, r.text
        session = r.json()["id"]
        levels = [{"name": "rooms", "groups": ROOMS}]
        r = client.post(
            "/hierarchies",
            json={"world": "office", "name": "mine", "levels": levels},
            headers=headers,
        )
        assert r.status_code == 201, r.text
        hierarchy = r.json()["id"]
    EXISTING.update(
        token=admin,
        session_id=session,
        hierarchy_id=hierarchy,
        person_id=person.id,
        key="office",
        symbol="hall",
    )
    return EXISTING


def _with_existing(_context: Any, path_parameters: dict[str, Any] | None) -> Any:
    """The generated path parameters, or those with the ids that exist (half the time)."""
    if not path_parameters:
        return st.just(path_parameters)
    known = {k: EXISTING[k] for k in path_parameters if k in EXISTING}
    return st.sampled_from([path_parameters, {**path_parameters, **known}])


schema = schemathesis.openapi.from_asgi("/openapi.json", APP)
schema.hook("flatmap_path_parameters")(_with_existing)


@pytest.mark.slow
@schema.parametrize()
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
)
def test_no_operation_answers_a_server_error(
    case: schemathesis.Case[Any], existing: dict[str, Any]
) -> None:
    case.call_and_validate(headers=_auth(existing["token"]), checks=[not_a_server_error])
