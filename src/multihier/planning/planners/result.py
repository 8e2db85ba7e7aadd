"""What an embedded planner returns, and the one method every planner has.

A planner takes PDDL text (a domain and a problem) and a timeout in seconds and returns a
:class:`PlannerResult`: a status, the ground actions of the plan (PDDL names, lower case),
its cost as the PDDL metric counts it (the plan length without action costs), and the wall
time of the call.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

from multihier.errors import MultihierError


class PlannerStatus(StrEnum):
    """How a planner call ended."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True)
class GroundAction:
    """One step of a plan: an action name and its arguments, PDDL names in lower case.

    >>> str(GroundAction("go", ("a", "b")))
    '(go a b)'
    """

    name: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"

    @classmethod
    def parse(cls, text: str) -> GroundAction:
        """Return the action written as ``(name arg...)`` (parentheses optional).

        >>> GroundAction.parse("(GO a B)")
        GroundAction(name='go', args=('a', 'b'))
        """
        words = text.strip().strip("()").lower().split()
        if not words:
            raise PlannerError(f"empty plan step {text!r}")
        return cls(words[0], tuple(words[1:]))


@dataclass(frozen=True)
class PlannerResult:
    """The outcome of one planner call.

    ``actions`` is empty unless ``status`` is SOLVED (an empty plan means that the goal holds
    already); ``cost`` is None without a plan; ``seconds`` is the wall time of the call and
    ``planner`` the registry name of the planner; ``message`` says why a call failed, or
    what the planner ignored.
    """

    status: PlannerStatus
    actions: tuple[GroundAction, ...]
    cost: float | None
    seconds: float
    planner: str
    message: str = ""

    @property
    def solved(self) -> bool:
        """Return whether the call found a plan."""
        return self.status is PlannerStatus.SOLVED


class Planner(Protocol):
    """An embedded classical planner, found by name in the registry."""

    name: str

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """Return the result of planning for the problem within ``timeout`` seconds."""
        ...


class PlannerError(MultihierError):
    """A planner cannot be used as asked (unknown option, duplicate registration)."""


class PlannerMissingError(PlannerError):
    """A registered planner whose package is not installed."""

    def __init__(self, planner: str, package: str) -> None:
        self.planner = planner
        self.package = package
        super().__init__(f"planner {planner!r} is not installed: pip install {package}")
