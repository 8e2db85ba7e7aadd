"""The one exception tree of multihier.

Every message names the offending thing (vertex, edge, level, symbol, file and line), so that
a shell can print it on one line. Only the shells (CLI, service) turn errors into exit codes
or HTTP statuses.
"""

from __future__ import annotations

from collections.abc import Sequence


class MultihierError(Exception):
    """Base class of every error multihier raises on purpose."""


class GraphError(MultihierError):
    """An annotated graph would be malformed: a loop, a dangling edge, a duplicate id."""


class AbstractionError(MultihierError):
    """An abstraction breaks constraints (1) or is composed with one it does not meet."""


class HierarchyError(MultihierError):
    """A hierarchy or multi-AH-graph is malformed (a gap between levels, a duplicate name)."""


class UnknownSymbolError(MultihierError):
    """A symbol (vertex id or label) that the model does not hold."""

    def __init__(self, symbol: str, where: str, suggestions: Sequence[str] = ()) -> None:
        self.symbol = symbol
        self.where = where
        self.suggestions = tuple(suggestions)
        hint = ""
        if self.suggestions:
            hint = " (did you mean " + ", ".join(repr(s) for s in self.suggestions) + "?)"
        super().__init__(f"unknown symbol {symbol!r} in {where}{hint}")


class WorldFileError(MultihierError):
    """A world file is malformed. Holds every problem found, one line each."""

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = tuple(problems)
        first = self.problems[0] if self.problems else "malformed world file"
        more = f" (and {len(self.problems) - 1} more)" if len(self.problems) > 1 else ""
        super().__init__(first + more)
