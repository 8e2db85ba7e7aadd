"""The planning service under load: 20 concurrent sessions over loopback (docs/service.md).

Starts a real server process (``multihier serve --db sqlite:///<tmp> --port <free>``) on
loopback, makes an admin (as ``multihier user add`` does), uploads the shipped worlds (office,
wheelchair), makes one person per client, then runs the clients at once, each in a thread of
its own with an ``httpx.Client``: a session of ``--steps`` steps (10 by default: the goal and
nine operations) on a shipped world, the goals varied across clients (:data:`SCRIPTS`: the
paper's two conversations and eight more), with no pause between steps.

Every client checks that each reply is its own: status 201/200, step numbers consecutive from
1, the command it sent, its goal's words in the report (``Goal: <goal>``); then that its
history holds every step in order, that its list of sessions is its one session, and that
reading another client's session (and its history) is 404.

Prints a table per operation kind (the command word; ``start`` is ``POST /sessions``, then
``history``, ``list`` and ``foreign``, the 404 reads) and overall: count, errors (a wrong
status, or a reply that fails a check), median, p95 and max latency in seconds, and the
throughput of the concurrent phase (requests per second). ``--out FILE`` writes the same as
JSON. Target: p95 at most 1 s overall with 20 concurrent sessions.

    .venv/bin/python benchmarks/service_load.py --clients 20 --out out/service_load.json
    .venv/bin/python benchmarks/service_load.py --base http://127.0.0.1:8000 --token TOKEN
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx

from multihier.world import example_path

#: How long one request may take before the client gives up, in seconds.
REQUEST_TIMEOUT = 120.0


@dataclass(frozen=True, slots=True)
class Script:
    """One client's conversation: the world, the person of the world file, the goal's words
    and the operations after ``go to <goal>``."""

    world: str
    person: str
    goal: str
    operations: tuple[str, ...]

    def commands(self, steps: int) -> tuple[str, ...]:
        """The first ``steps`` commands, ``go to <goal>`` first (the script repeats ``show``
        when it is shorter)."""
        wanted = [f"go to {self.goal}", *self.operations]
        wanted += ["show"] * max(0, steps - len(wanted))
        return tuple(wanted[:steps])


SCRIPTS: tuple[Script, ...] = (
    # Sec. III-B: the mail clerk avoids the West Corridor and Room 2, then suggests the way.
    Script(
        "office",
        "employee",
        "Sam's Office",
        (
            "avoid West Corridor, Room 2",
            "via Hall, East Corridor, Sam's Office",
            "detail",
            "undo",
            "show",
            "table",
            "finish",
            "undo",
            "show",
        ),
    ),
    # Sec. IV: the wheelchair user goes to Room 9, another plan twice, Mary, not Door 11.
    Script(
        "wheelchair",
        "user",
        "Room 9",
        ("another", "another", "choose Mary", "avoid Door 11", "finish", "undo", "show", "table"),
    ),
    Script(
        "office",
        "employee",
        "Room 4",
        ("avoid West Corridor", "detail", "undo", "another", "show", "table", "accept", "finish"),
    ),
    Script(
        "wheelchair",
        "user",
        "Room 12",
        ("another", "detail", "undo", "avoid Corridor 1", "show", "table", "accept", "finish"),
    ),
    Script(
        "office",
        "employee",
        "Room 1",
        ("avoid East Corridor", "detail", "another", "undo", "show", "table", "accept", "finish"),
    ),
    Script(
        "wheelchair",
        "user",
        "Room 15",
        ("another", "avoid Door 11", "detail", "undo", "table", "show", "accept", "finish"),
    ),
    Script(
        "office",
        "employee",
        "Room 3",
        (
            "table",
            "avoid West",
            "via Hall, East Corridor, Room 3",
            "detail",
            "undo",
            "show",
            "finish",
            "undo",
        ),
    ),
    Script(
        "wheelchair",
        "user",
        "Room 2",
        ("another", "another", "detail", "undo", "show", "table", "accept", "finish"),
    ),
    Script(
        "office",
        "employee",
        "West Corridor",
        ("another", "detail", "undo", "avoid Room 2", "show", "table", "finish", "undo"),
    ),
    Script(
        "wheelchair",
        "user",
        "Room 17",
        ("avoid Corridor 3", "another", "detail", "undo", "show", "table", "accept", "finish"),
    ),
)


def script_for(client: int) -> Script:
    """The script of client number ``client`` (the scripts in turn)."""
    return SCRIPTS[client % len(SCRIPTS)]


# -- the server ---------------------------------------------------------------------------------


def free_port() -> int:
    """A TCP port free on loopback now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def multihier_command() -> list[str]:
    """The command that runs the ``multihier`` command line of this environment."""
    beside = Path(sys.executable).with_name("multihier")
    if beside.is_file():
        return [str(beside)]
    found = shutil.which("multihier")
    if found is not None:
        return [found]
    return [sys.executable, "-c", "from multihier.cli import app; app()"]


