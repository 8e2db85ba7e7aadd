"""The shared state and the generic checks of reading a world file's content.

A :class:`Checker` holds the problems found so far and what later checks refer to (the ground
vertex ids with their lines and coordinates); its methods check one value each (a mapping's
keys, a string, annotations) and report what is wrong. The world's parts are checked by its
subclasses in :mod:`multihier.world.check_ground` and :mod:`multihier.world.check_hierarchies`.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

from multihier.world.problems import Problems, describe, suggestion
from multihier.world.spec import WorldSpec
from multihier.world.world import ID_PATTERN
from multihier.world.yaml_lines import LineDict, LineList


class Checker:
    """Generic checks that report to one :class:`Problems`."""

    def __init__(self, problems: Problems, base: Path | None) -> None:
        self.p = problems
        self.base = base
        self.spec = WorldSpec()
        #: Ground vertex ids and the lines they are defined on.
        self.vertex_ids: dict[str, int] = {}
        self.positions: dict[str, tuple[float, ...] | None] = {}

    def keys(
        self,
        m: LineDict,
        element: str,
        allowed: tuple[str, ...] | frozenset[str],
        required: tuple[str, ...] = (),
    ) -> bool:
        """Report unknown, duplicate and missing keys of ``m``; True when there were none."""
        before = len(self.p)
        for k in m:
            if k not in allowed:
                hint = suggestion(k, allowed) if isinstance(k, str) else ""
                self.p.add(m.line_of(k), element, f"unknown key {k!r}{hint}")
        for k, line in m.duplicates:
            self.p.add(line, element, f"duplicate key {k!r}")
        for k in required:
            if k not in m:
                self.p.add(m.line, element, f"missing required key {k!r}")
        return len(self.p) == before

    def mapping(self, value: Any, line: int, element: str, what: str) -> LineDict | None:
        """``value`` when it is a mapping; otherwise None, and the problem reported."""
        if isinstance(value, LineDict):
            return value
        self.p.add(
            line, element, f"{subject(element, what)}must be a mapping, got {describe(value)}"
        )
        return None

    def seq(self, value: Any, line: int, element: str, what: str) -> LineList | None:
        """``value`` when it is a list; otherwise None, and the problem reported."""
        if isinstance(value, LineList):
            return value
        self.p.add(line, element, f"{subject(element, what)}must be a list, got {describe(value)}")
        return None

    def text(
        self, m: LineDict, key: str, element: str, *, required: bool = False, ident: bool = False
    ) -> str | None:
        """The string ``m[key]``; None (reported if it is wrong or required) otherwise."""
        if key not in m:
            return None
        value = m[key]
        line = m.line_of(key)
        if value is None and not required:
            return None
        what = subject(element, key)
        if not isinstance(value, str):
            quote = "; quote it" if isinstance(value, int | float | bool) else ""
            self.p.add(line, element, f"{what}must be a string, got {describe(value)}{quote}")
            return None
        if required and not value:
            self.p.add(line, element, f"{what}must not be empty")
            return None
        if ident and not ID_PATTERN.fullmatch(value):
            self.p.add(
                line,
                element,
                f"{what}{value!r} must be made of letters, digits, '_', '.' and '-'",
            )
            return None
        return value

    def annotations(self, m: LineDict, element: str) -> dict[str, Any] | None:
        """The plain-data annotations of ``m`` ({} when absent), None when they are wrong."""
        if "annotations" not in m or m["annotations"] is None:
            return {}
        line = m.line_of("annotations")
        value = self.mapping(m["annotations"], line, element, "annotations")
        if value is None:
            return None
        ok = True
        for k in value:
            if not isinstance(k, str):
                self.p.add(value.line_of(k), element, f"annotation key {k!r} must be a string")
                ok = False
        for k, kline in value.duplicates:
            self.p.add(kline, element, f"duplicate annotation key {k!r}")
            ok = False
        try:
            plain = _plain(value, set())
        except _NotPlainError as e:
            self.p.add(line, element, f"annotations {e}")
            return None
        return plain if ok else None


def subject(element: str, what: str) -> str:
    """``what`` and a space to open a message about it, or nothing when ``element`` says it."""
    if element == what or element.endswith("." + what):
        return ""
    return what + " "


_FLOAT_MAX = int(sys.float_info.max)


def finite(value: Any) -> bool:
    """True for a finite float or an int that a float can hold (not a bool)."""
    if type(value) is float:
        return math.isfinite(value)
    return type(value) is int and -_FLOAT_MAX <= value <= _FLOAT_MAX


#: How deeply annotation values may nest.
MAX_ANNOTATION_DEPTH = 50


class _NotPlainError(ValueError):
    """Annotations that contain themselves or nest too deeply."""


def _plain(value: Any, active: set[int], depth: int = 0) -> Any:
    """``value`` as plain dicts and lists (not the line-keeping kinds).

    Raises :class:`_NotPlainError` when it contains itself or nests too deeply.
    """
    if not isinstance(value, dict | list):
        return value
    if id(value) in active:
        raise _NotPlainError("must not contain themselves (through a YAML alias)")
    if depth >= MAX_ANNOTATION_DEPTH:
        raise _NotPlainError(f"must not nest deeper than {MAX_ANNOTATION_DEPTH} levels")
    active.add(id(value))
    if isinstance(value, dict):
        out: Any = {k: _plain(v, active, depth + 1) for k, v in value.items()}
    else:
        out = [_plain(v, active, depth + 1) for v in value]
    active.discard(id(value))
    return out
