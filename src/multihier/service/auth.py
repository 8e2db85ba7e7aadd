"""Bearer tokens: each person has one; the database keeps only its SHA-256 digest.

A request names its person with ``Authorization: Bearer <token>``. :func:`add_person` makes a
person and answers the token, which is shown once and never stored.
"""

from __future__ import annotations

import hashlib
import secrets
from dataclasses import dataclass

import sqlalchemy as sa
from sqlalchemy.engine import Connection

from multihier.service import store
from multihier.service.errors import ConflictError, InvalidError, UnauthorizedError

#: Random bytes in a token (it is written URL-safe, 43 characters).
TOKEN_BYTES = 32

MAX_NAME = 200


@dataclass(frozen=True, slots=True)
class Person:
    """A person of the service: id, name and whether they manage worlds and people."""

    id: int
    name: str
    admin: bool


def hash_token(token: str) -> str:
    """The SHA-256 digest of ``token``, hex: what the database keeps."""
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def new_token() -> str:
    """A fresh random token."""
    return secrets.token_urlsafe(TOKEN_BYTES)


def add_person(conn: Connection, name: str, *, admin: bool = False) -> tuple[Person, str]:
    """Make the person ``name``; returns them and their token. Raises :class:`ConflictError`
    when the name is taken and :class:`InvalidError` for an empty or overlong name."""
    name = name.strip()
    if not name or len(name) > MAX_NAME or any(c in name for c in "\r\n"):
        raise InvalidError(f"a person's name must be one line of 1 to {MAX_NAME} characters")
    taken = conn.execute(sa.select(store.people.c.id).where(store.people.c.name == name)).first()
    if taken is not None:
        raise ConflictError(f"person {name!r} exists already")
    token = new_token()
    pid = conn.execute(
        sa.insert(store.people).values(
            name=name, admin=admin, token_hash=hash_token(token), created=store.now()
        )
    ).inserted_primary_key
    assert pid is not None
    return Person(int(pid[0]), name, admin), token


def person_of_token(conn: Connection, token: str | None) -> Person:
    """The person whose token is ``token``; raises :class:`UnauthorizedError` for none."""
    if not token:
        raise UnauthorizedError("no token: send 'Authorization: Bearer <token>'")
    row = conn.execute(
        sa.select(store.people.c.id, store.people.c.name, store.people.c.admin).where(
            store.people.c.token_hash == hash_token(token)
        )
    ).first()
    if row is None:
        raise UnauthorizedError("unknown token")
    return Person(int(row.id), str(row.name), bool(row.admin))
