"""pyperplan, in process: parse, ground, then greedy best-first search with hFF.

pyperplan reads typed STRIPS only, so the PDDL text is rewritten first
(:func:`strips_for_pyperplan`): action costs are dropped (the search ignores them; the cost
of the plan found is still reported, and the result's message says so), and negative
preconditions are compiled away: each negated predicate ``p`` gets a complement ``not-p``
that the actions keep up to date and that holds initially for every tuple of objects where
``p`` does not.

The search runs in a worker thread with a deadline (:mod:`.deadline`), so the call returns
by its timeout and leaves no work running.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Iterable, Mapping, Sequence

from multihier.planning.planners.deadline import Failed, Finished, run_with_deadline
from multihier.planning.planners.pddl_task import (
    PddlTask,
    PddlTextError,
    SExpr,
    format_sexpr,
    literals,
    parse_sexpr,
    sections,
    typed_list,
)
from multihier.planning.planners.result import (
    GroundAction,
    PlannerError,
    PlannerResult,
    PlannerStatus,
)

COSTS_IGNORED = "pyperplan ignores action costs: the plan's cost was not minimised"

_STRIPS_REQUIREMENTS = (":strips", ":typing")


def strips_for_pyperplan(domain_pddl: str, problem_pddl: str) -> tuple[str, str]:
    """Return the domain and problem rewritten as typed STRIPS without costs or negations."""
    domain_expr = parse_sexpr(domain_pddl)
    problem_expr = parse_sexpr(problem_pddl)
    domain = sections(domain_expr, "domain")
    problem = sections(problem_expr, "problem")
    assert isinstance(domain_expr, list)
    assert isinstance(problem_expr, list)
    complement = _complements(domain, problem)
    new_domain: list[SExpr] = domain_expr[:2]
    for part in domain_expr[2:]:
        assert isinstance(part, list)
        head = part[0]
        if head == ":requirements":
            new_domain.append([head, *(r for r in part[1:] if r in _STRIPS_REQUIREMENTS)])
        elif head == ":predicates":
            extra: list[SExpr] = []
            for declaration in part[1:]:
                twin = _complement_of(declaration, complement)
                if twin is not None and isinstance(declaration, list):
                    extra.append([twin, *declaration[1:]])
            new_domain.append([*part, *extra])
        elif head == ":action":
            new_domain.append(_rewrite_action(part, complement))
        elif head != ":functions":
            new_domain.append(part)
    new_problem: list[SExpr] = problem_expr[:2]
    for part in problem_expr[2:]:
        assert isinstance(part, list)
        head = part[0]
        if head == ":init":
            facts = [f for f in part[1:] if not (isinstance(f, list) and f and f[0] == "=")]
            facts += _initial_complements(domain, problem, complement)
            new_problem.append([head, *facts])
        elif head == ":goal":
            new_problem.append([head, _conjunction(part[1], complement, "the goal")])
        elif head != ":metric":
            new_problem.append(part)
    return format_sexpr(new_domain), format_sexpr(new_problem)


def _complement_of(atom: SExpr, complement: Mapping[str, str]) -> str | None:
    """Return the complement's name of the predicate of ``atom``, or None if it has none."""
    if isinstance(atom, list) and atom and isinstance(atom[0], str):
        return complement.get(atom[0])
    return None


def _complements(
    domain: Mapping[str, list[SExpr]], problem: Mapping[str, list[SExpr]]
) -> dict[str, str]:
    """Return a fresh complement name for each predicate negated in a precondition or goal."""
    negated: set[str] = set()
    formulas: list[tuple[SExpr, str]] = [(g, "the goal") for g in problem.get(":goal", [])]
    for form in domain[":action"]:
        assert isinstance(form, list)
        for index in range(2, len(form) - 1, 2):
            if form[index] == ":precondition":
                formulas.append((form[index + 1], f"action {form[1]!r}"))
    for formula, where in formulas:
        for positive, atom in literals(formula, where):
            if not positive and isinstance(atom, list) and isinstance(atom[0], str):
                if atom[0] == "=":
                    raise PddlTextError(f"negated equality in {where}: not supported by pyperplan")
                negated.add(atom[0])
    taken = {d[0] for d in domain.get(":predicates", []) if isinstance(d, list) and d}
    complement: dict[str, str] = {}
    for name in sorted(negated):
        fresh = f"not-{name}"
        while fresh in taken:
            fresh = f"not-{fresh}"
        taken.add(fresh)
        complement[name] = fresh
    return complement


def _conjunction(formula: SExpr, complement: Mapping[str, str], where: str) -> SExpr:
    parts: list[SExpr] = ["and"]
    for positive, atom in literals(formula, where):
        assert isinstance(atom, list)
        if positive:
            parts.append(atom)
        else:
            assert isinstance(atom[0], str)
            parts.append([complement[atom[0]], *atom[1:]])
    return parts


