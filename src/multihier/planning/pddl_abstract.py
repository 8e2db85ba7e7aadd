"""Abstract and restricted problems as PDDL text: κ applied to a PDDL problem (HPWA's levels).

HPWA on PDDL (:mod:`multihier.planning.hpwa_pddl`) hands the embedded planner PDDL text at
every level: :func:`abstract_domain` (types relaxed to ``object``, kept as type predicates),
:func:`level_problem` (the problem mapped through κ and restricted to the kept symbols) and
:func:`state_problem` (a ground problem from a reached state to part of the goal). It also
simulates plans on the s-expression reading of a task (:func:`advance`, :func:`achieved`).

>>> from multihier.planning.pddl_graph import TINY_DOMAIN, TINY_PROBLEM, read_pddl
>>> p = read_pddl(TINY_DOMAIN, TINY_PROBLEM)
>>> print(level_problem(p, {"r1": "a1", "r2": "a1", "ball": "a1", "bot": "bot"}, None))
... # doctest: +NORMALIZE_WHITESPACE
(define (problem tiny1) (:domain tiny)
(:objects a1 bot)
(:init (hpwa-type-room a1) (hpwa-type-ball a1) (hpwa-type-robot bot) (conn a1 a1) (at a1 a1)
(in bot a1))
(:goal (in bot a1)))
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from multihier.planning.pddl_graph import PddlProblem
from multihier.planning.planners import GroundAction, PddlTask
from multihier.planning.planners.pddl_task import SExpr, format_sexpr, ground_atom, typed_list

__all__ = [
    "abstract_domain",
    "achieved",
    "advance",
    "goal_atoms",
    "level_problem",
    "related",
    "state_problem",
    "type_predicate",
]


def abstract_domain(problem: PddlProblem) -> str:
    """Return the domain as PDDL text for abstract problems: types relaxed to ``object``.

    A typed parameter keeps its type as a precondition on a type predicate
    (:func:`type_predicate`), which holds for a symbol when one of its objects has that type:
    so the planner still grounds an action only on symbols that can play its parameters.
    """
    parts: list[SExpr] = ["define", ["domain", problem.domain_name]]
    kinds = sorted({k for o in problem.objects.values() for k in problem.ancestors(o)})
    for key, value in problem.domain_sections.items():
        if key in ("name", ":types", ":action"):
            continue
        entries = [_untyped(v) for v in value]
        if key == ":predicates":
            entries += [[type_predicate(k), "?x"] for k in kinds]
        parts.append([key, *entries])
    if ":predicates" not in problem.domain_sections:
        declared: list[SExpr] = [[type_predicate(k), "?x"] for k in kinds]
        parts.append([":predicates", *declared])
    for form in problem.domain_sections[":action"]:
        assert isinstance(form, list)
        action = list(form)
        fields = {action[i]: i for i in range(2, len(action) - 1, 2) if isinstance(action[i], str)}
        params = action[fields[":parameters"] + 1] if ":parameters" in fields else []
        typed = typed_list(params if isinstance(params, list) else [])
        checks: list[SExpr] = [[type_predicate(t), v] for v, t in typed if t in kinds]
        if checks:
            if ":precondition" in fields:
                index = fields[":precondition"] + 1
                action[index] = ["and", *checks, action[index]]
            else:
                action[2:2] = [":precondition", ["and", *checks]]
        parts.append(_untyped(action))
    return format_sexpr(parts)


def type_predicate(kind: str) -> str:
    """Return the name of the predicate that stands for the PDDL type ``kind`` when abstract."""
    return f"hpwa-type-{kind}"


def level_problem(
    problem: PddlProblem,
    kappa: Mapping[str, str] | None,
    keep: Iterable[str] | None,
    *,
    name: str | None = None,
    leave_out: Iterable[str] = (),
) -> str:
    """Return the problem as PDDL text at a level.

    ``kappa`` maps each object to its symbol (None: the ground, objects keep their types;
    otherwise the symbols are untyped objects); ``keep`` the symbols (or, at the ground, the
    objects) kept, None for all. Facts naming a symbol not kept are dropped; the goal is mapped
    and kept whole. The objects of ``leave_out`` are left out before κ applies: their facts
    and their types do not reach their symbols (other items, at an abstract level).
    """

    def up(x: str) -> str:
        return kappa.get(x, x) if kappa is not None else x

    kept = None if keep is None else set(keep)
    out = frozenset(leave_out)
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
    if kappa is not None:
        for obj, kind in problem.objects.items():
            symbol = kappa.get(obj)
            if symbol is not None and obj not in out and (kept is None or symbol in kept):
                for t in problem.ancestors(kind):
                    facts[f"({type_predicate(t)} {symbol})"] = None
    for entry in problem.init:
        if out and out.intersection(entry.objects):
            continue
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


def state_problem(
    problem: PddlProblem,
    state: Iterable[tuple[str, ...]],
    goal: Sequence[tuple[str, ...]],
    keep: Iterable[str] | None,
) -> str:
    """Return the ground problem from ``state`` (atoms) to the conjunction ``goal``, over the
    objects ``keep`` (None: all); facts naming other objects are dropped, numeric values kept
    from the initial state."""
    kept = None if keep is None else set(keep)

    def fits(objs: Iterable[str]) -> bool:
        return kept is None or all(o in kept or o not in problem.objects for o in objs)

    objs = [o for o in problem.objects if kept is None or o in kept]
    facts = ["(" + " ".join(atom) + ")" for atom in sorted(state) if fits(atom[1:])]
    facts += [format_sexpr(e.expr) for e in problem.init if e.numeric and fits(e.objects)]
    goals = " ".join("(" + " ".join(atom) + ")" for atom in goal)
    lines = [
        f"(define (problem {problem.name}-part) (:domain {problem.domain_name})",
        "(:objects " + " ".join(f"{o} - {problem.objects[o]}" for o in objs) + ")",
        "(:init " + " ".join(facts) + ")",
        f"(:goal (and {goals}))",
    ]
    for key, value in problem.problem_sections.items():
        if key not in ("name", ":domain", ":objects", ":init", ":goal", ":action"):
            lines.append(format_sexpr([key, *value]))
    return "\n".join(lines) + ")\n"


def goal_atoms(goal: SExpr) -> list[tuple[str, ...]] | None:
    """The atoms of a goal that is a conjunction of positive ground atoms, else None."""
    parts = goal[1:] if isinstance(goal, list) and goal and goal[0] == "and" else [goal]
    atoms: list[tuple[str, ...]] = []
    for part in parts:
        if not isinstance(part, list) or not part or part[0] in ("not", "or", "=", "forall"):
            return None
        if not all(isinstance(t, str) and not t.startswith("?") for t in part):
            return None
        atoms.append(tuple(t for t in part if isinstance(t, str)))
    return atoms


def advance(
    task: PddlTask, state: set[tuple[str, ...]], actions: Iterable[GroundAction]
) -> tuple[set[tuple[str, ...]], str | None]:
    """Apply ``actions`` to ``state`` (in place); returns the state and the first failure."""
    for number, action in enumerate(actions, start=1):
        schema = task.actions.get(action.name)
        if schema is None or len(schema.parameters) != len(action.args):
            return state, f"step {number} {action}: unknown action or wrong arity"
        binding = dict(zip(schema.parameters, action.args, strict=True))
        for positive, atom in schema.precondition:
            fact = ground_atom(atom, binding)
            holds = fact[1] == fact[2] if fact[0] == "=" and len(fact) == 3 else fact in state
            if holds != positive:
                return state, f"step {number} {action}: a precondition fails"
        effects = [(positive, ground_atom(atom, binding)) for positive, atom in schema.effect]
        state.difference_update(f for positive, f in effects if not positive)
        state.update(f for positive, f in effects if positive)
    return state, None


def achieved(
    task: PddlTask,
    plan: Sequence[GroundAction],
    goals: Sequence[tuple[str, ...]],
    kappa: Mapping[str, str],
) -> list[int]:
    """For each ground goal atom, the number of abstract steps after which its image first
    holds (the plan's length when it never does)."""
    images = [(g[0], *(kappa.get(o, o) for o in g[1:])) for g in goals]
    state = set(task.facts)
    found = [0 if image in state else -1 for image in images]
    for number, action in enumerate(plan, start=1):
        advance(task, state, [action])
        for g, image in enumerate(images):
            if found[g] < 0 and image in state:
                found[g] = number
    return [f if f >= 0 else len(plan) for f in found]


def related(state: Iterable[tuple[str, ...]], agents: frozenset[str]) -> set[str]:
    """The agents and every object a fact of ``state`` relates an agent to."""
    found = set(agents)
    for atom in state:
        if agents.intersection(atom[1:]):
            found.update(atom[1:])
    return found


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
