"""Fast Downward, called directly on PDDL files (the build that ``up-fast-downward`` ships).

A small task (domain and problem text of at most ``inprocess_limit`` characters, 100,000 by
default) is translated in this process and searched by the search binary run directly
(:mod:`.fd_inprocess`; in a pool of translator processes when one is in use, as in the
service), which saves the start-up of two Python interpreters per call; its plans are those
of the driver. A larger task, or a search alias other than ``lama-first``,
goes through the driver, whose translation can be killed on timeout.

The driver script ``fast-downward.py`` inside the installed ``up_fast_downward`` package is
run as a process on a domain and a problem written to a temporary folder, which is also the
working folder (the translator writes ``output.sas`` there). The plan is read from
``sas_plan``. unified-planning's ``OneshotPlanner`` is not used: building a ``Problem``
enumerates every grounding of every fluent, which costs far more than planning.

Exit codes of the driver (https://www.fast-downward.org/latest/documentation/exit-codes/):
0-3 a plan was found; 10 and 11 the task is proved unsolvable; 12 the search space was
exhausted by an incomplete search; 13 no plan within the bound; 20-24 out of time or memory;
30-37 errors.
"""

from __future__ import annotations

import importlib.util
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from multihier.planning.planners import fd_inprocess
from multihier.planning.planners.process import ProcessOutcome, run_process_group
from multihier.planning.planners.result import (
    GroundAction,
    PlannerError,
    PlannerResult,
    PlannerStatus,
)

#: The default search: greedy best-first with lazy evaluation, the FF heuristic and its
#: preferred operators, guided by the action costs. On the indoor domain it finds the same
#: plans as ``lama-first`` and skips the landmark computation (see benchmarks/planner_cost.py).
DEFAULT_SEARCH = "lazy_greedy([ff()], preferred=[ff()])"

#: Tasks whose domain and problem text together have at most this many characters are
#: translated in process. A translation cannot be interrupted; at this size it takes well
#: under a second.
INPROCESS_LIMIT = 100_000

_UNSOLVABLE = {
    10: "the translator proved the task unsolvable",
    11: "the search proved the task unsolvable",
    12: "the search space was exhausted without a plan (incomplete search)",
    13: "no plan within the cost bound",
}
_OUT_OF_TIME = {21: "translator", 23: "search"}
_OUT_OF_MEMORY = {20: "translator", 22: "search", 24: "search"}


def find_driver() -> Path:
    """Return the path of ``fast-downward.py`` in the installed ``up_fast_downward`` package.

    The package is located without importing it (its ``__init__`` imports unified-planning,
    which takes most of a second). Raises ModuleNotFoundError when it is not installed.
    """
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("No module named 'up_fast_downward'", name="up_fast_downward")
    for location in spec.submodule_search_locations:
        driver = Path(location) / "downward" / "fast-downward.py"
        if driver.is_file():
            return driver
    raise ModuleNotFoundError("up_fast_downward ships no downward/fast-downward.py")


def search_arguments(search: str) -> list[str]:
    """Return the driver's arguments for ``search``: an alias name or a search expression.

    >>> search_arguments("lama-first")
    ['--alias', 'lama-first']
    >>> search_arguments("astar(lmcut())")
    ['--search', 'astar(lmcut())']
    """
    search = search.strip()
    if not search:
        raise PlannerError("empty Fast Downward search")
    if "(" in search:
        return ["--search", search]
    return ["--alias", search]


