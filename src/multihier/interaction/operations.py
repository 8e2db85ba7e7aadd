"""What each of the person's operations does to a session's state (Sec. III-A).

Every handler takes the session and the parsed command and answers the new state (None when
nothing changes) with the reply; it raises a :class:`~multihier.errors.MultihierError` for a
command that cannot be done, and :meth:`Session.apply <multihier.interaction.session.Session.
apply>` turns that into a refusal that changes nothing. ``another`` is in
:mod:`multihier.interaction.another`. The operations, as the person's guide tells them
(docs/interaction.md):

- ``go to X``: the goal symbol (any level of the person's hierarchy, or the ground) refined to
  a ground vertex (:mod:`multihier.interaction.goal`; the next candidate when the planner finds
  one unreachable). Planning starts at the top of the planning hierarchy: HPWA stops at the
  *current level* and that level's plan is reported, unless it says nothing true about the
  task; then the session plans one level lower (footnote 10: a trivial top level is skipped).
  It is so when the plan is empty while the robot is not at the goal, or when, within the
  ground its symbols stand for, the robot cannot reach the goal on the navigation graph, the
  doors closed or locked in the world counting as walls unless the plan opens or unlocks them
  (at L2 of the wheelchair world the locked door of office 9 is abstracted away, and
  ``(GO b2 b1)`` is such a plan).
- ``detail``: the same plan one level lower in the person's words; ``deeper``: plan one level
  lower in the planner's hierarchy; ``show``, ``table``, ``help``.
- ``avoid X, Y``: forbid their ground; plan at the highest level at which some symbol lies
  wholly inside what is forbidden, or lower if the plan was lower.
- ``via X, Y, Z``: plan only over the ground they embrace (with the robot's place and goal).
- ``choose X``: keep the possibilities that involve X and refine to the ground; planning stays
  within the region of the chosen plan. On a single abstract plan, the members of the sets X
  is in that are in no other set of the schema are left out of that region.
- ``accept``: plan to the ground within the region of the current plan, which stays the region.
- ``finish``: the final ground plan.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from multihier.interaction.commands import Command, CommandError, SymbolMatch, Verb, help_text
from multihier.interaction.goal import GoalError, goal_candidates
from multihier.interaction.planning import PlanningError
from multihier.interaction.state import Option, Reply, SessionState

if TYPE_CHECKING:
    from multihier.interaction.session import Session

Outcome = tuple[SessionState | None, Reply]
"""What a handler answers: the new state (None: unchanged) and the reply."""

Handler = Callable[["Session", Command], Outcome]


def go(s: Session, command: Command) -> Outcome:
    """A new goal: the restrictions of the last one are dropped."""
    match = s.vocabulary.resolve(command.words[0])
    members = s.vocabulary.ground_of(match)
    candidates = goal_candidates(
        s.world.model.ground,
        members,
        robot=s.world.robot,
        person=s.person,
        reach=s.reach,
    )
    shown = max(match.level, 1) if match.hierarchy == s.person.name else 1
    shown = min(shown, s.person.height)
    base = SessionState(level=s.planning.height, shown=shown)
    notes = [n for n in (match.note,) if n]
    last: PlanningError | None = None
    for k, goal in enumerate(candidates):
        state = base.with_(
            goal_words=match.label,
            goal_symbol=match.symbol,
            goal_hierarchy=match.hierarchy,
            goal=goal,
            candidates=tuple(candidates[k + 1 :]),
        )
        try:
            option = s.plans.plan(state, state.level)
        except PlanningError as error:
            if not error.unsolvable:
                raise
            notes.append(f"{s.reporter.label(goal)!r} cannot be reached")
            last = error
            continue
        if goal not in members or len(members) > 1:
            notes.append(f"{match.label}: going to {s.reporter.label(goal)!r}")
        state = state.with_(level=option.level, options=(option,))
        return s.answer(state, notes)
    raise GoalError(f"no place of {match.label!r} can be reached ({last})")


def detail(s: Session, _command: Command) -> Outcome:
    """The same plan one level lower in the person's hierarchy."""
    if s.state.shown == 0:
        raise CommandError(
            "this is already the most detailed level of your words; "
            "'deeper' plans again in more detail"
        )
    return s.answer(s.state.with_(shown=s.state.shown - 1))


