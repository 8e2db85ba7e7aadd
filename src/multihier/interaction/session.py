"""The interactive task-planning session (Sec. III): one person, one world, one planner.

A :class:`Session` is a state machine. :meth:`Session.apply` reads one command in the person's
words (:mod:`multihier.interaction.commands`), does it (:mod:`multihier.interaction.operations`,
:mod:`multihier.interaction.another`), planning with HPWA when the command asks for it
(:mod:`multihier.interaction.planning`), and answers a
:class:`~multihier.interaction.state.Reply` with a report in the person's words
(:mod:`multihier.interaction.report`). It never prints. A command that cannot be done answers
``ok=False`` with the reason and changes nothing; ``undo`` goes back one change. The state is
plain data (:class:`~multihier.interaction.state.SessionState`): :meth:`Session.to_json` and
:meth:`Session.from_json` store and restore a session with its history (what the session only
remembers to answer faster — the planner's memory, restricted hierarchies, alternatives'
searches — is not stored).

Before the first goal only ``go to``, ``show``, ``table``, ``help`` and ``undo`` make sense;
after ``finish``, ``undo`` goes back to the plan, or a new goal starts again. The report is at
the level the person spoke at (at least level 1 of their hierarchy).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.interaction.commands import CommandError, Verb, Vocabulary, parse_command
from multihier.interaction.faithful import PlanCheck
from multihier.interaction.goal import distances
from multihier.interaction.operations import Handler, Outcome, handlers
from multihier.interaction.planner import DEFAULT_PLANNER, MemoPlanner, make_planner
from multihier.interaction.planning import StatePlanning
from multihier.interaction.report import Report, Step, render
from multihier.interaction.reporter import Reporter
from multihier.interaction.state import Option, Reading, Reply, SessionState
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.planning.domain import Domain, resolve_domain
from multihier.planning.problem import check_facts
from multihier.planning.region import RegionCache, navigation_types
from multihier.planning.state import Fact, psi_o
from multihier.world import World

FORMAT = "multihier-session/1"

_ALWAYS = frozenset({Verb.GO, Verb.HELP, Verb.SHOW, Verb.TABLE, Verb.UNDO})
"""The commands that make sense before the first goal and after the final plan."""

_READINGS_KEPT = 64
"""How many readings of single plans a session remembers."""


class SessionError(MultihierError):
    """A session that cannot be made or restored (no such person, a session of another world)."""


class Session:
    """One person talking with the planner about tasks in one world (module notes)."""

    def __init__(
        self,
        world: World,
        person: str | None = None,
        planner: str = DEFAULT_PLANNER,
        *,
        planning: str | None = None,
        timeout: float = 60.0,
    ) -> None:
        self.world = world
        model = world.model
        self.person = _person_hierarchy(world, person)
        self.planning = _planning_hierarchy(world, planning)
        self.planner_name = planner
        self.timeout = timeout
        self.domain: Domain = resolve_domain(world)
        self.vocabulary = Vocabulary(model, self.person)
        facts = check_facts(world.facts, self.domain, where="world facts")
        init = frozenset(
            {*psi_o(model.ground, self.domain), *facts, Fact(self.domain.robot_at, (world.robot,))}
        )
        self.reporter = Reporter(model.ground, self.person, self.domain, init)
        check = PlanCheck(
            model.ground, self.domain, init, navigation_types(model.ground, self.domain)
        )
        self.plans = StatePlanning(
            world,
            self.domain,
            self.planning,
            MemoPlanner(make_planner(planner)),
            timeout=timeout,
            check=check,
            reporter=self.reporter,
            init=init,
        )
        self.reach = distances(model.ground, world.robot)
        self.state = SessionState(level=self.planning.height, shown=min(1, self.person.height))
        self.undo_stack: list[SessionState] = []
        self.history: list[Reply] = []
        self._handlers: dict[Verb, Handler] = handlers()
        self._readings: OrderedDict[tuple[Any, ...], tuple[Step, ...]] = OrderedDict()

    @property
    def planner(self) -> MemoPlanner:
        """The embedded planner (it remembers the problems it solved)."""
        planner = self.plans.planner
        assert isinstance(planner, MemoPlanner)
        return planner

    @planner.setter
    def planner(self, planner: MemoPlanner) -> None:
        self.plans.planner = planner

    @property
    def regions(self) -> RegionCache:
        """The restricted regions the session planned over, kept."""
        return self.plans.regions

    # -- the one entry point --------------------------------------------------------------

    def apply(self, text: str) -> Reply:
        """Do the command ``text`` and answer; never raises for a bad command (ok=False, the
        reason in the message, nothing changed)."""
        undo = False
        try:
            command = parse_command(text)
            undo = command.verb is Verb.UNDO
            if undo:
                new, reply = self._undo()
            else:
                self._check_phase(command.verb)
                new, reply = self._handlers[command.verb](self, command)
            if command.note:
                reply = replace(reply, message=f"({command.note})\n{reply.message}")
        except MultihierError as error:
            new, reply = None, Reply(False, str(error))
        reply = replace(reply, command=text)
        if reply.ok and new is not None:
            if undo:
                self.state = new
            elif new != self.state:
                self.undo_stack.append(self.state)
                self.state = new
        self.history.append(reply)
        return reply

    def report(self, *, final: bool = False) -> Report | None:
        """The report of the current plan (None before the first goal)."""
        return self.report_of(self.state, final=final or self.state.finished)

    def _check_phase(self, verb: Verb) -> None:
        if verb in _ALWAYS:
            return
        if not self.state.has_plan:
            raise CommandError("no plan yet: say where to go, e.g. 'go to Room 9' (or 'help')")
        if self.state.finished:
            raise CommandError(
                "the plan is final: say 'undo' to go on talking about it, or give a new goal"
            )

    def _undo(self) -> Outcome:
        if not self.undo_stack:
            raise CommandError("there is nothing to undo")
        state = self.undo_stack.pop()
        report = self.report_of(state, final=state.finished)
        text = "undone" if report is None else "undone\n" + self.render(report, state)
        return state, Reply(True, text, report)

    # -- reports ------------------------------------------------------------------------------

    def report_of(self, state: SessionState, *, final: bool = False) -> Report | None:
        """The report of the plan of ``state`` (None when it has none)."""
        if not state.options:
            return None
        first, *more = state.options
        also = [(o.plan, self.plans.hierarchy(state, o.isolated), o.level) for o in more]
        notes = [n for o in state.options[:1] for n in o.notes]
        return self.reporter.report(
            first.plan,
            self.plans.hierarchy(state, first.isolated),
            first.level,
            start=self.world.robot,
            level=state.shown,
            cost=first.cost,
            notes=notes,
            final=final,
            also=also,
        )

    def reading(self, state: SessionState) -> Reading:
        """How the plan of ``state`` reads at the level shown: the level and its steps."""
        if len(state.options) == 1:
            steps = self._steps(state, state.options[0])
        else:
            report = self.report_of(state)
            assert report is not None
            steps = report.view().reading
        return state.shown, tuple(s.text for s in steps)

    def mergeable(self, state: SessionState, options: Sequence[Option]) -> bool:
        """Whether the readings of ``options`` at the shown level have the same steps."""
        return self.reporter.merge([self._steps(state, o) for o in options]) is not None

    def _steps(self, state: SessionState, option: Option) -> tuple[Step, ...]:
        """The reading of ``option`` alone at the level ``state`` shows (remembered: ``another``
        reads the same plans again)."""
        level = min(state.shown, self.person.height)
        key = (option.level, option.actions, option.isolated, level, *self._restriction(state))
        found = self._readings.get(key)
        if found is None:
            hierarchy = self.plans.hierarchy(state, option.isolated)
            schema = self.reporter.ground_schema(option.plan, hierarchy, option.level)
            found = self.reporter.view(schema, level, self.world.robot).reading
            self._readings[key] = found
            while len(self._readings) > _READINGS_KEPT:
                self._readings.popitem(last=False)
        return found

    @staticmethod
    def _restriction(state: SessionState) -> tuple[Any, ...]:
        return (state.goal, state.forbidden, state.via, state.chosen)

    def render(self, report: Report, state: SessionState, *, table: bool = False) -> str:
        """The text of ``report``: the goal and the restrictions of ``state``, then the plan."""
        names = self.person.level_names

        def label(k: int) -> str:
            return f"Level {k}" if names[k] in (f"L{k}", "ground") else f"Level {k} ({names[k]})"

        head = []
        if state.goal is not None:
            head.append(f"Goal: {state.goal_words} ({self.reporter.label(state.goal)})")
        restrictions = [
            ("avoiding", state.forbidden_words),
            ("via", state.via_words),
            ("chosen", state.chosen_words),
        ]
        head += [
            f"{what.capitalize()}: {', '.join(words)}" for what, words in restrictions if words
        ]
        return "\n".join([*head, render(report, table=table, label=label)])

    def answer(
        self,
        state: SessionState,
        notes: Sequence[str] = (),
        *,
        final: bool = False,
        table: bool = False,
    ) -> tuple[SessionState, Reply]:
        """``state`` with the reply that reports its plan, ``notes`` first."""
        report = self.report_of(state, final=final)
        assert report is not None
        if notes:
            report = replace(report, notes=(*notes, *report.notes))
        return state, Reply(True, self.render(report, state, table=table), report)

    # -- storing ----------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """The session as data: world, person, planner, state, undo stack and history."""
        return {
            "format": FORMAT,
            "world": self.world.name,
            "person": self.person.name,
            "planning": self.planning.name,
            "planner": self.planner_name,
            "timeout": self.timeout,
            "state": self.state.to_json(),
            "undo": [s.to_json() for s in self.undo_stack],
            "history": [r.to_json() for r in self.history],
        }

    @classmethod
    def from_json(cls, world: World, data: Mapping[str, Any]) -> Session:
        """The session ``data`` holds (from :meth:`to_json`), over ``world``. Raises
        :class:`SessionError` for data of another format or of another world."""
        if data.get("format") != FORMAT:
            raise SessionError(f"not a session ({FORMAT}): format {data.get('format')!r}")
        if data.get("world") != world.name:
            raise SessionError(
                f"the session is of world {data.get('world')!r}, not of {world.name!r}"
            )
        session = cls(
            world,
            str(data["person"]),
            str(data.get("planner", DEFAULT_PLANNER)),
            planning=str(data["planning"]),
            timeout=float(data.get("timeout", 60.0)),
        )
        session.state = SessionState.from_json(data["state"])
        session.undo_stack = [SessionState.from_json(s) for s in data.get("undo", ())]
        session.history = [Reply.from_json(r) for r in data.get("history", ())]
        return session


# -- helpers ------------------------------------------------------------------------------------


def _person_hierarchy(world: World, person: str | None) -> Hierarchy:
    """The communication hierarchy of ``person`` (its owner or its name); the only one when
    ``person`` is None."""
    comm = world.model.of_kind(HierarchyKind.COMMUNICATION)
    if not comm:
        raise SessionError(f"world {world.name!r} has no communication hierarchy")
    if person is None:
        if len(comm) > 1:
            names = ", ".join(sorted(h.owner or h.name for h in comm))
            raise SessionError(f"world {world.name!r} has several people ({names}): say who")
        return comm[0]
    for h in comm:
        if person in (h.owner, h.name):
            return h
    raise UnknownSymbolError(
        person, f"the people of world {world.name!r}", [h.owner or h.name for h in comm]
    )


def _planning_hierarchy(world: World, name: str | None) -> Hierarchy:
    if name is not None:
        return world.model.hierarchy(name)
    found = world.model.of_kind(HierarchyKind.PLANNING)
    if not found:
        raise SessionError(f"world {world.name!r} has no planning hierarchy")
    return found[0]
