"""Plan shortening: greedy action elimination, validated on the ground problem.

A plan refined segment by segment can carry steps that a later segment makes useless (a walk
there and back, a receptacle opened twice). :func:`shorten` removes them: for each step in
turn it tries the plan without that step, dropping every later step whose precondition then
fails, and keeps the shorter plan when it still reaches the goal from the initial state
(greedy action elimination, Fink and Yang 1992; Nakhost and Müller 2010). The plan returned
is valid whenever the plan given is; it is never longer, and never costlier when actions
have non-negative costs.

>>> from multihier.planning.pddl_graph import TINY_DOMAIN, TINY_PROBLEM
>>> from multihier.planning.planners import GroundAction, PddlTask
>>> task = PddlTask(TINY_DOMAIN, TINY_PROBLEM)
>>> plan = [GroundAction("move", ("bot", "r1", "r2")), GroundAction("move", ("bot", "r2", "r1")),
...         GroundAction("move", ("bot", "r1", "r2"))]
>>> shorten(task, plan)
(GroundAction(name='move', args=('bot', 'r1', 'r2')),)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from multihier.planning.planners import GroundAction, PddlTask
from multihier.planning.planners.pddl_task import Atom, ground_atom

__all__ = ["shorten"]


@dataclass(frozen=True, slots=True)
class _Step:
    action: GroundAction
    applicable: bool  # its equalities hold
    needs: frozenset[Atom]
    forbids: frozenset[Atom]
    adds: frozenset[Atom]
    deletes: frozenset[Atom]


def shorten(task: PddlTask, actions: Sequence[GroundAction]) -> tuple[GroundAction, ...]:
    """Return ``actions`` with every step removed whose removal (with the later steps that
    then cannot apply) still reaches ``task``'s goal; the plan unchanged when it does not
    replay on ``task`` or names an unknown action."""
    steps = [_step(task, a) for a in actions]
    if any(s is None for s in steps):
        return tuple(actions)
    plan = [s for s in steps if s is not None]
    goal_true = frozenset(ground_atom(a, {}) for positive, a in task.goal if positive)
    goal_false = frozenset(ground_atom(a, {}) for positive, a in task.goal if not positive)

    def reaches(state: set[Atom], rest: Sequence[_Step]) -> list[_Step] | None:
        kept: list[_Step] = []
        for s in rest:
            if s.applicable and s.needs <= state and s.forbids.isdisjoint(state):
                state.difference_update(s.deletes)
                state.update(s.adds)
                kept.append(s)
        if goal_true <= state and goal_false.isdisjoint(state):
            return kept
        return None

    replayed = reaches(set(task.facts), plan)
    if replayed is None or len(replayed) != len(plan):
        return tuple(actions)  # the plan does not replay: leave it to the validation
    state = set(task.facts)
    i = 0
    while i < len(plan):
        rest = reaches(set(state), plan[i + 1 :])
        if rest is not None:
            plan = plan[:i] + rest
            continue
        s = plan[i]
        state.difference_update(s.deletes)
        state.update(s.adds)
        i += 1
    return tuple(s.action for s in plan)


def _step(task: PddlTask, action: GroundAction) -> _Step | None:
    schema = task.actions.get(action.name)
    if schema is None or len(schema.parameters) != len(action.args):
        return None
    binding = dict(zip(schema.parameters, action.args, strict=True))
    applicable = True
    needs: set[Atom] = set()
    forbids: set[Atom] = set()
    for positive, atom in schema.precondition:
        fact = ground_atom(atom, binding)
        if fact[0] == "=" and len(fact) == 3:
            applicable &= (fact[1] == fact[2]) == positive
        elif positive:
            needs.add(fact)
        else:
            forbids.add(fact)
    adds = {ground_atom(a, binding) for positive, a in schema.effect if positive}
    deletes = {ground_atom(a, binding) for positive, a in schema.effect if not positive}
    return _Step(
        action,
        applicable,
        frozenset(needs),
        frozenset(forbids),
        frozenset(adds),
        frozenset(deletes - adds),
    )
