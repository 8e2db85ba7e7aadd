"""HPWA for the states of a session: the restrictions as HPWA's arguments, the level shown.

A :class:`~multihier.interaction.state.SessionState` holds the goal and the person's
restrictions; :class:`StatePlanning` turns them into HPWA runs over the session's planning
hierarchy and remembers what a person meets again:

- **The ground planned over.** ``avoid`` forbids ground vertices; ``via`` and ``choose`` (or
  ``accept``) allow only a region, with the robot's place and the goal
  (:func:`~multihier.planning.region.keep_of`). The planning hierarchy restricted to that ground,
  with the vertices HPWA isolated (:attr:`~multihier.planning.hpwa.HPWAResult.isolated`), is
  the one the plan's symbols belong to (:meth:`StatePlanning.hierarchy`); the restricted
  hierarchies are kept in the session's region cache, whose parent the sessions of a process
  share (:data:`~multihier.planning.region.SHARED_CACHE`), as they share the world's
  :class:`~multihier.planning.ground_task.GroundTask` and its bounds.
- **The level reported** (footnote 10): :meth:`StatePlanning.plan` plans down to a level and
  lower while the plan there says nothing true about the task
  (:mod:`multihier.interaction.faithful`).
- **Alternatives**: one :class:`~multihier.planning.alternatives.AlternativeSearch` per task,
  restriction and level of difference, kept (:meth:`StatePlanning.alternatives`): a second
  ``another`` goes on where the first stopped, and ``undo`` back to a restriction finds its
  search again.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterable
from dataclasses import replace
from typing import Any

from multihier.errors import MultihierError
from multihier.interaction.faithful import PlanCheck
from multihier.interaction.reporter import Reporter
from multihier.interaction.state import Option, SessionState, actions_of
from multihier.model.hierarchy import Hierarchy
from multihier.planning.alternatives import AlternativeSearch
from multihier.planning.bound import GroundTask
from multihier.planning.domain import Domain
from multihier.planning.ground_task import shared_ground_task
from multihier.planning.hpwa import HPWAResult, hpwa
from multihier.planning.planners import Planner
from multihier.planning.region import SHARED_CACHE, RegionCache, keep_of, region
from multihier.planning.state import Fact

#: How many alternatives' searches a session keeps (one per task and restriction).
SEARCHES_KEPT = 8


class PlanningError(MultihierError):
    """HPWA found no plan (``unsolvable`` tells whether the planner proved there is none)."""

    def __init__(self, message: str, *, unsolvable: bool) -> None:
        self.unsolvable = unsolvable
        super().__init__(message)


class StatePlanning:
    """HPWA over ``planning`` for the states of one session in ``world`` (module notes).

    ``planner`` is the session's embedded planner (it may be replaced, by a memory shared
    among sessions); ``regions`` the session's cache of restricted regions.
    """

    def __init__(
        self,
        world: Any,
        domain: Domain,
        planning: Hierarchy,
        planner: Planner,
        *,
        timeout: float,
        check: PlanCheck,
        reporter: Reporter,
        init: frozenset[Fact],
    ) -> None:
        self.world = world
        self.domain = domain
        self.planning = planning
        self.planner = planner
        self.timeout = timeout
        self.check = check
        self.reporter = reporter
        self.init = init
        self.regions = RegionCache(size=32, parent=SHARED_CACHE)
        self._searches: OrderedDict[tuple[Any, ...], AlternativeSearch] = OrderedDict()
        self._task: GroundTask | None = None

    # -- the restrictions ----------------------------------------------------------------------

    def goal_facts(self, state: SessionState) -> tuple[Fact, ...]:
        """The goal of ``state`` as ground facts: the robot at the goal vertex."""
        assert state.goal is not None
        return (Fact(self.domain.robot_at, (state.goal,)),)

    def allowed(self, state: SessionState) -> frozenset[str] | None:
        """The only ground vertices ``state`` allows (its ``via`` and chosen regions; None:
        no such restriction)."""
        regions = [frozenset(r) for r in (state.via, state.chosen) if r is not None]
        if not regions:
            return None
        out = regions[0]
        for r in regions[1:]:
            out &= r
        return out

    def keep(self, state: SessionState) -> frozenset[str] | None:
        """The ground HPWA plans over for ``state`` (None: the whole ground)."""
        return keep_of(
            self.world.model,
            self.domain,
            robot=self.world.robot,
            goal=self.goal_facts(state),
            forbidden=frozenset(state.forbidden),
            allowed=self.allowed(state),
            cache=self.regions,
        )

    def hierarchy(self, state: SessionState, isolated: Iterable[str] = ()) -> Hierarchy:
        """The planning hierarchy over the ground HPWA plans over for ``state``, with the
        ``isolated`` vertices symbols of their own (as HPWA made it)."""
        made = region(
            self.world.model,
            self.domain,
            self.planning.name,
            self.keep(state),
            isolated=frozenset(isolated),
            cache=self.regions,
        )
        assert made.hierarchy is not None
        return made.hierarchy

    # -- planning ------------------------------------------------------------------------------

    def hpwa(self, state: SessionState, stop: int) -> HPWAResult:
        """HPWA for ``state`` down to level ``stop``; raises :class:`PlanningError` when it
        finds no plan."""
        result = hpwa(
            self.world,
            self.goal_facts(state),
            hierarchy=self.planning.name,
            planner=self.planner,
            stop_level=stop,
            forbidden=frozenset(state.forbidden),
            allowed=self.allowed(state),
            timeout=self.timeout,
            cache=self.regions,
        )
        if not result.solved or result.plan is None:
            raise PlanningError(
                f"no plan: {result.message or result.status.value}",
                unsolvable=result.status.value == "unsolvable",
            )
        return result

    @staticmethod
    def option(result: HPWAResult) -> Option:
        """The plan of ``result`` as a session option (its level, actions, cost of a ground
        plan, the vertices HPWA isolated, its message as a note)."""
        assert result.plan is not None
        return Option(
            level=result.level,
            actions=actions_of(result.plan),
            cost=result.cost if result.level == 0 else None,
            isolated=tuple(sorted(result.isolated)),
            notes=tuple(n for n in (result.message,) if n),
        )

    def plan(self, state: SessionState, level: int) -> Option:
        """HPWA down to ``level``, or lower while the plan there says nothing true."""
        for stop in range(level, -1, -1):
            option = self.option(self.hpwa(state, stop))
            if stop == 0 or self.informative(state, option):
                return option
        raise AssertionError("the ground level always answers")  # pragma: no cover

    def refined(self, state: SessionState, option: Option) -> Option:
        """``option`` refined to the ground: its ground plan, or HPWA within ``state``."""
        ground = option.ground_plan
        if ground is not None:
            return replace(option, level=0, actions=actions_of(ground), ground=None)
        return self.plan(state, 0)

    def informative(self, state: SessionState, option: Option) -> bool:
        """Whether the plan of ``option`` says something true about the task
        (:mod:`multihier.interaction.faithful`)."""
        assert state.goal is not None
        return self.check.informative(
            option.plan,
            self.hierarchy(state, option.isolated),
            option.level,
            robot=self.world.robot,
            goal=state.goal,
            schema_of=self.reporter.ground_schema,
        )

    def level_seeing(self, forbidden: frozenset[str]) -> int:
        """The highest planning level with a symbol that lies wholly inside ``forbidden``."""
        for level in range(self.planning.height, 0, -1):
            for s in self.planning.symbols(level):
                if self.planning.ground_vertices(s) <= forbidden:
                    return level
        return 0

    def ground_of_symbols(self, state: SessionState, option: Option) -> set[str]:
        """The ground vertices the symbols of ``option``'s plan stand for."""
        if option.level == 0:
            return set(option.plan.symbols())
        h = self.hierarchy(state, option.isolated)
        out: set[str] = set()
        for s in option.plan.symbols():
            if s in h:
                out |= h.ground_vertices(s)
        return out

    # -- alternatives ----------------------------------------------------------------------------

    def alternatives(self, state: SessionState, level_of: tuple[str, int]) -> AlternativeSearch:
        """The search for alternatives of ``state``'s task within its restrictions, differing
        at ``level_of`` (kept: the same one for the same task and restriction)."""
        goal = self.goal_facts(state)
        allowed = self.allowed(state)
        key = (
            goal,
            tuple(state.forbidden),
            None if allowed is None else tuple(sorted(allowed)),
            level_of,
            self.planning.name,
        )
        found = self._searches.get(key)
        if found is not None and found.planner is self.planner:
            self._searches.move_to_end(key)
            return found
        if self._task is None:
            self._task = shared_ground_task(self.world, self.domain, self.init)
        search = AlternativeSearch(
            self.world,
            goal,
            level_of=level_of,
            hierarchy=self.planning.name,
            planner=self.planner,
            forbidden=frozenset(state.forbidden),
            allowed=allowed,
            cache=self.regions,
            task=self._task,
        )
        self._searches[key] = search
        while len(self._searches) > SEARCHES_KEPT:
            self._searches.popitem(last=False)
        return search
