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

:func:`use_translator_pool` moves these translations to a pool of persistent worker
processes (:mod:`.translator_pool`), each with the translator imported once: they then run in
parallel, and one that exceeds its timeout is killed. The service turns the pool on at
start-up; the command line keeps the translator in its own process (one call would pay a
worker's start-up).

Exit codes follow the driver (https://www.fast-downward.org/latest/documentation/exit-codes/):
the translator's 20 (out of memory) and 31 (input error) as it reports them, 30 for any
other failure; the search's own codes as they are.
"""

from __future__ import annotations

import atexit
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
from typing import TYPE_CHECKING

from multihier.planning.planners.process import ProcessOutcome, run_process_group

if TYPE_CHECKING:
    from multihier.planning.planners.translator_pool import TranslatorPool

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
_POOL_LOCK = threading.Lock()  # held while the translator pool is switched


@dataclass
class _PoolState:
    pool: TranslatorPool | None = None
    at_exit: bool = False  # whether the pool's shutdown at exit is registered


_POOL = _PoolState()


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


def use_translator_pool(
    size: int | None = None, bin_folder: Path | None = None, *, start: bool = True
) -> TranslatorPool | None:
    """Translate in a pool of ``size`` worker processes (``os.cpu_count()`` when None) for
    the build folder ``bin_folder`` (that of the installed driver when None); 0 turns the pool
    off (translations in this process again).

    Returns the pool now used (None when off). A pool of the same size and folder is kept,
    another one shut down; ``start`` starts its workers now. The pool is shut down at exit.
    Raises ModuleNotFoundError when no folder is given and up-fast-downward is missing.
    """
    from multihier.planning.planners.translator_pool import TranslatorPool

    with _POOL_LOCK:
        old = _POOL.pool
        pool: TranslatorPool | None = None
        if size != 0:
            if bin_folder is None:
                from multihier.planning.planners.fast_downward import find_driver

                bin_folder = build_folder(find_driver())
            pool = TranslatorPool(bin_folder, size)
            same = old is not None and (old.bin_folder, old.size) == (bin_folder, pool.size)
            if old is not None and same and not old.closed:
                pool, old = old, None
        _POOL.pool = pool
        if not _POOL.at_exit:
            atexit.register(use_translator_pool, 0)
            _POOL.at_exit = True
    if old is not None:
        old.close()
    if pool is not None and start:
        pool.start()
    return pool


def translator_pool() -> TranslatorPool | None:
    """Return the translator pool in use (None: translations run in this process)."""
    pool = _POOL.pool
    return None if pool is None or pool.closed else pool


def translate_task(
    bin_folder: Path,
    domain: Path,
    problem: Path,
    sas_file: Path,
    options: Sequence[str] = (),
    *,
    timeout: float | None = None,
) -> TranslateOutcome | None:
    """Translate with the translator of ``bin_folder``: in the pool when one is in use for
    that folder (:func:`use_translator_pool`), else in this process (:func:`translate`).

    Returns the outcome, or None when ``timeout`` seconds passed first. Raises ImportError
    when the translator cannot be imported.
    """
    pool = translator_pool()
    if pool is not None and pool.bin_folder == bin_folder:
        from multihier.planning.planners.result import PlannerError

        try:
            return pool.translate(domain, problem, sas_file, options, timeout=timeout)
        except PlannerError:  # shut down meanwhile (at exit): translate here
            pass
    translator = load_translator(bin_folder)
    return translate(translator, domain, problem, sas_file, options, timeout=timeout)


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
