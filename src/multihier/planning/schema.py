"""Plan schemas (Sec. III-B): a compact form for a set of plans, ``(GO {b1, b2} {b3, b4, b5})``.

A :class:`PlanSchema` is a sequence of :class:`SchemaAction`, each an action name with a *set*
of symbols per parameter. It stands for the plain Cartesian product of its sets: every plan
with the same names that picks one member of each set (:func:`expand`). :func:`compress` goes
the other way, from any set of plans to schemas whose expansions are exactly that set.

PlanDown links the occurrences of one abstract symbol (it is refined alike everywhere in a
refined plan) and a product cannot express that link, so :func:`plan_down_schema` gives the
smallest schema that *contains* PlanDown(p) — each parameter's set is the set of subsymbols
that parameter takes over PlanDown(p). It is exact (expands to PlanDown(p)) when no abstract
symbol with more than one refinement occurs twice in ``p``; ``compress(plan_down(p))`` is
always exact.

>>> a = PlanSchema((SchemaAction("go", (frozenset({"b2", "b1"}), frozenset({"b3", "b4"}))),))
>>> print(a, a.count)
(GO {b1, b2} {b3, b4}) 4
>>> [str(p) for p in expand(a)]
['(GO b1 b3)', '(GO b1 b4)', '(GO b2 b3)', '(GO b2 b4)']
>>> compress(expand(a)) == (a,)
True
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

from multihier.planning.plan import (
    Action,
    OperatorTable,
    Plan,
    PlanError,
    PlanFilter,
    StateAbstractionLike,
    operator_predicates,
    plan_refinements,
)


def _members(s: frozenset[str]) -> str:
    if len(s) == 1:
        return next(iter(s))
    return "{" + ", ".join(sorted(s)) + "}"


@dataclass(frozen=True, slots=True)
class SchemaAction:
    """An action whose parameter ``j`` is any member of ``args[j]``: ``(GO {b1, b2} b3)``.

    The name is stored in lower case and written in upper case; a one-member set is written
    as its member, an empty set (no possible symbol) as ``{}``.
    """

    name: str
    args: tuple[frozenset[str], ...] = ()

    def __post_init__(self) -> None:
        head = Action(self.name)  # validates the name
        args = tuple(frozenset(s) for s in self.args)
        for s in args:
            Action(head.name, tuple(s))  # validates the members
        object.__setattr__(self, "name", head.name)
        object.__setattr__(self, "args", args)

    @classmethod
    def from_action(cls, action: Action) -> SchemaAction:
        """The schema action that stands for ``action`` alone."""
        return cls(action.name, tuple(frozenset([s]) for s in action.args))

    @property
    def count(self) -> int:
        """How many actions it stands for: the product of the sizes of its sets."""
        return math.prod(len(s) for s in self.args)

    def covers(self, action: Action) -> bool:
        """True when ``action`` is one of the actions it stands for."""
        return (
            action.name == self.name
            and len(action.args) == len(self.args)
            and all(b in s for b, s in zip(action.args, self.args, strict=True))
        )

    def __str__(self) -> str:
        return "(" + " ".join([self.name.upper(), *(_members(s) for s in self.args)]) + ")"


@dataclass(frozen=True, slots=True)
class PlanSchema:
    """A sequence of schema actions, standing for the product of all their sets."""

    actions: tuple[SchemaAction, ...] = ()

    def __post_init__(self) -> None:
        actions = tuple(self.actions)
        for a in actions:
            if not isinstance(a, SchemaAction):
                raise PlanError(f"a plan schema holds schema actions, not {a!r}")
        object.__setattr__(self, "actions", actions)

    @classmethod
    def from_plan(cls, plan: Plan) -> PlanSchema:
        """The schema that stands for ``plan`` alone."""
        return cls(tuple(SchemaAction.from_action(a) for a in plan.actions))

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self) -> Iterator[SchemaAction]:
        return iter(self.actions)

    @property
    def count(self) -> int:
        """How many plans it stands for (``len(list(expand(self)))``), without enumerating."""
        return math.prod(a.count for a in self.actions)

    def covers(self, plan: Plan) -> bool:
        """True when ``plan`` is one of the plans it stands for."""
        return len(plan.actions) == len(self.actions) and all(
            s.covers(a) for s, a in zip(self.actions, plan.actions, strict=True)
        )

    def symbols(self) -> frozenset[str]:
        """Every symbol in some set of the schema."""
        return frozenset(b for a in self.actions for s in a.args for b in s)

    def __str__(self) -> str:
        return " ".join(str(a) for a in self.actions) if self.actions else "{}"


# -- expansion and compression ---------------------------------------------------------------------

Shape = tuple[tuple[str, int], ...]
"""Action names and arities of a plan: the plans of one schema share it."""

Box = tuple[frozenset[str], ...]
"""The sets of a schema, flattened over its actions."""


def _build(shape: Shape, flat: Sequence[str]) -> Plan:
    actions = []
    start = 0
    for name, n in shape:
        actions.append(Action(name, tuple(flat[start : start + n])))
        start += n
    return Plan(tuple(actions))


def _schema(shape: Shape, box: Box) -> PlanSchema:
    actions = []
    start = 0
    for name, n in shape:
        actions.append(SchemaAction(name, box[start : start + n]))
        start += n
    return PlanSchema(tuple(actions))


def expand(schema: PlanSchema) -> Iterator[Plan]:
    """Every plan ``schema`` stands for, without repetition, members taken in sorted order."""
    shape = tuple((a.name, len(a.args)) for a in schema.actions)
    sets = [sorted(s) for a in schema.actions for s in a.args]
    for flat in itertools.product(*sets):
        yield _build(shape, flat)


def _merge(boxes: set[Box], width: int) -> set[Box]:
    """Merge disjoint boxes that differ in one coordinate only, coordinate by coordinate (last
    first), until no two can be merged. Two boxes equal outside coordinate ``k`` are disjoint
    in ``k``, so their union is again a box: the union of all boxes is kept, and they stay
    pairwise disjoint."""
    changed = True
    while changed:
        changed = False
        for k in reversed(range(width)):
            by_rest: dict[Box, set[str]] = {}
            for box in boxes:
                by_rest.setdefault(box[:k] + box[k + 1 :], set()).update(box[k])
            if len(by_rest) < len(boxes):
                changed = True
                boxes = {(*rest[:k], frozenset(m), *rest[k:]) for rest, m in by_rest.items()}
    return boxes


def _key(schema: PlanSchema) -> tuple[int, tuple[tuple[str, tuple[tuple[str, ...], ...]], ...]]:
    """Shorter schemas first, then by names and sorted members."""
    return len(schema), tuple(
        (a.name, tuple(tuple(sorted(s)) for s in a.args)) for a in schema.actions
    )


def compress(plans: Iterable[Plan]) -> tuple[PlanSchema, ...]:
    """Pairwise disjoint schemas whose expansions together are exactly the set of ``plans``.

    Plans are grouped by their action names and arities; within a group, schemas that differ
    in one parameter set only are merged (greedily, parameter by parameter, the last first,
    until nothing merges). The result does not depend on the order of ``plans``, is sorted
    (shorter schemas first), and its counts add up to the number of distinct plans. A
    non-empty product-shaped set compresses to its one schema: ``compress(expand(s)) == (s,)``
    whenever ``s.count > 0``.
    The result is not always the fewest schemas possible (that problem is NP-hard).
    """
    groups: dict[Shape, set[Box]] = {}
    for p in plans:
        shape = tuple((a.name, len(a.args)) for a in p.actions)
        box = tuple(frozenset([s]) for a in p.actions for s in a.args)
        groups.setdefault(shape, set()).add(box)
    out = [
        _schema(shape, box)
        for shape, boxes in groups.items()
        for box in _merge(boxes, sum(n for _, n in shape))
    ]
    return tuple(sorted(out, key=_key))


# -- schemas and the abstraction -------------------------------------------------------------------


def plan_down_schema(
    plan: Plan, sa: StateAbstractionLike, *, allowed: PlanFilter | None = None
) -> PlanSchema:
    """The compact form of PlanDown(p), computed without enumerating it: each parameter gets
    the refinements of its symbol (:func:`plan_refinements`, ``allowed`` applied).

    ``expand`` of it contains PlanDown(p) and equals it when no abstract symbol with more
    than one refinement occurs twice in ``p`` (a product cannot say "refined alike"); each
    parameter's set is exactly what that parameter takes over PlanDown(p) when PlanDown(p) is
    not empty. Raises :class:`AbstractionError` for a symbol without subsymbols.
    """
    options = plan_refinements(plan, sa, allowed=allowed)
    return PlanSchema(
        tuple(
            SchemaAction(a.name, tuple(frozenset(options[s]) for s in a.args)) for a in plan.actions
        )
    )


def schema_up(
    schema: PlanSchema, sa: StateAbstractionLike, operators: OperatorTable
) -> PlanSchema | None:
    """PlanUp of a schema: each set mapped by κ, or None when τ is undefined on a predicate of
    one of its operators or κ on one of its members (so PlanUp is undefined on its plans).

    κ is a function, so the image of a product is the product of the images: ``expand`` of
    the result is exactly ``{plan_up(p) for p in expand(schema)}``.
    """
    out = []
    for a in schema.actions:
        if any(sa.tau(p) is None for p in operator_predicates(a.name, operators)):
            return None
        sets = []
        for members in a.args:
            image = set()
            for b in members:
                up = sa.kappa(b)
                if up is None:
                    return None
                image.add(up)
            sets.append(frozenset(image))
        out.append(SchemaAction(a.name, tuple(sets)))
    return PlanSchema(tuple(out))
