"""PDDL text read as s-expressions, enough to price and replay a plan on it.

The planners receive PDDL *text*. This module reads it into nested lists of lower-case atoms
(PDDL is case-insensitive) so that a planner adapter can rewrite it (pyperplan reads neither
action costs nor negative preconditions), price a plan with the problem's action costs, and
replay a plan on the initial state. Only conjunctions of literals are understood, which is
what the indoor domain uses.

>>> parse_sexpr("(go a b) ; a comment")
['go', 'a', 'b']
>>> format_sexpr(["at", "kb", ["office"]])
'(at kb (office))'
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeAlias

from multihier.errors import MultihierError

SExpr: TypeAlias = str | list["SExpr"]
Atom: TypeAlias = tuple[str, ...]

_TOKEN = re.compile(r";[^\n]*|[()]|[^\s()]+")


class PddlTextError(MultihierError):
    """PDDL text that cannot be read, or uses a construct this reader does not handle."""


def parse_sexpr(text: str) -> SExpr:
    """Return the one s-expression in ``text`` (comments dropped, atoms lower-cased)."""
    stack: list[list[SExpr]] = [[]]
    position = 0  # of the last token; its line is counted only for an error message
    for match in _TOKEN.finditer(text):
        token = match.group()
        position = match.start()
        if token.startswith(";"):
            continue
        if token == "(":
            stack.append([])
        elif token == ")":
            if len(stack) == 1:
                raise PddlTextError(f"unbalanced ')' at line {_line(text, position)}")
            closed = stack.pop()
            stack[-1].append(closed)
        else:
            stack[-1].append(token.lower())
    if len(stack) != 1:
        raise PddlTextError(
            f"unbalanced '(': {len(stack) - 1} left open at the end (line {_line(text, position)})"
        )
    if len(stack[0]) != 1:
        raise PddlTextError(f"expected one s-expression, found {len(stack[0])}")
    return stack[0][0]


def _line(text: str, position: int) -> int:
    """The line (from 1) of ``position`` in ``text``."""
    return text.count("\n", 0, position) + 1


def format_sexpr(expr: SExpr) -> str:
    """Return ``expr`` written back as PDDL text on one line."""
    if isinstance(expr, str):
        return expr
    return "(" + " ".join(format_sexpr(e) for e in expr) + ")"


def sections(define: SExpr, kind: str) -> dict[str, list[SExpr]]:
    """Return the sections of a ``(define (kind name) ...)`` form keyed by their keyword.

    Actions are collected under ``":action"`` as a list of action forms; the name is under
    ``"name"`` as a one-element list.
    """
    if (
        not isinstance(define, list)
        or len(define) < 2
        or define[0] != "define"
        or not isinstance(define[1], list)
        or len(define[1]) != 2
        or define[1][0] != kind
    ):
        raise PddlTextError(f"not a PDDL {kind}: expected (define ({kind} <name>) ...)")
    found: dict[str, list[SExpr]] = {"name": [define[1][1]], ":action": []}
    for part in define[2:]:
        if not isinstance(part, list) or not part or not isinstance(part[0], str):
            raise PddlTextError(f"malformed section {format_sexpr(part)[:60]!r} in the {kind}")
        if part[0] == ":action":
            found[":action"].append(part)
        else:
            found[part[0]] = part[1:]
    return found


def typed_list(items: Sequence[SExpr]) -> list[tuple[str, str]]:
    """Return ``[(name, type)]`` for a typed list such as ``?a ?b - place ?c`` (default object)."""
    result: list[tuple[str, str]] = []
    pending: list[str] = []
    index = 0
    while index < len(items):
        item = items[index]
        if item == "-":
            if index + 1 >= len(items) or not isinstance(items[index + 1], str):
                raise PddlTextError("a '-' in a typed list is not followed by a type name")
            kind = items[index + 1]
            assert isinstance(kind, str)
            result.extend((name, kind) for name in pending)
            pending = []
            index += 2
            continue
        if not isinstance(item, str):
            raise PddlTextError(f"unexpected {format_sexpr(item)!r} in a typed list")
        pending.append(item)
        index += 1
    result.extend((name, "object") for name in pending)
    return result


def literals(formula: SExpr, where: str) -> Iterator[tuple[bool, SExpr]]:
    """Yield ``(positive, atom)`` for each literal of a conjunction; other connectives fail."""
    if not isinstance(formula, list) or not formula:
        return
    head = formula[0]
    if head == "and":
        for part in formula[1:]:
            yield from literals(part, where)
    elif head == "not":
        if len(formula) != 2 or not isinstance(formula[1], list):
            raise PddlTextError(f"malformed negation {format_sexpr(formula)!r} in {where}")
        yield False, formula[1]
    elif head in ("or", "imply", "exists", "forall", "when"):
        raise PddlTextError(f"{head!r} in {where}: only conjunctions of literals are supported")
    else:
        yield True, formula


def ground_atom(atom: SExpr, binding: Mapping[str, str]) -> Atom:
    """Return ``atom`` with its variables replaced by the objects in ``binding``."""
    if not isinstance(atom, list) or not all(isinstance(term, str) for term in atom):
        raise PddlTextError(f"not an atom: {format_sexpr(atom)!r}")
    return tuple(binding.get(term, term) for term in atom if isinstance(term, str))


@dataclass(frozen=True)
class ActionSchema:
    """One ``(:action ...)``: its parameters, literals of pre and eff, and cost term."""

    name: str
    parameters: tuple[str, ...]
    precondition: tuple[tuple[bool, SExpr], ...]
    effect: tuple[tuple[bool, SExpr], ...]
    cost: SExpr | None


def action_schemas(domain: Mapping[str, list[SExpr]]) -> dict[str, ActionSchema]:
    """Return the domain's actions by name (``increase (total-cost)`` becomes ``cost``)."""
    schemas: dict[str, ActionSchema] = {}
    for form in domain[":action"]:
        assert isinstance(form, list)
        name = form[1] if len(form) > 1 and isinstance(form[1], str) else "?"
        fields: dict[str, SExpr] = {}
        for index in range(2, len(form) - 1, 2):
            key = form[index]
            if isinstance(key, str):
                fields[key] = form[index + 1]
        parameters = fields.get(":parameters", [])
        params = typed_list(parameters if isinstance(parameters, list) else [])
        effects: list[tuple[bool, SExpr]] = []
        cost: SExpr | None = None
        for positive, atom in literals(fields.get(":effect", []), f"action {name!r}"):
            if positive and isinstance(atom, list) and atom and atom[0] in ("increase", "decrease"):
                if len(atom) == 3 and atom[0] == "increase" and atom[1] == ["total-cost"]:
                    cost = atom[2]
                continue
            effects.append((positive, atom))
        schemas[name] = ActionSchema(
            name=name,
            parameters=tuple(p for p, _ in params),
            precondition=tuple(literals(fields.get(":precondition", []), f"action {name!r}")),
            effect=tuple(effects),
            cost=cost,
        )
    return schemas


