"""The ground of a world as a search space, for lower bounds on the cost of plans.

:class:`GroundTask` holds what does not change between the tasks of one world: the initial
facts, the moves and what each costs in :func:`~multihier.planning.hpwa.plan_cost` (the least
weight of a weighted navigation edge), the navigation graph both ways, and the operators
compiled for a search that starts each action from the robot's place: the positive
preconditions in a join order (the robot's place first; a literal whose predicate some operator
adds comes once its arguments are bound) so that the ground actions with the robot at a place
are made once, over the initial facts, when the place is first met
(:meth:`GroundTask.actions_at`), and only the changing facts are checked in each state.

A state is its difference from the initial state: (facts added, initial facts removed), a few
facts even in a 10,000-place building. :mod:`multihier.planning.bound` searches it.

A domain whose operators are richer than STRIPS with negation, or whose operators do not each
start from the robot's place with every parameter bound by their positive preconditions, has no
compiled operators (``operators`` is None).
"""

from __future__ import annotations

import heapq
import math
import threading
from collections import OrderedDict, defaultdict
from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from multihier.planning.domain import Domain
from multihier.planning.levels import moves_need_relation
from multihier.planning.problem import check_facts
from multihier.planning.region import RegionCache, region
from multihier.planning.state import Fact, psi_o

INF = math.inf

SHARED_KEPT = 8
"""How many ground tasks :func:`shared_ground_task` keeps (one per world a process serves)."""

MEMO_KEPT = 4096
"""How many entries a :class:`GroundTask`'s ``memo`` holds before it starts over."""

_SHARED: OrderedDict[tuple[Any, ...], tuple[Any, GroundTask]] = OrderedDict()
_SHARED_LOCK = threading.Lock()

Delta = tuple[frozenset[Fact], frozenset[Fact]]
"""A state as (facts added to the initial state, initial facts removed)."""


@dataclass(frozen=True, slots=True)
class _Literal:
    predicate: str
    args: tuple[str, ...]
    static: bool  # no operator changes its predicate


@dataclass(frozen=True, slots=True)
class _Operator:
    name: str
    parameters: tuple[str, ...]
    positive: tuple[_Literal, ...]  # the robot's place first, then in join order
    negative: tuple[_Literal, ...]
    adds: tuple[_Literal, ...]
    deletes: tuple[_Literal, ...]
    cost: tuple[str, str] | None  # the parameters of the move the action costs


@dataclass(frozen=True, slots=True)
class Action:
    """A ground action: the changing facts it needs and forbids, its effects, its cost."""

    needs: tuple[Fact, ...]
    forbids: tuple[Fact, ...]
    adds: tuple[Fact, ...]
    deletes: tuple[Fact, ...]
    cost: float
    vertices: tuple[str, ...]

    def applicable(self, state: Delta, init: frozenset[Fact]) -> bool:
        added, removed = state
        for f in self.needs:
            if f not in added and (f not in init or f in removed):
                return False
        return all(f not in added and (f not in init or f in removed) for f in self.forbids)

    def apply(self, state: Delta, init: frozenset[Fact]) -> Delta:
        added, removed = set(state[0]), set(state[1])
        for f in self.deletes:
            added.discard(f)
            if f in init:
                removed.add(f)
        for f in self.adds:
            if f in init:
                removed.discard(f)
            else:
                added.add(f)
        return frozenset(added), frozenset(removed)


def _ground(args: tuple[str, ...], binding: Mapping[str, str]) -> tuple[str, ...]:
    return tuple(binding.get(a, a) for a in args)


# -- what does not change between tasks of one world ---------------------------------------------


