"""Reading a PDDL domain with the ``pddl`` package into the plain data multihier needs.

The ``pddl`` package (0.5) reads a static numeric function of objects such as ``(dist ?a ?b)``
only under ``:numeric-fluents``, while PDDL 3.1's ``:action-costs`` allows it and Fast Downward
refuses ``:numeric-fluents``. Domains are written for the planners (``:action-costs`` alone);
before parsing, ``:numeric-fluents`` is added to the text handed to the ``pddl`` package.
"""

from __future__ import annotations

import functools
import re
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, NamedTuple

from multihier.errors import MultihierError


class DomainError(MultihierError):
    """A planning domain or its Γ mapping is malformed (names the file and the element)."""


class PddlLiteral(NamedTuple):
    """A literal of an operator: ``(predicate args...)``, negated when ``positive`` is False.

    ``args`` are variables (``?x``) or constants of the domain.
    """

    positive: bool
    predicate: str
    args: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ParsedOperator:
    """An action as read: typed parameters, predicate names, cost, STRIPS literals or None."""

    parameters: tuple[tuple[str, str], ...]
    predicates: frozenset[str]
    cost_parameters: tuple[str, ...]
    preconditions: tuple[PddlLiteral, ...] | None
    effects: tuple[PddlLiteral, ...] | None


@dataclass(frozen=True, slots=True)
class ParsedDomain:
    """A domain as read: name, requirements, types (-> parent), predicates and functions
    (-> parameter types), constants (-> type), operators."""

    name: str
    requirements: frozenset[str]
    types: dict[str, str | None]
    predicates: dict[str, tuple[str, ...]]
    functions: dict[str, tuple[str, ...]]
    constants: dict[str, str]
    operators: dict[str, ParsedOperator]


_REQUIREMENTS = re.compile(r"\(\s*:requirements\b", re.IGNORECASE)


def with_numeric_fluents(text: str) -> str:
    """``text`` with ``:numeric-fluents`` added to an ``:action-costs`` requirement list."""
    low = text.lower()
    if ":action-costs" not in low or ":numeric-fluents" in low:
        return text
    return _REQUIREMENTS.sub("(:requirements :numeric-fluents", text, count=1)


def parse_domain_text(text: str, source: str) -> ParsedDomain:
    """The domain in ``text``; raises a one-line error naming ``source`` if unreadable."""
    try:
        return _parse(text)
    except DomainError as exc:
        raise DomainError(f"{source}: {exc}") from None


@functools.lru_cache(maxsize=16)
def _parse(text: str) -> ParsedDomain:
    """The parsed domain (cached by text: the pddl package builds its grammar on every call)."""
    from pddl.parser.domain import DomainParser

    had_limit = hasattr(sys, "tracebacklimit")
    limit = getattr(sys, "tracebacklimit", None)
    try:
        d = DomainParser()(with_numeric_fluents(text))
    except Exception as exc:  # the pddl package raises lark, validation and value errors
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DomainError(f"not a PDDL domain ({first})") from None
    finally:
        # The pddl package sets sys.tracebacklimit while parsing and leaves it at 0 after an
        # error: put back what was there.
        if had_limit:
            sys.tracebacklimit = limit
        elif hasattr(sys, "tracebacklimit"):
            del sys.tracebacklimit

    def typed(terms: Iterable[Any]) -> tuple[tuple[str, str], ...]:
        return tuple((str(t), _type_of(t)) for t in terms)

    # The pddl package's names are str subclasses with a slow __eq__: keep plain strings.
    types = {str(k): (None if v is None else str(v)) for k, v in d.types.items()}
    predicates = {
        str(p.name): tuple(t for _, t in typed(p.terms))
        for p in sorted(d.predicates, key=lambda p: _position(text, "(", p.name, ":predicates"))
    }
    functions = {
        str(f.name): tuple(t for _, t in typed(f.terms))
        for f in d.functions
        if f.name != "total-cost"
    }
    constants = {str(c.name): _type_of(c) for c in d.constants}
    operators: dict[str, ParsedOperator] = {}
    # The pddl package keeps actions and predicates in sets: restore the order of the text.
    for a in sorted(d.actions, key=lambda a: _position(text, ":action", a.name)):
        pre = _literals(a.precondition)
        eff, cost = _effects(a.effect)
        operators[str(a.name)] = ParsedOperator(
            parameters=typed(a.parameters),
            predicates=frozenset(_predicate_names(a.precondition) | _predicate_names(a.effect)),
            cost_parameters=cost,
            preconditions=pre,
            effects=eff,
        )
    return ParsedDomain(
        name=str(d.name),
        requirements=frozenset(str(r) for r in d.requirements if str(r).lower() in text.lower()),
        types=types,
        predicates=predicates,
        functions=functions,
        constants=constants,
        operators=operators,
    )


