"""Fast Downward's translator in a pool of persistent worker processes.

In one process the translator holds the interpreter lock and runs under a global lock
(:mod:`.fd_inprocess`): concurrent translations take turns on one core. A
:class:`TranslatorPool` instead keeps up to ``size`` worker processes
(:mod:`.translator_worker`), each of which has imported the translator once, and hands each
translation to an idle one over a JSON-lines pipe. Translations then run in parallel, and
they can be interrupted: a call that exceeds its timeout kills its worker (a fresh one is
started when next needed) and answers as a timeout.

A worker found dead before a call is replaced silently; one that dies during a call is
replaced too, and that call answers the driver's critical error code (30) with a message
naming the worker and how it ended. No call waits past its timeout.

Measured on 2 cores (docs/benchmarks.md): a trivial task costs about the same through the
pool as in process once the workers are up; a worker's start-up (an interpreter and the
translator's import) is about 0.15 s, which is why the command line keeps the in-process
path and the service turns the pool on at start-up.
"""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from multihier.planning.planners.fd_inprocess import TRANSLATE_CRITICAL_ERROR, TranslateOutcome
from multihier.planning.planners.result import PlannerError

WORKER_MODULE = "multihier.planning.planners.translator_worker"

_EXIT_WAIT = 1.0  # seconds a closed worker may take to end before it is killed


class _WorkerDiedError(Exception):
    """A worker ended, or its pipe broke, before it answered."""


class _Worker:
    """One worker process and what it has written that is not read yet."""

    def __init__(self, command: Sequence[str]) -> None:
        self.process = subprocess.Popen(
            list(command),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=None,
            start_new_session=True,  # a signal to the server's group does not reach it
        )
        self.ready = False
        self._buffer = bytearray()
        self._lock = threading.Lock()

    @property
    def pid(self) -> int:
        """Return the worker's process id."""
        return self.process.pid

    def alive(self) -> bool:
        """Return whether the worker process is still running."""
        return self.process.poll() is None

    def send(self, message: dict[str, Any]) -> None:
        """Write ``message`` as one line to the worker; raises _WorkerDiedError when its
        input is closed."""
        stdin = self.process.stdin
        assert stdin is not None
        try:
            stdin.write(json.dumps(message).encode("utf-8") + b"\n")
            stdin.flush()
        except (BrokenPipeError, ValueError, OSError) as error:
            raise _WorkerDiedError(f"its input is closed ({error})") from error

    def receive(self, deadline: float | None) -> dict[str, Any] | None:
        """Return the worker's next line as a JSON object, or None when ``deadline``
        (``perf_counter`` time) passes first; raises _WorkerDiedError at the end of its output."""
        stdout = self.process.stdout
        assert stdout is not None
        descriptor = stdout.fileno()
        with selectors.DefaultSelector() as selector:
            selector.register(descriptor, selectors.EVENT_READ)
            while b"\n" not in self._buffer:
                wait = None if deadline is None else deadline - time.perf_counter()
                if wait is not None and wait <= 0:
                    return None
                if not selector.select(wait):
                    continue
                chunk = os.read(descriptor, 1 << 16)
                if not chunk:
                    raise _WorkerDiedError(self.ending())
                self._buffer += chunk
        line, _, rest = self._buffer.partition(b"\n")
        self._buffer = bytearray(rest)
        try:
            message = json.loads(line)
        except ValueError as error:
            raise _WorkerDiedError(f"it wrote a line that is not JSON ({error})") from error
        if not isinstance(message, dict):
            raise _WorkerDiedError("it wrote a line that is not a JSON object")
        return message

    def ending(self) -> str:
        """Return how the worker ended, waiting for it briefly (for a message)."""
        try:
            code = self.process.wait(timeout=_EXIT_WAIT)
        except subprocess.TimeoutExpired:
            return "its output ended"
        if code < 0:
            return f"killed by signal {-code}"
        return f"exit code {code}"

    def signal_kill(self) -> None:
        """Send SIGKILL to the worker's process group, unless the worker is reaped already
        (its id could then be another process's)."""
        with self._lock:
            if self.process.returncode is None:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(self.process.pid, signal.SIGKILL)

    def kill(self) -> None:
        """Kill the worker's process group, reap the worker and close its pipes."""
        self.signal_kill()
        self.process.wait()
        self._close_pipes()

    def close(self) -> None:
        """End the worker: close its input (it ends there), kill it if it lingers."""
        stdin = self.process.stdin
        if stdin is not None:
            with contextlib.suppress(OSError):
                stdin.close()
        try:
            self.process.wait(timeout=_EXIT_WAIT)
        except subprocess.TimeoutExpired:
            self.kill()
            return
        self._close_pipes()

    def _close_pipes(self) -> None:
        for pipe in (self.process.stdin, self.process.stdout):
            if pipe is not None:
                with contextlib.suppress(OSError):
                    pipe.close()


