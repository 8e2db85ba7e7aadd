"""A throwaway PostgreSQL cluster for tests: pytest fixtures and the class behind them.

:func:`pg_cluster` (one per test run) runs ``initdb`` with trust authentication in a temporary
folder and starts the server with ``pg_ctl start -w`` on a free loopback port; it is stopped
and the folder removed at the end. :func:`pg_url` makes a fresh database in it for one test
(``createdb``) and yields its SQLAlchemy URL, ``postgresql+psycopg://postgres@127.0.0.1:PORT/db``.
Both skip the test, saying what to install, when no ``initdb`` is found or the ``psycopg``
driver cannot be imported. PostgreSQL refuses to run as root: a root process runs the server
binaries as the ``postgres`` system user.

A test module uses them by importing them: ``from pg_server import pg_cluster, pg_url``.
"""

from __future__ import annotations

import glob
import importlib.util
import itertools
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

#: Where Debian-like systems keep the server binaries of each version.
_VERSIONED_BINS = "/usr/lib/postgresql/*/bin"

#: The system user that runs the server when the tests run as root.
SERVER_USER = "postgres"

#: The role the URLs connect as (made by ``initdb -U``; trust authentication, no password).
ROLE = "postgres"


def find_bin_dir() -> Path | None:
    """The folder of the PostgreSQL server binaries (``initdb``, ``pg_ctl``, ``createdb``):
    that of ``initdb`` on the PATH, else the newest of ``/usr/lib/postgresql/*/bin``; None
    when there is none."""
    found = shutil.which("initdb")
    if found is not None:
        return Path(found).resolve().parent
    candidates = [Path(p) for p in glob.glob(_VERSIONED_BINS) if (Path(p) / "initdb").exists()]
    if not candidates:
        return None

    def version(path: Path) -> tuple[int, ...]:
        digits = path.parent.name.split(".")
        return tuple(int(d) for d in digits if d.isdigit())

    return max(candidates, key=version)


def missing() -> str | None:
    """Why no cluster can be run here, as what to install; None when one can."""
    if importlib.util.find_spec("psycopg") is None:
        return "the PostgreSQL driver is not installed: pip install 'psycopg[binary]'"
    if find_bin_dir() is None:
        return "no PostgreSQL server binaries (initdb): install PostgreSQL, e.g. postgresql-15"
    if os.geteuid() == 0:
        try:
            pwd.getpwnam(SERVER_USER)
        except KeyError:
            return f"running as root and no {SERVER_USER!r} system user to run the server as"
    return None


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on just now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


class PgCluster:
    """A PostgreSQL cluster in a temporary folder, serving on ``127.0.0.1:port``."""

    def __init__(self, bin_dir: Path) -> None:
        self.bin_dir = bin_dir
        self.root = Path(tempfile.mkdtemp(prefix="multihier-pg-"))
        self.data = self.root / "data"
        self.log = self.root / "server.log"
        self.port = 0
        self._names = itertools.count(1)
        self._as_user: list[str] = []
        if os.geteuid() == 0:  # initdb and postgres refuse to run as root
            user = pwd.getpwnam(SERVER_USER)
            os.chown(self.root, user.pw_uid, user.pw_gid)
            self._as_user = ["runuser", "-u", SERVER_USER, "--"]

    def _run(self, tool: str, *args: str) -> None:
        command = [*self._as_user, str(self.bin_dir / tool), *args]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            log = self.log.read_text(errors="replace") if self.log.exists() else ""
            raise RuntimeError(
                f"{tool} failed ({done.returncode}): {done.stderr.strip()}\n{log[-2000:]}"
            )

    def start(self, attempts: int = 5) -> None:
        """Make the cluster (trust authentication, role :data:`ROLE`) and start the server on a
        free loopback port; raises RuntimeError when it cannot."""
        self._run(
            "initdb",
            "-D",
            str(self.data),
            "-U",
            ROLE,
            "--auth=trust",
            "--encoding=UTF8",
            "--locale=C",
            "--no-sync",
        )
        for attempt in range(attempts):  # another process may take the port meanwhile
            self.port = free_port()
            options = (
                f"-c listen_addresses=127.0.0.1 -c port={self.port}"
                f" -c unix_socket_directories={self.root}"
                " -c fsync=off -c synchronous_commit=off -c full_page_writes=off"
            )
            try:
                self._run(
                    "pg_ctl",
                    "start",
                    "-w",
                    "-t",
                    "60",
                    "-D",
                    str(self.data),
                    "-l",
                    str(self.log),
                    "-o",
                    options,
                )
                return
            except RuntimeError:
                if attempt == attempts - 1:
                    raise

    def url(self, database: str) -> str:
        """The SQLAlchemy URL of ``database`` in this cluster."""
        return f"postgresql+psycopg://{ROLE}@127.0.0.1:{self.port}/{database}"

    def create_database(self) -> str:
        """Make a fresh, empty database; returns its name."""
        name = f"multihier_{next(self._names)}"
        self._run("createdb", "-h", "127.0.0.1", "-p", str(self.port), "-U", ROLE, name)
        return name

    def drop_database(self, name: str) -> None:
        """Drop the database ``name``, closing the connections still open to it."""
        import psycopg

        with psycopg.connect(
            f"host=127.0.0.1 port={self.port} user={ROLE} dbname=postgres", autocommit=True
        ) as conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')

    def stop(self) -> None:
        """Stop the server (when it runs) and remove the cluster's folder."""
        if (self.data / "postmaster.pid").exists():
            self._run("pg_ctl", "stop", "-w", "-m", "immediate", "-D", str(self.data))
        shutil.rmtree(self.root, ignore_errors=True)


@pytest.fixture(scope="session")
def pg_cluster() -> Iterator[PgCluster]:
    """A running throwaway cluster for the whole test run (the test is skipped, saying what
    to install, when PostgreSQL or its driver is missing)."""
    reason = missing()
    if reason is not None:
        pytest.skip(reason)
    bin_dir = find_bin_dir()
    assert bin_dir is not None
    cluster = PgCluster(bin_dir)
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()


@pytest.fixture
def pg_url(pg_cluster: PgCluster) -> Iterator[str]:
    """The SQLAlchemy URL of a fresh, empty database, dropped after the test."""
    name = pg_cluster.create_database()
    yield pg_cluster.url(name)
    pg_cluster.drop_database(name)
