"""HPWA's backtracking when a level cannot be refined (Sec. II-B; the order is in the notes of
:mod:`multihier.planning.hpwa`): *isolate* the blocking vertices that kept the robot out, with
the doors a relaxed plan of the ground task unlocks
(:func:`~multihier.planning.exploration.relaxed_unlocks`), making them symbols of their own at
every level (:func:`~multihier.planning.region.isolate`), and *re-plan above* over the level
above widened around the failing region.
"""

from __future__ import annotations

from multihier.planning.exploration import relaxed_unlocks
from multihier.planning.ground_task import ground_task
from multihier.planning.hpwa_run import RunState, _Attempt
from multihier.planning.plan import Plan
from multihier.planning.region import region


class Backtracking(RunState):
    """A run that can isolate blocking vertices and re-plan the level above."""

    def key_doors(self) -> frozenset[str]:
        """The vertices a relaxed plan of the ground task over the region unlocks
        (:func:`~multihier.planning.levels.relaxed_unlocks`; empty when it finds none);
        worked out once per run."""
        if self.unlocks is None:
            task = ground_task(self.world, self.domain, self.cache)
            found = None
            if task.operators is not None:
                found = relaxed_unlocks(
                    task,
                    self.goal,
                    self.levels.blocking,
                    graph=self.region.ground,
                    navigation=self.region.navigation,
                    hard=self.hard_blocked(),
                    keep=self.region.keep,
                )
            self.unlocks = found or frozenset()
        return self.unlocks

    def isolate(self, vertices: frozenset[str]) -> None:
        """Make ``vertices`` symbols of their own from now on (noted as ``isolate:...``)."""
        self.isolated |= vertices
        self.notes.append("isolate:" + ",".join(sorted(vertices)))
        self.use(
            region(
                self.model,
                self.domain,
                self.hierarchy_name,
                self.keep,
                isolated=self.isolated,
                cache=self.cache,
            )
        )

    def replan_above(
        self, level: int, kept_here: frozenset[str], failing: frozenset[str], plan: Plan
    ) -> tuple[_Attempt, frozenset[str], frozenset[str]] | None:
        """Plan ``level`` again over its kept symbols widened around the failing region of
        the level below; returns the attempt, the symbols it used and the union to refine
        (None when that gives nothing new)."""
        h = self.levels.h
        a = h.abstractions[level - 1]
        parents = {p for s in failing if (p := a.supervertex(s)) is not None}
        region_above = self.levels.widen(level, kept_here | parents)
        if region_above == kept_here or self.levels.hopeless(level, region_above):
            return None
        again = self.attempt(level, region_above)
        if again.plan is None or again.plan == plan:
            return None
        return again, region_above, self.levels.kept_below(again.plan, level) | failing
