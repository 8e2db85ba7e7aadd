"""HPWA on any PDDL problem: plan through an automatic abstraction of the problem's objects.

:func:`solve_pddl` takes a domain and a problem as PDDL text and returns a
:class:`SolveResult`. The method:

1. **Ψ read backwards.** The problem's objects and relations become an annotated graph
   (:func:`~multihier.planning.pddl_graph.pddl_graph`); the navigation predicates
   (``roomsconnected``) are the edges along which
   :func:`~multihier.planning.construct.build_planning_hierarchy` groups places, every other
   relation ties an object to where it is (a location goes with its place and room, an item
   with its location). Levels: ``ground, L1, ..., Ln``.
2. **Abstract problems.** At level k every object is mapped to its symbol (κ), every initial
   fact and the goal with it (duplicates merged, a numeric value the least of its sources),
   and the domain's types are relaxed to ``object``, each kept as a type predicate that holds
   for a symbol when one of its objects has the type (without them the planner would ground
   every action on every tuple of symbols); constants stay themselves. The *mobile* objects
   (those whose every relation may change: an item, the agent) that the goal names, and the
   agents, stay symbols of their own, so that the abstract plan names the items it moves. The
   embedded planner plans there. Restricted to a set of symbols, a level's problem keeps only
   the facts whose symbols are all kept.
3. **Going down.** From a plan at level k the symbols kept one planned level down are those
   under the plan's action arguments, the goal's objects, the agents and what their initial
   facts name, and the *global* objects (those in no relation, such as bag slots: kept
   everywhere). Other mobile objects are left out at first. The ground problem keeps, under
   each kept symbol, the objects of the types the abstract plan used the symbol as (ActionDown
   refines a parameter within its type), with their full types, and is planned by the same
   planner.
4. **Backtracking.** When a level cannot be planned (unsolvable, out of time) the kept region
   keeps objects of every type (``all-types``), then is widened by the adjacent symbols of the
   level above with every mobile object in it (``widen:1``, ``widen:2``), then the whole level
   is planned, and as a last resort the ground problem is planned flat, so that a solvable
   problem is never called unsolvable. A ground plan of a restricted problem is replayed on
   the *full* problem (:meth:`PddlTask.replay`) before it is returned; one that fails there
   counts as a failure of the level.

Two variants (``variant``): ``"levels"`` plans every level from the top down (the paper's
HPWA); ``"region"`` plans one abstract level (``region_level``, by default L1, the finest)
over the whole level, only to select the region, and then the ground once. The second makes
two planner calls where the first makes one per level; on the Taskography problems it is the
faster (docs/solve.md), so it is the default.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from multihier.model.hierarchy import Hierarchy
from multihier.planning.construct import build_planning_hierarchy
from multihier.planning.pddl_abstract import (
    abstract_domain,
    achieved,
    advance,
    goal_atoms,
    level_problem,
    related,
    state_problem,
)
from multihier.planning.pddl_graph import (
    PddlProblem,
    object_edge_types,
    pddl_graph,
    read_pddl,
)
from multihier.planning.planners import (
    FastDownwardPlanner,
    GroundAction,
    GuardedPlanner,
    PddlTask,
    Planner,
    PlannerResult,
    PlannerStatus,
    get_planner,
)
from multihier.planning.planners.pddl_task import typed_list

__all__ = [
    "DEFAULT_MAX_CHILDREN",
    "DEFAULT_SOLVE_PLANNER",
    "DEFAULT_TOP_SIZE",
    "LevelRecord",
    "SolveResult",
    "Variant",
    "pddl_hierarchy",
    "resolve_planner",
    "solve_pddl",
]

Variant = Literal["region", "levels"]

DEFAULT_MAX_CHILDREN = 4
"""Rooms (navigation vertices) per symbol of the automatic hierarchy."""

DEFAULT_TOP_SIZE = 4
"""The top level of the automatic hierarchy has at most this many symbols."""

DEFAULT_SOLVE_PLANNER = "fast-downward:lama-first"
"""The embedded planner of ``solve``: the project's default search stalls on the ten-item
Taskography problems (no plan in 120 s where ``lama-first`` takes 33 s, flat)."""

SEGMENT_TRIES = 3
"""How many kept sets a segment of a serialized refinement tries before HPWA gives up the
serialization and refines the whole abstract plan at once."""

WIDEN_RINGS = 2
"""How many rings of adjacent symbols a failing region is widened by."""


@dataclass(frozen=True)
class LevelRecord:
    """One level planned: its index and name, the symbols kept (ids of that level; at the
    ground, object names), the number of objects of its problem, the planner's seconds over
    all attempts, the status and length of its last plan, the backtracking used (``widen:1``,
    ``widen:2``, ``whole-level``, ``flat``) and the number of planner calls."""

    level: int
    name: str
    symbols: tuple[str, ...]
    objects: int
    planner_seconds: float
    status: PlannerStatus
    steps: int
    backtracking: tuple[str, ...] = ()
    attempts: int = 1

    def to_json(self) -> dict[str, Any]:
        """Return the record as JSON data."""
        return {
            "level": self.level,
            "name": self.name,
            "symbols": list(self.symbols),
            "objects": self.objects,
            "planner_seconds": round(self.planner_seconds, 4),
            "status": str(self.status),
            "steps": self.steps,
            "backtracking": list(self.backtracking),
            "attempts": self.attempts,
        }


@dataclass(frozen=True)
class SolveResult:
    """The outcome of :func:`solve_pddl`.

    ``actions`` is the ground plan (lower-case PDDL names; empty unless solved), ``cost`` its
    cost on the full problem (action costs, else its length), ``seconds`` the wall time of the
    whole run (reading, hierarchy, every planner call including its translation, validation),
    ``levels`` one record per level planned, top first; ``validated`` whether the plan was
    replayed on the full ground problem and held; ``fell_back_flat`` whether the ground was
    planned in one go as a last resort; ``message`` why a run failed.
    """

    status: PlannerStatus
    actions: tuple[GroundAction, ...]
    cost: float | None
    seconds: float
    planner: str
    levels: tuple[LevelRecord, ...]
    validated: bool
    fell_back_flat: bool
    message: str = ""
    names: Mapping[str, str] = field(default_factory=dict, repr=False)

    @property
    def solved(self) -> bool:
        """Return whether a plan was found."""
        return self.status is PlannerStatus.SOLVED

    def step_json(self, action: GroundAction) -> dict[str, Any]:
        """Return one step as ``multihier plan --json`` writes it (names as the text spells)."""
        name = self.names.get(action.name, action.name)
        labels = [self.names.get(a, a) for a in action.args]
        return {
            "action": name,
            "args": list(action.args),
            "labels": labels,
            "performer": "robot",
            "pddl": "(" + " ".join([name, *labels]) + ")",
        }

    def to_json(self) -> dict[str, Any]:
        """Return the result as the JSON of ``multihier plan --json``, plus ``levels``."""
        return {
            "status": str(self.status),
            "plan": [self.step_json(a) for a in self.actions],
            "cost": self.cost,
            "seconds": round(self.seconds, 4),
            "planner": self.planner,
            "levels": [r.to_json() for r in self.levels],
            "validated": self.validated,
            "fell_back_flat": self.fell_back_flat,
            "message": self.message,
        }


def pddl_hierarchy(
    problem: PddlProblem,
    *,
    max_children: int = DEFAULT_MAX_CHILDREN,
    top_size: int = DEFAULT_TOP_SIZE,
) -> Hierarchy:
    """Return the automatic planning hierarchy over ``problem``'s graph (Ψ read backwards).

    Navigation types are ``problem.navigation``; every other predicate of the initial state
    ties an object to where it is; no vertex type closes a room.
    """
    return build_planning_hierarchy(
        pddl_graph(problem),
        name="planning",
        max_children=max_children,
        top_size=top_size,
        nav_types=problem.navigation,
        object_edge_types=object_edge_types(problem),
        door_types=(),
    )


def solve_pddl(
    domain_text: str,
    problem_text: str,
    *,
    planner: str | Planner = DEFAULT_SOLVE_PLANNER,
    flat: bool = False,
    timeout: float = 300.0,
    variant: Variant = "region",
    region_level: int = 1,
    max_children: int = DEFAULT_MAX_CHILDREN,
    top_size: int = DEFAULT_TOP_SIZE,
    serialize: bool = True,
    domain_source: str = "domain",
    problem_source: str = "problem",
) -> SolveResult:
    """Return the HPWA plan (or, with ``flat``, the flat plan) of a PDDL problem.

    ``planner`` is a registry name or a planner; ``timeout`` bounds the whole run (seconds);
    ``variant`` and ``region_level`` as the module notes say; ``max_children`` and
    ``top_size`` shape the automatic hierarchy. Raises a
    :class:`~multihier.errors.MultihierError` for malformed PDDL (naming ``domain_source`` or
    ``problem_source``) or an unknown planner; every other outcome is a status of the result.
    """
    start = time.perf_counter()
    problem = read_pddl(
        domain_text, problem_text, domain_source=domain_source, problem_source=problem_source
    )
    chosen = resolve_planner(planner) if isinstance(planner, str) else planner
    run = _Run(problem, chosen, start, timeout)
    run.serialize = serialize
    if flat:
        return run.flat([])
    hierarchy = pddl_hierarchy(problem, max_children=max_children, top_size=top_size)
    top = hierarchy.height
    if variant == "levels":
        order = list(range(top, -1, -1))
    else:
        order = [min(max(region_level, 1), top), 0] if top else [0]
    return run.hierarchical(hierarchy, order)


def resolve_planner(name: str) -> Planner:
    """Return the planner registered as ``name``, or for ``fast-downward:<search>`` Fast
    Downward with that search (an alias such as ``lama-first`` or a search expression).

    Raises what :func:`get_planner` raises for an unknown or missing planner.
    """
    base, _, search = name.partition(":")
    if base == "fast-downward" and search:
        get_planner(base)  # fails here, naming the package, when Fast Downward is missing
        return GuardedPlanner(name, FastDownwardPlanner(search, name=name))
    return get_planner(name)


# -- the run ---------------------------------------------------------------------------------


class _Run:
    def __init__(self, problem: PddlProblem, planner: Planner, start: float, timeout: float):
        self.problem = problem
        self.planner = planner
        self.start = start
        self.timeout = timeout
        self.abstract_domain = ""
        self.mobile: frozenset[str] = frozenset()
        self.serialize = True
        self.parameter_types: dict[str, tuple[str, ...]] = {}
        for form in problem.domain_sections[":action"]:
            assert isinstance(form, list)
            assert isinstance(form[1], str)
            fields = {form[i]: form[i + 1] for i in range(2, len(form) - 1, 2)}
            params = fields.get(":parameters", [])
            typed = typed_list(params if isinstance(params, list) else [])
            self.parameter_types[form[1]] = tuple(kind for _, kind in typed)
        self.kappas: dict[int, dict[str, str]] = {}
        self._task: PddlTask | None = None

    @property
    def task(self) -> PddlTask:
        if self._task is None:
            self._task = PddlTask(self.problem.domain_text, self.problem.problem_text)
        return self._task

    def remaining(self) -> float:
        return self.timeout - (time.perf_counter() - self.start)

    def call(self, domain: str, problem: str, share: float) -> PlannerResult:
        budget = self.remaining() * share
        return self.planner.solve(domain, problem, budget)

    def hierarchical(self, h: Hierarchy, order: Sequence[int]) -> SolveResult:
        p = self.problem
        self.abstract_domain = abstract_domain(p)
        self.mobile = _mobile(h)
        always_objects = p.goal_objects() | p.agent_objects() | _isolated(h)
        own = self.mobile & always_objects
        self.kappas = {k: _kappa(h, k, p, own) for k in order}
        records: list[LevelRecord] = []
        # mentioned: the symbols that the plan of the level planned before (above) names
        mentioned: frozenset[str] = frozenset()
        roles: dict[str, set[str]] = {}
        above: int | None = None
        for k in order:
            kappa = self.kappas[k]
            always = frozenset(kappa.get(o, o) for o in always_objects)
            if above is None:
                regions: list[tuple[frozenset[str] | None, str]] = [(None, "")]
            else:
                regions = self.regions(
                    h, k, above=above, mentioned=mentioned, always=always, roles=roles
                )
            outcome = self.plan_level(h, k, regions)
            records.append(outcome.record)
            result = outcome.result
            if result is None or not result.solved:
                if result is not None and (
                    result.status is PlannerStatus.ERROR or (k == 0 and outcome.whole)
                ):
                    return self.failed(records, result, fell_back=outcome.whole and k == 0)
                return self.flat(records)
            if k == 0:
                return self.finish(result.actions, records, fell_back=False)
            if self.serialize and order[-1] == 0 and order[order.index(k) + 1] == 0:
                serial = self.serialized(h, k, result.actions, outcome.text)
                if serial is not None:
                    records.append(serial.record)
                    if serial.result is not None and serial.result.solved:
                        return self.finish(serial.result.actions, records, fell_back=False)
            mentioned = frozenset(a for act in result.actions for a in act.args) | always
            roles = self.roles(result.actions)
            above = k
        return self.flat(records)

    def regions(
        self,
        h: Hierarchy,
        k: int,
        *,
        above: int,
        mentioned: frozenset[str],
        always: frozenset[str],
        roles: Mapping[str, set[str]],
    ) -> list[tuple[frozenset[str] | None, str]]:
        """The kept sets to try at level k: under ``mentioned``, widened, then the whole level.

        A symbol is kept when the symbol above it is in the region; a mobile object when the
        plan above names it, or, once widened, when it lies (initially) in the region. At the
        ground the first try keeps, under each symbol, only the objects of the types the plan
        above used that symbol as (``roles``: ActionDown refines a parameter within its type).
        """
        graph = h.level(above)
        up = h.abstraction(k, above).nu if k < above else {}
        where = h.abstraction(0, above).nu
        symbols = (
            [v for v in h.level(k).vertices if v not in self.mobile]
            if k
            else [o for o in self.problem.objects if o not in self.mobile]
        )
        found: list[tuple[frozenset[str] | None, str]] = []
        named = frozenset(m for m in mentioned if m in self.mobile)
        # a mobile object the plan names stays itself above: its region is where it lies
        region = frozenset(s for s in mentioned if s in graph.vertices) | frozenset(
            where[m] for m in named if m in where
        )
        region = _connected(graph, region, frozenset(where.get(a) for a in self.problem.agents))
        total = len(symbols) + len(self.mobile)
        if k == 0 and roles:
            p = self.problem
            typed = frozenset(
                o
                for o in symbols
                if up.get(o) in region
                and roles.get(up[o], set()).intersection(p.ancestors(p.objects[o]))
            )
            found.append((typed | always | named, ""))
        for ring in range(WIDEN_RINGS + 1):
            kept = frozenset(s for s in symbols if up.get(s) in region) | always | named
            if ring:
                kept |= frozenset(m for m in self.mobile if where.get(m) in region)
            if len(kept) >= total:
                break
            if not found or kept != found[-1][0]:
                found.append((kept, f"widen:{ring}" if ring else ("all-types" if found else "")))
            region = region | frozenset(n for s in region for n in graph.neighbours(s))
        if k or not found:  # the whole ground is the flat problem, planned last
            found.append((None, "whole-level" if found else ""))
        return found

    def serialized(
        self,
        h: Hierarchy,
        above: int,
        plan: tuple[GroundAction, ...],
        abstract_text: str,
    ) -> _Outcome | None:
        """Refine the abstract plan goal by goal (None when the goal is not a conjunction of
        two or more atoms): the ground goals are ordered by the step at which the abstract plan
        achieves their image, and each segment of the abstract plan is refined from the ground
        state the previous segments reached, over the region the segment names, with the goals
        reached so far kept as goals. Returns the ground outcome of the whole sequence (its
        plan is the concatenation), unsolved when a segment failed every region.
        """
        p = self.problem
        goals = goal_atoms(p.goal)
        if goals is None or len(goals) < 2:
            return None
        isolated = _isolated(h)
        kappa = self.kappas[above]
        reached = achieved(PddlTask(self.abstract_domain, abstract_text), plan, goals, kappa)
        order = sorted(range(len(goals)), key=lambda g: (reached[g], g))
        state = set(self.task.facts)
        actions: list[GroundAction] = []
        seconds, attempts, largest = 0.0, 0, 0
        used: list[str] = [f"segments:{len({reached[g] for g in order})}"]
        kept_all: set[str] = set()
        done: list[tuple[str, ...]] = []
        previous = 0
        position = 0
        while position < len(order):
            step = reached[order[position]]
            batch = [g for g in order[position:] if reached[g] == step]
            position += len(batch)
            done += [goals[g] for g in batch]
            segment = plan[previous:step]
            previous = step
            objects = {o for atom in done for o in atom[1:] if o in p.objects}
            now = {o for g in batch for o in goals[g][1:] if o in p.objects}
            agents = related(state, p.agents) & p.objects.keys()
            fixed = frozenset(objects | agents | isolated)
            mentioned = frozenset(a for act in segment for a in act.args) | frozenset(
                kappa.get(o, o) for o in now | agents | isolated
            )
            regions = self.regions(
                h, 0, above=above, mentioned=mentioned, always=fixed, roles=self.roles(segment)
            )
            regions = [r for r in regions if r[0] is not None][:SEGMENT_TRIES]
            current = frozenset(state)
            goal_now = tuple(done)

            def text_of(
                kept: frozenset[str] | None,
                current: frozenset[tuple[str, ...]] = current,
                goal_now: tuple[tuple[str, ...], ...] = goal_now,
            ) -> str:
                return state_problem(p, current, goal_now, kept)

            def check(
                found: tuple[GroundAction, ...], current: frozenset[tuple[str, ...]] = current
            ) -> str | None:
                return advance(self.task, set(current), found)[1]

            outcome = self.plan_level(h, 0, regions, text_of, check)
            seconds += outcome.record.planner_seconds
            attempts += outcome.record.attempts
            largest = max(largest, outcome.record.objects)
            kept_all.update(outcome.record.symbols)
            used += [b for b in outcome.record.backtracking if b not in used]
            result = outcome.result
            if result is None or not result.solved:
                return self._serial(
                    kept_all,
                    objects=largest,
                    seconds=seconds,
                    result=result,
                    actions=actions,
                    used=used,
                    attempts=attempts,
                )
            actions += result.actions
            state = advance(self.task, state, result.actions)[0]
        solved = PlannerResult(PlannerStatus.SOLVED, tuple(actions), None, seconds, "")
        return self._serial(
            kept_all,
            objects=largest,
            seconds=seconds,
            result=solved,
            actions=actions,
            used=used,
            attempts=attempts,
        )

    def _serial(
        self,
        kept: set[str],
        *,
        objects: int,
        seconds: float,
        result: PlannerResult | None,
        actions: list[GroundAction],
        used: list[str],
        attempts: int,
    ) -> _Outcome:
        status = result.status if result is not None else PlannerStatus.TIMEOUT
        record = LevelRecord(
            level=0,
            name="ground",
            symbols=tuple(sorted(kept)),
            objects=objects,
            planner_seconds=seconds,
            status=status,
            steps=len(actions),
            backtracking=tuple(used),
            attempts=attempts,
        )
        return _Outcome(record, result, False)

    def roles(self, actions: Sequence[GroundAction]) -> dict[str, set[str]]:
        """Each symbol the plan names, with the parameter types it stands at."""
        found: dict[str, set[str]] = {}
        for action in actions:
            kinds = self.parameter_types.get(action.name, ())
            for arg, kind in zip(action.args, kinds, strict=False):
                found.setdefault(arg, set()).add(kind)
        return found

    def plan_level(
        self,
        h: Hierarchy,
        k: int,
        regions: Sequence[tuple[frozenset[str] | None, str]],
        text_of: Callable[[frozenset[str] | None], str] | None = None,
        check: Callable[[tuple[GroundAction, ...]], str | None] | None = None,
    ) -> _Outcome:
        """Plan level ``k`` over each kept set of ``regions`` in turn until one is solved.

        ``text_of`` writes the problem of a kept set (default: :func:`level_problem`),
        ``check`` says why a ground plan fails on the full problem (default: replay it).
        """
        p = self.problem
        kappa = None if k == 0 else self.kappas[k]
        domain = p.domain_text if k == 0 else self.abstract_domain
        if text_of is None:
            text_of = lambda kept: level_problem(p, kappa, kept, name=f"{p.name}-l{k}")  # noqa: E731
        if check is None:
            check = lambda actions: self.task.replay((a.name, a.args) for a in actions)  # noqa: E731
        text = ""
        seconds = 0.0
        used: list[str] = []
        result: PlannerResult | None = None
        kept: frozenset[str] | None = None
        for number, (kept, why) in enumerate(regions):
            if why:
                used.append(why)
            if self.remaining() <= 0:
                break
            text = text_of(kept)
            last = number == len(regions) - 1
            result = self.call(domain, text, 1.0 if (last and k) else 0.5)
            seconds += result.seconds
            if result.solved and k == 0:
                failure = check(result.actions)
                if failure is not None:
                    result = PlannerResult(
                        PlannerStatus.UNSOLVABLE, (), None, result.seconds, result.planner, failure
                    )
            if result.solved or result.status is PlannerStatus.ERROR:
                break
        if kept is None:
            names: Iterable[str] = h.level(k).vertices if k else p.objects
        else:
            names = kept
        record = LevelRecord(
            level=k,
            name=h.level_names[k],
            symbols=tuple(sorted(names)),
            objects=len(p.objects) if kept is None else len(_objects_under(kept, kappa, p)),
            planner_seconds=seconds,
            status=result.status if result is not None else PlannerStatus.TIMEOUT,
            steps=len(result.actions) if result is not None else 0,
            backtracking=tuple(used),
            attempts=len(used) + 1 if result is not None else len(used),
        )
        return _Outcome(record, result, kept is None, text)

    def flat(self, records: list[LevelRecord]) -> SolveResult:
        """Plan the full ground problem in one go (the last resort, or ``--flat``)."""
        p = self.problem
        if self.remaining() <= 0:
            return self.done(PlannerStatus.TIMEOUT, (), records, "out of time", records != [])
        result = self.call(p.domain_text, p.problem_text, 1.0)
        records = [
            *records,
            LevelRecord(
                level=0,
                name="ground",
                symbols=tuple(sorted(p.objects)),
                objects=len(p.objects),
                planner_seconds=result.seconds,
                status=result.status,
                steps=len(result.actions),
                backtracking=("flat",) if records else (),
            ),
        ]
        if not result.solved:
            return self.failed(records, result, fell_back=len(records) > 1)
        return self.finish(result.actions, records, fell_back=len(records) > 1)

    def finish(
        self, actions: tuple[GroundAction, ...], records: list[LevelRecord], *, fell_back: bool
    ) -> SolveResult:
        failure = self.task.replay((a.name, a.args) for a in actions)
        if failure is not None:
            message = f"the plan fails on the ground problem: {failure}"
            return self.done(PlannerStatus.ERROR, (), records, message, fell_back)
        cost = self.task.plan_cost((a.name, a.args) for a in actions)
        return self.done(PlannerStatus.SOLVED, actions, records, "", fell_back, cost=cost)

    def failed(
        self, records: list[LevelRecord], result: PlannerResult, *, fell_back: bool = False
    ) -> SolveResult:
        message = result.message or str(result.status)
        return self.done(result.status, (), records, message, fell_back)

    def done(
        self,
        status: PlannerStatus,
        actions: tuple[GroundAction, ...],
        records: list[LevelRecord],
        message: str,
        fell_back: bool,
        *,
        cost: float | None = None,
    ) -> SolveResult:
        return SolveResult(
            status=status,
            actions=actions,
            cost=cost,
            seconds=time.perf_counter() - self.start,
            planner=self.planner.name,
            levels=tuple(records),
            validated=status is PlannerStatus.SOLVED,
            fell_back_flat=fell_back,
            message=message,
            names=self.problem.names,
        )


@dataclass(frozen=True)
class _Outcome:
    record: LevelRecord
    result: PlannerResult | None
    whole: bool
    text: str = ""


def _kappa(h: Hierarchy, k: int, problem: PddlProblem, mobile: frozenset[str]) -> dict[str, str]:
    """κ at level ``k``: each problem object's symbol; a mobile object stays itself."""
    if k == 0:
        return {o: o for o in problem.objects}
    nu = h.abstraction(0, k).nu
    return {o: (o if o in mobile else nu[o]) for o in problem.objects if o in nu}


