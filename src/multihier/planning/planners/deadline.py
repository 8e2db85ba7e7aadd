"""Running pure-Python work in a thread with a wall-clock deadline.

An in-process planner (pyperplan) cannot be killed like a process. The work runs in a
worker thread; when the deadline passes, the thread is stopped by raising an exception in it
(``PyThreadState_SetAsyncExc``), which interrupts pure-Python code at its next bytecode, and
the call waits briefly for the thread to end. The exception derives from BaseException, so
``except Exception`` blocks inside the work do not swallow it.
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar("T")

_STOP_GRACE = 0.5  # seconds to wait for the stopped thread to unwind


class _Stop(BaseException):
    """Raised inside the worker thread when its deadline has passed."""


@dataclass(frozen=True)
class Finished(Generic[T]):
    """The work returned ``value``."""

    value: T


@dataclass(frozen=True)
class Failed:
    """The work raised ``error``."""

    error: Exception


@dataclass(frozen=True)
class Stopped:
    """The deadline passed; ``alive`` tells whether the thread was still unwinding."""

    alive: bool


class _Worker(threading.Thread, Generic[T]):
    def __init__(self, work: Callable[[], T], name: str) -> None:
        super().__init__(name=name, daemon=True)
        self._work = work
        self.lock = threading.Lock()
        self.outcome: Finished[T] | Failed | None = None

    def run(self) -> None:
        try:
            outcome: Finished[T] | Failed
            try:
                outcome = Finished(self._work())
            except Exception as error:
                outcome = Failed(error)
            # The lock makes "finished" and "stopped" exclusive: the caller decides to stop
            # the thread only while holding it and seeing no outcome.
            with self.lock:
                self.outcome = outcome
        except _Stop:
            pass


def run_with_deadline(
    work: Callable[[], T], timeout: float, name: str = "multihier-worker"
) -> Finished[T] | Failed | Stopped:
    """Run ``work()`` in a thread for at most ``timeout`` seconds.

    Returns Finished with its value, Failed with the exception it raised, or Stopped when
    the deadline passed (the thread has then been interrupted).
    """
    worker = _Worker(work, name)
    worker.start()
    try:
        worker.join(max(timeout, 0.0))
    except BaseException:  # an interrupt in the caller stops the work too
        _interrupt(worker)
        raise
    if _interrupt(worker):
        worker.join(_STOP_GRACE)
        return Stopped(alive=worker.is_alive())
    worker.join()
    assert worker.outcome is not None
    return worker.outcome


def _interrupt(worker: _Worker[T]) -> bool:
    """Raise _Stop in the worker unless it has finished; return whether it was raised.

    The decision is taken under the worker's lock, so a worker that has stored its outcome
    is never interrupted.
    """
    with worker.lock:
        if worker.outcome is not None or worker.ident is None:
            return False
        ctypes.pythonapi.PyThreadState_SetAsyncExc(
            ctypes.c_ulong(worker.ident), ctypes.py_object(_Stop)
        )
        return True
