"""Fast Downward without its driver: the translator in this process, the search as a process.

A call of Fast Downward's driver starts two Python interpreters (the driver, then the
translator) before the search binary; on a small task that start-up is most of the call.
Here the translator shipped with ``up-fast-downward`` (``builds/release/bin/fast_downward``)
is imported once and run in this process on the PDDL files, and the search binary
``downward`` is started directly on the ``output.sas`` it writes, in a process group of its
own (killed on timeout like the driver's processes).

The translator keeps its options in module globals: translations are serialised by a lock,
and its output is captured while it runs (``sys.stdout`` and ``sys.stderr`` are redirected for
that time, so whatever another thread prints meanwhile lands in the capture). A translation
cannot be interrupted, which is why only small tasks take this path.

Exit codes follow the driver (https://www.fast-downward.org/latest/documentation/exit-codes/):
the translator's 20 (out of memory) and 31 (input error) as it reports them, 30 for any
other failure; the search's own codes as they are.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.machinery
import importlib.util
import io
import sys
import threading
import time
import traceback
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from multihier.planning.planners.process import ProcessOutcome, run_process_group

#: The search expressions of the driver's aliases that this path runs itself, copied from
#: ``driver/aliases.py`` of Fast Downward 24.06 as shipped by up-fast-downward 1.0.0. Other
#: aliases (portfolios, anytime configurations) go through the driver.
SEARCH_ALIASES: dict[str, str] = {
    "lama-first": (
        "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),"
        "pref=false),cost_type=one),"
        "let(hff, eval_modify_costs(ff(),cost_type=one),"
        "lazy_greedy([hff,hlm],preferred=[hff,hlm],\n"
        "                               cost_type=one,reopen_closed=false)))"
    ),
}

TRANSLATE_OUT_OF_MEMORY = 20
TRANSLATE_CRITICAL_ERROR = 30
TRANSLATE_INPUT_ERROR = 31

SAS_FILE = "output.sas"
PLAN_FILE = "sas_plan"

_LOCK = threading.Lock()  # held while the translator runs
_IMPORT_LOCK = threading.Lock()
_TRANSLATORS: dict[Path, _Translator] = {}


@dataclass(frozen=True)
class _Translator:
    """The translator's modules that a call needs."""

    options: ModuleType
    main: ModuleType
    parse_error: type[BaseException]


@dataclass(frozen=True)
class TranslateOutcome:
    """How an in-process translation ended: the driver's exit code and the captured output."""

    returncode: int
    stdout: str
    stderr: str
    seconds: float

    def as_process(self) -> ProcessOutcome:
        """Return the outcome as if the translator had run as a process."""
        return ProcessOutcome(self.returncode, self.stdout, self.stderr)


def build_folder(driver: Path) -> Path:
    """Return the ``bin`` folder of the release build next to the driver ``driver``."""
    return driver.parent / "builds" / "release" / "bin"


def search_binary(driver: Path) -> Path:
    """Return the path of the search binary ``downward`` of the build next to ``driver``."""
    return build_folder(driver) / "downward"


def inprocess_search(search: str) -> str | None:
    """Return the search expression for ``search`` (an expression or an alias), or None for an
    alias this path does not know.

    >>> inprocess_search("astar(lmcut())")
    'astar(lmcut())'
    >>> inprocess_search("seq-opt-bjolp") is None
    True
    """
    search = search.strip()
    if "(" in search:
        return search
    return SEARCH_ALIASES.get(search)


