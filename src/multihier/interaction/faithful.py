"""Whether an abstract plan says something true about the task (the level a session reports).

HPWA plans from the top of the planning hierarchy down to a chosen level. An abstract plan can be
too optimistic to tell a person anything: at level 2 of the wheelchair world the locked door of
office 9 is abstracted away and the plan is just ``(GO b2 b1)``, while every real plan fetches a
key first. The session shows a plan only when :meth:`PlanCheck.informative` holds, and plans one
level lower otherwise (the paper skips its trivial top level the same way, footnote 10):

- an empty plan is informative only when the robot is at the goal already;
- otherwise, within the ground vertices of the plan's symbols (with those of the robot's and
  the goal's symbols), the robot must reach the goal on the navigation graph, the *walls* left
  out: the vertices with a blocking fact (one that some operator requires to be false:
  ``closed``, ``locked``) that no action removes for free, unless the plan itself removes it
  (``(UNLOCK a9 …)``). An action removes a fact for free when it needs no fact some action adds
  (other than the robot's place) and its conditions on blocking facts hold of the vertex: a
  closed door is no wall (it is opened on the way), a locked one is (it takes a key).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable

from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import Domain
from multihier.planning.levels import blocking_predicates
from multihier.planning.plan import Plan
from multihier.planning.schema import PlanSchema
from multihier.planning.state import Fact

SchemaOf = Callable[[Plan, Hierarchy, int], PlanSchema]
"""PlanDown of a plan of a level of a hierarchy, to the ground (the reporter's)."""


class PlanCheck:
    """What :meth:`informative` needs of a world, computed once."""

    def __init__(
        self,
        ground: AnnotatedGraph,
        domain: Domain,
        init: frozenset[Fact],
        navigation: Iterable[str],
    ) -> None:
        self.ground = ground
        self.navigation = frozenset(navigation)
        blocking = blocking_predicates(domain)
        self.openers = openers(domain, blocking)
        self.walls = walls(domain, init, blocking)

    def informative(
        self,
        plan: Plan,
        hierarchy: Hierarchy,
        level: int,
        *,
        robot: str,
        goal: str,
        schema_of: SchemaOf,
    ) -> bool:
        """Whether ``plan`` (of ``level`` of ``hierarchy``) says something true about going
        from ``robot`` to ``goal`` (module notes). A ground plan always does."""
        if level == 0:
            return True
        if not plan.actions:
            return robot == goal
        symbols = set(plan.symbols())
        for v in (robot, goal):
            up = hierarchy.supervertex(v, level)
            if up is not None:
                symbols.add(up)
        inside: set[str] = set()
        for s in symbols:
            if s in hierarchy:
                inside |= hierarchy.ground_vertices(s)
        opened: set[str] = set()
        for action in schema_of(plan, hierarchy, level).actions:
            for j in self.openers.get(action.name, ()):
                opened |= action.args[j]
        passable = inside - ((self.walls & inside) - opened)
        return reaches(self.ground, robot, goal, passable, self.navigation)


def openers(domain: Domain, blocking: frozenset[str]) -> dict[str, tuple[int, ...]]:
    """For each operator that makes a blocking fact false (open, unlock), the parameters it
    does so on."""
    out: dict[str, tuple[int, ...]] = {}
    for name, op in domain.operators.items():
        variables = [v for v, _ in op.parameters]
        found = {
            variables.index(a)
            for lit in op.effects or ()
            if not lit.positive and lit.predicate in blocking
            for a in lit.args
            if a in variables
        }
        if found:
            out[name] = tuple(sorted(found))
    return out


def walls(domain: Domain, init: frozenset[Fact], blocking: frozenset[str]) -> frozenset[str]:
    """The vertices with a blocking fact that no action removes for free: an action is free
    when it needs no fact that some action adds (other than the robot's place) and its
    conditions on blocking facts hold of the vertex. A closed door is no wall (it is opened
    on the way); a locked one is (it takes a key)."""
    added = {
        lit.predicate
        for op in domain.operators.values()
        for lit in op.effects or ()
        if lit.positive
    } - {domain.robot_at}
    facts: dict[str, set[str]] = {}
    for f in init:
        if f.predicate in blocking and len(f.args) == 1:
            facts.setdefault(f.args[0], set()).add(f.predicate)
    free: list[tuple[str, set[str], set[str]]] = []  # removed predicate, must hold, must not
    for op in domain.operators.values():
        pre = op.preconditions
        if pre is None or any(lit.positive and lit.predicate in added for lit in pre):
            continue
        for eff in op.effects or ():
            if eff.positive or eff.predicate not in blocking or len(eff.args) != 1:
                continue
            (x,) = eff.args
            must = {lit.predicate for lit in pre if lit.positive and lit.args == (x,)}
            must_not = {lit.predicate for lit in pre if not lit.positive and lit.args == (x,)}
            free.append((eff.predicate, must & blocking, must_not & blocking))
    out = set()
    for v, here in facts.items():
        removable = {p for p, must, must_not in free if must <= here and not must_not & here}
        if here - removable:
            out.add(v)
    return frozenset(out)


def reaches(
    ground: AnnotatedGraph,
    source: str,
    target: str,
    inside: set[str] | frozenset[str],
    nav: Iterable[str],
) -> bool:
    """Whether ``target`` can be reached from ``source`` over edges of the types ``nav``
    without leaving ``inside``."""
    if source not in inside or target not in inside:
        return source == target
    types = set(nav)
    seen = {source}
    queue = deque([source])
    while queue:
        v = queue.popleft()
        if v == target:
            return True
        for e in ground.out_edges(v):
            if e.type in types and e.ter in inside and e.ter not in seen:
                seen.add(e.ter)
                queue.append(e.ter)
    return False
