"""Refining an abstract plan segment by segment (HPWA on PDDL, the goal a conjunction).

The abstract plan, planned once over the whole abstract level, orders the work. It is cut
into **segments** (:func:`segment_plan`): a segment ends at the step after which the image of
one or more ground goal atoms first holds. Its ground problem (:func:`refine_segments`) starts
from the ground state the previous segments reached and has as goal

- the goal atoms the segment achieves;
- its **subgoals**: the facts among objects that stay symbols of their own (the agent, the
  goal's items, global objects such as bag slots) that the segment adds and leaves holding —
  an item stowed in the bag for a later goal stays in the bag, as the abstract plan has it;
- the goal atoms reached before whose objects the problem keeps (so that they stay reached;
  an object left out cannot be disturbed).

A goal atom whose image holds from the start (an item already in the right abstract symbol,
not yet in the right receptacle) joins the first segment that names one of its symbols, or a
segment of its own at the end.

The ground problem of a segment is narrow (:class:`~multihier.planning.pddl_support.Support`):
the rooms on shortest paths from the agent to the segment's objects, through the rooms under
the abstract symbols the segment names when they connect them; of those rooms, only their
gateways; and the support of every object kept. When it cannot be planned, the segment tries
every object of those rooms (``all-types``), then the kept sets of the whole abstract
segment's region (as the whole plan is refined, :meth:`Descent.regions`), at most
:data:`SEGMENT_TRIES` problems; should a segment still fail, the caller refines the whole
abstract plan at once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from multihier.model.hierarchy import Hierarchy
from multihier.planning.pddl_abstract import advance, goal_atoms, related, state_problem
from multihier.planning.pddl_result import LevelOutcome, LevelRecord
from multihier.planning.planners import GroundAction, PddlTask, PlannerResult, PlannerStatus
from multihier.planning.planners.pddl_task import Atom

if TYPE_CHECKING:
    from multihier.planning.pddl_descent import Descent

__all__ = ["SEGMENT_TRIES", "Segment", "own_symbols", "refine_segments", "segment_plan"]

SEGMENT_TRIES = 4
"""How many kept sets a segment tries before the refinement gives the segments up."""


@dataclass(frozen=True)
class Segment:
    """A part of the abstract plan: its abstract steps, the indices of the ground goal atoms
    it achieves, and its subgoals (ground facts among objects of their own)."""

    steps: tuple[GroundAction, ...]
    goals: tuple[int, ...]
    subgoals: tuple[Atom, ...] = ()


def segment_plan(
    task: PddlTask,
    plan: Sequence[GroundAction],
    goals: Sequence[Atom],
    *,
    kappa: Mapping[str, str],
    nu: Mapping[str, str],
    own: Mapping[str, str],
) -> list[Segment]:
    """Return the segments of the abstract ``plan`` (on the abstract ``task``) for the ground
    ``goals``: cut where goal images first hold (``kappa`` maps objects to symbols, ``own``
    the symbols of objects of their own to those objects), with the goals whose image holds
    from the start joined to the first segment naming one of their symbols (``nu``: each
    object's symbol of the level) or to a last segment; steps after the last cut are
    dropped."""
    images = [(g[0], *(kappa.get(o, o) for o in g[1:])) for g in goals]
    state = set(task.facts)
    early = [g for g, image in enumerate(images) if image in state]
    reached = set(early)
    start = set(state)
    segments: list[Segment] = []
    current: list[GroundAction] = []
    for action in plan:
        advance(task, state, [action])
        current.append(action)
        new = tuple(g for g, image in enumerate(images) if g not in reached and image in state)
        if not new:
            continue
        reached.update(new)
        wanted = {goals[g] for g in new}
        subgoals = tuple(
            sorted(
                sub
                for f in state - start
                if len(f) >= 3 and all(a in own for a in f[1:])
                for sub in [(f[0], *(own[a] for a in f[1:]))]
                if sub not in wanted
            )
        )
        segments.append(Segment(tuple(current), new, subgoals))
        current, start = [], set(state)
    late = [g for g in range(len(goals)) if g not in reached]
    for g in [*early, *late]:
        symbols = {nu.get(o, o) for o in goals[g][1:]} | {kappa.get(o, o) for o in goals[g][1:]}
        for index, segment in enumerate(segments):
            if g in early and symbols & {a for step in segment.steps for a in step.args}:
                segments[index] = Segment(segment.steps, (*segment.goals, g), segment.subgoals)
                break
        else:
            if segments and not segments[-1].steps:
                last = segments[-1]
                segments[-1] = Segment((), (*last.goals, g), last.subgoals)
            else:
                segments.append(Segment((), (g,)))
    return segments


def own_symbols(kappa: Mapping[str, str], isolated: frozenset[str]) -> dict[str, str]:
    """Return the symbols of the objects of their own (those ``kappa`` maps to themselves,
    and the global objects of ``isolated``, each a symbol alone) mapped to those objects."""
    members: dict[str, list[str]] = {}
    for obj, symbol in kappa.items():
        members.setdefault(symbol, []).append(obj)
    return {
        symbol: objs[0]
        for symbol, objs in members.items()
        if len(objs) == 1 and (objs[0] == symbol or objs[0] in isolated)
    }


def refine_segments(
    run: Descent,
    h: Hierarchy,
    above: int,
    plan: tuple[GroundAction, ...],
    abstract_text: str,
) -> LevelOutcome | None:
    """Refine the abstract ``plan`` of level ``above`` segment by segment (None when the goal
    is not a conjunction of ground atoms). Returns the ground outcome of the whole sequence
    (its plan the concatenation of the segments'), unsolved when a segment failed every kept
    set it tried."""
    goals = goal_atoms(run.problem.goal)
    if not goals:
        return None
    refinement = _Refinement(run, h, above, goals)
    abstract_task = PddlTask(run.abstract_domain, abstract_text)
    segments = segment_plan(
        abstract_task,
        plan,
        goals,
        kappa=refinement.kappa,
        nu=refinement.nu,
        own=refinement.own,
    )
    refinement.used.append(f"segments:{len(segments)}")
    solved = all(refinement.refine(segment) for segment in segments)
    return refinement.outcome(solved)


class _Refinement:
    """The ground refinement of one abstract plan, segment by segment: the state reached, the
    plan so far and the figures of its record."""

    def __init__(self, run: Descent, h: Hierarchy, above: int, goals: Sequence[Atom]) -> None:
        self.run = run
        self.h = h
        self.above = above
        self.goals = goals
        self.kappa = run.kappas[above]
        self.nu = h.abstraction(0, above).nu
        self.own = own_symbols(self.kappa, run.isolated)
        self.state = set(run.task.facts)
        self.actions: list[GroundAction] = []
        self.done: list[Atom] = []
        self.seconds, self.attempts, self.largest = 0.0, 0, 0
        self.used: list[str] = []
        self.kept: set[str] = set()
        self.result: PlannerResult | None = None

    def refine(self, segment: Segment) -> bool:
        """Plan ``segment`` from the state reached; return whether it was solved."""
        run, p = self.run, self.run.problem
        reached = [self.goals[g] for g in segment.goals if self.goals[g] in self.state]
        self.done += [a for a in reached if a not in self.done]
        wanted = tuple(
            [self.goals[g] for g in segment.goals if self.goals[g] not in self.state]
            + [f for f in segment.subgoals if f not in self.state]
        )
        if not wanted:
            return True  # what the segment achieves holds already
        current = frozenset(self.state)
        earlier = tuple(self.done)

        def text_of(kept: frozenset[str] | None) -> str:
            inside = [
                g
                for g in earlier
                if kept is None or all(o in kept for o in g[1:] if o in p.objects)
            ]
            return state_problem(p, current, (*wanted, *inside), kept)

        def check(found: tuple[GroundAction, ...]) -> str | None:
            return advance(run.task, set(current), found)[1]

        outcome = run.plan_level(self.h, 0, self.tries(segment, wanted), text_of, check)
        record = outcome.record
        self.seconds += record.planner_seconds
        self.attempts += record.attempts
        self.largest = max(self.largest, record.objects)
        self.kept.update(record.symbols)
        self.used += [b for b in record.backtracking if b not in self.used]
        self.result = outcome.result
        if self.result is None or not self.result.solved:
            return False
        self.actions += self.result.actions
        self.state = advance(run.task, self.state, self.result.actions)[0]
        self.done += [a for a in wanted if a in self.goals and a not in self.done]
        return True

    def tries(
        self, segment: Segment, wanted: Sequence[Atom]
    ) -> list[tuple[frozenset[str] | None, str]]:
        """The kept sets a segment tries: narrow, with every object of its rooms, then the
        kept sets of its abstract region (at most :data:`SEGMENT_TRIES`)."""
        run, p, support, nu = self.run, self.run.problem, self.run.support, self.nu
        named = {self.own[a] for step in segment.steps for a in step.args if a in self.own}
        objects = {o for atom in wanted for o in atom[1:] if o in p.objects}
        anchors = (named | objects | p.agents) & p.objects.keys()
        where = support.where_all(sorted(anchors), self.state)
        starts = {where[a] for a in p.agents if a in where}
        mentioned = {a for step in segment.steps for a in step.args} | {
            nu[v] for v in where.values() if v in nu
        }
        allowed = {v for v in support.navigation if nu.get(v) in mentioned}
        region = support.region(starts, where.values(), allowed)
        seeds = frozenset((anchors | run.isolated) - support.navigation)
        around = (related(self.state, seeds) & p.objects.keys()) - support.navigation
        narrow = frozenset(support.closure(region | anchors | around | run.isolated))
        rooms = frozenset(o for o, v in support.homes().items() if v in region)
        tries: list[tuple[frozenset[str] | None, str]] = [(narrow, "")]
        if not rooms <= narrow:
            tries.append((narrow | rooms, "all-types"))
        fixed = frozenset(anchors | around | run.isolated)
        whole = run.regions(
            self.h,
            0,
            above=self.above,
            mentioned=frozenset(mentioned) | frozenset(self.kappa.get(o, o) for o in fixed),
            always=fixed,
            roles=run.roles(segment.steps),
        )
        for kept, why in whole:
            wider = None if kept is None else kept | narrow
            if wider is not None and len(tries) < SEGMENT_TRIES and wider != tries[-1][0]:
                tries.append((wider, why or "region"))
        return tries

    def outcome(self, solved: bool) -> LevelOutcome:
        """The ground outcome: the plan so far when ``solved`` (every segment was), else the
        last planner result."""
        result = self.result
        if solved:
            name = result.planner if result is not None else ""
            result = PlannerResult(
                PlannerStatus.SOLVED, tuple(self.actions), None, self.seconds, name
            )
        record = LevelRecord(
            level=0,
            name="ground",
            symbols=tuple(sorted(self.kept)),
            objects=self.largest,
            planner_seconds=self.seconds,
            status=result.status if result is not None else PlannerStatus.TIMEOUT,
            steps=len(self.actions),
            backtracking=tuple(self.used),
            attempts=self.attempts,
        )
        return LevelOutcome(record, result, False)