class GroundTask:
    """The ground of one world as a search space: initial facts (``init``, when given, must
    be Ψo of the ground, the world's facts and the robot's place), moves and their costs, the
    operators compiled, and the ground actions at each place (made when first needed)."""

    def __init__(self, world: Any, domain: Domain, *, init: frozenset[Fact] | None = None) -> None:
        self.domain = domain
        ground = world.model.ground
        if init is None:
            facts = check_facts(world.facts, domain, where="world facts")
            init = frozenset(
                {*psi_o(ground, domain), *facts, Fact(domain.robot_at, (world.robot,))}
            )
        self.init = init
        self.places = (world.robot,)
        self.moves = _moves(ground, domain)
        self.succ: dict[str, list[tuple[str, float]]] = defaultdict(list)
        self.pred: dict[str, list[tuple[str, float]]] = defaultdict(list)
        for (u, v), w in self.moves.items():
            self.succ[u].append((v, w))
            self.pred[v].append((u, w))
        self.follows_graph = moves_need_relation(domain)
        self.operators = _compile(domain)
        self._added = {lit.predicate for op in self.operators or () for lit in op.adds}
        self.moves_cost_distance = self.operators is not None and all(
            _costs_its_move(op, domain.robot_at) for op in self.operators
        )
        self._every: dict[str, list[tuple[str, ...]]] = defaultdict(list)
        for f in init:
            self._every[f.predicate].append(f.args)
        self._index: dict[tuple[str, int], dict[str, list[tuple[str, ...]]]] = {}
        self._at: dict[str, list[Action]] = {}
        self._distances: dict[str, dict[str, float]] = {}
        self.memo: dict[Any, Any] = {}
        """What users derive from the task alone (the bounds of :mod:`multihier.planning.
        bound`), kept with it; bounded to :data:`MEMO_KEPT` entries."""

    def distances_to(self, target: str) -> dict[str, float]:
        """The least cost of moving from each vertex to ``target`` (Dijkstra backwards)."""
        found = self._distances.get(target)
        if found is None:
            found = self._distances[target] = _distances_to(target, self.pred)
        return found

    def actions_at(self, place: str) -> list[Action]:
        """The ground actions with the robot at ``place`` whose unchanging preconditions hold."""
        found = self._at.get(place)
        if found is None:
            found = []
            for op in self.operators or ():
                start = {op.positive[0].args[0]: place}
                for b in self._bindings(op.positive[1:], start):
                    if any(
                        n.static and Fact(n.predicate, _ground(n.args, b)) in self.init
                        for n in op.negative
                    ):
                        continue
                    found.append(self._action(op, b))
            self._at[place] = found
        return found

    def _action(self, op: _Operator, b: Mapping[str, str]) -> Action:
        cost = 0.0
        if op.cost is not None:
            cost = self.moves.get((b[op.cost[0]], b[op.cost[1]]), 0.0)
        return Action(
            needs=tuple(
                Fact(lit.predicate, _ground(lit.args, b)) for lit in op.positive if not lit.static
            ),
            forbids=tuple(
                Fact(n.predicate, _ground(n.args, b)) for n in op.negative if not n.static
            ),
            adds=tuple(Fact(lit.predicate, _ground(lit.args, b)) for lit in op.adds),
            deletes=tuple(Fact(lit.predicate, _ground(lit.args, b)) for lit in op.deletes),
            cost=cost,
            vertices=tuple(b[v] for v in op.parameters),
        )

    def _by(self, predicate: str, k: int) -> dict[str, list[tuple[str, ...]]]:
        """The initial facts of ``predicate`` by their ``k``-th argument (made when first
        asked for)."""
        index = self._index.get((predicate, k))
        if index is None:
            index = defaultdict(list)
            for args in self._every.get(predicate, ()):
                if k < len(args):
                    index[args[k]].append(args)
            self._index[(predicate, k)] = index  # whole, for the sessions that share it
        return index

    def _bindings(
        self, literals: tuple[_Literal, ...], binding: dict[str, str]
    ) -> Iterator[dict[str, str]]:
        """Bindings of ``literals`` over the initial facts, passing over the literals whose
        predicate some operator adds (bound by then; checked in each state): a superset of the
        bindings that hold in any state."""
        if not literals:
            yield binding
            return
        lit, rest = literals[0], literals[1:]
        if all(not a.startswith("?") or a in binding for a in lit.args) and not lit.static:
            if lit.predicate in self._added or Fact(lit.predicate, _ground(lit.args, binding)) in (
                self.init
            ):
                yield from self._bindings(rest, binding)  # checked in each state
            return
        rows: list[tuple[str, ...]] | None = None
        for k, a in enumerate(lit.args):
            value = binding.get(a) if a.startswith("?") else a
            if value is not None:
                found = self._by(lit.predicate, k).get(value, [])
                if rows is None or len(found) < len(rows):
                    rows = found
        for args in self._every.get(lit.predicate, []) if rows is None else rows:
            b = _unify(lit.args, args, binding)
            if b is not None:
                yield from self._bindings(rest, b)


def shared_ground_task(world: Any, domain: Domain, init: frozenset[Fact]) -> GroundTask:
    """The :class:`GroundTask` of ``world`` with initial facts ``init``, one per process for
    the same model, domain, robot, facts and ``init`` (:data:`SHARED_KEPT` kept): the sessions
    of one world share what it makes when first needed, and the bounds it remembers. Safe
    to share among threads (what it makes is stored once whole)."""
    key = (id(world.model), domain.name, world.robot, tuple(world.facts), init)
    with _SHARED_LOCK:
        found = _SHARED.get(key)
        if found is not None and found[0] is world.model:
            _SHARED.move_to_end(key)
            return found[1]
    task = GroundTask(world, domain, init=init)
    with _SHARED_LOCK:
        _SHARED[key] = (world.model, task)
        while len(_SHARED) > SHARED_KEPT:
            _SHARED.popitem(last=False)
    return task


def ground_task(world: Any, domain: Domain, cache: RegionCache | None = None) -> GroundTask:
    """The :class:`GroundTask` of ``world``, kept with the world's whole-ground region in
    ``cache`` (so a session makes it once)."""
    whole = region(world.model, domain, None, None, cache=cache)
    key = ("ground task", domain.name, world.robot, tuple(world.facts))
    task = whole.memo.get(key)
    if not isinstance(task, GroundTask):
        task = whole.memo[key] = GroundTask(world, domain)
    return task


