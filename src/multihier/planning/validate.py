"""Checking plans in process: a plan simulator and a relaxed reachability test.

:func:`check_plan` applies a plan, step by step, to the initial facts of a
:class:`~multihier.planning.problem.PlanningProblem` with the domain's STRIPS operators
(preconditions with negation, add and delete effects) and checks every precondition, the
arguments' types and, at the end, the goal. It works on facts over vertex ids, takes time
linear in the plan's length, and serves where unified-planning's validator (the independent
judge, :func:`~multihier.planning.pddl_text.validate_plan`) is too slow: UP's problems grow with
the square of the number of objects.

:func:`relaxed_reachability` computes every fact reachable when delete effects are ignored
(negative preconditions hold where the fact is false initially or some reachable action deletes
it). A goal that is not relaxed-reachable is unreachable: a sound, planner-free unsolvability
test. It also says which facts no reachable action deletes (a locked door nobody can unlock),
which HPWA uses to diagnose why a region could not be refined.

>>> from multihier.model import AnnotatedGraph, Edge, Vertex
>>> from multihier.planning.domain import builtin_domain
>>> from multihier.planning.plan import Action, Plan
>>> from multihier.planning.problem import build_problem
>>> g = AnnotatedGraph([Vertex("a"), Vertex("d", "door", annotations={"state": "closed"}),
...                     Vertex("b")], [Edge("ad", "a", "d"), Edge("db", "d", "b")])
>>> p = build_problem(g, builtin_domain("indoor"), robot="a", goal="(robot-at b)")
>>> check_plan(p, Plan((Action("go", ("a", "d")),))).message
'step 1 (GO a d): precondition (not (closed d)) does not hold'
>>> check_plan(p, Plan((Action("open", ("d", "a")), Action("go", ("a", "d")),
...                     Action("go", ("d", "b"))))).valid
True
>>> relaxed_reachability(p).goal_reachable
True
"""

from __future__ import annotations

import threading
from collections import OrderedDict, defaultdict
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from multihier.errors import MultihierError
from multihier.planning._pddl_parse import PddlLiteral
from multihier.planning.domain import Domain, Operator
from multihier.planning.plan import Action, Plan
from multihier.planning.problem import PlanningProblem
from multihier.planning.state import Fact


class PlanCheckError(MultihierError):
    """A domain whose operators are richer than STRIPS with negation cannot be simulated."""


@dataclass(frozen=True, slots=True)
class PlanCheck:
    """The outcome of :func:`check_plan`.

    ``valid`` when every step was applicable and the goal holds at the end; else ``step`` is the
    1-based index of the first failing step (None when only the goal fails) and ``message`` one
    line naming the step and the literal. ``state`` holds the facts after the last applied step.
    """

    valid: bool
    step: int | None
    message: str
    state: frozenset[Fact]


def _strips(
    op: Operator, domain: Domain
) -> tuple[tuple[PddlLiteral, ...], tuple[PddlLiteral, ...]]:
    if op.preconditions is None or op.effects is None:
        raise PlanCheckError(
            f"domain {domain.name!r}: operator {op.name!r} is richer than STRIPS with negation "
            "and cannot be simulated"
        )
    return op.preconditions, op.effects


def _ground(lit: PddlLiteral, binding: Mapping[str, str]) -> Fact:
    return Fact(lit.predicate, tuple(binding.get(a, a) for a in lit.args))


def _type_ok(problem: PlanningProblem, arg: str, wanted: str) -> bool:
    domain = problem.domain
    if wanted == "object":
        return True
    have = problem.objects.get(arg) or domain.constants.get(arg)
    if have is None:
        return False
    if wanted.startswith("(either"):
        return any(have in domain.subtypes(t) for t in wanted[1:-1].split()[1:])
    return have in domain.subtypes(wanted)