def deeper(s: Session, _command: Command) -> Outcome:
    """Plan again one level lower in the planning hierarchy."""
    if s.state.level == 0:
        raise CommandError("the plan is already a plan of the ground")
    state = s.state
    option = s.plans.plan(state, state.level - 1)
    return s.answer(state.with_(level=option.level, options=(option,), accepted=False))


def avoid(s: Session, command: Command) -> Outcome:
    """Plan without the ground of the symbols named."""
    matches = s.vocabulary.resolve_all(command.words)
    gone = frozenset().union(*(s.vocabulary.ground_of(m) for m in matches))
    _refuse_losing_the_task(s, gone, "avoid")
    forbidden = frozenset(s.state.forbidden) | gone
    level = min(s.state.level, s.plans.level_seeing(forbidden))
    state = s.state.with_(
        forbidden_words=(*s.state.forbidden_words, *(m.label for m in matches)),
        forbidden=tuple(sorted(forbidden)),
        seen=(),
        accepted=False,
    )
    option = s.plans.plan(state, level)
    notes = [m.note for m in matches if m.note]
    return s.answer(state.with_(level=option.level, options=(option,)), notes)


def via(s: Session, command: Command) -> Outcome:
    """Plan only over the ground the symbols named embrace."""
    matches = s.vocabulary.resolve_all(command.words)
    embraced = frozenset().union(*(s.vocabulary.ground_of(m) for m in matches))
    state = s.state.with_(
        via_words=tuple(m.label for m in matches),
        via=tuple(sorted(embraced)),
        seen=(),
        accepted=False,
    )
    option = s.plans.plan(state, state.level)
    notes = [m.note for m in matches if m.note]
    return s.answer(state.with_(level=option.level, options=(option,)), notes)


def choose(s: Session, command: Command) -> Outcome:
    """Keep the possibilities that involve the symbols named; refine to the ground."""
    matches = s.vocabulary.resolve_all(command.words)
    state = s.state
    wanted = [s.vocabulary.ground_of(m) for m in matches]
    words = ", ".join(m.label for m in matches)
    if len(state.options) > 1:
        kept = tuple(o for o in state.options if all(_involves(s, o, w) for w in wanted))
        if not kept:
            raise CommandError(f"none of the possibilities of the plan has {words}")
        if len(kept) > 1:
            return s.answer(state.with_(options=kept, chosen_words=(words,)))
        option = kept[0]
        chosen = region_of(s, option, state)
    else:
        option = state.options[0]
        if option.level == 0 and option.ground_plan is not None:
            raise CommandError("the plan has one possibility: there is nothing to choose")
        chosen = region_of(s, option, state) - _left_out(s, state, matches)
        option = replace(option, ground=None)
    if state.chosen is not None:
        chosen &= frozenset(state.chosen)
    new = state.with_(chosen_words=(*state.chosen_words, words), chosen=tuple(sorted(chosen)))
    refined = s.plans.refined(new, option)
    return s.answer(new.with_(level=0, options=(refined,)))


def accept(s: Session, _command: Command) -> Outcome:
    """Refine the plan to the ground within the region of its symbols, kept as the region."""
    state = s.state
    option = state.options[0]
    chosen = region_of(s, option, state)
    if state.chosen is not None:
        chosen &= frozenset(state.chosen)
    new = state.with_(chosen=tuple(sorted(chosen)), accepted=True)
    refined = s.plans.refined(new, option)
    notes = ["accepted: 'finish' ends the talk, or go on asking"]
    return s.answer(new.with_(level=0, options=(refined,)), notes)


