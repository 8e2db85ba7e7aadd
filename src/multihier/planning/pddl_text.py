"""PDDL text of a planning problem, written directly in time linear in its size.

Three dialects, because the readers disagree on action costs:

- ``"action-costs"`` (the default): the domain text as written (``:action-costs``, the cost of
  ``go`` is the static function ``(dist ?from ?to)``), and a problem with integer
  ``(= (dist a b) n)`` values and ``(:metric minimize (total-cost))``. Fast Downward and
  unified-planning read it.
- ``"numeric-fluents"``: the same with ``:numeric-fluents`` added to the requirements, which
  the ``pddl`` package (0.5) demands for a static function of objects and numeric planners
  (ENHSP) accept; Fast Downward refuses that requirement.
- ``"strips"``: no costs, and negative preconditions compiled away: each negated predicate
  ``p`` gets a complement ``not-p`` that holds initially for every grounding where ``p`` does
  not and that every effect on ``p`` updates. pyperplan (which reads neither ``:functions`` nor
  negative preconditions), the ``pddl`` package and any STRIPS planner read it; plans keep the
  same action names and arguments.

Names are those of the problem's :class:`~multihier.planning.problem.NameMap`.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from multihier.planning._pddl_parse import DomainError, PddlLiteral, with_numeric_fluents
from multihier.planning.domain import Domain
from multihier.planning.state import Fact

if TYPE_CHECKING:
    from multihier.planning.problem import PlanningProblem

Dialect = Literal["action-costs", "numeric-fluents", "strips"]
DIALECTS: tuple[Dialect, ...] = ("action-costs", "numeric-fluents", "strips")

_PER_LINE = 12


def to_pddl(problem: PlanningProblem, dialect: Dialect = "action-costs") -> tuple[str, str]:
    """``(domain_text, problem_text)`` of ``problem`` in ``dialect`` (see the module notes)."""
    if dialect not in DIALECTS:
        raise DomainError(f"unknown PDDL dialect {dialect!r}: use one of {', '.join(DIALECTS)}")
    domain = problem.domain
    costs = dialect != "strips" and ":action-costs" in domain.requirements
    complements: dict[str, str] = {}
    if dialect == "strips":
        domain_text, complements = strips_domain(domain)
    elif dialect == "numeric-fluents":
        domain_text = with_numeric_fluents(domain.text)
    else:
        domain_text = domain.text
    return domain_text, _problem_text(problem, costs, complements)


def _problem_text(problem: PlanningProblem, costs: bool, complements: dict[str, str]) -> str:
    domain = problem.domain
    names = dict(problem.names.items())
    names.update((c, c) for c in domain.constants)

    def atoms(predicate: str, groundings: list[tuple[str, ...]]) -> list[str]:
        # One string per atom, sorted: the text does not depend on set order. Atoms of one
        # and two arguments (nearly all of them) take a faster path.
        n = names
        head = f"    ({predicate} "
        arities = {len(args) for args in groundings}
        if arities == {1}:
            lines = [f"{head}{n[a]})" for (a,) in groundings]
        elif arities == {2}:
            lines = [f"{head}{n[a]} {n[b]})" for a, b in groundings]
        else:
            lines = [
                "    (" + " ".join([predicate, *(n[a] for a in args)]) + ")" for args in groundings
            ]
        lines.sort()
        return lines

    by_type: dict[str, list[str]] = {}
    for vid, t in problem.objects.items():
        by_type.setdefault(t, []).append(names[vid])
    out = [f"(define (problem {problem.name})", f"  (:domain {domain.name})", "  (:objects"]
    for t, members in by_type.items():
        for i in range(0, len(members), _PER_LINE):
            chunk = " ".join(members[i : i + _PER_LINE])
            out.append(f"    {chunk} - {t}" if i + _PER_LINE >= len(members) else f"    {chunk}")
    out[-1] += ")"
    out.append("  (:init")
    groups: dict[str, list[tuple[str, ...]]] = {p: [] for p in domain.predicates}
    for f in problem.init:
        groups.setdefault(f.predicate, []).append(f.args)
    for p, groundings in groups.items():
        out.extend(atoms(p, groundings))
    for p, c in complements.items():
        out.extend(atoms(c, list(_complement_args(problem, p))))
    if costs:
        lines = [
            "    (= (" + " ".join([fn, *[names[a] for a in args]]) + f") {cost})"
            for (fn, args), cost in problem.costs.items()
        ]
        lines.sort()
        out.extend(lines)
        out.append("    (= (total-cost) 0)")
    out[-1] += ")"
    if problem.goal:
        out.append("  (:goal (and")
        out.extend(
            "    (" + " ".join([f.predicate, *(names[a] for a in f.args)]) + ")"
            for f in problem.goal
        )
        out[-1] += "))"
    else:
        out.append("  (:goal (and))")
    if costs:
        out.append("  (:metric minimize (total-cost))")
    out[-1] += ")"
    return "\n".join(out) + "\n"


def _complement_args(problem: PlanningProblem, predicate: str) -> Iterable[tuple[str, ...]]:
    """Every grounding of ``predicate`` over objects of its parameter types that does not
    hold initially (where its complement holds)."""
    domain = problem.domain
    everything = [*problem.objects.items(), *domain.constants.items()]
    holding = {f.args for f in problem.init if f.predicate == predicate}
    columns = []
    for t in domain.predicates[predicate]:
        accepted = domain.subtypes(t)
        columns.append([v for v, vt in everything if t == "object" or vt in accepted])
    return (args for args in itertools.product(*columns) if args not in holding)


# -- the strips dialect of a domain -------------------------------------------------------------


def strips_domain(domain: Domain) -> tuple[str, dict[str, str]]:
    """The domain as typed STRIPS without costs or negative preconditions, and the name of
    each negated predicate's complement. Raises DomainError for an operator that is not a
    conjunction of literals."""
    negated: list[str] = []
    for op in domain.operators.values():
        if op.preconditions is None or op.effects is None:
            raise DomainError(
                f"domain {domain.name!r}: operator {op.name!r} is richer than STRIPS with "
                "negation; the strips dialect cannot write it"
            )
        for lit in op.preconditions:
            if not lit.positive and lit.predicate not in negated:
                negated.append(lit.predicate)
    used = set(domain.predicates)
    complements: dict[str, str] = {}
    for p in negated:
        c, k = f"not-{p}", 2
        while c in used:
            c, k = f"not-{p}-{k}", k + 1
        used.add(c)
        complements[p] = c
    out = [f"(define (domain {domain.name})", "  (:requirements :strips :typing)"]
    out.append("  (:types")
    for t, parent in domain.types.items():
        out.append(f"    {t} - {parent or 'object'}")
    out[-1] += ")"
    if domain.constants:
        consts = " ".join(f"{c} - {t}" for c, t in domain.constants.items())
        out.append(f"  (:constants {consts})")
    out.append("  (:predicates")
    for p, types in domain.predicates.items():
        out.append("    " + _skeleton(p, types))
        if p in complements:
            out.append("    " + _skeleton(complements[p], types))
    out[-1] += ")"
    for op in domain.operators.values():
        params = " ".join(f"{v} - {t}" for v, t in op.parameters)
        pre = [_literal(lit, complements) for lit in op.preconditions or ()]
        eff: list[str] = []
        for lit in op.effects or ():
            eff.append(_write(lit))
            if lit.predicate in complements:
                flipped = PddlLiteral(not lit.positive, complements[lit.predicate], lit.args)
                eff.append(_write(flipped))
        out.append(f"  (:action {op.name}")
        out.append(f"    :parameters ({params})")
        out.append(f"    :precondition (and {' '.join(pre)})")
        out.append(f"    :effect (and {' '.join(eff)}))")
    out.append(")")
    return "\n".join(out) + "\n", complements


def _skeleton(predicate: str, params: tuple[str, ...]) -> str:
    variables = " ".join(f"?x{i} - {t}" for i, t in enumerate(params))
    return f"({predicate} {variables})" if params else f"({predicate})"


def _write(lit: PddlLiteral) -> str:
    atom = "(" + " ".join([lit.predicate, *lit.args]) + ")"
    return atom if lit.positive else f"(not {atom})"


def _literal(lit: PddlLiteral, complements: dict[str, str]) -> str:
    if not lit.positive and lit.predicate in complements:
        return _write(PddlLiteral(True, complements[lit.predicate], lit.args))
    return _write(lit)


# -- unified-planning ---------------------------------------------------------------------------


def to_unified_planning(problem: PlanningProblem) -> Any:
    """A ``unified_planning`` Problem read from this problem's own PDDL text by UP's
    PDDLReader (action-costs dialect), the cost functions defaulting to 0 where the text gives
    no value (only relations that hold have a weight; UP's validators want every value
    defined). Meant for small problems, validation and interoperability: UP's reader and
    writers grow much faster than linearly with the number of objects."""
    domain_text, problem_text = to_pddl(problem, "action-costs")
    up_problem = _reader().parse_problem_string(domain_text, problem_text)
    zero = up_problem.environment.expression_manager.Int(0)
    defaults = up_problem.fluents_defaults
    for fluent in up_problem.fluents:
        if (fluent.type.is_int_type() or fluent.type.is_real_type()) and fluent not in defaults:
            defaults[fluent] = zero
    return up_problem


@functools.lru_cache(maxsize=1)
def _reader() -> Any:
    """One unified-planning PDDLReader: building its grammar takes seconds, reading is cheap
    and leaves nothing behind between problems."""
    from unified_planning.io import PDDLReader

    return PDDLReader()


@dataclass(frozen=True, slots=True)
class Validation:
    """What unified-planning's plan validator says of a plan: valid or not, the plan's cost
    (total-cost, when the problem has costs) and the reason of a failure."""

    valid: bool
    cost: float | None
    reason: str


def validate_plan(
    problem: PlanningProblem, steps: Iterable[tuple[str, Sequence[str]]], up_problem: Any = None
) -> Validation:
    """Check a plan — ``(action, PDDL argument names)`` steps, as planners return them —
    against ``problem`` with unified-planning's sequential plan validator. ``up_problem`` is
    :func:`to_unified_planning` of ``problem`` when the caller already has it."""
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.engines.results import ValidationResultStatus
    from unified_planning.plans import ActionInstance, SequentialPlan

    if up_problem is None:
        up_problem = to_unified_planning(problem)
    instances = []
    for name, args in steps:
        if not up_problem.has_action(name):
            return Validation(False, None, f"unreadable plan: no action {name!r}")
        unknown = [a for a in args if not up_problem.has_object(a)]
        if unknown:
            return Validation(False, None, f"unreadable plan: no object {unknown[0]!r}")
        action = up_problem.action(name)
        instances.append(ActionInstance(action, [up_problem.object(a) for a in args]))
    plan = SequentialPlan(instances)
    with SequentialPlanValidator() as validator:
        result = validator.validate(up_problem, plan)
    valid = result.status is ValidationResultStatus.VALID
    cost = None
    for value in (result.metric_evaluations or {}).values():
        cost = float(value)
    reason = ""
    if not valid:
        why = result.reason.name if result.reason is not None else result.status.name
        reason = why.lower().replace("_", " ")
        if result.inapplicable_action is not None:
            reason += f": {result.inapplicable_action}"
    return Validation(valid, cost if valid else None, reason)


def fact_text(fact: Fact, problem: PlanningProblem) -> str:
    """A fact of ``problem`` as PDDL text, with the problem's object names."""
    args = [a if a in problem.domain.constants else problem.names.name(a) for a in fact.args]
    return "(" + " ".join([fact.predicate, *args]) + ")"
