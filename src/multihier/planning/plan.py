"""Plans and their translation along an abstraction (Sec. III-A): ActionUp, PlanUp, ActionDown,
PlanDown (the plan refinement function, PRF).

An :class:`Action` is an operator instantiated on symbol ids (vertex ids of one level), a
:class:`Plan` a sequence of actions. Every function here is pure and works through a *state
abstraction* (:class:`StateAbstractionLike`, built from a graph abstraction by Ψa): ``kappa``
(κ, the paper's π) abstracts a parameter, ``kappa_inverse`` refines it, ``tau`` (τ, the paper's
ξ) abstracts a predicate name.

- **ActionUp** is partial: defined iff τ is defined on every predicate of the operator
  (pre ∪ post) and κ on every parameter; it keeps the name and maps the parameters by κ.
- **PlanUp** is the plan of the ActionUps, undefined when one of them is.
- **ActionDown** gives every combination of refinements of the parameters (each in κ⁻¹ of its
  symbol), with repeated parameters refined alike.
- **PlanDown** gives every combination over the whole plan, and *within one refined plan an
  abstract symbol is refined to the same subsymbol everywhere it occurs* (the paper's x1/x2
  condition). Hence PlanUp(p′) = p for every p′ in PlanDown(p).

The paper's example (Sec. III-B), with c1 = {b1, b2} and c2 = {b3, b4, b5}:

>>> from types import SimpleNamespace
>>> groups = {"c1": {"b1", "b2"}, "c2": {"b3", "b4", "b5"}}
>>> sa = SimpleNamespace(kappa_inverse=lambda s: frozenset(groups.get(s, ())))
>>> p = Plan((Action("GO", ("c1", "c2")),))
>>> print(p, plan_down_count(p, sa))
(GO c1 c2) 6
>>> [str(q) for q in sorted(plan_down(p, sa))][:2]
['(GO b1 b3)', '(GO b1 b4)']
"""

from __future__ import annotations

import difflib
import itertools
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

from multihier.errors import AbstractionError, MultihierError, UnknownSymbolError

OperatorTable = Mapping[str, frozenset[str]]
"""Action name -> names of the predicates in the operator's pre ∪ post conditions."""

ParamFilter = Callable[[int, str], bool]
"""``allowed(j, b)``: may subsymbol ``b`` stand at parameter ``j`` (0-based) of the action?"""

PlanFilter = Callable[[int, int, str], bool]
"""``allowed(i, j, b)``: may ``b`` stand at parameter ``j`` of action ``i`` (both 0-based)?"""


class PlanError(MultihierError):
    """A plan or action is malformed, or cannot be refined as asked."""


class TooManyPlansError(PlanError):
    """PlanDown would yield more plans than the caller's limit."""

    def __init__(self, plan: Plan, count: int, limit: int) -> None:
        self.plan = plan
        self.count = count
        self.limit = limit
        super().__init__(
            f"PlanDown of {plan} yields {count} plans, more than the limit of {limit} "
            "(plan_down_schema gives the compact form)"
        )


class StateAbstractionLike(Protocol):
    """What plan translation needs of a state abstraction ``As = (Q, S, τ, κ)`` (Ψa)."""

    def kappa(self, param: str, /) -> str | None:
        """κ(param): the symbol one abstraction up, or None where κ is undefined."""
        ...

    def kappa_inverse(self, param: str, /) -> frozenset[str]:
        """κ⁻¹(param): the subsymbols of ``param`` (empty for a symbol of no upper level)."""
        ...

    def tau(self, predicate: str, /) -> str | None:
        """τ(predicate): the abstract predicate name, or None where τ is undefined."""
        ...


def _is_symbol(s: object) -> bool:
    return isinstance(s, str) and bool(s) and not any(c.isspace() for c in s)


@dataclass(frozen=True, slots=True, order=True)
class Action:
    """An operator instantiated on symbols: ``(GO b1 b3)``.

    The name is stored in lower case (PDDL names are case-insensitive; the planners return
    them in lower case); ``str`` writes it in upper case, as the paper does. Symbols are ids
    without white space, kept as given.
    """

    name: str
    args: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not _is_symbol(self.name):
            raise PlanError(f"an action name must be a word without spaces, got {self.name!r}")
        object.__setattr__(self, "name", self.name.lower())
        args = tuple(self.args)
        for s in args:
            if not _is_symbol(s):
                raise PlanError(f"action {self.name!r}: parameter {s!r} is no symbol id")
        object.__setattr__(self, "args", args)

    def __str__(self) -> str:
        return "(" + " ".join([self.name.upper(), *self.args]) + ")"


