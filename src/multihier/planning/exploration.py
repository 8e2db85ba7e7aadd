"""Relaxed-plan exploration of the ground task, for HPWA's isolation of doors (Sec. II-B).

- **Blocking predicates** (:func:`blocking_predicates`): those some operator requires to be
  false (``closed``, ``locked``); :func:`fetched_blocking` keeps those only something fetched
  removes (``locked``: ``unlock`` needs the key held).
- **Reachability** on a graph's navigation edges, avoiding some vertices
  (:func:`reachable_from`).
- **Which doors the task must unlock** (:func:`relaxed_unlocks`): a relaxed plan of the ground
  task (delete effects ignored) names every blocking fact it removes with something fetched
  first: a locked door, the door behind which its key lies, and so on down a chain of keys.
"""

from __future__ import annotations

from collections import defaultdict, deque
from collections.abc import Collection, Iterable
from typing import TYPE_CHECKING

from multihier.model.graph import AnnotatedGraph
from multihier.planning.domain import Domain
from multihier.planning.state import Fact

if TYPE_CHECKING:  # ground_task imports multihier.planning.levels, which imports this module
    from multihier.planning.ground_task import Action as GroundAction
    from multihier.planning.ground_task import GroundTask

__all__ = [
    "blocking_predicates",
    "fetched_blocking",
    "reachable_from",
    "relaxed_unlocks",
]


def blocking_predicates(domain: Domain) -> frozenset[str]:
    """Unary predicates some operator requires to be false (``closed``, ``locked``)."""
    out = set()
    for op in domain.operators.values():
        for lit in op.preconditions or ():
            if not lit.positive and len(domain.predicates.get(lit.predicate, ())) == 1:
                out.add(lit.predicate)
    return frozenset(out)


def fetched_blocking(domain: Domain) -> frozenset[str]:
    """The blocking predicates (:func:`blocking_predicates`) that every operator removing them
    removes only with a changing fact other than the robot's place and the fact itself
    (``locked``: ``unlock`` needs the key held; not ``closed``: ``open`` needs nothing
    fetched). A domain whose operators are not plain STRIPS has none."""
    ops = list(domain.operators.values())
    if any(op.preconditions is None or op.effects is None for op in ops):
        return frozenset()
    changing = {e.predicate for op in ops for e in op.effects or ()}
    out = set()
    for p in blocking_predicates(domain):
        removers = [
            op for op in ops if any(not e.positive and e.predicate == p for e in op.effects or ())
        ]
        if removers and all(
            any(
                lit.positive and lit.predicate in changing - {p, domain.robot_at}
                for lit in op.preconditions or ()
            )
            for op in removers
        ):
            out.add(p)
    return frozenset(out)


def reachable_from(
    graph: AnnotatedGraph,
    start: str,
    edge_types: Collection[str],
    *,
    avoid: Collection[str] = frozenset(),
) -> set[str]:
    """The vertices of ``graph`` reachable from ``start`` along edges of ``edge_types``,
    entering none of ``avoid``."""
    seen = {start}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        for e in graph.out_edges(u):
            if e.type in edge_types and e.ter not in seen and e.ter not in avoid:
                seen.add(e.ter)
                queue.append(e.ter)
    return seen


def relaxed_unlocks(
    task: GroundTask,
    goal: Iterable[Fact],
    blocking: Collection[str],
    *,
    graph: AnnotatedGraph,
    navigation: Collection[str],
    hard: Collection[str],
    keep: Collection[str] | None = None,
) -> frozenset[str] | None:
    """The vertices whose blocking fact (``locked``) a relaxed plan of the ground ``task``
    removes with an action that needs a fact fetched first (a key), other than the robot's
    place: the doors a plan of ``goal`` most likely unlocks, the chain of keys included.

    The relaxed plan comes from exploring, from the robot's place, every action that can ever
    apply, delete effects ignored (a negative precondition holds where its fact is false
    initially or an action fired deletes it), each fact kept with its first achiever, then
    chaining back from the goal. To stay cheap on a large ground, the robot floods the
    navigation edges of ``graph`` (``navigation`` types) from each place it reaches, entering
    none of ``hard`` (the vertices with a blocking fact only something fetched removes), and
    the task's actions are made only at the places where more than a move may happen: those
    with an edge of another type, those in ``hard`` and their neighbours. So the answer is a
    guess (HPWA only uses it to choose what to isolate; a plan is validated all the same).
    Only vertices of ``keep`` (None: all) are used. Returns None when the goal is not reached
    so."""
    explored = _Exploration(task, tuple(goal), graph, navigation, frozenset(hard), keep=keep)
    if not explored.run():
        return None
    return explored.unlocks(blocking)