def add_admin(db_url: str, name: str = "admin") -> str:
    """Make the admin ``name`` in the database ``db_url`` (created when needed), as
    ``multihier user add --admin`` does; returns the token."""
    from multihier.service import store
    from multihier.service.auth import add_person

    engine = store.make_engine(db_url)
    try:
        store.migrate(engine)
        with store.transaction(engine) as conn:
            _person, token = add_person(conn, name, admin=True)
    finally:
        engine.dispose()
    return token


@dataclass
class Server:
    """A running ``multihier serve`` process and its address."""

    process: subprocess.Popen[bytes]
    base: str
    db_url: str


def wait_until_up(base: str, process: subprocess.Popen[bytes], seconds: float = 60.0) -> None:
    """Return once the service at ``base`` answers; raises RuntimeError when the process ends
    or ``seconds`` pass first."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"the server ended with status {process.returncode}")
        try:
            httpx.get(f"{base}/openapi.json", timeout=1.0)
            return
        except httpx.TransportError:
            time.sleep(0.1)
    raise RuntimeError(f"the service at {base} did not start within {seconds:g} s")


def cpu_seconds(pid: int) -> float:
    """The CPU time, user and system, of process ``pid`` and its descendants so far (their
    ended children included)."""
    import psutil

    total = 0.0
    root = psutil.Process(pid)
    for p in [root, *root.children(recursive=True)]:
        try:
            t = p.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += t.user + t.system + t.children_user + t.children_system
    return total


@contextmanager
def serve(
    db_url: str, port: int | None = None, log: Path | None = None, workers: int = 1
) -> Iterator[Server]:
    """A ``multihier serve`` process over ``db_url`` on a free loopback port (``workers``
    server processes), stopped (SIGTERM, then SIGKILL) when the block ends."""
    port = free_port() if port is None else port
    command = [*multihier_command(), "serve", "--db", db_url, "--port", str(port)]
    command += ["--workers", str(workers), "--no-access-log"]
    out = subprocess.DEVNULL if log is None else log.open("ab")
    process = subprocess.Popen(command, stdout=out, stderr=out)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_until_up(base, process)
        yield Server(process, base, db_url)
    finally:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        if log is not None and not isinstance(out, int):
            out.close()


# -- the clients --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Sample:
    """One request: its kind, wall time in seconds and whether it was answered as expected."""

    kind: str
    seconds: float
    error: bool


@dataclass
class Client:
    """What one client did: its samples and every fault it saw (an empty list: none)."""

    index: int
    script: Script
    token: str = ""
    session: int | None = None
    samples: list[Sample] = field(default_factory=list)
    faults: list[str] = field(default_factory=list)
    ok_replies: int = 0


def _auth(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def _kind(command: str) -> str:
    return command.split(maxsplit=1)[0].lower() if command.strip() else "?"


class _Timed:
    """Requests of one client, each timed and recorded under a kind."""

    def __init__(self, client: Client, http: httpx.Client) -> None:
        self.client = client
        self.http = http

    def request(
        self, kind: str, method: str, path: str, expect: int, **kwargs: Any
    ) -> httpx.Response | None:
        start = time.perf_counter()
        try:
            r = self.http.request(method, path, headers=_auth(self.client.token), **kwargs)
        except httpx.HTTPError as error:
            self.client.samples.append(Sample(kind, time.perf_counter() - start, True))
            self.client.faults.append(f"{method} {path}: {type(error).__name__}: {error}")
            return None
        seconds = time.perf_counter() - start
        bad = r.status_code != expect
        self.client.samples.append(Sample(kind, seconds, bad))
        if bad:
            self.client.faults.append(
                f"{method} {path}: {r.status_code} (expected {expect}): {r.text[:200]}"
            )
            return None
        return r

    def check(self, condition: bool, fault: str) -> bool:
        """Record ``fault`` when ``condition`` is false (and mark the last sample an error)."""
        if not condition:
            self.client.faults.append(fault)
            if self.client.samples:
                last = self.client.samples[-1]
                self.client.samples[-1] = Sample(last.kind, last.seconds, True)
        return condition


def _check_reply(timed: _Timed, reply: dict[str, Any], step: int, command: str, goal: str) -> None:
    sid = timed.client.session
    where = f"session {sid} step {step}"
    timed.check(reply.get("step") == step, f"{where}: step {reply.get('step')!r}")
    timed.check(reply.get("command") == command, f"{where}: command {reply.get('command')!r}")
    if reply.get("ok") and reply.get("report") is not None:
        timed.client.ok_replies += 1
        timed.check(
            f"Goal: {goal} (" in str(reply.get("message")),
            f"{where}: the reply is not about {goal!r}: {str(reply.get('message'))[:80]!r}",
        )


def run_client(
    client: Client,
    base: str,
    steps: int,
    started: threading.Barrier,
    sessions: dict[int, int],
) -> None:
    """Play ``client``'s script on the service at ``base``; every fault lands in
    ``client.faults``. ``sessions`` maps each client's index to its session (filled by the
    clients before ``started`` lets them read one another's)."""
    script = client.script
    commands = script.commands(steps)
    with httpx.Client(base_url=base, timeout=REQUEST_TIMEOUT) as http:
        timed = _Timed(client, http)
        body = {"world": script.world, "person": script.person, "goal": script.goal}
        r = timed.request("start", "POST", "/sessions", 201, json=body)
        if r is not None:
            data = r.json()
            client.session = int(data["id"])
            sessions[client.index] = client.session
            _check_reply(timed, data["reply"], 1, commands[0], script.goal)
        try:
            started.wait(timeout=REQUEST_TIMEOUT)
        except threading.BrokenBarrierError:
            client.faults.append("the other clients did not start")
        if client.session is None:
            return
        sid = client.session
        for step, command in enumerate(commands[1:], start=2):
            r = timed.request(
                _kind(command), "POST", f"/sessions/{sid}/operations", 200, json={"text": command}
            )
            if r is not None:
                _check_reply(timed, r.json(), step, command, script.goal)
        r = timed.request("history", "GET", f"/sessions/{sid}/history", 200)
        if r is not None:
            got = r.json()["steps"]
            timed.check(
                [s["step"] for s in got] == list(range(1, len(commands) + 1)),
                f"session {sid}: history steps {[s['step'] for s in got]}",
            )
            timed.check(
                [s["command"] for s in got] == list(commands),
                f"session {sid}: history commands {[s['command'] for s in got]}",
            )
        r = timed.request("list", "GET", "/sessions", 200)
        if r is not None:
            ids = [s["id"] for s in r.json()]
            timed.check(ids == [sid], f"client {client.index}: its sessions are {ids}")
        others = sorted(s for i, s in sessions.items() if i != client.index)
        if others:
            other = others[client.index % len(others)]
            timed.request("foreign", "GET", f"/sessions/{other}", 404)
            timed.request("foreign", "GET", f"/sessions/{other}/history", 404)


