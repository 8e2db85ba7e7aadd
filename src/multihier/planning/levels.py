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
- **Which doors the task must unlock**
  (:func:`~multihier.planning.exploration.relaxed_unlocks`): a relaxed plan of the ground
  task (delete effects ignored) names every blocking fact it removes with something fetched
  first: a locked door, the door behind which its key lies, and so on down a chain of keys.

Results that depend only on the region and the world (state abstractions, lifted facts) are kept
in the region's memo, so that the next task on the same world does not pay for them again.
"""

from __future__ import annotations

from collections.abc import Iterable

from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import Domain
from multihier.planning.exploration import (
    blocking_predicates,
    fetched_blocking,
    reachable_from,
    relaxed_unlocks,
)
from multihier.planning.plan import Plan
from multihier.planning.problem import PlanningProblem, build_problem
from multihier.planning.region import Region, object_closure
from multihier.planning.state import Fact, StateAbstraction, abstract_state, beta, psi_a
from multihier.planning.state import vertex_facts as vertex_facts_of
from multihier.planning.validate import relaxed_reachability

__all__ = [
    "Levels",
    "blocking_predicates",
    "fetched_blocking",
    "moves_need_relation",
    "reachable_from",
    "relaxed_unlocks",
]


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