class FastDownwardPlanner:
    """Fast Downward as a planner process.

    ``search`` is a driver alias (``"lama-first"``) or a search expression
    (``"lazy_greedy([ff()], preferred=[ff()])"``, the default); ``translate_options`` are
    passed to the translator (for instance ``--invariant-generation-max-candidates 0``).
    Tasks of at most ``inprocess_limit`` characters (domain plus problem) are translated in
    this process; 0 sends every task through the driver.
    """

    def __init__(
        self,
        search: str = DEFAULT_SEARCH,
        *,
        translate_options: Sequence[str] = (),
        name: str = "fast-downward",
        driver: Path | None = None,
        inprocess_limit: int = INPROCESS_LIMIT,
    ) -> None:
        self.name = name
        self.search = search
        self.translate_options = tuple(translate_options)
        self.driver = driver if driver is not None else find_driver()
        self.inprocess_limit = inprocess_limit
        self._search_arguments = search_arguments(search)
        self._inprocess_search = fd_inprocess.inprocess_search(search)
        self._binary = fd_inprocess.search_binary(self.driver)
        self._inprocess = self._inprocess_search is not None and self._binary.is_file()

    def inprocess(self, domain_pddl: str, problem_pddl: str) -> bool:
        """Return whether a task of this text is translated in this process."""
        return self._inprocess and len(domain_pddl) + len(problem_pddl) <= self.inprocess_limit

    def command(self, domain: Path, problem: Path, plan: Path) -> list[str]:
        """Return the command line that solves ``problem`` and writes the plan to ``plan``."""
        command = [sys.executable, str(self.driver), "--plan-file", str(plan)]
        if self._search_arguments[0] == "--alias":
            command += self._search_arguments
        command += [str(domain), str(problem)]
        if self.translate_options:
            command += ["--translate-options", *self.translate_options]
        if self._search_arguments[0] == "--search":
            command += ["--search-options", *self._search_arguments]
        return command

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """Return the result of one Fast Downward run, killed after ``timeout`` seconds."""
        start = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="multihier-fd-") as folder:
            work = Path(folder)
            domain, problem, plan = work / "domain.pddl", work / "problem.pddl", work / "sas_plan"
            domain.write_text(domain_pddl, encoding="utf-8")
            problem.write_text(problem_pddl, encoding="utf-8")
            outcome: ProcessOutcome | None = None
            if self.inprocess(domain_pddl, problem_pddl):
                outcome = self._solve_inprocess(work, start + timeout)
            if outcome is None:
                remaining = timeout - (time.perf_counter() - start)
                outcome = run_process_group(self.command(domain, problem, plan), work, remaining)
            plan_text = plan.read_text(encoding="utf-8") if plan.is_file() else None
        return self._result(outcome, plan_text, timeout, time.perf_counter() - start)

    def _solve_inprocess(self, work: Path, deadline: float) -> ProcessOutcome | None:
        """Return the outcome of translating here and searching in ``work`` until ``deadline``
        (``perf_counter`` time), or None when the translator cannot be imported."""
        search = self._inprocess_search
        assert search is not None
        try:
            translated = fd_inprocess.translate_task(
                fd_inprocess.build_folder(self.driver),
                work / "domain.pddl",
                work / "problem.pddl",
                work / fd_inprocess.SAS_FILE,
                self.translate_options,
                timeout=deadline - time.perf_counter(),
            )
        except ImportError:
            self._inprocess = False
            return None
        remaining = deadline - time.perf_counter()
        if translated is None or remaining <= 0:
            return ProcessOutcome(None, "", "")
        if translated.returncode != 0:
            return translated.as_process()
        return fd_inprocess.run_search(self._binary, search, work, remaining)

    def _result(
        self, outcome: ProcessOutcome, plan_text: str | None, timeout: float, seconds: float
    ) -> PlannerResult:
        if outcome.returncode is None:
            message = f"Fast Downward killed after {timeout:g} s"
            return PlannerResult(PlannerStatus.TIMEOUT, (), None, seconds, self.name, message)
        if outcome.returncode in (0, 1, 2, 3) and plan_text is not None:
            actions, cost = parse_sas_plan(plan_text)
            return PlannerResult(PlannerStatus.SOLVED, actions, cost, seconds, self.name)
        status, message = exit_status(outcome.returncode, outcome.last_line())
        return PlannerResult(status, (), None, seconds, self.name, message)


def exit_status(code: int, detail: str = "") -> tuple[PlannerStatus, str]:
    """Return the status and message for an exit code of the driver that left no plan.

    >>> exit_status(11)
    (<PlannerStatus.UNSOLVABLE: 'unsolvable'>, 'the search proved the task unsolvable')
    >>> exit_status(31, "Undefined object")[1]
    'Fast Downward exit code 31: Undefined object'
    """
    if code in _UNSOLVABLE:
        return PlannerStatus.UNSOLVABLE, _UNSOLVABLE[code]
    if code in _OUT_OF_TIME:
        return PlannerStatus.TIMEOUT, f"Fast Downward's {_OUT_OF_TIME[code]} ran out of time"
    if code in _OUT_OF_MEMORY:
        return PlannerStatus.ERROR, f"Fast Downward's {_OUT_OF_MEMORY[code]} ran out of memory"
    detail = detail or "no output"
    if code in (0, 1, 2, 3):
        return PlannerStatus.ERROR, f"Fast Downward exit code {code} but no plan file: {detail}"
    if code < 0:
        return PlannerStatus.ERROR, f"Fast Downward killed by signal {-code}: {detail}"
    return PlannerStatus.ERROR, f"Fast Downward exit code {code}: {detail}"


def parse_sas_plan(text: str) -> tuple[tuple[GroundAction, ...], float | None]:
    """Return the actions and the cost of a ``sas_plan`` file (cost None if not stated).

    >>> parse_sas_plan("(go a b)\\n(go b c)\\n; cost = 2 (unit cost)\\n")
    ((GroundAction(name='go', args=('a', 'b')), GroundAction(name='go', args=('b', 'c'))), 2.0)
    """
    actions: list[GroundAction] = []
    cost: float | None = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith(";"):
            words = line.lstrip(";").split()
            if len(words) >= 3 and words[0] == "cost" and words[1] == "=":
                cost = float(words[2])
            continue
        actions.append(GroundAction.parse(line))
    return tuple(actions), cost