def finish(s: Session, _command: Command) -> Outcome:
    """The final plan on the ground; the talk ends."""
    state = s.state
    refined = s.plans.refined(state, state.options[0])
    return s.answer(state.with_(level=0, options=(refined,), finished=True), final=True)


def show(s: Session, _command: Command) -> Outcome:
    """The current plan again."""
    if not s.state.has_plan:
        return None, Reply(True, "no plan yet: say where to go, e.g. 'go to Room 9'")
    return None, s.answer(s.state, final=s.state.finished)[1]


def table(s: Session, _command: Command) -> Outcome:
    """The current plan at every level of the person's hierarchy."""
    if not s.state.has_plan:
        return None, Reply(True, "no plan yet: say where to go, e.g. 'go to Room 9'")
    return None, s.answer(s.state, final=s.state.finished, table=True)[1]


def help_(_s: Session, _command: Command) -> Outcome:
    """The list of commands."""
    return None, Reply(True, help_text())


# -- helpers ------------------------------------------------------------------------------------


def _refuse_losing_the_task(s: Session, vertices: frozenset[str], what: str) -> None:
    if s.world.robot in vertices:
        where = s.reporter.label(s.world.robot)
        raise CommandError(f"cannot {what} that: the robot is there ({where!r})")
    if s.state.goal in vertices:
        raise CommandError(
            f"cannot {what} that: it holds the goal ({s.state.goal_words!r}); "
            "give another goal with 'go to'"
        )


def region_of(s: Session, option: Option, state: SessionState) -> frozenset[str]:
    """The ground of the symbols of ``option`` at the person's level (its ground plan's
    symbols), or of its planning symbols for an abstract plan."""
    ground = option.ground_plan
    if ground is not None:
        vertices = set(ground.symbols()) | {s.world.robot}
        symbols = s.person.cover(vertices, state.shown) if state.shown else vertices
        out: set[str] = set()
        for x in symbols:
            out |= s.person.ground_vertices(x)
        return frozenset(out)
    return frozenset(s.plans.ground_of_symbols(state, option))


def _left_out(s: Session, state: SessionState, matches: Sequence[SymbolMatch]) -> frozenset[str]:
    """For ``choose`` on one plan: the ground of the other members of the sets of the shown
    schema that hold the chosen symbols, when they are in no other set (the robot's place and
    the goal stay)."""
    report = s.report_of(state)
    assert report is not None
    labels = {m.label for m in matches}
    sets = [
        set(members) for view in report.view().actions if view is not None for members in view.args
    ]
    if not any(labels & members for members in sets):
        raise CommandError(f"{', '.join(sorted(labels))} is no possibility of the plan")
    with_chosen = set().union(*(m for m in sets if labels & m)) - labels
    elsewhere = set().union(*(m for m in sets if not labels & m))
    out: set[str] = set()
    for label in with_chosen - elsewhere:
        for x in s.person.find(label):
            out |= s.person.ground_vertices(x)
    out -= {s.world.robot, state.goal or ""}
    return frozenset(out)


def _involves(s: Session, option: Option, vertices: frozenset[str]) -> bool:
    plan = option.ground_plan or option.plan
    return bool(vertices & (set(plan.symbols()) | s.plans.ground_of_symbols(s.state, option)))


def handlers() -> dict[Verb, Handler]:
    """The handler of every command word but ``undo`` (which the session does itself)."""
    from multihier.interaction.another import another

    return {
        Verb.GO: go,
        Verb.DETAIL: detail,
        Verb.DEEPER: deeper,
        Verb.AVOID: avoid,
        Verb.VIA: via,
        Verb.ANOTHER: another,
        Verb.CHOOSE: choose,
        Verb.ACCEPT: accept,
        Verb.FINISH: finish,
        Verb.SHOW: show,
        Verb.TABLE: table,
        Verb.HELP: help_,
    }
