"""How a plan is told to a person (Sec. III-A 3 and III-B): PlanDown, PlanUp, readings.

A plan of some level of the planning hierarchy is refined to the ground (PlanDown) and abstracted
into the person's communication hierarchy (PlanUp) at each of its levels:

- **PlanDown, type-filtered.** Each parameter of each action is refined, on its own, to the
  ground vertices of its symbol that can stand there: a ground vertex may take parameter ``?p``
  of an operator only if every precondition of the operator on ``?p`` over a predicate that no
  operator adds holds of it in the initial ground state (``ask ?person``: ``(at ?person ?place)``
  and ``(holds ?person ?key)`` — only people; ``go ?to``: ``(nav ?from ?to)`` — only places and
  doors). Parameters are refined independently (a product, as a plan schema is), so a symbol
  that stands for a key, a key box and a place in one abstract action (``(TAKE a7 a7 a7)``) reads
  ``(TAKE key4 keybox r7)``.
- **PlanUp** of the ground schema into level ``k`` of the person's hierarchy (Ψa of the
  abstraction from the ground to ``k``), action by action; an action whose ActionUp is undefined
  there (GO at a level of one symbol) is "N/A", as in Fig. 7.

Each level is shown as plan schemas in the person's labels, symbols in the order of their level,
and as a *reading*: navigation as the destinations it goes to ("GO to Corridor 2", "GO to Room
7"; consecutive identical ones merged), the other actions as what is asked of whom ("TAKE a Key
from the KeyBox", "ASK {Mark, Mary} for a Key"; above the ground a key is "a Key"). Several plans
shown as one have one reading, their words joined step by step (:meth:`Reporter.merge`). A
ground plan is read step by step and abbreviated as
:mod:`multihier.interaction.ground_reading` describes.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from multihier.interaction.ground_reading import _PLACEHOLDER, TEMPLATES, GroundReading
from multihier.interaction.memories import MEMOS_KEPT, VIEWS_KEPT, _memos
from multihier.interaction.report import (
    LevelView,
    PlannedAction,
    Report,
    SchemaView,
    Step,
    members_text,
)
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import Domain
from multihier.planning.plan import Plan
from multihier.planning.schema import PlanSchema, SchemaAction, schema_up
from multihier.planning.state import Fact, StateAbstraction, psi_a

#: Above the ground, an object of these vertex types is named by its kind, not by its label.
GENERIC: Mapping[str, str] = {"key": "a Key"}


# -- type-filtered PlanDown -------------------------------------------------------------------


def slot_candidates(domain: Domain, init: Iterable[Fact]) -> dict[tuple[str, int], frozenset[str]]:
    """For each (operator, parameter index) that some precondition constrains, the ground
    vertices that may stand there (module notes); a slot absent from the result is free.

    Only positive preconditions over predicates that no operator adds count: such a fact holds
    in a reachable state only if it holds initially. An operator whose preconditions or
    effects are not plain literals constrains nothing.
    """
    added: set[str] = set()
    for op in domain.operators.values():
        if op.effects is None:
            return {}
        added.update(lit.predicate for lit in op.effects if lit.positive)
    by_predicate: dict[str, list[tuple[str, ...]]] = {}
    for f in init:
        by_predicate.setdefault(f.predicate, []).append(f.args)
    out: dict[tuple[str, int], frozenset[str]] = {}
    for name, op in domain.operators.items():
        if op.preconditions is None:
            continue
        variables = [v for v, _ in op.parameters]
        for lit in op.preconditions:
            if not lit.positive or lit.predicate in added:
                continue
            rows = by_predicate.get(lit.predicate, [])
            for pos, arg in enumerate(lit.args):
                if arg not in variables:
                    continue
                j = variables.index(arg)
                here = frozenset(r[pos] for r in rows if pos < len(r))
                out[(name, j)] = out[(name, j)] & here if (name, j) in out else here
    return out


# -- the reporter -----------------------------------------------------------------------------


class Reporter(GroundReading):
    """Tells plans to one person: holds what does not change between reports (the slots'
    candidates, Ψa of the person's abstractions, the order of their symbols) and remembers
    the views it made (a view depends only on the ground schema, the level and the start)."""

    def __init__(
        self,
        ground: AnnotatedGraph,
        person: Hierarchy,
        domain: Domain,
        init: Iterable[Fact],
    ) -> None:
        self._ground = ground
        self._person = person
        self._domain = domain
        init = frozenset(init)
        self._slots = slot_candidates(domain, init)
        self._operators = domain.operator_table()
        self._sa: dict[int, StateAbstraction] = {}
        self._order: dict[int, dict[str, int]] = {}
        for k, graph in enumerate(person.levels):
            self._order[k] = {v: i for i, v in enumerate(graph.vertices)}
        memos = _memos(ground, person, domain, init)
        self._views: dict[tuple[PlanSchema, int, str], LevelView] = memos.views
        self._ups = memos.ups
        self._downs = memos.downs

    @property
    def person(self) -> Hierarchy:
        return self._person

    def _state_abstraction(self, level: int) -> StateAbstraction:
        if level not in self._sa:
            self._sa[level] = psi_a(self._person.abstraction(0, level), self._domain)
        return self._sa[level]

    def ground_schema(self, plan: Plan, hierarchy: Hierarchy | None, level: int) -> PlanSchema:
        """PlanDown of ``plan`` (over symbols of ``level`` of ``hierarchy``; the ground when
        ``level`` is 0) to the ground, each parameter refined on its own and type-filtered."""
        actions = []
        for a in plan.actions:
            grounds = tuple(
                frozenset([s]) if level == 0 or hierarchy is None else hierarchy.ground_vertices(s)
                for s in a.args
            )
            key = (a.name, grounds)
            made = self._downs.get(key)
            if made is None:
                sets = []
                for j, ground in enumerate(grounds):
                    allowed = self._slots.get((a.name, j))
                    kept = ground & allowed if allowed is not None else ground
                    sets.append(kept or ground)
                made = SchemaAction(a.name, tuple(sets))
                if len(self._downs) >= VIEWS_KEPT * 4:
                    self._downs.clear()
                self._downs[key] = made
            actions.append(made)
        return PlanSchema(tuple(actions))

    def _labels(self, symbols: Iterable[str], level: int) -> tuple[str, ...]:
        order = self._order[level]
        return tuple(self.label(s) for s in sorted(symbols, key=lambda s: (order.get(s, 0), s)))

    def view(self, schema: PlanSchema, level: int, start: str) -> LevelView:
        """The ground ``schema`` at ``level`` of the person's hierarchy, read from ``start``
        (remembered)."""
        key = (schema, level, start)
        found = self._views.get(key)
        if found is not None:
            return found
        actions = tuple(self._action_up(a, level)[1] for a in schema.actions)
        here = self._person.supervertex(start, level) if level else start
        reading = self._abstract_reading(schema, actions, here, level)
        found = LevelView(level, self._person.level_names[level], actions, reading)
        if len(self._views) >= VIEWS_KEPT:
            self._views.clear()
        self._views[key] = found
        return found

    def _action_up(
        self, a: SchemaAction, level: int
    ) -> tuple[SchemaAction | None, SchemaView | None]:
        """PlanUp of the ground schema action ``a`` to ``level`` and its view in labels (None:
        undefined there); remembered."""
        key = (a, level)
        found = self._ups.get(key)
        if found is None:
            if level == 0:
                up: SchemaAction | None = a
            else:
                one = schema_up(PlanSchema((a,)), self._state_abstraction(level), self._operators)
                up = None if one is None else one.actions[0]
            view = (
                None
                if up is None
                else SchemaView(up.name, tuple(self._labels(s, level) for s in up.args))
            )
            if len(self._ups) >= VIEWS_KEPT * 4:
                self._ups.clear()
            found = self._ups[key] = (up, view)
        return found

    def _abstract_reading(
        self,
        schema: PlanSchema,
        actions: Sequence[SchemaView | None],
        here: str | None,
        level: int,
    ) -> tuple[Step, ...]:
        where: tuple[str, ...] = () if here is None else (self.label(here),)
        out: list[Step] = []
        for ground, view in zip(schema.actions, actions, strict=True):
            if view is None:
                continue
            if view.name == "go" and len(view.args) == 2:
                if view.args[1] != where:
                    out.append(self.step("go", (view.args[1],)))
                    where = view.args[1]
                continue
            words = []
            for members, labels in zip(ground.args, view.args, strict=True):
                types = {self._ground.vertices[v].type for v in members}
                generic = GENERIC.get(next(iter(types))) if len(types) == 1 else None
                words.append((generic,) if generic and level > 0 else labels)
            shown = self._shown(view.name, len(words))
            out.append(self.step(view.name, tuple(words[j] for j in shown)))
        return tuple(out)

    def _shown(self, action: str, arity: int) -> list[int]:
        """The parameters a reading of ``action`` names, in the order it names them."""
        template = TEMPLATES.get(action)
        op = self._domain.operators.get(action)
        if template is None or op is None or len(op.parameters) != arity:
            return list(range(arity))
        names = [v.lstrip("?") for v, _ in op.parameters]
        wanted = _PLACEHOLDER.findall(template)
        if not all(w in names for w in wanted):
            return list(range(arity))
        return [names.index(w) for w in wanted]

    def step(self, action: str, words: tuple[tuple[str, ...], ...]) -> Step:
        """The step of a reading that does ``action`` naming these words (label sets) in the
        order its reading names them (for ``go``, one: the destination)."""
        if action == "go":
            text = f"GO to {members_text(words[0])}"
        else:
            template = TEMPLATES.get(action)
            names = _PLACEHOLDER.findall(template) if template is not None else []
            if template is not None and len(names) == len(words):
                filled = dict(zip(names, (members_text(w) for w in words), strict=True))
                text = _PLACEHOLDER.sub(lambda m: filled[m.group(1)], template)
            else:
                text = " ".join([action.upper(), *(members_text(w) for w in words)])
        return Step(text, self.performer(action), action, words)

    def merge(self, readings: Sequence[Sequence[Step]]) -> tuple[Step, ...] | None:
        """One reading for several: step by step, the words of each parameter joined
        (``GO to {Room 11, Room 12}``, ``ASK {Mark, Mary} for a Key``); None when they do not
        have the same steps (actions and parameters) in the same order."""
        first = readings[0]
        if any(len(r) != len(first) for r in readings):
            return None
        out = []
        for steps in zip(*readings, strict=True):
            head = steps[0]
            if any(s.action != head.action or len(s.words) != len(head.words) for s in steps):
                return None
            if not head.action:
                return None
            words = tuple(
                tuple(dict.fromkeys(w for s in steps for w in s.words[j]))
                for j in range(len(head.words))
            )
            out.append(self.step(head.action, words))
        return tuple(out)

    # -- the report --------------------------------------------------------------------------

    def report(
        self,
        plan: Plan,
        planning: Hierarchy,
        planning_level: int,
        *,
        start: str,
        level: int,
        cost: float | None = None,
        notes: Sequence[str] = (),
        final: bool = False,
        also: Sequence[tuple[Plan, Hierarchy, int]] = (),
    ) -> Report:
        """The report of ``plan`` (over symbols of ``planning_level`` of ``planning``, which
        may be a restricted copy of the planning hierarchy), shown at ``level`` of the
        person's hierarchy; the robot starts at ground vertex ``start``.

        ``also`` holds more plans (each with its hierarchy and level) shown with it as one:
        each level's reading joins theirs step by step where they have the same steps
        (:meth:`merge`); the schemas, and the plan, are those of ``plan``; a ground plan's
        steps and abbreviated reading are given only for a plan shown alone."""
        schema = self.ground_schema(plan, planning, planning_level)
        views = tuple(self.view(schema, k, start) for k in range(self._person.height + 1))
        if also:
            others = [
                [self.view(self.ground_schema(p, h, lv), k, start) for p, h, lv in also]
                for k in range(self._person.height + 1)
            ]
            merged = []
            for view, more in zip(views, others, strict=True):
                reading = self.merge([view.reading, *(m.reading for m in more)])
                merged.append(
                    view
                    if reading is None
                    else LevelView(view.level, view.name, view.actions, reading)
                )
            views = tuple(merged)
        ground = planning_level == 0 and not also
        return Report(
            person=self._person.name,
            level=min(level, self._person.height),
            planning=planning.name,
            planning_level=planning_level,
            plan=str(plan),
            views=views,
            steps=self.steps(plan) if ground else (),
            reading=self.ground_reading(plan) if ground else (),
            cost=cost,
            notes=tuple(notes),
            final=final,
            options=1 + len(also),
            actions=tuple(
                PlannedAction(
                    a.name,
                    a.args,
                    tuple(self.label(s) if planning_level == 0 else s for s in a.args),
                    self.performer(a.name),
                )
                for a in plan.actions
            ),
        )


__all__ = [
    "GENERIC",
    "MEMOS_KEPT",
    "TEMPLATES",
    "VIEWS_KEPT",
    "Reporter",
    "slot_candidates",
]
