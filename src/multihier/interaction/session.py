"""The interactive task-planning session (Sec. III): one person, one world, one planner.

A :class:`Session` is a state machine. :meth:`Session.apply` reads one command in the person's
words (:mod:`multihier.interaction.commands`), plans with HPWA when the command asks for it, and
answers a :class:`~multihier.interaction.state.Reply` with a report in the person's words
(:mod:`multihier.interaction.report`). It never prints. A command that cannot be done answers
``ok=False`` with the reason and changes nothing; ``undo`` goes back one change. The state is
plain data (:class:`~multihier.interaction.state.SessionState`): :meth:`Session.to_json` and
:meth:`Session.from_json` store and restore a session with its history.

The phases of Sec. III-A and what the person can do:

- ``go to X``: the goal symbol (any level of the person's hierarchy, or the ground) is refined
  to a ground vertex (:mod:`multihier.interaction.goal`; when the planner finds it unreachable,
  the next candidate is tried). Planning starts at the top of the planning hierarchy: HPWA
  stops at the *current level* and the plan of that level is reported. A plan that says nothing
  true about the task is not reported; the session plans one level lower instead (footnote 10:
  a trivial top level is skipped). It is so when the plan is empty while the robot is not at
  the goal, or when it is *too optimistic to read*: within the ground its symbols stand for,
  the robot cannot reach the goal on the navigation graph, the doors that are closed or locked
  in the world counting as walls unless the plan itself opens or unlocks them (at L2 of the
  wheelchair world the locked door of office 9 is abstracted away, and ``(GO b2 b1)`` is such
  a plan).
- The report is at the level the person spoke at (at least level 1 of their hierarchy);
  ``detail`` shows the same plan one level lower there, ``deeper`` plans one level lower in
  the planning hierarchy, ``table`` shows every level (Fig. 7), ``show`` the report again.
- ``avoid X, Y``: the ground vertices of X, Y are forbidden. The planner plans at the highest
  level at which some symbol lies wholly inside what is forbidden (that is where the planner
  "sees" the rejection: the text's b4 at L2), or lower if it was lower.
- ``via X, Y, Z``: plan only over the ground the symbols embrace (with the robot's place and the
  goal).
- ``another``: the next plan by cost whose reading at the level the person is shown differs
  from every plan shown so far (HPWA's alternatives, with that level of the person's hierarchy
  as the level of difference); further alternatives of the same cost whose readings have the
  same steps are shown with it as one schema ("ASK {Mark, Mary} for a Key").
- ``choose X``: keep the possibilities of the current plan that involve X and refine to the
  ground; from then on, planning stays within the region of the chosen plan (its symbols at
  the person's level). On a single abstract plan, the members of the sets X is in that are in
  no other set of the schema are left out of that region.
- ``accept``: plan to the ground within the region of the current plan, which stays the region.
- ``finish``: the final ground plan, every step in the person's labels and abbreviated.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import replace
from typing import Any

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.interaction.commands import (
    Command,
    CommandError,
    SymbolMatch,
    Verb,
    Vocabulary,
    help_text,
    parse_command,
)
from multihier.interaction.faithful import PlanCheck
from multihier.interaction.goal import GoalError, distances, goal_candidates
from multihier.interaction.planner import DEFAULT_PLANNER, MemoPlanner, make_planner
from multihier.interaction.report import Report, render
from multihier.interaction.reporter import Reporter
from multihier.interaction.state import Option, Reply, SessionState, actions_of
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.planning.alternatives import alternatives
from multihier.planning.domain import Domain, resolve_domain
from multihier.planning.hpwa import HPWAResult, hpwa
from multihier.planning.problem import check_facts
from multihier.planning.region import (
    RegionCache,
    navigation_types,
    object_closure,
    region,
)
from multihier.planning.state import Fact, psi_o
from multihier.world import World

FORMAT = "multihier-session/1"

#: How many alternatives beyond the next one ``another`` asks for, to find plans of equal cost.
LOOKAHEAD = 1

_TIE = 1e-6


class SessionError(MultihierError):
    """A session that cannot be made or restored (no such person, a session of another world)."""


# -- the session --------------------------------------------------------------------------------


class _PlanningError(MultihierError):
    """HPWA found no plan (``unsolvable`` tells whether the planner proved there is none)."""

    def __init__(self, message: str, *, unsolvable: bool) -> None:
        self.unsolvable = unsolvable
        super().__init__(message)


Handler = Callable[[Command], tuple[SessionState | None, Reply]]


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
        self.planner = MemoPlanner(make_planner(planner))
        self.timeout = timeout
        self.domain: Domain = resolve_domain(world)
        self.regions = RegionCache(size=32)
        self.vocabulary = Vocabulary(model, self.person)
        facts = check_facts(world.facts, self.domain, where="world facts")
        self._init = frozenset(
            {*psi_o(model.ground, self.domain), *facts, Fact(self.domain.robot_at, (world.robot,))}
        )
        self.reporter = Reporter(model.ground, self.person, self.domain, self._init)
        self.check = PlanCheck(
            model.ground, self.domain, self._init, navigation_types(model.ground, self.domain)
        )
        self._reach = distances(model.ground, world.robot)
        self.state = SessionState(level=self.planning.height, shown=min(1, self.person.height))
        self.undo_stack: list[SessionState] = []
        self.history: list[Reply] = []
        self._handlers: dict[Verb, Handler] = {
            Verb.GO: self._go,
            Verb.DETAIL: self._detail,
            Verb.DEEPER: self._deeper,
            Verb.AVOID: self._avoid,
            Verb.VIA: self._via,
            Verb.ANOTHER: self._another,
            Verb.CHOOSE: self._choose,
            Verb.ACCEPT: self._accept,
            Verb.FINISH: self._finish,
            Verb.SHOW: self._show,
            Verb.TABLE: self._table,
            Verb.HELP: self._help,
        }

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
                new, reply = self._handlers[command.verb](command)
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
        return self._report(self.state, final=final or self.state.finished)

    def _check_phase(self, verb: Verb) -> None:
        always = {Verb.GO, Verb.HELP, Verb.SHOW, Verb.TABLE, Verb.UNDO}
        if verb in always:
            return
        if not self.state.has_plan:
            raise CommandError("no plan yet: say where to go, e.g. 'go to Room 9' (or 'help')")
        if self.state.finished:
            raise CommandError(
                "the plan is final: say 'undo' to go on talking about it, or give a new goal"
            )

    # -- commands -----------------------------------------------------------------------

    def _go(self, command: Command) -> tuple[SessionState | None, Reply]:
        match = self.vocabulary.resolve(command.words[0])
        members = self.vocabulary.ground_of(match)
        candidates = goal_candidates(
            self.world.model.ground,
            members,
            robot=self.world.robot,
            person=self.person,
            reach=self._reach,
        )
        shown = max(match.level, 1) if match.hierarchy == self.person.name else 1
        shown = min(shown, self.person.height)
        base = SessionState(level=self.planning.height, shown=shown)
        notes = [n for n in (match.note,) if n]
        last: _PlanningError | None = None
        for k, goal in enumerate(candidates):
            state = base.with_(
                goal_words=match.label,
                goal_symbol=match.symbol,
                goal_hierarchy=match.hierarchy,
                goal=goal,
                candidates=tuple(candidates[k + 1 :]),
            )
            try:
                option = self._plan(state, state.level)
            except _PlanningError as error:
                if not error.unsolvable:
                    raise
                notes.append(f"{self.reporter.label(goal)!r} cannot be reached")
                last = error
                continue
            if goal not in members or len(members) > 1:
                notes.append(f"{match.label}: going to {self.reporter.label(goal)!r}")
            state = state.with_(level=option.level, options=(option,))
            return self._answer(state, notes)
        raise GoalError(f"no place of {match.label!r} can be reached ({last})")

    def _detail(self, _command: Command) -> tuple[SessionState | None, Reply]:
        if self.state.shown == 0:
            raise CommandError(
                "this is already the most detailed level of your words; "
                "'deeper' plans again in more detail"
            )
        return self._answer(self.state.with_(shown=self.state.shown - 1))

    def _deeper(self, _command: Command) -> tuple[SessionState | None, Reply]:
        if self.state.level == 0:
            raise CommandError("the plan is already a plan of the ground")
        state = self.state
        option = self._plan(state, state.level - 1)
        return self._answer(state.with_(level=option.level, options=(option,), accepted=False))

    def _avoid(self, command: Command) -> tuple[SessionState | None, Reply]:
        matches = self.vocabulary.resolve_all(command.words)
        gone = frozenset().union(*(self.vocabulary.ground_of(m) for m in matches))
        self._refuse_losing_the_task(gone, "avoid")
        forbidden = frozenset(self.state.forbidden) | gone
        level = min(self.state.level, self._level_seeing(forbidden))
        state = self.state.with_(
            forbidden_words=(*self.state.forbidden_words, *(m.label for m in matches)),
            forbidden=tuple(sorted(forbidden)),
            seen=(),
            accepted=False,
        )
        option = self._plan(state, level)
        notes = [m.note for m in matches if m.note]
        return self._answer(state.with_(level=option.level, options=(option,)), notes)

    def _via(self, command: Command) -> tuple[SessionState | None, Reply]:
        matches = self.vocabulary.resolve_all(command.words)
        embraced = frozenset().union(*(self.vocabulary.ground_of(m) for m in matches))
        state = self.state.with_(
            via_words=tuple(m.label for m in matches),
            via=tuple(sorted(embraced)),
            seen=(),
            accepted=False,
        )
        option = self._plan(state, state.level)
        notes = [m.note for m in matches if m.note]
        return self._answer(state.with_(level=option.level, options=(option,)), notes)

    def _another(self, _command: Command) -> tuple[SessionState | None, Reply]:
        state = self.state
        seen = set(state.seen) | {self._reading(state.with_(options=(o,))) for o in state.options}
        k = len(seen) + 1 + LOOKAHEAD
        found = alternatives(
            self.world,
            self._goal_facts(state),
            k,
            level_of=(self.person.name, state.shown),
            hierarchy=self.planning.name,
            planner=self.planner,
            forbidden=frozenset(state.forbidden),
            allowed=self._allowed(state),
            timeout=self.timeout,
            cache=self.regions,
        )
        fresh: list[tuple[HPWAResult, Option, tuple[int, tuple[str, ...]]]] = []
        for result in found:
            if result.plan is None:
                continue
            option = self._option(result)
            reading = self._reading(state.with_(options=(option,)))
            if reading in seen or any(r == reading for _, _, r in fresh):
                continue
            fresh.append((result, option, reading))
        if not fresh:
            raise CommandError("there is no other plan that you would see as different")
        first, option, reading = fresh[0]
        bundle = [option]
        for result, other, _ in fresh[1:]:
            if not _same_cost(first.cost, result.cost):
                break
            if self._mergeable(state, [*bundle, other]):
                bundle.append(other)
        new = state.with_(
            options=tuple(replace(o, notes=()) for o in bundle),
            seen=tuple(sorted(seen)),
            accepted=False,
        )
        level = self.person.level_names[state.shown]
        note = f"the next plan by cost that reads differently in your words ({level})"
        if len(bundle) > 1:
            note += f"; {len(bundle)} plans of the same cost, shown as one"
        return self._answer(new, [note])

    def _choose(self, command: Command) -> tuple[SessionState | None, Reply]:
        matches = self.vocabulary.resolve_all(command.words)
        state = self.state
        wanted = [self.vocabulary.ground_of(m) for m in matches]
        words = ", ".join(m.label for m in matches)
        if len(state.options) > 1:
            kept = tuple(o for o in state.options if all(self._involves(o, w) for w in wanted))
            if not kept:
                raise CommandError(f"none of the possibilities of the plan has {words}")
            if len(kept) > 1:
                return self._answer(state.with_(options=kept, chosen_words=(words,)))
            option = kept[0]
            chosen = self._region_of(option, state)
        else:
            option = state.options[0]
            if option.level == 0 and option.ground_plan is not None:
                raise CommandError("the plan has one possibility: there is nothing to choose")
            chosen = self._region_of(option, state) - self._left_out(state, matches)
            option = replace(option, ground=None)
        if state.chosen is not None:
            chosen &= frozenset(state.chosen)
        new = state.with_(
            chosen_words=(*state.chosen_words, words),
            chosen=tuple(sorted(chosen)),
        )
        refined = self._refined(new, option)
        return self._answer(new.with_(level=0, options=(refined,)))

    def _accept(self, _command: Command) -> tuple[SessionState | None, Reply]:
        state = self.state
        option = state.options[0]
        chosen = self._region_of(option, state)
        if state.chosen is not None:
            chosen &= frozenset(state.chosen)
        new = state.with_(chosen=tuple(sorted(chosen)), accepted=True)
        refined = self._refined(new, option)
        notes = ["accepted: 'finish' ends the talk, or go on asking"]
        return self._answer(new.with_(level=0, options=(refined,)), notes)

    def _finish(self, _command: Command) -> tuple[SessionState | None, Reply]:
        state = self.state
        refined = self._refined(state, state.options[0])
        new = state.with_(level=0, options=(refined,), finished=True)
        return self._answer(new, final=True)

    def _show(self, _command: Command) -> tuple[SessionState | None, Reply]:
        if not self.state.has_plan:
            return None, Reply(True, "no plan yet: say where to go, e.g. 'go to Room 9'")
        return None, self._answer(self.state, final=self.state.finished)[1]

    def _table(self, _command: Command) -> tuple[SessionState | None, Reply]:
        if not self.state.has_plan:
            return None, Reply(True, "no plan yet: say where to go, e.g. 'go to Room 9'")
        return None, self._answer(self.state, final=self.state.finished, table=True)[1]

    def _help(self, _command: Command) -> tuple[SessionState | None, Reply]:
        return None, Reply(True, help_text())

    def _undo(self) -> tuple[SessionState | None, Reply]:
        if not self.undo_stack:
            raise CommandError("there is nothing to undo")
        state = self.undo_stack.pop()
        report = self._report(state, final=state.finished)
        text = "undone" if report is None else "undone\n" + self._render(report, state)
        return state, Reply(True, text, report)

    # -- planning -------------------------------------------------------------------------

    def _goal_facts(self, state: SessionState) -> tuple[Fact, ...]:
        assert state.goal is not None
        return (Fact(self.domain.robot_at, (state.goal,)),)

    def _allowed(self, state: SessionState) -> frozenset[str] | None:
        regions = [frozenset(r) for r in (state.via, state.chosen) if r is not None]
        if not regions:
            return None
        out = regions[0]
        for r in regions[1:]:
            out &= r
        return out

    def _keep(self, state: SessionState) -> frozenset[str] | None:
        """The ground HPWA plans over (as :func:`~multihier.planning.hpwa.hpwa` makes it)."""
        allowed = self._allowed(state)
        forbidden = frozenset(state.forbidden)
        if not forbidden and allowed is None:
            return None
        model = self.world.model
        base = frozenset(model.ground.vertices) - forbidden
        if allowed is not None:
            full = region(model, self.domain, None, None, cache=self.regions)
            goal = {a for f in self._goal_facts(state) for a in f.args}
            wanted = allowed | {self.world.robot} | goal
            base &= object_closure(model.ground, wanted - forbidden, full.navigable, full.ties)
        return base

    def _hierarchy(self, state: SessionState, isolated: Iterable[str] = ()) -> Hierarchy:
        """The planning hierarchy over the ground HPWA plans over (isolating as it did)."""
        made = region(
            self.world.model,
            self.domain,
            self.planning.name,
            self._keep(state),
            isolated=frozenset(isolated),
            cache=self.regions,
        )
        assert made.hierarchy is not None
        return made.hierarchy

    def _hpwa(self, state: SessionState, stop: int) -> HPWAResult:
        result = hpwa(
            self.world,
            self._goal_facts(state),
            hierarchy=self.planning.name,
            planner=self.planner,
            stop_level=stop,
            forbidden=frozenset(state.forbidden),
            allowed=self._allowed(state),
            timeout=self.timeout,
            cache=self.regions,
        )
        if not result.solved or result.plan is None:
            raise _PlanningError(
                f"no plan: {result.message or result.status.value}",
                unsolvable=result.status.value == "unsolvable",
            )
        return result

    def _option(self, result: HPWAResult) -> Option:
        assert result.plan is not None
        isolated = sorted(
            {
                v
                for record in result.levels
                for tag in record.backtracking
                if tag.startswith("isolate:")
                for v in tag[len("isolate:") :].split(",")
            }
        )
        notes = tuple(n for n in (result.message,) if n)
        return Option(
            level=result.level,
            actions=actions_of(result.plan),
            cost=result.cost if result.level == 0 else None,
            isolated=tuple(isolated),
            notes=notes,
        )

    def _plan(self, state: SessionState, level: int) -> Option:
        """HPWA down to ``level``, or lower while the plan there says nothing true."""
        for stop in range(level, -1, -1):
            result = self._hpwa(state, stop)
            option = self._option(result)
            if stop == 0 or self._informative(state, option):
                return option
        raise AssertionError("the ground level always answers")  # pragma: no cover

    def _refined(self, state: SessionState, option: Option) -> Option:
        """``option`` refined to the ground: its ground plan, or HPWA within ``state``."""
        ground = option.ground_plan
        if ground is not None:
            return replace(option, level=0, actions=actions_of(ground), ground=None)
        return self._plan(state, 0)

    def _informative(self, state: SessionState, option: Option) -> bool:
        """Whether the plan of ``option`` says something true about the task
        (:mod:`multihier.interaction.faithful`)."""
        assert state.goal is not None
        return self.check.informative(
            option.plan,
            self._hierarchy(state, option.isolated),
            option.level,
            robot=self.world.robot,
            goal=state.goal,
            schema_of=self.reporter.ground_schema,
        )

    def _level_seeing(self, forbidden: frozenset[str]) -> int:
        """The highest planning level with a symbol that lies wholly inside ``forbidden``."""
        for level in range(self.planning.height, 0, -1):
            for s in self.planning.symbols(level):
                if self.planning.ground_vertices(s) <= forbidden:
                    return level
        return 0

    def _refuse_losing_the_task(self, vertices: frozenset[str], what: str) -> None:
        if self.world.robot in vertices:
            where = self.reporter.label(self.world.robot)
            raise CommandError(f"cannot {what} that: the robot is there ({where!r})")
        if self.state.goal in vertices:
            raise CommandError(
                f"cannot {what} that: it holds the goal ({self.state.goal_words!r}); "
                "give another goal with 'go to'"
            )

    def _region_of(self, option: Option, state: SessionState) -> frozenset[str]:
        """The ground of the symbols of ``option`` at the person's level (its ground plan's
        symbols), or of its planning symbols for an abstract plan."""
        ground = option.ground_plan
        if ground is not None:
            vertices = set(ground.symbols()) | {self.world.robot}
            symbols = self.person.cover(vertices, state.shown) if state.shown else vertices
            out: set[str] = set()
            for s in symbols:
                out |= self.person.ground_vertices(s)
            return frozenset(out)
        h = self._hierarchy(state, option.isolated)
        out = set()
        for s in option.plan.symbols():
            if s in h:
                out |= h.ground_vertices(s)
        return frozenset(out)

    def _left_out(self, state: SessionState, matches: Sequence[SymbolMatch]) -> frozenset[str]:
        """For ``choose`` on one plan: the ground of the other members of the sets of the
        shown schema that hold the chosen symbols, when they are in no other set (the robot's
        place and the goal stay)."""
        report = self._report(state)
        assert report is not None
        labels = {m.label for m in matches}
        sets = [
            set(members)
            for view in report.view().actions
            if view is not None
            for members in view.args
        ]
        if not any(labels & members for members in sets):
            raise CommandError(f"{', '.join(sorted(labels))} is no possibility of the plan")
        with_chosen = set().union(*(m for m in sets if labels & m)) - labels
        elsewhere = set().union(*(m for m in sets if not labels & m))
        out: set[str] = set()
        for label in with_chosen - elsewhere:
            for s in self.person.find(label):
                out |= self.person.ground_vertices(s)
        out -= {self.world.robot, state.goal or ""}
        return frozenset(out)

    def _involves(self, option: Option, vertices: frozenset[str]) -> bool:
        plan = option.ground_plan or option.plan
        return bool(vertices & (set(plan.symbols()) | self._ground_of_symbols(option)))

    def _ground_of_symbols(self, option: Option) -> set[str]:
        if option.level == 0:
            return set(option.plan.symbols())
        h = self._hierarchy(self.state, option.isolated)
        out: set[str] = set()
        for s in option.plan.symbols():
            if s in h:
                out |= h.ground_vertices(s)
        return out

    # -- reports --------------------------------------------------------------------------

    def _report(self, state: SessionState, *, final: bool = False) -> Report | None:
        if not state.options:
            return None
        first, *more = state.options
        also = [(o.plan, self._hierarchy(state, o.isolated), o.level) for o in more]
        notes = [n for o in state.options[:1] for n in o.notes]
        return self.reporter.report(
            first.plan,
            self._hierarchy(state, first.isolated),
            first.level,
            start=self.world.robot,
            level=state.shown,
            cost=first.cost,
            notes=notes,
            final=final,
            also=also,
        )

    def _reading(self, state: SessionState) -> tuple[int, tuple[str, ...]]:
        report = self._report(state)
        assert report is not None
        return state.shown, tuple(s.text for s in report.view().reading)

    def _mergeable(self, state: SessionState, options: Sequence[Option]) -> bool:
        """Whether the readings of ``options`` at the shown level have the same steps."""
        readings = []
        for option in options:
            report = self._report(state.with_(options=(option,)))
            assert report is not None
            readings.append(report.view().reading)
        return self.reporter.merge(readings) is not None

    def _render(self, report: Report, state: SessionState, *, table: bool = False) -> str:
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

    def _answer(
        self,
        state: SessionState,
        notes: Sequence[str] = (),
        *,
        final: bool = False,
        table: bool = False,
    ) -> tuple[SessionState, Reply]:
        report = self._report(state, final=final)
        assert report is not None
        if notes:
            report = replace(report, notes=(*notes, *report.notes))
        return state, Reply(True, self._render(report, state, table=table), report)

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


def _same_cost(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return False
    return math.isclose(a, b, rel_tol=_TIE, abs_tol=_TIE)