# -- set-up -------------------------------------------------------------------------------------


def _moves(ground: Any, domain: Domain) -> dict[tuple[str, str], float]:
    """(ini, ter) -> what a move between them costs in :func:`plan_cost`: the least weight of
    an edge of a weighted, non-local type (0 for a related pair without such an edge)."""
    types = {e.type for e in ground.edges.values()}
    gammas = {t: domain.edge_gamma(t) for t in types}
    related = {t for t, g in gammas.items() if g is not None and g.relation and not g.local}
    weighted = {t for t in related if (g := gammas[t]) is not None and g.weight is not None}
    out: dict[tuple[str, str], float] = {}
    for e in ground.edges.values():
        if e.type in related:
            w = e.weight if e.type in weighted else 0.0
            key = (e.ini, e.ter)
            if w < out.get(key, INF):
                out[key] = w
    return out


def _distances_to(target: str, pred: Mapping[str, list[tuple[str, float]]]) -> dict[str, float]:
    dist = {target: 0.0}
    heap = [(0.0, target)]
    while heap:
        d, v = heapq.heappop(heap)
        if d > dist.get(v, INF):
            continue
        for u, w in pred.get(v, ()):
            if d + w < dist.get(u, INF):
                dist[u] = d + w
                heapq.heappush(heap, (d + w, u))
    return dist


def _compile(domain: Domain) -> list[_Operator] | None:
    """The operators anchored at the robot's place (module notes); None when one is not."""
    changed: set[str] = set()
    added: set[str] = set()
    for op in domain.operators.values():
        if op.preconditions is None or op.effects is None:
            return None
        changed.update(lit.predicate for lit in op.effects)
        added.update(lit.predicate for lit in op.effects if lit.positive)
    out = []
    for op in domain.operators.values():
        assert op.preconditions is not None
        assert op.effects is not None
        params = tuple(v for v, _ in op.parameters)

        def literal(predicate: str, args: tuple[str, ...]) -> _Literal:
            return _Literal(predicate, args, predicate not in changed)

        positive = [literal(p.predicate, p.args) for p in op.preconditions if p.positive]
        ordered = _anchored(positive, domain.robot_at, added)
        if ordered is None or not set(params) <= {a for lit in positive for a in lit.args}:
            return None
        cost = None
        if len(op.cost_parameters) >= 2 and all(c in params for c in op.cost_parameters[:2]):
            cost = (op.cost_parameters[0], op.cost_parameters[1])
        out.append(
            _Operator(
                op.name,
                params,
                ordered,
                tuple(literal(n.predicate, n.args) for n in op.preconditions if not n.positive),
                tuple(literal(e.predicate, e.args) for e in op.effects if e.positive),
                tuple(literal(e.predicate, e.args) for e in op.effects if not e.positive),
                cost,
            )
        )
    return out


def _anchored(
    literals: list[_Literal], robot_at: str, added: Collection[str]
) -> tuple[_Literal, ...] | None:
    """``literals`` with the robot's place first, then an order in which each literal whose
    predicate some operator adds comes once its arguments are bound, literals with a bound
    argument before those without; None when there is no such order."""
    anchors = [
        lit
        for lit in literals
        if lit.predicate == robot_at and len(lit.args) == 1 and lit.args[0].startswith("?")
    ]
    if len(anchors) != 1:
        return None
    bound = {anchors[0].args[0]}
    rest = [lit for lit in literals if lit is not anchors[0]]
    out = [anchors[0]]
    while rest:

        def unbound(lit: _Literal) -> int:
            return sum(a.startswith("?") and a not in bound for a in lit.args)

        eligible = [
            lit for lit in rest if lit.static or lit.predicate not in added or not unbound(lit)
        ]
        if not eligible:
            return None
        best = min(eligible, key=lambda lit: (unbound(lit) == len(lit.args), unbound(lit)))
        rest.remove(best)
        out.append(best)
        bound.update(a for a in best.args if a.startswith("?"))
    return tuple(out)


def _costs_its_move(op: _Operator, robot_at: str) -> bool:
    """Whether ``op``, when it puts the robot somewhere, costs the move from its place there."""
    moving = [a for a in op.adds if a.predicate == robot_at]
    if not moving:
        return True
    if op.cost is None:
        return False
    start = op.positive[0].args
    return start == (op.cost[0],) and all(m.args == (op.cost[1],) for m in moving)


def _unify(
    pattern: tuple[str, ...], args: tuple[str, ...], binding: dict[str, str]
) -> dict[str, str] | None:
    if len(pattern) != len(args):
        return None
    out = dict(binding)
    for var, value in zip(pattern, args, strict=True):
        if not var.startswith("?"):
            if var != value:
                return None
        elif out.setdefault(var, value) != value:
            return None
    return out


__all__ = ["INF", "Action", "Delta", "GroundTask", "ground_task", "shared_ground_task"]
