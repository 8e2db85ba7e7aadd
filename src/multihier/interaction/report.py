"""Reports (Sec. III-A 3 and III-B): a plan of the planner, told in the person's words.

A :class:`Report` is what a person is shown of one plan (or of several shown as one): the plan in
the planner's symbols and the level it was made at; a :class:`LevelView` per level of the
person's communication hierarchy, with the plan as plan schemas in their labels
(``(GO {Hall, East Corridor} {East Corridor, Room 3})``, "N/A" where ActionUp is undefined, as in
Fig. 7) and its *reading* ("GO to Corridor 2", "TAKE a Key from the KeyBox"); and, for a ground
plan, every step in the person's labels and the plan read with navigation abbreviated ("GO to
entrance offices 7, 8, 9, 18", "ASK Mary for key1"). How a plan becomes a report is
:mod:`multihier.interaction.reporter`.

A report is plain data (JSON round trip: :meth:`Report.to_json`, :meth:`Report.from_json`);
:func:`render` gives its text, :func:`plan_json` its plan as data.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

# -- the data ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Step:
    """One line of a reading, and who does it (``robot`` or ``person``). A step of a reading
    above the ground also keeps its action and the words of each of its parameters (a set of
    labels each; "GO to X" has one, the destination), so that readings can be merged."""

    text: str
    performer: str = "robot"
    action: str = ""
    words: tuple[tuple[str, ...], ...] = ()

    def to_json(self) -> dict[str, Any]:
        return {
            "text": self.text,
            "performer": self.performer,
            "action": self.action,
            "words": [list(w) for w in self.words],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Step:
        return cls(
            str(data["text"]),
            str(data.get("performer", "robot")),
            str(data.get("action", "")),
            tuple(tuple(str(x) for x in w) for w in data.get("words", ())),
        )


def members_text(labels: Sequence[str]) -> str:
    """A set of labels as the person reads it: the label alone, or ``{A, B}``."""
    return labels[0] if len(labels) == 1 else "{" + ", ".join(labels) + "}"


@dataclass(frozen=True, slots=True)
class SchemaView:
    """A schema action in labels: ``(GO {Hall, East Corridor} {East Corridor, Room 3})``."""

    name: str
    args: tuple[tuple[str, ...], ...]

    @property
    def count(self) -> int:
        """How many actions it stands for."""
        return math.prod(len(a) for a in self.args)

    def __str__(self) -> str:
        return "(" + " ".join([self.name.upper(), *(members_text(a) for a in self.args)]) + ")"


@dataclass(frozen=True, slots=True)
class LevelView:
    """A plan at one level of the person's hierarchy: schema actions (None where ActionUp is
    undefined, "N/A") and their reading."""

    level: int
    name: str
    actions: tuple[SchemaView | None, ...]
    reading: tuple[Step, ...]

    @property
    def defined(self) -> bool:
        """True when some action is defined at this level (or the plan is empty)."""
        return not self.actions or any(a is not None for a in self.actions)

    @property
    def possibilities(self) -> int:
        """How many ways the reading can go: the product of the sizes of the sets it names
        ("GO to {Room 11, Room 12}", "ASK {Mark, Mary} for a Key": 4)."""
        return math.prod(len(w) for step in self.reading for w in step.words)

    def schema_text(self) -> str:
        """The schemas of the level, "N/A" for an undefined action, "N/A" for none defined."""
        if not self.defined:
            return "N/A"
        if not self.actions:
            return "{} (nothing to do)"
        return " ".join("N/A" if a is None else str(a) for a in self.actions)

    def to_json(self) -> dict[str, Any]:
        return {
            "level": self.level,
            "name": self.name,
            "schemas": [
                None if a is None else {"name": a.name, "args": [list(s) for s in a.args]}
                for a in self.actions
            ],
            "text": self.schema_text(),
            "possibilities": self.possibilities,
            "reading": [s.to_json() for s in self.reading],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> LevelView:
        actions = tuple(
            None
            if a is None
            else SchemaView(str(a["name"]), tuple(tuple(str(x) for x in s) for s in a["args"]))
            for a in data["schemas"]
        )
        reading = tuple(Step.from_json(s) for s in data["reading"])
        return cls(int(data["level"]), str(data["name"]), actions, reading)


@dataclass(frozen=True, slots=True)
class PlannedAction:
    """An action of the reported plan: its name and symbols, their labels (the person's
    words for ground symbols, the ids above), and who performs it."""

    name: str
    args: tuple[str, ...]
    labels: tuple[str, ...]
    performer: str

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "args": list(self.args),
            "labels": list(self.labels),
            "performer": self.performer,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> PlannedAction:
        return cls(
            str(data["name"]),
            tuple(str(x) for x in data["args"]),
            tuple(str(x) for x in data["labels"]),
            str(data["performer"]),
        )


@dataclass(frozen=True, slots=True)
class Report:
    """A plan told to a person: the plan (over the planner's symbols at ``planning_level``),
    a view per level of the person's hierarchy (``views[k]`` is level ``k``), the level the
    person is shown (``level``), and for a ground plan its steps and abbreviated reading."""

    person: str
    level: int
    planning: str
    planning_level: int
    plan: str
    views: tuple[LevelView, ...]
    steps: tuple[Step, ...] = ()
    reading: tuple[Step, ...] = ()
    cost: float | None = None
    notes: tuple[str, ...] = ()
    final: bool = False
    options: int = 1
    actions: tuple[PlannedAction, ...] = ()

    def view(self, level: int | None = None) -> LevelView:
        """The view at ``level`` (default: the level the person is shown)."""
        return self.views[self.level if level is None else level]

    @property
    def ground(self) -> bool:
        """True when the plan is a ground plan shown alone (with its steps and reading)."""
        return self.planning_level == 0 and self.options == 1

    def to_json(self) -> dict[str, Any]:
        return {
            "person": self.person,
            "level": self.level,
            "planning": self.planning,
            "planning_level": self.planning_level,
            "plan": self.plan,
            "actions": [a.to_json() for a in self.actions],
            "views": [v.to_json() for v in self.views],
            "steps": [s.to_json() for s in self.steps],
            "reading": [s.to_json() for s in self.reading],
            "cost": self.cost,
            "notes": list(self.notes),
            "final": self.final,
            "options": self.options,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Report:
        return cls(
            person=str(data["person"]),
            level=int(data["level"]),
            planning=str(data["planning"]),
            planning_level=int(data["planning_level"]),
            plan=str(data["plan"]),
            views=tuple(LevelView.from_json(v) for v in data["views"]),
            steps=tuple(Step.from_json(s) for s in data["steps"]),
            reading=tuple(Step.from_json(s) for s in data["reading"]),
            cost=None if data.get("cost") is None else float(data["cost"]),
            notes=tuple(str(n) for n in data.get("notes", ())),
            final=bool(data.get("final", False)),
            options=int(data.get("options", 1)),
            actions=tuple(PlannedAction.from_json(a) for a in data.get("actions", ())),
        )


# -- text -------------------------------------------------------------------------------------


def render(
    report: Report, *, table: bool = False, label: Callable[[int], str] | None = None
) -> str:
    """The text of ``report`` as a person reads it: the plan in their words at the level they
    are shown (schemas and reading; for a ground plan also its abbreviated reading), with
    ``table`` one row per level of their hierarchy (Fig. 7), and for a final plan every step.
    ``label(k)`` names level ``k`` (default ``Level k``)."""
    name = label or (lambda k: f"Level {k}")
    lines: list[str] = []
    view = report.view()
    if report.final:
        lines.append("Final plan, in your words:")
    where = "the ground" if report.planning_level == 0 else f"level {report.planning_level}"
    plan = report.plan if len(report.actions) <= 8 else f"{len(report.actions)} actions"
    if report.options > 1:
        plan = f"{report.options} plans the planner finds equally good; the first: {plan}"
    lines.append(f"Planned at {where} of {report.planning!r}: {plan}")
    if table:
        width = max(len(name(v.level)) for v in report.views)
        lines.extend(f"  {name(v.level).ljust(width)}  {v.schema_text()}" for v in report.views)
    elif report.planning_level > 0:
        lines.append(f"{name(view.level)}: {view.schema_text()}")
    if not report.final:
        more = f" ({view.possibilities} possibilities)" if view.possibilities > 1 else ""
        lines.append(f"{name(view.level)}, read{more}:")
        lines.extend(_numbered(view.reading))
    if report.ground:
        if not report.final:
            lines.append("On the ground:")
        lines.extend(_numbered(report.reading))
    if report.final and report.steps:
        lines.append("Step by step:")
        lines.extend(f"  {s.text}" for s in report.steps)
    if report.cost is not None:
        lines.append(f"Cost: {report.cost:.1f}")
    lines.extend(f"Note: {n}" for n in report.notes)
    return "\n".join(lines)


def _numbered(steps: Sequence[Step]) -> list[str]:
    if not steps:
        return ["  (nothing to do)"]
    return [
        f"  {k}. {s.text}{' (you)' if s.performer != 'robot' else ''}"
        for k, s in enumerate(steps, start=1)
    ]


def plan_json(report: Report) -> dict[str, Any]:
    """The plan of ``report`` in the shape of ``multihier plan --json``: ``status``, ``plan``
    (one step each: ``action``, ``args`` (vertex ids), ``labels`` (the person's words for ground
    symbols), ``performer``, ``pddl``) and ``cost``; with the ``hierarchy`` and ``level`` the
    plan is of and its ``text``."""
    return {
        "status": "solved",
        "hierarchy": report.planning,
        "level": report.planning_level,
        "text": report.plan,
        "plan": [
            {
                "action": a.name,
                "args": list(a.args),
                "labels": list(a.labels),
                "performer": a.performer,
                "pddl": "(" + " ".join([a.name, *a.args]) + ")",
            }
            for a in report.actions
        ],
        "cost": report.cost,
    }


__all__ = [
    "LevelView",
    "PlannedAction",
    "Report",
    "SchemaView",
    "Step",
    "members_text",
    "plan_json",
    "render",
]