def check_plan(problem: PlanningProblem, plan: Plan | Iterable[Action]) -> PlanCheck:
    """Simulate ``plan`` (actions over vertex ids) from the problem's initial facts.

    Returns a :class:`PlanCheck`; raises :class:`PlanCheckError` for an operator richer than
    STRIPS with negation. Deletes are applied before adds, as PDDL says.
    """
    domain = problem.domain
    state = set(problem.init)
    actions = plan.actions if isinstance(plan, Plan) else tuple(plan)
    typed: dict[tuple[str, str], bool] = {}  # (argument, type) -> whether it is of the type
    for i, action in enumerate(actions, start=1):
        op = domain.operators.get(action.name)
        if op is None:
            return PlanCheck(False, i, f"step {i} {action}: no operator {action.name!r}", _f(state))
        if len(op.parameters) != len(action.args):
            return PlanCheck(
                False,
                i,
                f"step {i} {action}: {op.name} takes {len(op.parameters)} argument(s), "
                f"not {len(action.args)}",
                _f(state),
            )
        for (var, wanted), arg in zip(op.parameters, action.args, strict=True):
            ok = typed.get((arg, wanted))
            if ok is None:
                ok = typed[(arg, wanted)] = _type_ok(problem, arg, wanted)
            if not ok:
                what = "no object of the problem" if arg not in problem.objects else "not of type"
                detail = f"{what} {wanted}" if what == "not of type" else what
                return PlanCheck(
                    False, i, f"step {i} {action}: {var} = {arg!r} is {detail}", _f(state)
                )
        binding = {var: arg for (var, _), arg in zip(op.parameters, action.args, strict=True)}
        pre, eff = _strips(op, domain)
        for lit in pre:
            fact = _ground(lit, binding)
            if (fact in state) != lit.positive:
                shown = str(fact) if lit.positive else f"(not {fact})"
                return PlanCheck(
                    False, i, f"step {i} {action}: precondition {shown} does not hold", _f(state)
                )
        adds = [_ground(lit, binding) for lit in eff if lit.positive]
        for lit in eff:
            if not lit.positive:
                state.discard(_ground(lit, binding))
        state.update(adds)
    for fact in problem.goal:
        if fact not in state:
            return PlanCheck(False, None, f"goal {fact} does not hold after the plan", _f(state))
    return PlanCheck(True, None, "", _f(state))


def _f(state: set[Fact]) -> frozenset[Fact]:
    return frozenset(state)


# -- relaxed reachability -----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Relaxed:
    """Relaxed reachability (delete effects ignored): ``facts`` every reachable fact,
    ``deleted`` the facts some reachable action deletes, ``goal_reachable`` whether every goal
    fact is among ``facts``."""

    facts: frozenset[Fact]
    deleted: frozenset[Fact]
    goal_reachable: bool

    def kept(self, initial: Iterable[Fact]) -> frozenset[Fact]:
        """The facts of ``initial`` that no reachable action deletes."""
        return frozenset(f for f in initial if f not in self.deleted)


class _Index:
    """Facts by predicate and by (predicate, position, value), for joins."""

    def __init__(self) -> None:
        self.by_pred: dict[str, list[tuple[str, ...]]] = defaultdict(list)
        self.by_arg: dict[tuple[str, int, str], list[tuple[str, ...]]] = defaultdict(list)

    def add(self, fact: Fact) -> None:
        self.by_pred[fact.predicate].append(fact.args)
        for k, a in enumerate(fact.args):
            self.by_arg[(fact.predicate, k, a)].append(fact.args)

    def candidates(self, lit: PddlLiteral, binding: Mapping[str, str]) -> list[tuple[str, ...]]:
        best: list[tuple[str, ...]] | None = None
        for k, a in enumerate(lit.args):
            value = binding.get(a, None if a.startswith("?") else a)
            if value is not None:
                found = self.by_arg.get((lit.predicate, k, value), [])
                if best is None or len(found) < len(best):
                    best = found
        return list(best if best is not None else self.by_pred.get(lit.predicate, []))


def _unify(
    lit: PddlLiteral, args: tuple[str, ...], binding: dict[str, str]
) -> dict[str, str] | None:
    if len(args) != len(lit.args):
        return None
    out = dict(binding)
    for var, value in zip(lit.args, args, strict=True):
        if var.startswith("?"):
            bound = out.get(var)
            if bound is None:
                out[var] = value
            elif bound != value:
                return None
        elif var != value:
            return None
    return out


_Entry = tuple[list[PddlLiteral], list[PddlLiteral], tuple[PddlLiteral, ...]]
"""An operator as (positive preconditions, negative preconditions, effects)."""

_NOT = "\0not"  # marks, on the agenda, an initial fact that some reached action deletes


def _order(literals: list[PddlLiteral], binding: Mapping[str, str]) -> list[PddlLiteral]:
    """A join order: next always the literal with the most variables bound so far."""
    bound = set(binding)
    rest = list(literals)
    out = []
    while rest:
        best = max(rest, key=lambda lit: sum(a in bound or not a.startswith("?") for a in lit.args))
        rest.remove(best)
        out.append(best)
        bound.update(a for a in best.args if a.startswith("?"))
    return out