class TranslatorPool:
    """Up to ``size`` persistent translator workers (``os.cpu_count()`` by default) for the
    translator of the build folder ``bin_folder``; thread-safe.

    Workers start when first needed (or at :meth:`start`). ``command`` replaces the worker's
    command line (it must speak the protocol of :mod:`.translator_worker`).
    """

    def __init__(
        self,
        bin_folder: Path,
        size: int | None = None,
        *,
        command: Sequence[str] | None = None,
    ) -> None:
        wanted = (os.cpu_count() or 1) if size is None else size
        if wanted < 1:
            raise PlannerError(f"a translator pool needs at least one worker, not {wanted}")
        self.bin_folder = bin_folder
        self.size = wanted
        self.command = (
            list(command)
            if command is not None
            else [sys.executable, "-m", WORKER_MODULE, str(bin_folder)]
        )
        self.started = 0  # workers started so far (replacements included)
        self._slots = threading.BoundedSemaphore(wanted)
        self._lock = threading.Lock()
        self._idle: list[_Worker] = []
        self._busy: set[_Worker] = set()
        self._closed = False

    @property
    def closed(self) -> bool:
        """Return whether the pool has been shut down."""
        return self._closed

    def pids(self) -> list[int]:
        """Return the process ids of the pool's workers now running, idle or busy."""
        with self._lock:
            return sorted(w.pid for w in [*self._idle, *self._busy] if w.alive())

    def start(self) -> None:
        """Start every worker now (without waiting for them), so that the first calls do not
        wait for a worker's start-up."""
        with self._lock:
            self._check_open()
            while len(self._idle) + len(self._busy) < self.size:
                self._idle.append(self._spawn())

    def translate(
        self,
        domain: Path,
        problem: Path,
        sas_file: Path,
        options: Sequence[str] = (),
        *,
        timeout: float | None = None,
    ) -> TranslateOutcome | None:
        """Translate ``domain`` and ``problem`` into ``sas_file`` in a worker.

        Returns the outcome with the driver's exit code (30, with a message, when the worker
        died), or None when ``timeout`` seconds passed first (waiting for a free worker, or
        translating: that worker is killed). Raises ImportError when a worker cannot import
        the translator, PlannerError when the pool is shut down.
        """
        start = time.perf_counter()
        deadline = None if timeout is None else start + max(timeout, 0.0)
        if not self._slots.acquire(timeout=-1 if timeout is None else max(timeout, 0.0)):
            return None
        try:
            worker = self._take()
            try:
                answer = self._call(worker, domain, problem, sas_file, options, deadline=deadline)
            except _WorkerDiedError as died:
                self._discard(worker, kill=True)
                message = f"translator worker {worker.pid} died: {died}"
                return TranslateOutcome(
                    TRANSLATE_CRITICAL_ERROR, "", message, time.perf_counter() - start
                )
            except BaseException:
                self._discard(worker, kill=True)
                raise
            if answer is None:
                self._discard(worker, kill=True)
                return None
            self._give_back(worker)
            return TranslateOutcome(
                int(answer["returncode"]),
                str(answer.get("stdout", "")),
                str(answer.get("stderr", "")),
                time.perf_counter() - start,
            )
        finally:
            self._slots.release()

    def close(self) -> None:
        """Shut the pool down: idle workers end, busy ones are killed (their calls answer
        the critical error code); later calls raise PlannerError."""
        with self._lock:
            self._closed = True
            idle, busy = self._idle, list(self._busy)
            self._idle = []
        for worker in busy:
            worker.signal_kill()  # its caller sees the end of its output, and reaps it
        for worker in idle:
            worker.close()

    def __enter__(self) -> TranslatorPool:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    # -- workers ---------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise PlannerError("the translator pool is shut down")

    def _spawn(self) -> _Worker:
        self.started += 1
        return _Worker(self.command)

    def _take(self) -> _Worker:
        """Return an idle live worker, else a new one, marked busy (the caller holds a
        slot, so the pool never runs more than ``size``)."""
        dead: list[_Worker] = []
        with self._lock:
            self._check_open()
            worker = None
            while self._idle:
                candidate = self._idle.pop()
                if candidate.alive():
                    worker = candidate
                    break
                dead.append(candidate)
            if worker is None:
                worker = self._spawn()
            self._busy.add(worker)
        for gone in dead:
            gone.kill()
        return worker

    def _give_back(self, worker: _Worker) -> None:
        with self._lock:
            self._busy.discard(worker)
            if not self._closed:
                self._idle.append(worker)
                return
        worker.close()

    def _discard(self, worker: _Worker, *, kill: bool) -> None:
        with self._lock:
            self._busy.discard(worker)
        if kill:
            worker.kill()
        else:
            worker.close()

    def _call(
        self,
        worker: _Worker,
        domain: Path,
        problem: Path,
        sas_file: Path,
        options: Sequence[str],
        *,
        deadline: float | None,
    ) -> dict[str, Any] | None:
        """Return the worker's answer to one translation, None past ``deadline``."""
        if not worker.ready:
            hello = worker.receive(deadline)
            if hello is None:
                return None
            if not hello.get("ready"):
                raise ImportError(str(hello.get("error", "the translator cannot be imported")))
            worker.ready = True
        worker.send(
            {
                "domain": str(Path(domain).absolute()),
                "problem": str(Path(problem).absolute()),
                "sas_file": str(Path(sas_file).absolute()),
                "options": [str(option) for option in options],
            }
        )
        answer = worker.receive(deadline)
        if answer is not None and not isinstance(answer.get("returncode"), int):
            raise _WorkerDiedError("it answered without an exit code")
        return answer


__all__ = ["WORKER_MODULE", "TranslatorPool"]