class _Exploration:
    """The relaxed exploration of :func:`relaxed_unlocks`, with each fact's first achiever."""

    def __init__(
        self,
        task: GroundTask,
        goal: tuple[Fact, ...],
        graph: AnnotatedGraph,
        navigation: Collection[str],
        hard: frozenset[str],
        *,
        keep: Collection[str] | None,
    ) -> None:
        self.task = task
        self.init = task.init
        self.robot_at = task.domain.robot_at
        self.goal = goal
        self.graph = graph
        self.navigation = navigation
        self.hard = hard
        self.allowed = None if keep is None else {*keep, *task.domain.constants}
        self.achiever: dict[Fact, GroundAction] = {}  # facts made by an action, not initial
        self.moved: dict[str, str] = {}  # a place the flood reached -> where it came from
        self.deleter: dict[Fact, GroundAction] = {}  # initial facts deleted
        self.on_add: defaultdict[Fact, list[GroundAction]] = defaultdict(list)
        self.on_delete: defaultdict[Fact, list[GroundAction]] = defaultdict(list)
        self.missing: dict[int, int] = {}
        self.events: deque[Fact] = deque()
        self.flooded: set[str] = set()

    def made(self, f: Fact) -> bool:
        """Whether ``f`` holds in the relaxed exploration so far."""
        return (
            f in self.init
            or f in self.achiever
            or (f.predicate == self.robot_at and f.args[0] in self.moved)
        )

    def reached(self) -> bool:
        """Whether the goal holds."""
        return all(self.made(f) and f not in self.deleter for f in self.goal)

    def fire(self, a: GroundAction) -> None:
        for f in a.adds:
            if not self.made(f):
                self.achiever[f] = a
                self.events.append(f)
        for f in a.deletes:
            if f in self.init and f not in self.deleter:
                self.deleter[f] = a
                self.events.append(f)

    def consider(self, a: GroundAction) -> None:
        """Fire ``a`` now, or once what it needs holds and what it forbids is deleted."""
        if self.allowed is not None and any(v not in self.allowed for v in a.vertices):
            return
        unmet = 0
        for f in a.needs:
            if not self.made(f):
                self.on_add[f].append(a)
                unmet += 1
        for f in a.forbids:
            if f in self.init and f not in self.deleter:
                self.on_delete[f].append(a)
                unmet += 1
        if unmet:
            self.missing[id(a)] = unmet
        else:
            self.fire(a)

    def woken(self, waiting: list[GroundAction]) -> None:
        for a in waiting:
            self.missing[id(a)] -= 1
            if self.missing[id(a)] == 0:
                self.fire(a)

    def busy(self, v: str) -> bool:
        """Whether more than a move may happen at ``v`` (see :func:`relaxed_unlocks`)."""
        if v in self.hard:
            return True
        for e in (*self.graph.out_edges(v), *self.graph.in_edges(v)):
            if e.type not in self.navigation or e.ini in self.hard or e.ter in self.hard:
                return True
        return False

    def flood(self, start: str) -> None:
        """The robot at ``start``: every place it then reaches by moves alone."""
        queue = deque([start])
        self.flooded.add(start)
        while queue:
            u = queue.popleft()
            if u != start:
                self.woken(self.on_add.pop(Fact(self.robot_at, (u,)), []))
            if self.busy(u):
                for a in self.task.actions_at(u):
                    self.consider(a)
            if u in self.hard and u != start:
                continue
            for e in self.graph.out_edges(u):
                v = e.ter
                if e.type not in self.navigation or v in self.flooded or v in self.hard:
                    continue
                if self.allowed is not None and v not in self.allowed:
                    continue
                self.flooded.add(v)
                if not self.made(Fact(self.robot_at, (v,))):
                    self.moved[v] = u
                queue.append(v)

    def run(self) -> bool:
        """Explore until the goal holds or nothing more fires; returns whether it holds."""
        vertices = self.graph.vertices
        for place in self.task.places:
            if place in vertices:
                self.flood(place)
        while self.events and not self.reached():
            f = self.events.popleft()
            if f not in self.achiever:
                self.woken(self.on_delete.pop(f, []))
                continue
            if f.predicate == self.robot_at and len(f.args) == 1:
                place = f.args[0]
                if place in vertices and place not in self.flooded:
                    self.flood(place)
                elif place not in vertices:
                    for a in self.task.actions_at(place):
                        self.consider(a)
            self.woken(self.on_add.pop(f, []))
        return self.reached()

    def support(self, f: Fact) -> GroundAction | None:
        """The action that first made ``f`` (through the moves that reached a place)."""
        while f.predicate == self.robot_at and f.args and f.args[0] in self.moved:
            f = Fact(self.robot_at, (self.moved[f.args[0]],))
        return self.achiever.get(f)

    def unlocks(self, blocking: Collection[str]) -> frozenset[str]:
        """The vertices of the blocking facts the relaxed plan removes with a fetched fact."""
        used: dict[int, GroundAction] = {}
        stack = [a for f in self.goal if (a := self.support(f)) is not None]
        while stack:
            a = stack.pop()
            if id(a) in used:
                continue
            used[id(a)] = a
            stack.extend(b for f in a.needs if (b := self.support(f)) is not None)
            stack.extend(self.deleter[f] for f in a.forbids if f in self.deleter)
        out: set[str] = set()
        for a in used.values():
            if any(f not in self.init and f.predicate != self.robot_at for f in a.needs):
                out.update(
                    f.args[0]
                    for f in a.deletes
                    if f.predicate in blocking and len(f.args) == 1 and f in self.init
                )
        return frozenset(out)