def load_translator(bin_folder: Path) -> _Translator:
    """Return the translator of the build folder ``bin_folder``, imported once.

    The translator imports itself as ``fast_downward.translate``; when no module of that name
    is loaded yet, the namespace package ``fast_downward`` is created from ``bin_folder``
    (``sys.path`` is left as it is). When one is loaded already (the same translator is also
    installed as the package ``fast-downward.translate``), that one is used. Raises
    ImportError when the translator cannot be imported.
    """
    with _IMPORT_LOCK:
        known = _TRANSLATORS.get(bin_folder)
        if known is not None:
            return known
        if "fast_downward" not in sys.modules:
            spec = importlib.machinery.PathFinder.find_spec("fast_downward", [str(bin_folder)])
            if spec is None or spec.submodule_search_locations is None:
                raise ImportError(f"no Fast Downward translator in {bin_folder}")
            sys.modules["fast_downward"] = importlib.util.module_from_spec(spec)
        options = importlib.import_module("fast_downward.translate.options")
        main = importlib.import_module("fast_downward.translate.main")
        parser = importlib.import_module("fast_downward.translate.pddl_parser")
        translator = _Translator(options, main, parser.ParseError)
        _TRANSLATORS[bin_folder] = translator
        return translator


def translate(
    translator: _Translator,
    domain: Path,
    problem: Path,
    sas_file: Path,
    options: Sequence[str] = (),
    *,
    timeout: float | None = None,
) -> TranslateOutcome | None:
    """Run ``translator`` on ``domain`` and ``problem``, writing the task to ``sas_file``.

    Returns the outcome with the driver's exit code for the translator, or None when the
    lock was not free within ``timeout`` seconds (another translation was running).
    """
    start = time.perf_counter()
    acquired = _LOCK.acquire(timeout=-1 if timeout is None else max(timeout, 0.0))
    if not acquired:
        return None
    stdout, stderr = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            code = _translate(
                translator, [str(domain), str(problem), "--sas-file", str(sas_file), *options]
            )
    finally:
        _LOCK.release()
    return TranslateOutcome(code, stdout.getvalue(), stderr.getvalue(), time.perf_counter() - start)


def _translate(translator: _Translator, arguments: list[str]) -> int:
    """Return the driver's exit code of one translation (output goes to sys.stdout/stderr)."""
    try:
        translator.options.set_options(arguments)
    except SystemExit as error:  # argparse: unknown or malformed translator option
        return 0 if error.code in (None, 0) else TRANSLATE_INPUT_ERROR
    main = translator.main
    for counter in ("simplified_effect_condition_counter", "added_implied_precondition_counter"):
        setattr(main, counter, 0)  # statistics it prints, counted in module globals
    try:
        main.main()
    except MemoryError:
        print("Translator ran out of memory")
        return TRANSLATE_OUT_OF_MEMORY
    except translator.parse_error as error:
        print(error)
        return TRANSLATE_INPUT_ERROR
    except SystemExit as error:
        return _exit_code(error)
    except Exception:
        traceback.print_exc(file=sys.stderr)
        return TRANSLATE_CRITICAL_ERROR
    return 0


def _exit_code(error: SystemExit) -> int:
    """Return the driver's code for the translator's ``sys.exit(code)``."""
    code = error.code
    if code is None or code == 0:
        return 0
    if isinstance(code, int):
        # The driver reports a translator's exit code 1 (a crash) as a critical error.
        return TRANSLATE_CRITICAL_ERROR if code == 1 else code
    print(code, file=sys.stderr)
    return TRANSLATE_CRITICAL_ERROR


def search_command(binary: Path, search: str, plan_file: str = PLAN_FILE) -> list[str]:
    """Return the command that runs ``binary`` on ``output.sas`` in its working folder.

    The search reads the task from its standard input; a shell that ``exec``\\ s the binary
    redirects it, so the process group stays that of the search alone.
    """
    return [
        "/bin/sh",
        "-c",
        f'exec "$@" < {SAS_FILE}',
        "sh",
        str(binary),
        "--search",
        search,
        "--internal-plan-file",
        plan_file,
    ]


def run_search(binary: Path, search: str, work: Path, timeout: float) -> ProcessOutcome:
    """Run the search expression ``search`` on ``work/output.sas``, the plan to
    ``work/sas_plan``; return its outcome (``returncode`` None when killed on timeout)."""
    return run_process_group(search_command(binary, search), work, timeout)
