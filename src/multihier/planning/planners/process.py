"""Running a planner process with a wall-clock timeout that leaves nothing behind.

A planner's command line often starts further processes (Fast Downward's driver starts the
translator, then the search binary). The command therefore runs in a session and process
group of its own; on timeout the whole group is killed and the call waits, briefly, until
no process of the group is left running.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

_GONE_WAIT = 1.0  # seconds to wait for killed grandchildren to disappear


@dataclass(frozen=True)
class ProcessOutcome:
    """How a process ended: its exit code (None when killed on timeout) and its output."""

    returncode: int | None
    stdout: str
    stderr: str

    @property
    def timed_out(self) -> bool:
        """Return whether the process was killed because the timeout expired."""
        return self.returncode is None

    def last_line(self) -> str:
        """Return the last non-empty line of stderr, else of stdout, else ''."""
        for text in (self.stderr, self.stdout):
            lines = [line.strip() for line in text.splitlines() if line.strip()]
            if lines:
                return lines[-1]
        return ""


def run_process_group(command: Sequence[str], cwd: Path, timeout: float) -> ProcessOutcome:
    """Run ``command`` in ``cwd`` in a new process group, killing the group after ``timeout``.

    Returns the exit code and output; ``returncode`` is None when the timeout expired.
    """
    process = subprocess.Popen(
        list(command),
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        stdout, stderr = process.communicate(timeout=max(timeout, 0.0))
    except subprocess.TimeoutExpired:
        # Kill the group while its leader is not yet reaped, so its id cannot be reused.
        _kill_group(process.pid)
        stdout, stderr = process.communicate()
        _wait_until_gone(process.pid)
        return ProcessOutcome(None, stdout, stderr)
    except BaseException:
        _kill_group(process.pid)
        process.wait()
        raise
    return ProcessOutcome(process.returncode, stdout, stderr)


def _kill_group(pgid: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pgid, signal.SIGKILL)


def _wait_until_gone(pgid: int) -> None:
    """Wait, at most a second, until no process of group ``pgid`` is left running.

    Killed grandchildren are orphans that the system's init reaps; until it does they are
    zombies, which are dead and do not count.
    """
    deadline = time.monotonic() + _GONE_WAIT
    while _group_alive(pgid) and time.monotonic() < deadline:
        time.sleep(0.005)


def _group_alive(pgid: int) -> bool:
    """Return whether some process of group ``pgid`` is alive (not a zombie)."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    proc = Path("/proc")
    if not proc.is_dir():
        return True
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            # after the command's closing parenthesis: state, ppid, pgrp, ...
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False