def _mobile(h: Hierarchy) -> frozenset[str]:
    """Ground vertices whose every relation is dynamic (an item, the agent): they stay
    symbols of their own in abstract problems, so that an abstract plan names them."""
    g = h.ground
    found = []
    for v in g:
        edges = g.out_edges(v.id) + g.in_edges(v.id)
        if edges and all(e.annotations.get("dynamic") for e in edges):
            found.append(v.id)
    return frozenset(found)


def _connected(graph: Any, region: frozenset[str], start: frozenset[str | None]) -> frozenset[str]:
    """``region`` with the symbols of a shortest path (in ``graph``, either direction) from each
    of its parts to the part holding ``start`` (the agents' symbols) added."""
    if not region:
        return region
    seeds = sorted(s for s in start if s is not None and s in region) or [min(region)]
    joined = set(_component(graph, seeds[0], region))
    for s in sorted(region):
        if s in joined:
            continue
        parent: dict[str, str | None] = {s: None}
        queue = [s]
        reached: str | None = None
        while queue and reached is None:
            nxt = []
            for u in queue:
                for w in sorted(graph.neighbours(u)):
                    if w not in parent:
                        parent[w] = u
                        if w in joined:
                            reached = w
                            break
                        nxt.append(w)
                if reached is not None:
                    break
            queue = nxt
        node = reached
        while node is not None:
            joined.add(node)
            node = parent[node]
        joined |= _component(graph, s, region)
    return frozenset(joined | region)


def _component(graph: Any, start: str, region: frozenset[str]) -> set[str]:
    """The symbols of ``region`` reachable from ``start`` inside ``region``."""
    seen = {start}
    stack = [start]
    while stack:
        for w in graph.neighbours(stack.pop()):
            if w in region and w not in seen:
                seen.add(w)
                stack.append(w)
    return seen


def _isolated(h: Hierarchy) -> frozenset[str]:
    """The ground vertices in no relation: global objects, kept at every level."""
    return frozenset(v.id for v in h.ground if v.annotations.get("isolated"))


def _objects_under(
    kept: frozenset[str], kappa: Mapping[str, str] | None, problem: PddlProblem
) -> list[str]:
    if kappa is None:
        return [o for o in problem.objects if o in kept]
    return [o for o in problem.objects if kappa.get(o) in kept]