def setup(base: str, admin: str, clients: int) -> list[Client]:
    """Upload the shipped worlds and make one person per client; returns the clients."""
    with httpx.Client(base_url=base, timeout=REQUEST_TIMEOUT, headers=_auth(admin)) as http:
        for name in ("office", "wheelchair"):
            text = example_path(name).read_text(encoding="utf-8")
            r = http.post("/worlds", content=text, headers={"Content-Type": "application/yaml"})
            if r.status_code not in (201, 409):
                raise RuntimeError(f"uploading {name}: {r.status_code} {r.text[:200]}")
        out = []
        for i in range(clients):
            r = http.post("/people", json={"name": f"load-{i:02d}-{os.getpid()}"})
            if r.status_code != 201:
                raise RuntimeError(f"making person {i}: {r.status_code} {r.text[:200]}")
            out.append(Client(i, script_for(i), token=str(r.json()["token"])))
    return out


def run_load(base: str, admin: str, clients: int = 20, steps: int = 10) -> dict[str, Any]:
    """Run ``clients`` concurrent sessions of ``steps`` steps on the service at ``base``
    (``admin``: an admin's token); returns the summary (:func:`summarise`) with every fault
    under ``faults`` and each client's session under ``sessions``."""
    people = setup(base, admin, clients)
    started = threading.Barrier(clients)
    sessions: dict[int, int] = {}
    threads = [
        threading.Thread(target=run_client, args=(c, base, steps, started, sessions))
        for c in people
    ]
    begin = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.perf_counter() - begin
    summary = summarise([s for c in people for s in c.samples], wall)
    summary["clients"] = clients
    summary["steps"] = steps
    summary["ok_replies"] = sum(c.ok_replies for c in people)
    summary["faults"] = [f"client {c.index}: {f}" for c in people for f in c.faults]
    summary["sessions"] = {
        str(c.index): {"session": c.session, "world": c.script.world, "goal": c.script.goal}
        for c in people
    }
    return summary


