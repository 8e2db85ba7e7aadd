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
   and the domain's types are relaxed to ``object``; constants stay themselves. The embedded
   planner plans there. Restricted to a set of symbols, a level's problem keeps only the facts
   whose symbols are all kept.
3. **Going down.** From a plan at level k the symbols kept one planned level down are those
   under the plan's action arguments, the goal's objects, the agents and what their initial
   facts name, and the *global* objects (those in no relation, such as bag slots: kept
   everywhere). The ground problem keeps the objects under the kept symbols, with their full
   types, and is planned by the same planner.
4. **Backtracking.** When a level cannot be planned (unsolvable, out of time) the kept region
   is widened by the adjacent symbols of the level above (two rings), then the whole level is
   planned, and as a last resort the ground problem is planned flat, so that a solvable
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
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from multihier.model.hierarchy import Hierarchy
from multihier.planning.construct import build_planning_hierarchy
from multihier.planning.pddl_graph import (
    PddlProblem,
    object_edge_types,
    pddl_graph,
    read_pddl,
)
from multihier.planning.planners import (
    DEFAULT_PLANNER,
    GroundAction,
    PddlTask,
    Planner,
    PlannerResult,
    PlannerStatus,
    get_planner,
)
from multihier.planning.planners.pddl_task import SExpr, format_sexpr

__all__ = [
    "DEFAULT_MAX_CHILDREN",
    "DEFAULT_TOP_SIZE",
    "LevelRecord",
    "SolveResult",
    "Variant",
    "abstract_domain",
    "level_problem",
    "pddl_hierarchy",
    "solve_pddl",
]

Variant = Literal["region", "levels"]

DEFAULT_MAX_CHILDREN = 4
"""Rooms (navigation vertices) per symbol of the automatic hierarchy."""

DEFAULT_TOP_SIZE = 4
"""The top level of the automatic hierarchy has at most this many symbols."""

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


def abstract_domain(problem: PddlProblem) -> str:
    """Return the domain as PDDL text with its types relaxed to ``object``."""
    parts: list[SExpr] = ["define", ["domain", problem.domain_name]]
    for key, value in problem.domain_sections.items():
        if key not in ("name", ":types", ":action"):
            parts.append([key, *(_untyped(v) for v in value)])
    parts.extend(_untyped(form) for form in problem.domain_sections[":action"])
    return format_sexpr(parts)


def level_problem(
    problem: PddlProblem,
    kappa: Mapping[str, str] | None,
    keep: Iterable[str] | None,
    *,
    name: str | None = None,
) -> str:
    """Return the problem as PDDL text at a level.

    ``kappa`` maps each object to its symbol (None: the ground, objects keep their types;
    otherwise the symbols are untyped objects); ``keep`` the symbols (or, at the ground, the
    objects) kept, None for all. Facts naming a symbol not kept are dropped; the goal is mapped
    and kept whole.
    """

    def up(x: str) -> str:
        return kappa.get(x, x) if kappa is not None else x

    kept = None if keep is None else set(keep)
    lines = [f"(define (problem {name or problem.name}) (:domain {problem.domain_name})"]
    if kappa is None:
        objs = [o for o in problem.objects if kept is None or o in kept]
        body = " ".join(f"{o} - {problem.objects[o]}" for o in objs)
    else:
        symbols = sorted({kappa[o] for o in problem.objects if o in kappa})
        body = " ".join(s for s in symbols if kept is None or s in kept)
    lines.append(f"(:objects {body})")
    facts: dict[str, None] = {}
    values: dict[str, tuple[float, str]] = {}
    for entry in problem.init:
        mapped = [up(o) for o in entry.objects]
        if kept is not None and any(m not in kept and m not in problem.constants for m in mapped):
            continue
        expr = _mapped(entry.expr, up)
        if entry.numeric:
            assert isinstance(expr, list)
            term, value = format_sexpr(expr[1]), expr[2]
            number = float(value) if isinstance(value, str) else 0.0
            if term not in values or number < values[term][0]:
                values[term] = (number, format_sexpr(expr))
        else:
            facts[format_sexpr(expr)] = None
    lines.append("(:init " + " ".join([*facts, *(t for _, t in values.values())]) + ")")
    goal = _mapped(problem.goal, up)
    if kappa is not None:
        goal = _untyped(goal)
    lines.append(f"(:goal {format_sexpr(goal)})")
    for key, value in problem.problem_sections.items():
        if key not in ("name", ":domain", ":objects", ":init", ":goal", ":action"):
            lines.append(format_sexpr([key, *value]))
    return "\n".join(lines) + ")\n"