@dataclass(frozen=True, slots=True, order=True)
class Plan:
    """A sequence of actions, written ``(GO b1 b2) (GO b2 b3)``; the empty plan is ``{}``."""

    actions: tuple[Action, ...] = ()

    def __post_init__(self) -> None:
        actions = tuple(self.actions)
        for a in actions:
            if not isinstance(a, Action):
                raise PlanError(f"a plan holds actions, not {a!r}")
        object.__setattr__(self, "actions", actions)

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self) -> Iterator[Action]:
        return iter(self.actions)

    def symbols(self) -> frozenset[str]:
        """Every symbol that some action of the plan takes as a parameter."""
        return frozenset(s for a in self.actions for s in a.args)

    def __str__(self) -> str:
        return " ".join(str(a) for a in self.actions) if self.actions else "{}"


# -- ActionUp / PlanUp -----------------------------------------------------------------------------


def operator_predicates(name: str, operators: OperatorTable) -> frozenset[str]:
    """The predicate names of operator ``name`` (looked up case-insensitively). Raises
    :class:`UnknownSymbolError`, with close names as suggestions, for a name with no operator."""
    found = operators.get(name)
    if found is not None:
        return found
    for key, value in operators.items():
        if key.lower() == name:
            return value
    close = difflib.get_close_matches(name, [k.lower() for k in operators], n=3)
    raise UnknownSymbolError(name, "the operators of the domain", close)


def action_up(action: Action, sa: StateAbstractionLike, operators: OperatorTable) -> Action | None:
    """ActionUp: the action one abstraction up, or None where ActionUp is undefined.

    Defined iff τ is defined on every predicate of the operator (``operators[action.name]``)
    and κ on every parameter; then the name is kept and each parameter mapped by κ. (The
    paper asks κ of the parameters of each predicate; in an operator every parameter occurs in
    some predicate.) Raises :class:`UnknownSymbolError` for an action name with no operator.
    """
    if any(sa.tau(p) is None for p in operator_predicates(action.name, operators)):
        return None
    args = []
    for s in action.args:
        up = sa.kappa(s)
        if up is None:
            return None
        args.append(up)
    return Action(action.name, tuple(args))


@dataclass(frozen=True, slots=True)
class PlanUpResult:
    """PlanUp applied action by action: ``images[i]`` is ActionUp of action ``i``, or None."""

    source: Plan
    images: tuple[Action | None, ...]

    @property
    def undefined(self) -> tuple[int, ...]:
        """The (0-based) positions of the actions that ActionUp leaves undefined."""
        return tuple(i for i, a in enumerate(self.images) if a is None)

    @property
    def plan(self) -> Plan | None:
        """PlanUp of the source: the plan of the images, or None when one is undefined."""
        if self.undefined:
            return None
        return Plan(tuple(a for a in self.images if a is not None))

    @property
    def defined(self) -> Plan:
        """The plan of the defined images, in order (the undefined ones dropped)."""
        return Plan(tuple(a for a in self.images if a is not None))

    def __str__(self) -> str:
        if not self.images:
            return "{}"
        return " ".join("N/A" if a is None else str(a) for a in self.images)


def plan_up_partial(plan: Plan, sa: StateAbstractionLike, operators: OperatorTable) -> PlanUpResult:
    """ActionUp of every action of ``plan``, undefined ones kept as None (reported "N/A")."""
    return PlanUpResult(plan, tuple(action_up(a, sa, operators) for a in plan.actions))


def plan_up(plan: Plan, sa: StateAbstractionLike, operators: OperatorTable) -> Plan | None:
    """PlanUp: the plan of the ActionUps of ``plan``, or None when one of them is undefined."""
    out = []
    for a in plan.actions:
        up = action_up(a, sa, operators)
        if up is None:
            return None
        out.append(up)
    return Plan(tuple(out))


# -- ActionDown / PlanDown -------------------------------------------------------------------------


def _options(
    symbols: Sequence[str],
    sa: StateAbstractionLike,
    allowed: Callable[[int, str], bool] | None,
    where: Callable[[int], str],
) -> dict[str, tuple[str, ...]]:
    """For each distinct symbol of ``symbols`` (in order of first occurrence), its sorted
    refinements allowed at *every* position where it occurs. Raises AbstractionError for a
    symbol without subsymbols (footnote 9: refinement is total)."""
    positions: dict[str, list[int]] = {}
    for k, s in enumerate(symbols):
        positions.setdefault(s, []).append(k)
    options: dict[str, tuple[str, ...]] = {}
    for s, ks in positions.items():
        subs = sa.kappa_inverse(s)
        if not subs:
            raise AbstractionError(
                f"symbol {s!r} ({where(ks[0])}) has no subsymbol to refine to: κ⁻¹ is empty"
            )
        options[s] = tuple(
            sorted(b for b in subs if allowed is None or all(allowed(k, b) for k in ks))
        )
    return options


