"""A translator worker: Fast Downward's translator imported once, translating on request.

Run as ``python -m multihier.planning.planners.translator_worker BIN_FOLDER`` by
:class:`~multihier.planning.planners.translator_pool.TranslatorPool`. It speaks JSON lines:
its first line on standard output is ``{"ready": true, "pid": N}`` once the translator of
``BIN_FOLDER`` is imported (or ``{"ready": false, "error": "..."}``, and it exits 1); then for
each request line ``{"domain": PATH, "problem": PATH, "sas_file": PATH, "options": [...]}`` on
standard input it answers one line ``{"returncode": N, "stdout": "...", "stderr": "...",
"seconds": S}``, translating in the folder of the SAS file as the driver does. It ends at the
end of its input.

The protocol has a file descriptor of its own: descriptor 1 is pointed at standard error, so
whatever else writes to standard output cannot corrupt the answers.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from multihier.planning.planners import fd_inprocess


def _answer(channel: TextIO, message: dict[str, Any]) -> None:
    channel.write(json.dumps(message) + "\n")
    channel.flush()


def serve(bin_folder: Path, requests: TextIO, channel: TextIO) -> int:
    """Answer the translation requests of ``requests`` on ``channel`` until the input ends;
    returns the process's exit code (1 when the translator cannot be imported)."""
    try:
        translator = fd_inprocess.load_translator(bin_folder)
    except ImportError as error:
        _answer(channel, {"ready": False, "error": str(error) or type(error).__name__})
        return 1
    _answer(channel, {"ready": True, "pid": os.getpid()})
    for line in requests:
        if not line.strip():
            continue
        request = json.loads(line)
        sas_file = Path(request["sas_file"])
        os.chdir(sas_file.parent)
        outcome = fd_inprocess.translate(
            translator,
            Path(request["domain"]),
            Path(request["problem"]),
            sas_file,
            [str(option) for option in request.get("options", ())],
        )
        assert outcome is not None  # no timeout: the lock is this process's alone
        _answer(
            channel,
            {
                "returncode": outcome.returncode,
                "stdout": outcome.stdout,
                "stderr": outcome.stderr,
                "seconds": outcome.seconds,
            },
        )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the worker on the build folder named by the first argument; returns its exit
    code."""
    arguments = list(sys.argv[1:] if argv is None else argv)
    if len(arguments) != 1:
        print("usage: translator_worker BIN_FOLDER", file=sys.stderr)
        return 2
    channel = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)
    return serve(Path(arguments[0]), sys.stdin, channel)


if __name__ == "__main__":
    sys.exit(main())
