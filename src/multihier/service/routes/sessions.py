"""Sessions (Sec. III): a person starts one with a goal, posts operations in their words, and
reads the report and the history. A person sees only their own; another's is 404.

Every step is committed before the reply: the session's state (its JSON without the history)
and the step's row of the history are written in one transaction. Requests on one session are
serialised by a lock per session in the process; across processes, the step count is checked
when writing (a step lost to a race is refused with 409, never written twice). A bad operation
is answered HTTP 200 with ``ok: false`` and the reason; the state does not change, and the
attempt is kept in the history as the conversation had it.

The session object a step works on is the live one of :mod:`multihier.service.live` when it is
at the step count just read from the database, else it is rebuilt from the stored JSON; it is
kept live again only once its step is committed.
"""

from __future__ import annotations

import json
from typing import Any

import sqlalchemy as sa
from fastapi import APIRouter
from sqlalchemy.engine import Connection

from multihier.interaction import Reply, Session
from multihier.interaction.report import plan_json
from multihier.service import store
from multihier.service.auth import Person
from multihier.service.deps import Context, ContextDep, PersonDep, RowId
from multihier.service.errors import ConflictError, InvalidError, NotFoundError
from multihier.service.routes.hierarchies import own_hierarchy
from multihier.service.routes.worlds import world_row
from multihier.service.schemas import (
    HistoryOut,
    OperationIn,
    ReplyOut,
    ReportOut,
    SessionIn,
    SessionOut,
    error_responses,
)
from multihier.service.worldtext import check_hierarchy

router = APIRouter(prefix="/sessions", tags=["sessions"])

_ERRORS = error_responses(401, 404, 409, 413, 422)


def reply_out(step: int, reply: Reply, data: dict[str, Any] | None = None) -> dict[str, Any]:
    """The answer body of step ``step``, which answered ``reply`` (``data``: its
    ``Reply.to_json`` when it is made already)."""
    report = reply.report
    if data is None:
        data = reply.to_json()
    return {
        "step": step,
        "command": reply.command,
        "ok": reply.ok,
        "message": reply.message,
        "report": data["report"],
        "plan": None if report is None else plan_json(report),
    }


def _state(session: Session) -> str:
    data = session.to_json()
    data["history"] = []  # kept row by row in session_steps
    return json.dumps(data)


def _own_session(conn: Connection, person: Person, session_id: int) -> sa.Row[Any]:
    t = store.sessions
    row = conn.execute(sa.select(t).where(t.c.id == session_id, t.c.owner_id == person.id)).first()
    if row is None:
        raise NotFoundError(f"no session {session_id}")
    return row


def _session_of(context: Context, row: sa.Row[Any]) -> Session:
    """The session of ``row``: the live one when it is at the row's step count (taken out of
    the cache: the caller keeps it again once its step is committed), else rebuilt from the
    row's JSON."""
    live = context.live.take(int(row.id), int(row.steps))
    if live is not None:
        return live
    return context.live.restore(str(row.world_text), json.loads(row.state))


def _insert_step(conn: Connection, session_id: int, seq: int, reply: Reply) -> dict[str, Any]:
    """Write step ``seq`` of the session; returns ``reply`` as data (``Reply.to_json``)."""
    data = reply.to_json()
    conn.execute(
        sa.insert(store.session_steps).values(
            session_id=session_id,
            seq=seq,
            command=reply.command,
            ok=reply.ok,
            reply=json.dumps(data),
            created=store.now(),
        )
    )
    return data


def _session_out(row: sa.Row[Any], person: str, reply: dict[str, Any] | None) -> dict[str, Any]:
    state = json.loads(row.state)
    return {
        "id": row.id,
        "world": row.world_name,
        "hierarchy": row.hierarchy_id,
        "person": person,
        "steps": row.steps,
        "finished": bool(state["state"].get("finished", False)),
        "reply": reply,
    }


