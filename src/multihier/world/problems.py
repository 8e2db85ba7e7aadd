"""The problems found in one world file, each ``<file>:<line>: <element>: <problem>``."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from typing import Any

#: Suggestions are looked up for this many unknown names per file; the search costs time on a
#: large world, and after a few dozen unknown names another suggestion helps nobody.
MAX_SUGGESTION_LOOKUPS = 25


class Problems:
    """Collects problems of one file; :meth:`lines` gives them ordered by line."""

    def __init__(self, source: str) -> None:
        self.source = source
        self._found: list[tuple[int, str]] = []
        self._lookups = 0

    def add(self, line: int, element: str, problem: str) -> None:
        """Record that ``element`` (on ``line``, 1-based) has ``problem``."""
        self._found.append((line, f"{self.source}:{line}: {element}: {problem}"))

    def __len__(self) -> int:
        return len(self._found)

    def lines(self) -> list[str]:
        """Every problem, one line each, by line number (ties keep the order found)."""
        return [text for _, text in sorted(self._found, key=lambda p: p[0])]

    def did_you_mean(self, word: str, choices: Iterable[str]) -> str:
        """`` (did you mean 'x'?)`` for close matches of ``word`` among ``choices``, else ``''``."""
        if self._lookups >= MAX_SUGGESTION_LOOKUPS:
            return ""
        self._lookups += 1
        return suggestion(word, choices)


def suggestion(word: str, choices: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` naming up to three close matches of ``word``, or ``''``."""
    close = difflib.get_close_matches(word, list(choices), n=3, cutoff=0.6)
    if not close:
        return ""
    return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"


def describe(value: Any) -> str:
    """A short phrase for a YAML value of the wrong kind: ``a list``, ``a string 'x'``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        return f"a string {shown!r}"
    if isinstance(value, int | float):
        return f"a number ({value!r})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return f"a {type(value).__name__}"


def listing(names: Sequence[str], limit: int = 8) -> str:
    """``'a', 'b' and 3 more``: the first ``limit`` names, quoted."""
    shown = ", ".join(repr(n) for n in names[:limit])
    if len(names) > limit:
        shown += f" and {len(names) - limit} more"
    return shown