def _substitutions(options: Mapping[str, tuple[str, ...]]) -> Iterator[dict[str, str]]:
    """Every choice of one option per symbol, as a map from each symbol to its choice."""
    distinct = list(options)
    for choice in itertools.product(*(options[s] for s in distinct)):
        yield dict(zip(distinct, choice, strict=True))


def action_down(
    action: Action, sa: StateAbstractionLike, allowed: ParamFilter | None = None
) -> frozenset[Action]:
    """ActionDown: every refinement of ``action`` one abstraction down.

    Each refined action has the same name and length, parameter ``j`` in κ⁻¹ of the abstract
    parameter ``j``, repeated parameters refined alike, and every combination is present.
    With ``allowed``, only subsymbols it admits are used (a repeated parameter's subsymbol must
    be admitted at each of its positions); the result may then be empty. Raises
    :class:`AbstractionError` for a parameter without subsymbols.
    """
    options = _options(action.args, sa, allowed, lambda j: f"parameter {j + 1} of {action}")
    return frozenset(
        Action(action.name, tuple(m[s] for s in action.args)) for m in _substitutions(options)
    )


def _flat(plan: Plan) -> tuple[list[str], list[tuple[int, int]]]:
    symbols = [s for a in plan.actions for s in a.args]
    slots = [(i, j) for i, a in enumerate(plan.actions) for j in range(len(a.args))]
    return symbols, slots


def plan_refinements(
    plan: Plan, sa: StateAbstractionLike, *, allowed: PlanFilter | None = None
) -> dict[str, tuple[str, ...]]:
    """For each distinct symbol of ``plan`` (in order of first occurrence), the subsymbols it
    may be refined to in PlanDown: κ⁻¹ of it, sorted, restricted to those ``allowed`` admits
    at every position where the symbol occurs. Raises :class:`AbstractionError` for a symbol
    without subsymbols."""
    symbols, slots = _flat(plan)

    def ok(k: int, b: str) -> bool:
        return allowed is None or allowed(slots[k][0], slots[k][1], b)

    def where(k: int) -> str:
        i, j = slots[k]
        return f"parameter {j + 1} of action {i + 1}, {plan.actions[i]}"

    return _options(symbols, sa, ok if allowed is not None else None, where)


def plan_down_count(
    plan: Plan, sa: StateAbstractionLike, *, allowed: PlanFilter | None = None
) -> int:
    """The number of plans PlanDown yields: the product, over the distinct symbols of the
    plan, of the number of their refinements. Computed without enumerating."""
    return math.prod(len(o) for o in plan_refinements(plan, sa, allowed=allowed).values())


def iter_plan_down(
    plan: Plan, sa: StateAbstractionLike, *, allowed: PlanFilter | None = None
) -> Iterator[Plan]:
    """PlanDown, lazily and without repetition, in a fixed order (refinements sorted by id).
    Symbols without subsymbols raise :class:`AbstractionError` at the call, not on iteration."""
    options = plan_refinements(plan, sa, allowed=allowed)

    def generate() -> Iterator[Plan]:
        for m in _substitutions(options):
            yield Plan(tuple(Action(a.name, tuple(m[s] for s in a.args)) for a in plan.actions))

    return generate()


def plan_down(
    plan: Plan,
    sa: StateAbstractionLike,
    *,
    allowed: PlanFilter | None = None,
    limit: int | None = None,
) -> frozenset[Plan]:
    """PlanDown (PRF): every refinement of ``plan`` one abstraction down.

    Each refined plan has the same length, its ``i``-th action is in ActionDown of the ``i``-th
    abstract action, and an abstract symbol is refined to the same subsymbol everywhere it
    occurs in it; every such plan is present, so every action of ActionDown(aᵢ) appears at
    position ``i`` of some refined plan. ``allowed`` restricts the subsymbols as in
    :func:`plan_refinements`. Raises :class:`TooManyPlansError` (counting first) when there
    would be more than ``limit`` plans, and :class:`AbstractionError` for a symbol without
    subsymbols.
    """
    if limit is not None:
        count = plan_down_count(plan, sa, allowed=allowed)
        if count > limit:
            raise TooManyPlansError(plan, count, limit)
    return frozenset(iter_plan_down(plan, sa, allowed=allowed))