def solve_pddl(
    domain_text: str,
    problem_text: str,
    *,
    planner: str | Planner = DEFAULT_PLANNER,
    flat: bool = False,
    timeout: float = 300.0,
    variant: Variant = "region",
    region_level: int = 1,
    max_children: int = DEFAULT_MAX_CHILDREN,
    top_size: int = DEFAULT_TOP_SIZE,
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
    chosen = get_planner(planner) if isinstance(planner, str) else planner
    run = _Run(problem, chosen, start, timeout)
    if flat:
        return run.flat([])
    hierarchy = pddl_hierarchy(problem, max_children=max_children, top_size=top_size)
    top = hierarchy.height
    if variant == "levels":
        order = list(range(top, -1, -1))
    else:
        order = [min(max(region_level, 1), top), 0] if top else [0]
    return run.hierarchical(hierarchy, order)


# -- the run ---------------------------------------------------------------------------------


class _Run:
    def __init__(self, problem: PddlProblem, planner: Planner, start: float, timeout: float):
        self.problem = problem
        self.planner = planner
        self.start = start
        self.timeout = timeout
        self.abstract_domain = ""
        self.mobile: frozenset[str] = frozenset()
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
        self.kappas = {k: _kappa(h, k, p, self.mobile) for k in order}
        always_objects = p.goal_objects() | p.agent_objects() | _isolated(h)
        records: list[LevelRecord] = []
        # mentioned: the symbols that the plan of the level planned before (above) names
        mentioned: frozenset[str] = frozenset()
        above: int | None = None
        for k in order:
            kappa = self.kappas[k]
            always = frozenset(kappa.get(o, o) for o in always_objects)
            if above is None:
                regions: list[tuple[frozenset[str] | None, str]] = [(None, "")]
            else:
                regions = self.regions(h, k, above, mentioned, always)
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
                return self.finish(outcome.result.actions, records, fell_back=False)
            mentioned = frozenset(a for act in outcome.result.actions for a in act.args) | always
            above = k
        return self.flat(records)

    def regions(
        self,
        h: Hierarchy,
        k: int,
        above: int,
        mentioned: frozenset[str],
        always: frozenset[str],
    ) -> list[tuple[frozenset[str] | None, str]]:
        """The kept sets to try at level k: under ``mentioned``, widened, then the whole level.

        A symbol is kept when the symbol above it is in the region; a mobile object when the
        plan above names it, or, once widened, when it lies (initially) in the region.
        """
        graph = h.level(above)
        up = h.abstraction(k, above).nu if k < above else {}
        where = h.abstraction(0, above).nu
        symbols = [v for v in h.level(k).vertices if v not in self.mobile] if k else [
            o for o in self.problem.objects if o not in self.mobile
        ]
        found: list[tuple[frozenset[str] | None, str]] = []
        region = frozenset(s for s in mentioned if s in graph.vertices)
        named = frozenset(m for m in mentioned if m in self.mobile)
        total = len(symbols) + len(self.mobile)
        for ring in range(WIDEN_RINGS + 1):
            kept = frozenset(s for s in symbols if up.get(s) in region) | always | named
            if ring:
                kept |= frozenset(m for m in self.mobile if where.get(m) in region)
            if len(kept) >= total:
                break
            if not found or kept != found[-1][0]:
                found.append((kept, f"widen:{ring}" if ring else ""))
            region = region | frozenset(n for s in region for n in graph.neighbours(s))
        if k or not found:  # the whole ground is the flat problem, planned last
            found.append((None, "whole-level" if found else ""))
        return found

    def plan_level(
        self, h: Hierarchy, k: int, regions: Sequence[tuple[frozenset[str] | None, str]]
    ) -> _Outcome:
        p = self.problem
        kappa = None if k == 0 else self.kappas[k]
        domain = p.domain_text if k == 0 else self.abstract_domain
        seconds = 0.0
        used: list[str] = []
        result: PlannerResult | None = None
        kept: frozenset[str] | None = None
        for number, (kept, why) in enumerate(regions):
            if why:
                used.append(why)
            if self.remaining() <= 0:
                break
            text = level_problem(p, kappa, kept, name=f"{p.name}-l{k}")
            last = number == len(regions) - 1
            result = self.call(domain, text, 1.0 if (last and k) else 0.5)
            seconds += result.seconds
            if result.solved and k == 0:
                failure = self.task.replay((a.name, a.args) for a in result.actions)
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
        return _Outcome(record, result, kept is None)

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


def _kappa(
    h: Hierarchy, k: int, problem: PddlProblem, mobile: frozenset[str]
) -> dict[str, str]:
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


def _isolated(h: Hierarchy) -> frozenset[str]:
    """The ground vertices in no relation: global objects, kept at every level."""
    return frozenset(v.id for v in h.ground if v.annotations.get("isolated"))


def _objects_under(
    kept: frozenset[str], kappa: Mapping[str, str] | None, problem: PddlProblem
) -> list[str]:
    if kappa is None:
        return [o for o in problem.objects if o in kept]
    return [o for o in problem.objects if kappa.get(o) in kept]


def _mapped(expr: SExpr, up: Any) -> SExpr:
    """``expr`` with every argument (not the head of a list) mapped by ``up``."""
    if isinstance(expr, str):
        return str(up(expr))
    if not expr:
        return expr
    head = expr[0]
    rest = [_mapped(e, up) for e in expr[1:]]
    return [head if isinstance(head, str) else _mapped(head, up), *rest]


def _untyped(expr: SExpr) -> SExpr:
    """``expr`` with every ``- type`` of a typed list dropped (a leading ``-`` is arithmetic)."""
    if isinstance(expr, str):
        return expr
    out: list[SExpr] = []
    skip = False
    for index, part in enumerate(expr):
        if skip:
            skip = False
            continue
        if part == "-" and index > 0:
            skip = True
            continue
        out.append(_untyped(part))
    return out