def _rewrite_action(form: list[SExpr], complement: Mapping[str, str]) -> SExpr:
    where = f"action {form[1]!r}"
    new: list[SExpr] = form[:2]
    for index in range(2, len(form) - 1, 2):
        key, value = form[index], form[index + 1]
        if key == ":precondition":
            value = _conjunction(value, complement, where)
        elif key == ":effect":
            effects: list[SExpr] = ["and"]
            for positive, atom in literals(value, where):
                assert isinstance(atom, list)
                if atom and atom[0] in ("increase", "decrease"):
                    continue
                twin = _complement_of(atom, complement)
                effects.append(atom if positive else ["not", atom])
                if twin is not None:
                    other: SExpr = [twin, *atom[1:]]
                    effects.append(["not", other] if positive else other)
            value = effects
        new += [key, value]
    return new


def _initial_complements(
    domain: Mapping[str, list[SExpr]],
    problem: Mapping[str, list[SExpr]],
    complement: Mapping[str, str],
) -> list[SExpr]:
    """Return ``(not-p o...)`` for every well-typed tuple where ``p`` is not initially true."""
    if not complement:
        return []
    parent = dict(typed_list(domain.get(":types", [])))
    members: dict[str, list[str]] = {}
    objects = typed_list(domain.get(":constants", [])) + typed_list(problem.get(":objects", []))
    for name, declared in objects:
        kind, seen = declared, set()
        while kind not in seen:  # the object belongs to its type and every ancestor
            seen.add(kind)
            members.setdefault(kind, []).append(name)
            kind = parent.get(kind, "object")
    initial = {
        tuple(f)
        for f in problem.get(":init", [])
        if isinstance(f, list) and all(isinstance(t, str) for t in f)
    }
    facts: list[SExpr] = []
    for declaration in domain.get(":predicates", []):
        twin = _complement_of(declaration, complement)
        if twin is None or not isinstance(declaration, list):
            continue
        kinds = [kind for _, kind in typed_list(declaration[1:])]
        for args in itertools.product(*(members.get(kind, []) for kind in kinds)):
            if (declaration[0], *args) not in initial:
                facts.append([twin, *args])
    return facts


class PyperplanPlanner:
    """pyperplan's Python API: ``search`` and ``heuristic`` are names from pyperplan's CLI."""

    def __init__(
        self, search: str = "gbf", heuristic: str = "hff", name: str = "pyperplan"
    ) -> None:
        from pyperplan import planner as pyperplan_planner

        if search not in pyperplan_planner.SEARCHES:
            raise PlannerError(f"unknown pyperplan search {search!r}")
        if heuristic not in pyperplan_planner.HEURISTICS:
            raise PlannerError(f"unknown pyperplan heuristic {heuristic!r}")
        self.name = name
        self.search = search
        self.heuristic = heuristic
        self._search = pyperplan_planner.SEARCHES[search]
        self._heuristic = pyperplan_planner.HEURISTICS[heuristic]
        self._uses_heuristic = search not in ("bfs", "ids", "sat")

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """Return the result of parsing, grounding and searching within ``timeout`` seconds."""
        start = time.perf_counter()
        outcome = run_with_deadline(
            lambda: self._plan(domain_pddl, problem_pddl), timeout, name="multihier-pyperplan"
        )
        seconds = time.perf_counter() - start
        if isinstance(outcome, Finished):
            steps, cost, message = outcome.value
            if steps is None:
                return PlannerResult(
                    PlannerStatus.UNSOLVABLE, (), None, seconds, self.name, "search space exhausted"
                )
            return PlannerResult(PlannerStatus.SOLVED, steps, cost, seconds, self.name, message)
        if isinstance(outcome, Failed):
            error = outcome.error
            message = f"pyperplan failed: {type(error).__name__}: {error}".splitlines()[0]
            return PlannerResult(PlannerStatus.ERROR, (), None, seconds, self.name, message)
        message = f"pyperplan stopped after {timeout:g} s"
        if outcome.alive:
            message += " (its thread is still unwinding)"
        return PlannerResult(PlannerStatus.TIMEOUT, (), None, seconds, self.name, message)

    def _plan(
        self, domain_pddl: str, problem_pddl: str
    ) -> tuple[tuple[GroundAction, ...] | None, float | None, str]:
        from pyperplan.grounding import ground
        from pyperplan.pddl.parser import Parser

        task_text = PddlTask(domain_pddl, problem_pddl)
        domain_text, problem_text = strips_for_pyperplan(domain_pddl, problem_pddl)
        parser = Parser(None)
        parser.domInput, parser.probInput = domain_text, problem_text
        problem = parser.parse_problem(parser.parse_domain(read_from_file=False), False)
        task = ground(problem)
        if self._uses_heuristic:
            solution = self._search(task, self._heuristic(task))
        else:
            solution = self._search(task)
        if solution is None:
            return None, None, ""
        steps = tuple(GroundAction.parse(operator.name) for operator in solution)
        cost = task_text.plan_cost(_pairs(steps))
        return steps, cost, COSTS_IGNORED if task_text.has_action_costs else ""


def _pairs(steps: Iterable[GroundAction]) -> Sequence[tuple[str, tuple[str, ...]]]:
    return [(step.name, step.args) for step in steps]
