"""What a session remembers between two commands, as plain data (JSON round trip).

- :class:`Option`: one plan the person is shown — its actions at some level of the planning
  hierarchy (vertex ids of that level), the ground plan when it is known, its cost, and the
  vertices HPWA isolated to find it (to rebuild the hierarchy its symbols belong to).
- :class:`SessionState`: the goal (the person's words, the symbol, the ground goal), the
  restrictions (forbidden vertices, the region of a suggested plan, the region of a chosen or
  accepted plan), the planning level and the level the person is shown, the current plan (one
  option, or several the person sees as one schema), the plans already shown (for
  ``another``), and whether the plan was accepted and the interaction finished.
- :class:`Reply`: what a command answers: whether it was understood and done, the text for
  the person, the report of the plan.

All of them are frozen; the session replaces its state as a whole, so ``undo`` only has to
keep the previous states.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

from multihier.interaction.report import Report
from multihier.planning.plan import Action, Plan

Actions = tuple[tuple[str, tuple[str, ...]], ...]
"""A plan as data: (action name, parameters) pairs."""


def actions_of(plan: Plan) -> Actions:
    """``plan`` as data."""
    return tuple((a.name, a.args) for a in plan.actions)


def plan_of(actions: Actions) -> Plan:
    """The plan that ``actions`` hold."""
    return Plan(tuple(Action(name, args) for name, args in actions))


def _actions_json(actions: Actions) -> list[list[Any]]:
    return [[name, list(args)] for name, args in actions]


def _actions_from(data: Sequence[Any]) -> Actions:
    return tuple((str(name), tuple(str(a) for a in args)) for name, args in data)


@dataclass(frozen=True, slots=True)
class Option:
    """A plan shown to the person: at planning ``level``, with its ground plan when known."""

    level: int
    actions: Actions
    ground: Actions | None = None
    cost: float | None = None
    isolated: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def plan(self) -> Plan:
        """The plan at ``level``."""
        return plan_of(self.actions)

    @property
    def ground_plan(self) -> Plan | None:
        """The ground plan, when known (the plan itself at level 0)."""
        if self.level == 0:
            return self.plan
        return None if self.ground is None else plan_of(self.ground)

    def to_json(self) -> dict[str, Any]:
        return {
            "level": self.level,
            "actions": _actions_json(self.actions),
            "ground": None if self.ground is None else _actions_json(self.ground),
            "cost": self.cost,
            "isolated": list(self.isolated),
            "notes": list(self.notes),
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Option:
        ground = data.get("ground")
        return cls(
            level=int(data["level"]),
            actions=_actions_from(data["actions"]),
            ground=None if ground is None else _actions_from(ground),
            cost=None if data.get("cost") is None else float(data["cost"]),
            isolated=tuple(str(v) for v in data.get("isolated", ())),
            notes=tuple(str(n) for n in data.get("notes", ())),
        )


Reading = tuple[int, tuple[str, ...]]
"""A plan as the person saw it: the level and the texts of its reading."""


@dataclass(frozen=True, slots=True)
class SessionState:
    """Everything a session knows between commands (module notes)."""

    goal_words: str = ""
    goal_symbol: str | None = None
    goal_hierarchy: str | None = None
    goal: str | None = None
    candidates: tuple[str, ...] = ()
    forbidden_words: tuple[str, ...] = ()
    forbidden: tuple[str, ...] = ()
    via_words: tuple[str, ...] = ()
    via: tuple[str, ...] | None = None
    chosen_words: tuple[str, ...] = ()
    chosen: tuple[str, ...] | None = None
    level: int = 0
    shown: int = 0
    options: tuple[Option, ...] = ()
    seen: tuple[Reading, ...] = ()
    accepted: bool = False
    finished: bool = False

    @property
    def has_plan(self) -> bool:
        return bool(self.options)

    def with_(self, **changes: Any) -> SessionState:
        """A copy with ``changes``."""
        return replace(self, **changes)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "options":
                value = [o.to_json() for o in value]
            elif f.name == "seen":
                value = [[level, list(texts)] for level, texts in value]
            elif isinstance(value, tuple):
                value = list(value)
            out[f.name] = value
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> SessionState:
        def words(name: str) -> tuple[str, ...]:
            return tuple(str(x) for x in data.get(name, ()))

        def region(name: str) -> tuple[str, ...] | None:
            value = data.get(name)
            return None if value is None else tuple(str(x) for x in value)

        def text(name: str) -> str | None:
            value = data.get(name)
            return None if value is None else str(value)

        return cls(
            goal_words=str(data.get("goal_words", "")),
            goal_symbol=text("goal_symbol"),
            goal_hierarchy=text("goal_hierarchy"),
            goal=text("goal"),
            candidates=words("candidates"),
            forbidden_words=words("forbidden_words"),
            forbidden=words("forbidden"),
            via_words=words("via_words"),
            via=region("via"),
            chosen_words=words("chosen_words"),
            chosen=region("chosen"),
            level=int(data.get("level", 0)),
            shown=int(data.get("shown", 0)),
            options=tuple(Option.from_json(o) for o in data.get("options", ())),
            seen=tuple((int(lv), tuple(str(t) for t in ts)) for lv, ts in data.get("seen", ())),
            accepted=bool(data.get("accepted", False)),
            finished=bool(data.get("finished", False)),
        )


@dataclass(frozen=True, slots=True)
class Reply:
    """What a command answers: ``ok`` (understood and done), the text for the person (why
    not, when not ok), and the report of the current plan when there is one."""

    ok: bool
    message: str
    report: Report | None = None
    command: str = ""

    def to_json(self) -> dict[str, Any]:
        return {
            "command": self.command,
            "ok": self.ok,
            "message": self.message,
            "report": None if self.report is None else self.report.to_json(),
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Reply:
        report = data.get("report")
        return cls(
            ok=bool(data["ok"]),
            message=str(data["message"]),
            report=None if report is None else Report.from_json(report),
            command=str(data.get("command", "")),
        )