# -- figures ------------------------------------------------------------------------------------


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q`` quantile (0..1) of ``values``, nearest rank."""
    ordered = sorted(values)
    rank = max(1, math.ceil(q * len(ordered)))
    return ordered[rank - 1]


def _figures(samples: Sequence[Sample]) -> dict[str, Any]:
    times = [s.seconds for s in samples]
    return {
        "count": len(samples),
        "errors": sum(s.error for s in samples),
        "median": statistics.median(times),
        "p95": percentile(times, 0.95),
        "max": max(times),
    }


def summarise(samples: Sequence[Sample], wall: float) -> dict[str, Any]:
    """Count, errors, median, p95 and max latency per kind and overall, and the throughput
    (requests per second over ``wall`` seconds)."""
    kinds: dict[str, list[Sample]] = defaultdict(list)
    for s in samples:
        kinds[s.kind].append(s)
    return {
        "kinds": {k: _figures(v) for k, v in sorted(kinds.items())},
        "overall": _figures(samples) if samples else {"count": 0, "errors": 0},
        "wall_seconds": wall,
        "throughput": len(samples) / wall if wall > 0 else 0.0,
    }


def table(summary: dict[str, Any]) -> str:
    """The summary as a text table."""
    head = f"{'kind':<10} {'count':>6} {'errors':>6} {'median':>8} {'p95':>8} {'max':>8}"
    lines = [head, "-" * len(head)]
    rows = [*summary["kinds"].items(), ("overall", summary["overall"])]
    for kind, f in rows:
        if not f["count"]:
            continue
        lines.append(
            f"{kind:<10} {f['count']:>6} {f['errors']:>6} {f['median']:>8.3f} "
            f"{f['p95']:>8.3f} {f['max']:>8.3f}"
        )
    lines.append(
        f"{summary['clients']} clients x {summary['steps']} steps in "
        f"{summary['wall_seconds']:.1f} s: {summary['throughput']:.1f} requests/s; "
        f"{len(summary['faults'])} fault(s)"
    )
    if "server_cpu_seconds" in summary:
        lines.append(
            f"server CPU {summary['server_cpu_seconds']:.1f} s "
            f"({summary.get('workers', 1)} worker process(es))"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns 0 when no client saw a fault."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clients", type=int, default=20)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--out", type=Path, help="write the figures as JSON to this file")
    parser.add_argument("--log", type=Path, help="append the server's output to this file")
    parser.add_argument("--workers", type=int, default=1, help="server processes (serve --workers)")
    parser.add_argument(
        "--base", help="load the service running at this address instead of starting one"
    )
    parser.add_argument("--token", help="an admin's token of the service at --base")
    args = parser.parse_args(argv)
    if args.base is not None:
        if not args.token:
            parser.error("--base needs --token (an admin's)")
        summary = run_load(args.base, args.token, args.clients, args.steps)
    else:
        with tempfile.TemporaryDirectory(prefix="multihier-load-") as folder:
            db_url = f"sqlite:///{Path(folder) / 'service.db'}"
            admin = add_admin(db_url)
            with serve(db_url, log=args.log, workers=args.workers) as server:
                before = cpu_seconds(server.process.pid)
                summary = run_load(server.base, admin, args.clients, args.steps)
                summary["server_cpu_seconds"] = cpu_seconds(server.process.pid) - before
            summary["workers"] = args.workers
    summary["machine"] = {
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
        "platform": platform.platform(),
    }
    print(table(summary))
    for fault in summary["faults"][:20]:
        print("fault:", fault)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return 0 if not summary["faults"] else 1


if __name__ == "__main__":
    sys.exit(main())