class _Relaxer:
    """The fixpoint of :func:`relaxed_reachability`."""

    def __init__(self, problem: PlanningProblem) -> None:
        self.init = problem.init
        self.ops: list[_Entry] = []
        for op in problem.domain.operators.values():
            pre, eff = _strips(op, problem.domain)
            positive = [lit for lit in pre if lit.positive]
            negative = [lit for lit in pre if not lit.positive]
            self.ops.append((positive, negative, eff))
        self.known: set[Fact] = set()
        self.deleted: set[Fact] = set()
        self.index = _Index()
        self.agenda: list[Fact] = []
        self.orders: dict[tuple[int, int], list[PddlLiteral]] = {}

    def learn(self, fact: Fact) -> None:
        if fact not in self.known:
            self.known.add(fact)
            self.index.add(fact)
            self.agenda.append(fact)

    def negated_ok(self, lit: PddlLiteral, binding: Mapping[str, str]) -> bool:
        if any(a.startswith("?") and a not in binding for a in lit.args):
            return True
        fact = _ground(lit, binding)
        return fact not in self.init or fact in self.deleted

    def fire(self, binding: Mapping[str, str], eff: tuple[PddlLiteral, ...]) -> None:
        for lit in eff:
            if any(a.startswith("?") and a not in binding for a in lit.args):
                continue  # an effect on a parameter no precondition binds: not grounded here
            fact = _ground(lit, binding)
            if lit.positive:
                self.learn(fact)
            elif fact not in self.deleted:
                self.deleted.add(fact)
                if fact in self.init:
                    self.agenda.append(Fact(_NOT, (fact.predicate, *fact.args)))

    def joins(self, rest: list[PddlLiteral], binding: dict[str, str]) -> Iterator[dict[str, str]]:
        """Every extension of ``binding`` that satisfies the literals ``rest``, in order."""
        if not rest:
            yield binding
            return
        lit, others = rest[0], rest[1:]
        for args in self.index.candidates(lit, binding):
            b = _unify(lit, args, binding)
            if b is not None:
                yield from self.joins(others, b)

    def trigger(self, binding: dict[str, str], key: tuple[int, int], entry: _Entry) -> None:
        """Fire ``entry`` for every completion of ``binding``; ``key`` names the literal that
        bound it (operator index, k-th positive literal, or ``-1 - j`` for negative j)."""
        order = self.orders.get(key)
        if order is None:
            positive = entry[0]
            k = key[1]
            rest = positive[:k] + positive[k + 1 :] if k >= 0 else positive
            order = self.orders[key] = _order(rest, binding)
        _, negative, eff = entry
        for full in list(self.joins(order, binding)):
            if all(self.negated_ok(lit, full) for lit in negative):
                self.fire(full, eff)

    def run(self) -> None:
        for i, entry in enumerate(self.ops):
            if not entry[0]:  # no positive precondition: fires once
                self.trigger({}, (i, -1), entry)
        for fact in self.init:
            self.learn(fact)
        while self.agenda:
            fact = self.agenda.pop()
            if fact.predicate == _NOT:
                self.newly_false(fact.args[0], fact.args[1:])
                continue
            for i, entry in enumerate(self.ops):
                for k, lit in enumerate(entry[0]):
                    if lit.predicate == fact.predicate:
                        b = _unify(lit, fact.args, {})
                        if b is not None:
                            self.trigger(b, (i, k), entry)

    def newly_false(self, predicate: str, args: tuple[str, ...]) -> None:
        for i, entry in enumerate(self.ops):
            for j, lit in enumerate(entry[1]):
                if lit.predicate == predicate:
                    b = _unify(lit, args, {})
                    if b is not None:
                        self.trigger(b, (i, -1 - j), entry)


def relaxed_reachability(problem: PlanningProblem) -> Relaxed:
    """Every fact reachable from the problem's initial facts when deletes are ignored.

    Semi-naive: each new fact is joined once with the facts known so far, for every
    precondition literal it matches. A negative precondition ``(not p)`` holds when ``p`` is
    false initially or some reached action deletes it; one whose variables the positive
    literals leave unbound is taken to hold (over-approximating keeps the test sound).
    Returns a :class:`Relaxed` (remembered: :data:`RELAXED_KEPT`); raises
    :class:`PlanCheckError` for an operator richer than STRIPS with negation.
    """
    key = (id(problem.domain), problem.init, problem.goal)
    with _RELAXED_LOCK:
        found = _RELAXED.get(key)
        if found is not None and found[0] is problem.domain:
            _RELAXED.move_to_end(key)
            return found[1]
    r = _Relaxer(problem)
    r.run()
    goal_ok = all(f in r.known for f in problem.goal)
    made = Relaxed(frozenset(r.known), frozenset(r.deleted), goal_ok)
    with _RELAXED_LOCK:
        _RELAXED[key] = (problem.domain, made)
        while len(_RELAXED) > RELAXED_KEPT:
            _RELAXED.popitem(last=False)
    return made


RELAXED_KEPT = 256
"""How many outcomes of :func:`relaxed_reachability` a process remembers: it depends only on
the domain, the initial facts and the goal, and HPWA (of every session of a world) meets the
same problems again."""

_RELAXED: OrderedDict[tuple[Any, ...], tuple[Domain, Relaxed]] = OrderedDict()
_RELAXED_LOCK = threading.Lock()