def initial_state(problem: Mapping[str, list[SExpr]]) -> tuple[set[Atom], dict[Atom, float]]:
    """Return the problem's true atoms and its numeric fluent values (``(= (f a) 3)``)."""
    facts: set[Atom] = set()
    values: dict[Atom, float] = {}
    for entry in problem.get(":init", []):
        if isinstance(entry, list) and entry and entry[0] == "=" and len(entry) == 3:
            term, value = entry[1], entry[2]
            if isinstance(value, str):
                values[ground_atom(term, {})] = _number(value)
        else:
            facts.add(ground_atom(entry, {}))
    return facts, values


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise PddlTextError(f"not a number: {text!r}") from None


def _binding(schema: ActionSchema, args: Sequence[str]) -> dict[str, str]:
    if len(args) != len(schema.parameters):
        raise PddlTextError(
            f"action {schema.name!r} takes {len(schema.parameters)} arguments, got {len(args)}"
        )
    return dict(zip(schema.parameters, args, strict=True))


def _step_cost(
    schema: ActionSchema, binding: Mapping[str, str], values: Mapping[Atom, float]
) -> float:
    if schema.cost is None:
        return 0.0
    if isinstance(schema.cost, str):
        return _number(schema.cost)
    term = ground_atom(schema.cost, binding)
    if term not in values:
        raise PddlTextError(
            f"cost {format_sexpr(list(term))} of action {schema.name!r} is undefined"
        )
    return values[term]


class PddlTask:
    """A domain and a problem read from PDDL text, enough to price and replay plans."""

    def __init__(self, domain_pddl: str, problem_pddl: str) -> None:
        self.domain = sections(parse_sexpr(domain_pddl), "domain")
        self.problem = sections(parse_sexpr(problem_pddl), "problem")
        self.actions = action_schemas(self.domain)
        self.facts, self.values = initial_state(self.problem)
        self.goal = tuple(literals(self.problem.get(":goal", [[]])[0], "the goal"))

    @property
    def has_action_costs(self) -> bool:
        """Return whether some action increases ``total-cost``."""
        return any(schema.cost is not None for schema in self.actions.values())

    def plan_cost(self, steps: Iterable[tuple[str, Sequence[str]]]) -> float:
        """Return the cost of a plan: the sum of action costs, or its length without costs."""
        steps = list(steps)
        if not self.has_action_costs:
            return float(len(steps))
        total = 0.0
        for name, args in steps:
            schema = self._schema(name)
            total += _step_cost(schema, _binding(schema, args), self.values)
        return total

    def replay(self, steps: Iterable[tuple[str, Sequence[str]]]) -> str | None:
        """Apply a plan to the initial state (deletes before adds).

        Returns None when every precondition holds and the goal is reached, else a one-line
        description of the first failure.
        """
        state = set(self.facts)
        for number, (name, args) in enumerate(steps, start=1):
            shown = "(" + " ".join([name, *args]) + ")"
            if name not in self.actions:
                return f"step {number} {shown}: unknown action {name!r}"
            schema = self.actions[name]
            if len(args) != len(schema.parameters):
                return f"step {number} {shown}: expected {len(schema.parameters)} arguments"
            binding = _binding(schema, args)
            for positive, atom in schema.precondition:
                fact = ground_atom(atom, binding)
                holds = fact[1] == fact[2] if fact[0] == "=" and len(fact) == 3 else fact in state
                if holds != positive:
                    word = "" if positive else "not "
                    return f"step {number} {shown}: precondition {word}{_show(fact)} fails"
            grounded = [(positive, ground_atom(atom, binding)) for positive, atom in schema.effect]
            state.difference_update(fact for positive, fact in grounded if not positive)
            state.update(fact for positive, fact in grounded if positive)
        for positive, atom in self.goal:
            fact = ground_atom(atom, {})
            if (fact in state) != positive:
                word = "" if positive else "not "
                return f"goal {word}{_show(fact)} does not hold at the end"
        return None

    def _schema(self, name: str) -> ActionSchema:
        if name not in self.actions:
            raise PddlTextError(f"unknown action {name!r} in a plan")
        return self.actions[name]


def _show(fact: Atom) -> str:
    return "(" + " ".join(fact) + ")"