@router.post("", status_code=201, response_model=SessionOut, responses=_ERRORS)
def start_session(body: SessionIn, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """Start a session going to ``goal``; answers it with the first reply (422 when the goal
    cannot be planned for, and then no session is made)."""
    if body.hierarchy is not None and body.person is not None:
        raise InvalidError("give a hierarchy or a person of the world file, not both")
    if body.hierarchy is not None and not 1 <= body.hierarchy <= store.MAX_ID:
        raise NotFoundError(f"no hierarchy {body.hierarchy}")
    with store.reading(context.engine) as conn:
        world = world_row(conn, body.world)
        text = str(world.text)
        if body.hierarchy is not None:
            h = own_hierarchy(conn, person, body.hierarchy)
            if h.world_id != world.id:
                raise InvalidError(
                    f"hierarchy {h.name!r} is over world {h.world_name!r}, not {world.name!r}"
                )
            text = check_hierarchy(text, json.loads(h.spec))
    session = context.live.new_session(text, body.person)
    reply = session.apply(f"go to {body.goal}")
    if not reply.ok:
        raise InvalidError(reply.message.replace("\n", " "))
    moment = store.now()
    with store.transaction(context.engine) as conn:
        key = conn.execute(
            sa.insert(store.sessions).values(
                owner_id=person.id,
                world_name=str(world.name),
                world_text=text,
                hierarchy_id=body.hierarchy,
                state=_state(session),
                steps=1,
                created=moment,
                updated=moment,
            )
        ).inserted_primary_key
        assert key is not None
        data = _insert_step(conn, int(key[0]), 1, reply)
        row = _own_session(conn, person, int(key[0]))
    context.live.keep(int(row.id), 1, session)
    return _session_out(row, session.person.name, reply_out(1, reply, data))


@router.get("", response_model=list[SessionOut], responses=_ERRORS)
def list_sessions(person: PersonDep, context: ContextDep) -> list[dict[str, Any]]:
    """The person's own sessions."""
    t = store.sessions
    with store.reading(context.engine) as conn:
        rows = conn.execute(sa.select(t).where(t.c.owner_id == person.id).order_by(t.c.id)).all()
    return [_session_out(r, json.loads(r.state)["person"], None) for r in rows]


@router.get("/{session_id}", response_model=SessionOut, responses=_ERRORS)
def get_session(session_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """One of the person's sessions."""
    with store.reading(context.engine) as conn:
        row = _own_session(conn, person, session_id)
    return _session_out(row, json.loads(row.state)["person"], None)


@router.post("/{session_id}/operations", response_model=ReplyOut, responses=_ERRORS)
def post_operation(
    session_id: RowId, body: OperationIn, person: PersonDep, context: ContextDep
) -> dict[str, Any]:
    """Do one operation (``another``, ``avoid Hall``, ``finish``, ...); answers the Reply,
    committed before it is sent. A bad operation answers ``ok: false`` and changes nothing."""
    with context.locks.of(session_id):
        with store.reading(context.engine) as conn:
            row = _own_session(conn, person, session_id)
        session = _session_of(context, row)
        reply = session.apply(body.text)
        seq = int(row.steps) + 1
        t = store.sessions
        with store.transaction(context.engine) as conn:
            done = conn.execute(
                sa.update(t)
                .where(t.c.id == session_id, t.c.steps == row.steps)
                .values(state=_state(session), steps=seq, updated=store.now())
            )
            if done.rowcount != 1:
                raise ConflictError(f"session {session_id} changed meanwhile: send it again")
            data = _insert_step(conn, session_id, seq, reply)
        context.live.keep(session_id, seq, session)
    return reply_out(seq, reply, data)


@router.get("/{session_id}/report", response_model=ReportOut, responses=_ERRORS)
def get_report(session_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """The report of the session's current plan, as data and as text, and the plan."""
    with store.reading(context.engine) as conn:
        row = _own_session(conn, person, session_id)
    session = _session_of(context, row)
    report = session.report()
    text = None if report is None else session.apply("show").message
    context.live.keep(session_id, int(row.steps), session)
    return {
        "session": session_id,
        "report": None if report is None else report.to_json(),
        "text": text,
        "plan": None if report is None else plan_json(report),
    }


@router.get("/{session_id}/history", response_model=HistoryOut, responses=_ERRORS)
def get_history(session_id: RowId, person: PersonDep, context: ContextDep) -> dict[str, Any]:
    """Every step of the session, in order."""
    s = store.session_steps
    with store.reading(context.engine) as conn:
        _own_session(conn, person, session_id)
        rows = conn.execute(
            sa.select(s.c.seq, s.c.reply).where(s.c.session_id == session_id).order_by(s.c.seq)
        ).all()
    steps = []
    for r in rows:
        data = json.loads(r.reply)
        steps.append(reply_out(int(r.seq), Reply.from_json(data), data))
    return {"session": session_id, "steps": steps}
