"""The service's database: SQLAlchemy Core tables and the migrations that make them.

SQLite (a file, created on first start) is the embedded default; PostgreSQL is tested too
(``postgresql+psycopg://...``). The schema is built by :data:`MIGRATIONS`, an ordered list of
schema versions: at start-up :func:`migrate` applies, in one transaction each, every version
above the one the ``schema_version`` table records, so a database made by an older version
opens in a newer one. A new version appends a migration and changes the tables below to match
what it makes.

Every transaction that may write (:func:`transaction`) runs alone: two writers never both read
and then both write, the second one waits for the first. On SQLite it is ``BEGIN IMMEDIATE``
(the write lock is taken at the start; the wait is up to :data:`SQLITE_BUSY_TIMEOUT`), in WAL
mode (readers and the one writer do not block one another; each commit is synced,
``synchronous=FULL``). On PostgreSQL it first takes the transaction-level advisory lock
:data:`PG_WRITE_LOCK`, in the default READ COMMITTED isolation, so that each statement after
the wait sees what the writer before it committed. A transaction that only reads
(:func:`reading`) reads one snapshot without waiting for writers: ``BEGIN DEFERRED`` on SQLite,
``REPEATABLE READ, READ ONLY`` on PostgreSQL.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from datetime import UTC, datetime
from typing import Any

import sqlalchemy as sa
from sqlalchemy.engine import Connection, Engine
from sqlalchemy.pool import StaticPool

from multihier.service.errors import InvalidError

DEFAULT_DB = "sqlite:///multihier.db"

#: How long a SQLite connection waits for another's write lock, in seconds.
SQLITE_BUSY_TIMEOUT = 30.0

#: The largest id a row can have (a signed 64-bit integer, as SQLite and PostgreSQL keep it).
MAX_ID = 2**63 - 1

#: The longest name (of a person, world or hierarchy) the database keeps, in characters.
MAX_NAME = 200

#: The key of the PostgreSQL advisory lock that every writing transaction holds (any fixed
#: 64-bit number: these are the bytes of "multihie").
PG_WRITE_LOCK = 0x6D756C7469686965

#: SQLite connections kept open for reuse (more are opened when the threads need them).
SQLITE_POOL_SIZE = 40

_READ_ONLY = "multihier_read_only"  # the execution option of a connection of reading()

metadata = sa.MetaData()

#: The type of ids: 64-bit, BIGINT (a key: BIGSERIAL) on PostgreSQL; INTEGER on SQLite, which
#: is 64-bit there and makes a primary key the table's rowid.
Id = sa.BigInteger().with_variant(sa.Integer(), "sqlite")

schema_version = sa.Table(
    "schema_version",
    metadata,
    sa.Column("version", sa.Integer, primary_key=True, autoincrement=False),
    sa.Column("applied", sa.DateTime(timezone=True), nullable=False),
)

people = sa.Table(
    "people",
    metadata,
    sa.Column("id", Id, primary_key=True),
    sa.Column("name", sa.String(MAX_NAME), nullable=False, unique=True),
    sa.Column("admin", sa.Boolean, nullable=False, default=False),
    sa.Column("token_hash", sa.String(64), nullable=False, unique=True),
    sa.Column("created", sa.DateTime(timezone=True), nullable=False),
)

worlds = sa.Table(
    "worlds",
    metadata,
    sa.Column("id", Id, primary_key=True),
    sa.Column("name", sa.String(MAX_NAME), nullable=False, unique=True),
    sa.Column("text", sa.Text, nullable=False),
    sa.Column("created_by", Id, sa.ForeignKey("people.id"), nullable=True),
    sa.Column("created", sa.DateTime(timezone=True), nullable=False),
)

hierarchies = sa.Table(
    "hierarchies",
    metadata,
    sa.Column("id", Id, primary_key=True),
    sa.Column("owner_id", Id, sa.ForeignKey("people.id"), nullable=False),
    sa.Column("world_id", Id, sa.ForeignKey("worlds.id"), nullable=False),
    sa.Column("name", sa.String(MAX_NAME), nullable=False),
    # The hierarchy as a world file writes it (name, kind, owner, ground_labels, levels), JSON.
    sa.Column("spec", sa.Text, nullable=False),
    sa.Column("created", sa.DateTime(timezone=True), nullable=False),
    sa.UniqueConstraint("owner_id", "name"),
)

sessions = sa.Table(
    "sessions",
    metadata,
    sa.Column("id", Id, primary_key=True),
    sa.Column("owner_id", Id, sa.ForeignKey("people.id"), nullable=False),
    sa.Column("world_name", sa.String(MAX_NAME), nullable=False),
    # The world the session plans in, as world file text, copied at the start: a session
    # does not change when its world or hierarchy is changed or deleted afterwards.
    sa.Column("world_text", sa.Text, nullable=False),
    sa.Column("hierarchy_id", Id, nullable=True),
    sa.Column("state", sa.Text, nullable=False),
    sa.Column("steps", sa.Integer, nullable=False),
    sa.Column("created", sa.DateTime(timezone=True), nullable=False),
    sa.Column("updated", sa.DateTime(timezone=True), nullable=False),
)

session_steps = sa.Table(
    "session_steps",
    metadata,
    sa.Column("session_id", Id, sa.ForeignKey("sessions.id"), primary_key=True),
    sa.Column("seq", sa.Integer, primary_key=True, autoincrement=False),
    sa.Column("command", sa.Text, nullable=False),
    sa.Column("ok", sa.Boolean, nullable=False),
    sa.Column("reply", sa.Text, nullable=False),
    sa.Column("created", sa.DateTime(timezone=True), nullable=False),
)

_V1_TABLES = (schema_version, people, worlds, hierarchies, sessions, session_steps)
_owner_index = sa.Index("ix_sessions_owner", sessions.c.owner_id)
_hierarchy_owner_index = sa.Index("ix_hierarchies_owner", hierarchies.c.owner_id)


def _v1(conn: Connection) -> None:
    """Version 1: people, worlds, hierarchies, sessions and their steps (no indexes)."""
    for table in _V1_TABLES:
        conn.execute(sa.schema.CreateTable(table))


def _v2(conn: Connection) -> None:
    """Version 2: indexes on the owner of sessions and hierarchies."""
    _owner_index.create(conn)
    _hierarchy_owner_index.create(conn)


#: The id columns of each table (version 3 makes them 64-bit on PostgreSQL).
_ID_COLUMNS: dict[str, tuple[str, ...]] = {
    people.name: ("id",),
    worlds.name: ("id", "created_by"),
    hierarchies.name: ("id", "owner_id", "world_id"),
    sessions.name: ("id", "owner_id", "hierarchy_id"),
    session_steps.name: ("session_id",),
}


def _v3(conn: Connection) -> None:
    """Version 3: ids are 64-bit on PostgreSQL, as :data:`MAX_ID` says (versions 1 and 2 made
    them 32-bit INTEGER there, with 32-bit sequences); nothing changes on SQLite, whose
    INTEGER is 64-bit already."""
    if conn.dialect.name != "postgresql":
        return
    for table, columns in _ID_COLUMNS.items():
        changes = ", ".join(f"ALTER COLUMN {c} TYPE BIGINT" for c in columns)
        conn.exec_driver_sql(f"ALTER TABLE {table} {changes}")
        if "id" in columns:
            sequence = conn.execute(sa.select(sa.func.pg_get_serial_sequence(table, "id")))
            name = sequence.scalar()
            if name is not None:
                conn.exec_driver_sql(f"ALTER SEQUENCE {name} AS BIGINT")


Migration = Callable[[Connection], None]

#: The schema versions, in order: ``MIGRATIONS[k]`` makes version ``k + 1``.
MIGRATIONS: tuple[Migration, ...] = (_v1, _v2, _v3)

#: The schema version this code reads and writes.
LATEST = len(MIGRATIONS)


def now() -> datetime:
    """The current time, UTC."""
    return datetime.now(UTC)


def make_engine(url: str) -> Engine:
    """An engine for ``url``: on PostgreSQL (and any other server), pooled connections checked
    before use; on SQLite, connections usable from any thread, a busy timeout, foreign keys on,
    WAL mode for a file, and every transaction begun with ``BEGIN IMMEDIATE`` (``BEGIN
    DEFERRED`` for :func:`reading`)."""
    parsed = sa.make_url(url)
    if parsed.get_backend_name() != "sqlite":
        engine = sa.create_engine(url, pool_pre_ping=True)
        if parsed.get_backend_name() == "postgresql":
            sa.event.listen(engine, "before_cursor_execute", _refuse_nul)
        return engine
    kwargs: dict[str, Any] = {
        "connect_args": {"check_same_thread": False, "timeout": SQLITE_BUSY_TIMEOUT}
    }
    memory = parsed.database in (None, "", ":memory:")
    if memory:
        kwargs["poolclass"] = StaticPool
    else:  # as many connections as the server's threads (opening one is cheap)
        kwargs["pool_size"] = SQLITE_POOL_SIZE
        kwargs["max_overflow"] = -1
    engine = sa.create_engine(url, **kwargs)

    @sa.event.listens_for(engine, "connect")
    def _connect(dbapi_conn: Any, _record: Any) -> None:
        # Let SQLAlchemy, not the driver, begin transactions, so that they can be IMMEDIATE.
        dbapi_conn.isolation_level = None
        cursor = dbapi_conn.cursor()
        cursor.execute("PRAGMA foreign_keys=ON")
        if not memory:
            cursor.execute("PRAGMA journal_mode=WAL")
            cursor.execute("PRAGMA synchronous=FULL")
        cursor.close()

    @sa.event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        read_only = conn.get_execution_options().get(_READ_ONLY, False)
        conn.exec_driver_sql("BEGIN DEFERRED" if read_only else "BEGIN IMMEDIATE")

    return engine


def _refuse_nul(
    _conn: Connection,
    _cursor: Any,
    _statement: str,
    parameters: Any,
    _context: Any,
    executemany: bool,
) -> None:
    """Raise :class:`InvalidError` (422) naming the parameter when a text parameter of a
    statement holds a NUL character, which PostgreSQL's text cannot (SQLite's can)."""
    rows = parameters if executemany else [parameters]
    for row in rows:
        items: Any = row.items() if isinstance(row, Mapping) else enumerate(row or ())
        for key, value in items:
            if isinstance(value, str) and "\x00" in value:
                name = re.sub(r"_\d+$", "", str(key))
                raise InvalidError(f"the {name} holds a NUL character (\\x00): it cannot be stored")


def current_version(conn: Connection) -> int:
    """The schema version of the database (0 for an empty one)."""
    if not sa.inspect(conn).has_table(schema_version.name):
        return 0
    found = conn.execute(sa.select(sa.func.max(schema_version.c.version))).scalar()
    return int(found or 0)


def migrate(engine: Engine, upto: int = LATEST) -> int:
    """Apply every migration above the database's version up to ``upto``; returns the
    version the database is at afterwards. Each version is applied in its own transaction."""
    while True:
        with transaction(engine) as conn:  # one migrating process at a time
            version = current_version(conn)
            if version >= upto:
                return version
            MIGRATIONS[version](conn)
            conn.execute(sa.insert(schema_version).values(version=version + 1, applied=now()))


@contextmanager
def transaction(engine: Engine) -> Iterator[Connection]:
    """A connection in one transaction, committed when the block ends, rolled back when it
    raises; it holds the write lock from its start (SQLite's, or on PostgreSQL the advisory
    lock :data:`PG_WRITE_LOCK`), so writers run one after another."""
    with engine.begin() as conn:
        if conn.dialect.name == "postgresql":
            conn.execute(sa.select(sa.func.pg_advisory_xact_lock(PG_WRITE_LOCK)))
        yield conn


@contextmanager
def reading(engine: Engine) -> Iterator[Connection]:
    """A connection in one transaction that only reads: one snapshot of the database (it
    takes no write lock, so it neither waits for writers nor holds them up)."""
    with engine.connect() as conn:
        options: dict[str, Any] = {_READ_ONLY: True}
        if conn.dialect.name == "postgresql":
            options.update(isolation_level="REPEATABLE READ", postgresql_readonly=True)
        reader = conn.execution_options(**options)
        with reader.begin():
            yield reader


__all__ = [
    "DEFAULT_DB",
    "LATEST",
    "MAX_ID",
    "MAX_NAME",
    "MIGRATIONS",
    "PG_WRITE_LOCK",
    "current_version",
    "hierarchies",
    "make_engine",
    "metadata",
    "migrate",
    "now",
    "people",
    "reading",
    "schema_version",
    "session_steps",
    "sessions",
    "transaction",
    "worlds",
]
