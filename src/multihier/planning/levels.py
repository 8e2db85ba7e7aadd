"""The planning problems of the levels of a region, for HPWA (Sec. II-B).

A :class:`Levels` holds, for one task (robot, goal, the world's extra facts) over one
:class:`~multihier.planning.region.Region`, how each level of the region's hierarchy becomes a
planning problem, and what HPWA needs to go down a level:

- **A level's problem** (:meth:`Levels.problem`): the objects are the level's symbols kept; the
  navigation facts and costs are Ψo of the level graph (a superedge costs its cheapest subedge);
  the other ground facts (local relations such as ``at``, ``in``, ``holds``, ``opens``, vertex
  facts, the world's extra facts, the robot's place) are abstracted through κ and τ
  (:func:`~multihier.planning.state.abstract_state`), and so is the goal.
- **Door states at abstract levels.** A fact of a *blocking* predicate (one that some operator
  requires to be false: ``closed``, ``locked``) on a ground vertex v is carried up to X = κ(v)
  only while X is *sealed* for it: every navigation edge entering X from outside lands on a
  vertex of X with that fact. A room with its closed door is sealed; a region with corridors is
  not, and the fact is dropped there (optimistic: the level below will meet the door).
- **Going down** (:meth:`Levels.kept_below`): the subsymbols of every symbol of the plan above
  (all action parameters), of the robot's and of the goal's symbols, with the objects they hold;
  :meth:`Levels.widen` adds a ring of adjacent symbols.
- **Why a level failed** (:meth:`Levels.blockers`): the blocking facts no reachable action
  removes next to where the robot can get to, by relaxed reachability
  (:func:`~multihier.planning.validate.relaxed_reachability`), as ground vertices.
- **Which doors the task must unlock** (:func:`relaxed_unlocks`): a relaxed plan of the ground
  task (delete effects ignored) names every blocking fact it removes with something fetched
  first: a locked door, the door behind which its key lies, and so on down a chain of keys.

Results that depend only on the region and the world (state abstractions, lifted facts) are kept
in the region's memo, so that the next task on the same world does not pay for them again.
"""

from __future__ import annotations

from collections import defaultdict, deque
from collections.abc import Collection, Iterable
from typing import TYPE_CHECKING

from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import Domain
from multihier.planning.plan import Plan
from multihier.planning.problem import PlanningProblem, build_problem
from multihier.planning.region import Region, object_closure
from multihier.planning.state import Fact, StateAbstraction, abstract_state, beta, psi_a
from multihier.planning.state import vertex_facts as vertex_facts_of
from multihier.planning.validate import relaxed_reachability

if TYPE_CHECKING:  # ground_task imports this module
    from multihier.planning.ground_task import Action as GroundAction
    from multihier.planning.ground_task import GroundTask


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


def moves_need_relation(domain: Domain) -> bool:
    """True when every operator that puts the robot somewhere needs it to stand at a place
    related to the new one by a non-local relation (``go``: ``(nav ?from ?to)``), so that
    reachability on the navigation graph is necessary for a robot-at goal."""
    relations = {
        g.relation
        for g in domain.gamma.values()
        if g is not None and not g.local and g.relation is not None
    }
    for op in domain.operators.values():
        if op.preconditions is None or op.effects is None:
            return False
        for eff in op.effects:
            if not (eff.positive and eff.predicate == domain.robot_at):
                continue
            (to,) = eff.args
            ok = any(
                lit.positive
                and lit.predicate in relations
                and lit.args[1:] == (to,)
                and any(
                    p.positive and p.predicate == domain.robot_at and p.args == lit.args[:1]
                    for p in op.preconditions
                )
                for lit in op.preconditions
            )
            if not ok:
                return False
    return True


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


