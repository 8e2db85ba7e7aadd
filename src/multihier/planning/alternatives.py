"""Alternative plans that differ at a given level of a given hierarchy (issue 4, part 2).

A person shown a plan may ask for another one "that goes another way", in their own words: at a
level of their communication hierarchy ("not through Room 7"). The *signature* of a ground plan
at level ``l`` of hierarchy ``h`` is the set of symbols of that level the plan passes through
(the places the robot stands at, abstracted up ``h``), without the symbols of the robot's start
and of the goal, which every plan shares. Two plans differ at that level when their signatures
differ.

:class:`AlternativeSearch` finds the next plans by forbidding what earlier plans used, a
Lawler/Yen style search over signatures: the first plan is HPWA's; a *candidate* is HPWA with
some of the level's symbols forbidden; the candidates of a plan forbid, in addition to what it
forbade, one symbol of its signature; the next plan is the cheapest candidate whose signature
is new, and after each choice every candidate whose signature is no longer new spawns
candidates in turn.

The search is lazy. A candidate carries a lower bound on its cost (its parent's at first, then
its own from :class:`~multihier.planning.bound.CostBound`: ∞ when the goal cannot be reached
without what it forbids); HPWA runs only on a candidate whose bound is the least of all, and the
next plan is chosen once no candidate left could be cheaper (costs compared to six decimals;
among candidates of equal cost one already planned goes first, then the least signature, then
the least forbidden set). Vertices that runs of the search had to isolate, and the doors the
bound's cheapest plan unlocks (:attr:`~multihier.planning.bound.CostBound.opened`), are
isolated from the start of the next runs (:func:`~multihier.planning.hpwa.hpwa`'s
``isolated``): HPWA need not find them again. The choices are those of searching every
candidate at once, but for the order among plans of equal cost and for HPWA planning a
candidate with those doors isolated from the start rather than after a restart.

The search keeps its frontier: asking for one more plan goes on from where it stopped, and a
session keeps one search per task and restriction. Plans come out ordered by cost (a plan is
given out once nothing the search may still find is cheaper), each validated on the ground by
HPWA and with a message naming what it avoids.

:func:`alternatives` is the one-call form: the first ``k`` plans of a fresh search, within
``max_searches`` HPWA runs and ``timeout`` seconds (fewer when the search runs out).
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from typing import Any

from multihier.model.hierarchy import Hierarchy
from multihier.planning.bound import INF, CostBound, GroundTask
from multihier.planning.domain import resolve_domain
from multihier.planning.hpwa import HPWAResult, hpwa
from multihier.planning.plan import Plan
from multihier.planning.planners import Planner
from multihier.planning.problem import parse_goal
from multihier.planning.region import RegionCache, keep_of, navigable, navigation_types
from multihier.planning.state import Fact

DEFAULT_SEARCHES = 20
"""How many HPWA runs one call of :meth:`AlternativeSearch.get` (or :func:`alternatives`)
makes at most, unless told otherwise."""

_DIGITS = 6
"""Costs and bounds are compared rounded to this many decimals: a bound summed in another
order than the cost it bounds may differ from it in the last bits."""


def visited(world: Any, plan: Plan, start: str) -> frozenset[str]:
    """The navigable ground vertices ``plan`` touches, with the robot's ``start``: where the
    robot stands or goes (objects such as keys and people are left out)."""
    ground = world.model.ground
    nav = navigable(ground, navigation_types(ground, resolve_domain(world)))
    out = {start}
    for action in plan:
        out.update(a for a in action.args if a in nav)
    return frozenset(out)


def signature(
    world: Any,
    plan: Plan,
    level_of: tuple[str, int],
    *,
    goal: Sequence[Fact] = (),
) -> frozenset[str]:
    """The symbols at ``level_of = (hierarchy, level)`` that the ground ``plan`` passes
    through, without those of the robot's start and of the goal's vertices."""
    name, level = level_of
    h: Hierarchy = world.model.hierarchy(name)
    ground = world.model.ground
    shared = {world.robot} | {a for f in goal for a in f.args if a in ground.vertices}
    return h.cover(visited(world, plan, world.robot), level) - h.cover(shared, level)


# -- the search ---------------------------------------------------------------------------------

_SOLVED, _BORN, _BOUNDED = 0, 1, 2
"""How far a candidate is known: its plan, a bound inherited from its parent, its own bound
(at equal value the frontier takes them in this order: a plan found is chosen before an equal
bound is looked into, and a bound is made before HPWA runs)."""


@dataclass(eq=False)
class _Candidate:
    avoid: frozenset[str]  # symbols of the level forbidden
    born: int  # the number of choices made when it was spawned
    bound: float
    stage: int = _BORN
    result: HPWAResult | None = None
    sig: frozenset[str] | None = None
    spawned: bool = False
    order: tuple[str, ...] = field(default=())
    opened: frozenset[str] = frozenset()  # doors its cheapest plan unlocks (to isolate)

    def key(self) -> tuple[Any, ...]:
        """Its place in the frontier: by bound (by cost once solved; rounded), then by stage,
        then by signature and forbidden symbols."""
        if self.stage == _SOLVED:
            assert self.result is not None
            assert self.sig is not None
            cost = self.result.cost if self.result.cost is not None else INF
            return (_rounded(cost), _SOLVED, sorted(self.sig), self.order)
        return (_rounded(self.bound), self.stage, self.order)


class AlternativeSearch:
    """The plans of one task that differ pairwise at ``level_of`` = (hierarchy name, level
    index), found one after the other and kept (module notes).

    ``hierarchy``, ``planner``, ``forbidden``, ``allowed`` and ``cache`` are passed to
    :func:`~multihier.planning.hpwa.hpwa`; ``bounds=False`` runs HPWA on every candidate (as
    an eager search would; for comparison); ``task`` is the world's
    :class:`~multihier.planning.ground_task.GroundTask` for the bounds (by default the one kept in
    ``cache``). ``searches`` counts the HPWA runs made, ``bounded`` the candidates whose own
    bound was computed; ``memo`` keeps what a user derives from the plans.
    """

    def __init__(
        self,
        world: Any,
        goal: Sequence[Fact] | str,
        *,
        level_of: tuple[str, int],
        hierarchy: str = "planning",
        planner: str | Planner = "fast-downward",
        forbidden: Collection[str] = frozenset(),
        allowed: Collection[str] | None = None,
        cache: RegionCache | None = None,
        bounds: bool = True,
        task: GroundTask | None = None,
    ) -> None:
        self.world = world
        self.goal = parse_goal(world, goal) if isinstance(goal, str) else tuple(goal)
        self.level_of = level_of
        name, level = level_of
        self.h: Hierarchy = world.model.hierarchy(name)
        self.h.level_index(level)
        self.hierarchy = hierarchy
        self.planner = planner
        self.forbidden = frozenset(forbidden)
        self.allowed = None if allowed is None else frozenset(allowed)
        self.cache = cache
        self.domain = resolve_domain(world)
        self._bound: CostBound | None = None
        self._isolated: frozenset[str] = frozenset()  # what the runs so far had to isolate
        self._task = task
        self.bounds = bounds
        self.searches = 0
        self.bounded = 0
        self.memo: dict[Any, Any] = {}  # what a user derives from the plans, kept with them
        self.chosen: list[HPWAResult] = []  # in the order chosen
        self.taken: dict[frozenset[str], int] = {}  # signature -> the choice that took it
        self.given: list[HPWAResult] = []  # in the order given out (by cost)
        self._held: list[tuple[float, int, HPWAResult]] = []  # chosen, not given out yet
        self._frontier: list[tuple[tuple[Any, ...], int, _Candidate]] = []
        self._count = itertools.count()
        self._known: dict[frozenset[str], _Candidate] = {}
        self._solved: list[_Candidate] = []
        root = _Candidate(frozenset(), 0, 0.0, stage=_BOUNDED)
        self._known[root.avoid] = root
        self._push(root)

    # -- asking ------------------------------------------------------------------------------

    def get(
        self, i: int, *, timeout: float = 120.0, max_searches: int = DEFAULT_SEARCHES
    ) -> HPWAResult | None:
        """The ``i``-th plan by cost (0: the cheapest, HPWA's own when nothing cheaper turns
        up), searching on as needed with at most ``max_searches`` more HPWA runs within
        ``timeout`` seconds; None when the search has no more, or ran out."""
        deadline = time.perf_counter() + timeout
        budget = [max_searches]
        while len(self.given) <= i:
            held = self._held[0][0] if self._held else INF
            if self._held and _not_above(held, self._search_bound(until=held)):
                self._give()
                continue
            if not self._choose(deadline, budget):
                if not self._held:
                    return None
                self._give()  # out of search: what is held comes out as it is
        return self.given[i]

    def take(
        self, k: int, *, timeout: float = 120.0, max_searches: int = DEFAULT_SEARCHES
    ) -> list[HPWAResult]:
        """The first ``k`` plans by cost (fewer when the search runs out), with at most
        ``max_searches`` more HPWA runs within ``timeout`` seconds in all."""
        deadline = time.perf_counter() + timeout
        start = self.searches
        for i in range(k):
            left = deadline - time.perf_counter()
            runs = max_searches - (self.searches - start)
            if self.get(i, timeout=max(left, 0.0), max_searches=max(runs, 0)) is None:
                break
        return self.given[:k]

    def bound(self, i: int, *, until: float = INF) -> float:
        """A lower bound on the cost of the ``i``-th plan by cost (its cost once known; ∞ when
        the search has no more). The bounds of candidates are worked out only while the
        bound is below ``until`` (a bound of ``until`` or more is all the caller needs)."""
        if i < len(self.given):
            cost = self.given[i].cost
            return INF if cost is None else cost
        held = self._held[0][0] if self._held else INF
        return min(held, self._search_bound(until=min(held, until)))

    # -- the frontier ------------------------------------------------------------------------

    def _push(self, c: _Candidate) -> None:
        heapq.heappush(self._frontier, (c.key(), next(self._count), c))

    def _search_bound(self, *, until: float = INF) -> float:
        """A lower bound on every plan the search may still choose: the frontier's least key
        (once the candidates at its top below ``until`` have their own bounds), or the bound
        of a candidate that spawns later."""
        while self._frontier:
            key, _, c = self._frontier[0]
            if c.stage == _BORN and key[0] < _rounded(until):
                heapq.heappop(self._frontier)
                self._bound_of(c)
                if c.bound < INF:
                    self._push(c)
            elif c.stage == _SOLVED and c.sig in self.taken:
                heapq.heappop(self._frontier)  # no longer new: it spawns (see _take)
            else:
                break
        values = [c.bound for c in self._solved if c.sig in self.taken and not c.spawned]
        if self._frontier:
            values.append(self._frontier[0][0][0])
        return min(values, default=INF)

    def _give(self) -> None:
        _, _, result = heapq.heappop(self._held)
        self.given.append(result)

    def _choose(self, deadline: float, budget: list[int]) -> bool:
        """Make the next choice; False when there is none (or the search ran out)."""
        j = len(self.chosen) + 1  # the choice being made
        while self._frontier:
            _, _, c = self._frontier[0]
            if c.stage == _BORN:
                heapq.heappop(self._frontier)
                self._bound_of(c)
                if c.bound < INF:
                    self._push(c)
                continue
            if c.stage == _BOUNDED:
                if budget[0] <= 0 or deadline - time.perf_counter() <= 0:
                    return False
                heapq.heappop(self._frontier)
                budget[0] -= 1
                self._solve(c, deadline)
                if c.sig is None:
                    continue
                self._push(c)
                if c.sig in self.taken and self._spawn_round(c) <= j - 1:
                    self._spawn(c, self._spawn_round(c))
                continue
            heapq.heappop(self._frontier)
            if c.sig in self.taken:
                continue  # no longer new: it spawns (see _take)
            self._take(c, j)
            return True
        return False

    def _take(self, c: _Candidate, j: int) -> None:
        assert c.sig is not None
        assert c.result is not None
        r = c.result
        name, level = self.level_of
        words = ", ".join(self.h.label(s) for s in sorted(c.avoid))
        note = f"avoiding {words} ({name}, level {level})" if c.avoid else "HPWA's own plan"
        r = dataclasses.replace(r, message="; ".join(m for m in (r.message, note) if m))
        self.chosen.append(r)
        self.taken[c.sig] = j
        cost = r.cost if r.cost is not None else INF
        heapq.heappush(self._held, (cost, j, r))
        for other in self._solved:
            if not other.spawned and other.sig in self.taken and self._spawn_round(other) <= j:
                self._spawn(other, self._spawn_round(other))

    def _spawn_round(self, c: _Candidate) -> int:
        """After which choice ``c`` spawns: the first one after its birth that took its
        signature (as a search that solves every candidate at once does)."""
        assert c.sig is not None
        return max(c.born + 1, self.taken[c.sig])

    def _spawn(self, c: _Candidate, born: int) -> None:
        if c.spawned:
            return
        c.spawned = True
        assert c.sig is not None
        for s in sorted(c.sig):
            avoid = c.avoid | {s}
            if avoid not in self._known:
                child = _Candidate(avoid, born, c.bound, order=tuple(sorted(avoid)))
                self._known[avoid] = child
                self._push(child)

    # -- one candidate -----------------------------------------------------------------------

    def _extra(self, avoid: frozenset[str]) -> frozenset[str]:
        return frozenset().union(*(self.h.ground_vertices(s) for s in avoid))

    def _bound_of(self, c: _Candidate) -> None:
        c.stage = _BOUNDED
        if not self.bounds:
            return
        if self._bound is None:
            model = self.world.model
            keep = keep_of(
                model,
                self.domain,
                robot=self.world.robot,
                goal=self.goal,
                forbidden=self.forbidden,
                allowed=self.allowed,
                cache=self.cache,
            )
            self._bound = CostBound(
                self.world,
                self.goal,
                keep=keep,
                domain=self.domain,
                cache=self.cache,
                task=self._task,
            )
        self.bounded += 1
        own = self._bound.bound(self._extra(c.avoid))
        c.bound = max(c.bound, own)
        c.opened = self._bound.opened

    def _solve(self, c: _Candidate, deadline: float) -> None:
        self.searches += 1
        r = hpwa(
            self.world,
            self.goal,
            hierarchy=self.hierarchy,
            planner=self.planner,
            forbidden=self.forbidden | self._extra(c.avoid),
            allowed=self.allowed,
            timeout=max(deadline - time.perf_counter(), 0.0),
            cache=self.cache,
            isolated=self._isolated | c.opened,
        )
        self._isolated |= r.isolated
        c.stage = _SOLVED
        c.result = r
        if r.solved and r.plan is not None and r.level == 0:
            c.sig = signature(self.world, r.plan, self.level_of, goal=self.goal)
            self._solved.append(c)


def _not_above(cost: float, bound: float) -> bool:
    """Whether ``cost`` is no more than ``bound``, but for the slack of bounds."""
    return _rounded(cost) <= _rounded(bound)


def _rounded(value: float) -> float:
    return round(value, _DIGITS) if value < INF else INF


def alternatives(
    world: Any,
    goal: Sequence[Fact] | str,
    k: int,
    *,
    level_of: tuple[str, int],
    hierarchy: str = "planning",
    planner: str | Planner = "fast-downward",
    forbidden: Collection[str] = frozenset(),
    allowed: Collection[str] | None = None,
    timeout: float = 120.0,
    max_searches: int = DEFAULT_SEARCHES,
    cache: RegionCache | None = None,
) -> list[HPWAResult]:
    """Up to ``k`` solved HPWA results whose plans differ pairwise at ``level_of`` =
    (hierarchy name, level index), cheapest first (the first is HPWA's own plan when nothing
    cheaper turns up).

    ``hierarchy``, ``planner``, ``forbidden`` and ``allowed`` are passed to :func:`hpwa`.
    At most ``max_searches`` HPWA runs are made within ``timeout`` seconds in all: the list
    may be shorter than ``k`` when the search runs out, or empty when not even a first plan
    exists. Each result's message says which symbols of ``level_of`` its search forbade.
    """
    if k <= 0:
        return []
    search = AlternativeSearch(
        world,
        goal,
        level_of=level_of,
        hierarchy=hierarchy,
        planner=planner,
        forbidden=forbidden,
        allowed=allowed,
        cache=cache,
    )
    return search.take(k, timeout=timeout, max_searches=max_searches)


__all__ = ["DEFAULT_SEARCHES", "AlternativeSearch", "alternatives", "signature", "visited"]