def _position(text: str, before: str, name: str, section: str = "") -> int:
    """Where ``name`` first follows ``before`` in ``text`` after ``section`` (else the end)."""
    start = max(text.lower().find(section), 0) if section else 0
    pattern = re.escape(before) + r"\s*" + re.escape(name) + r"(?![A-Za-z0-9_-])"
    found = re.compile(pattern, re.IGNORECASE).search(text, start)
    return found.start() if found else len(text)


def _type_of(term: Any) -> str:
    tags = sorted(str(t) for t in term.type_tags)
    if not tags:
        return "object"
    return tags[0] if len(tags) == 1 else "(either " + " ".join(tags) + ")"


def _predicate_names(formula: Any) -> set[str]:
    """Names of every predicate anywhere in a condition or effect."""
    from pddl.logic.base import BinaryOp, QuantifiedCondition, UnaryOp
    from pddl.logic.effects import Forall, When
    from pddl.logic.predicates import Predicate

    if formula is None:
        return set()
    if isinstance(formula, Predicate):
        return {str(formula.name)}
    if isinstance(formula, BinaryOp):
        return set().union(*(_predicate_names(op) for op in formula.operands))
    if isinstance(formula, UnaryOp):
        return _predicate_names(formula.argument)
    if isinstance(formula, QuantifiedCondition):
        return _predicate_names(formula.condition)
    if isinstance(formula, When):
        return _predicate_names(formula.condition) | _predicate_names(formula.effect)
    if isinstance(formula, Forall):
        return _predicate_names(formula.effect)
    return set()  # numeric expressions, equality


def _literal(formula: Any) -> PddlLiteral | None:
    from pddl.logic.base import Not
    from pddl.logic.predicates import Predicate

    positive = True
    if isinstance(formula, Not):
        positive, formula = False, formula.argument
    if isinstance(formula, Predicate):
        return PddlLiteral(positive, str(formula.name), tuple(str(t) for t in formula.terms))
    return None


def _parts(formula: Any) -> tuple[Any, ...]:
    from pddl.logic.base import And

    if formula is None:
        return ()
    if isinstance(formula, And):
        return tuple(formula.operands)
    return (formula,)


def _literals(formula: Any) -> tuple[PddlLiteral, ...] | None:
    """The literals of a conjunction of literals, or None when it is anything richer."""
    out = []
    for part in _parts(formula):
        lit = _literal(part)
        if lit is None:
            return None
        out.append(lit)
    return tuple(out)


def _effects(formula: Any) -> tuple[tuple[PddlLiteral, ...] | None, tuple[str, ...]]:
    """The effect literals (None when richer than STRIPS) and the cost's parameters."""
    from pddl.logic.functions import Increase, NumericFunction

    out: list[PddlLiteral] | None = []
    cost: tuple[str, ...] = ()
    for part in _parts(formula):
        if isinstance(part, Increase):
            target, amount = part.operands
            if isinstance(target, NumericFunction) and target.name == "total-cost":
                if isinstance(amount, NumericFunction):
                    cost = tuple(str(t) for t in amount.terms if str(t).startswith("?"))
                continue
            out = None
            continue
        lit = _literal(part)
        if lit is None or out is None:
            out = None
            continue
        out.append(lit)
    return (None if out is None else tuple(out)), cost