class Levels:
    """The level problems of one task over one region (see the module notes)."""

    def __init__(
        self,
        region: Region,
        domain: Domain,
        *,
        robot: str,
        goal: tuple[Fact, ...],
        facts: tuple[Fact, ...],
    ) -> None:
        self.region = region
        self.domain = domain
        self.robot = robot
        self.goal = goal
        self.facts = facts
        self.blocking = blocking_predicates(domain)
        ground = region.ground.vertices
        self.goal_vertices = frozenset(a for f in goal for a in f.args if a in ground)

    @property
    def h(self) -> Hierarchy:
        """The region's hierarchy (there must be one)."""
        h = self.region.hierarchy
        assert h is not None
        return h

    def state_abstraction(self, level: int) -> StateAbstraction:
        """Ψa of the abstraction from the ground to ``level``."""
        key = ("sa", level, self.domain.name)
        memo = self.region.memo
        if key not in memo:
            memo[key] = psi_a(self.h.abstraction(0, level), self.domain)
        sa: StateAbstraction = memo[key]
        return sa

    def local_facts(self) -> frozenset[Fact]:
        """The ground facts that are not navigation: local relations, vertex facts, the
        world's extra facts."""
        memo = self.region.memo
        key = ("local", self.domain.name, self.facts)
        if key not in memo:
            ground, nav = self.region.ground, self.region.navigation
            out: set[Fact] = set()
            for e in ground.edges.values():
                if e.type not in nav:
                    out |= beta(e, self.domain)
            if self.domain.vertex_rules:
                for v in ground:
                    out |= vertex_facts_of(v, self.domain)
            known = ground.vertices
            out.update(f for f in self.facts if all(a in known for a in f.args))
            memo[key] = frozenset(out)
        facts: frozenset[Fact] = memo[key]
        return facts

    def lifted(self, level: int) -> frozenset[Fact]:
        """The local facts abstracted to ``level``, blocking facts only on sealed symbols."""
        key = ("lifted", level, self.domain.name, self.facts)
        memo = self.region.memo
        if key not in memo:
            sa = self.state_abstraction(level)
            local = self.local_facts()
            up = abstract_state((f for f in local if f.predicate not in self.blocking), sa)
            memo[key] = up | self.sealed(level, local)
        facts: frozenset[Fact] = memo[key]
        return facts

    def sealed(self, level: int, local: frozenset[Fact]) -> frozenset[Fact]:
        """``(p X)`` for each blocking fact ``(p v)`` of the ground with X = κ(v) sealed for
        ``p``: every navigation edge entering X from outside lands on a vertex with ``(p .)``."""
        nu = dict(self.h.abstraction(0, level).nu)
        holders: dict[str, set[str]] = {}
        for f in local:
            if f.predicate in self.blocking and len(f.args) == 1:
                holders.setdefault(f.predicate, set()).add(f.args[0])
        candidates = {p: {nu[v] for v in vs if v in nu} for p, vs in holders.items()}
        anywhere = set().union(*candidates.values()) if candidates else set()
        unsealed: dict[str, set[str]] = {p: set() for p in holders}
        for ini, ter in self.navigation_pairs():
            x = nu.get(ter)
            if x in anywhere and nu.get(ini) != x:
                for p, vs in holders.items():
                    if ter not in vs:
                        unsealed[p].add(x)
        return frozenset(Fact(p, (x,)) for p, xs in candidates.items() for x in xs - unsealed[p])

    def navigation_pairs(self) -> list[tuple[str, str]]:
        """``(ini, ter)`` of every navigation edge of the region's ground."""
        memo = self.region.memo
        if "navigation pairs" not in memo:
            nav = self.region.navigation
            memo["navigation pairs"] = [
                (e.ini, e.ter) for e in self.region.ground.edges.values() if e.type in nav
            ]
        pairs: list[tuple[str, str]] = memo["navigation pairs"]
        return pairs

    def problem(self, level: int, kept: frozenset[str] | None) -> PlanningProblem:
        """The planning problem of ``level`` over the symbols ``kept`` (None: all)."""
        if level == 0:
            ground = self.region.ground
            graph = ground if kept is None else ground.subgraph(kept)
            return build_problem(
                graph, self.domain, robot=self.robot, goal=self.goal, facts=self.facts
            )
        sa = self.state_abstraction(level)
        whole = self.h.level(level)
        graph = whole if kept is None else whole.subgraph(kept)
        robot = sa.kappa(self.robot)
        assert robot is not None
        goal = abstract_state(self.goal, sa)
        return build_problem(
            graph,
            self.domain,
            robot=robot,
            goal=goal,
            facts=self.lifted(level),
            name=f"level-{level}",
        )

    def hopeless(self, level: int, kept: frozenset[str] | None) -> bool:
        """True when the problem is provably unsolvable by relaxed reachability."""
        return not relaxed_reachability(self.problem(level, kept)).goal_reachable

    def kept_below(self, plan: Plan, level: int) -> frozenset[str]:
        """The symbols of ``level - 1`` that refine the plan of ``level``: subsymbols of every
        plan parameter and of the robot's and goal's symbols, with the objects they hold."""
        h = self.h
        sa = self.state_abstraction(level)
        symbols = set(plan.symbols())
        symbols.add(sa.kappa(self.robot) or self.robot)
        symbols.update(sa.kappa(v) or v for v in self.goal_vertices)
        graph = h.level(level)
        below: set[str] = set()
        for s in symbols:
            if s in graph.vertices:
                below |= h.subvertices(s)
        return self.with_objects(level - 1, below)

    def with_objects(self, level: int, symbols: Iterable[str]) -> frozenset[str]:
        """``symbols`` of ``level`` and the objects they hold (:func:`object_closure`)."""
        graph = self.level_graph(level)
        return object_closure(graph, symbols, self.level_navigable(level), self.region.ties)

    def level_graph(self, level: int) -> AnnotatedGraph:
        """The region's graph of ``level``."""
        return self.region.ground if level == 0 else self.h.level(level)

    def level_navigable(self, level: int) -> frozenset[str]:
        """The symbols of ``level`` with a navigation edge (the others are objects)."""
        if level == 0:
            return self.region.navigable
        key = ("navigable", level)
        memo = self.region.memo
        if key not in memo:
            nav = self.region.navigation
            graph = self.h.level(level)
            memo[key] = frozenset(
                v for e in graph.edges.values() if e.type in nav for v in (e.ini, e.ter)
            )
        found: frozenset[str] = memo[key]
        return found

    def widen(self, level: int, symbols: frozenset[str]) -> frozenset[str]:
        """``symbols`` and the symbols of ``level`` joined to them by a navigation edge."""
        graph, nav = self.level_graph(level), self.region.navigation
        out = set(symbols)
        for s in symbols:
            for e in graph.out_edges(s):
                if e.type in nav:
                    out.add(e.ter)
            for e in graph.in_edges(s):
                if e.type in nav:
                    out.add(e.ini)
        return self.with_objects(level, out)

    def blockers(self, problem: PlanningProblem, level: int) -> frozenset[str]:
        """Ground vertices with a blocking fact no reachable action removes, next to where the
        robot can get to in the failed ``problem`` of ``level`` (the locked doors that kept it
        out; relaxed reachability decides what is reachable)."""
        relaxed = relaxed_reachability(problem)
        robot_at = self.domain.robot_at
        positions = {f.args[0] for f in relaxed.facts if f.predicate == robot_at}
        relations = {
            g.relation
            for g in self.domain.gamma.values()
            if g is not None and not g.local and g.relation is not None
        }
        next_to = {
            f.args[1]
            for f in problem.init
            if f.predicate in relations and len(f.args) == 2 and f.args[0] in positions
        }
        stuck = {
            f
            for f in relaxed.kept(problem.init)
            if f.predicate in self.blocking and f.args and f.args[0] in next_to
        }
        if level == 0:
            return frozenset(f.args[0] for f in stuck)
        local = self.local_facts()
        out: set[str] = set()
        for f in stuck:
            for v in self.h.ground_vertices(f.args[0]):
                if Fact(f.predicate, (v,)) in local:
                    out.add(v)
        return frozenset(out)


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
