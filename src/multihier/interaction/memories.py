"""The memories the reporters of one person share: views, PlanUp and PlanDown made once per
person, domain and initial facts (:func:`_memos`), of which a process keeps
:data:`MEMOS_KEPT`.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

from multihier.interaction.report import LevelView, SchemaView
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import Domain
from multihier.planning.schema import PlanSchema, SchemaAction
from multihier.planning.state import Fact

#: How many level views (four times as many schema actions) the reporters of one person
#: remember before they start over: a session reads the same plans again (``another``,
#: ``undo``, ``detail``, ``table``, the final report), and so do the sessions of one world.
VIEWS_KEPT = 1024

#: How many people's memories (:class:`_Memos`) a process keeps.
MEMOS_KEPT = 16


@dataclass(eq=False)
class _Memos:
    """What the reporters of one person in one world remember: views by (ground schema,
    level, start), PlanUp of schema actions by level, PlanDown of actions by their grounds
    (each depends only on the person's hierarchy, the domain and the initial facts)."""

    views: dict[tuple[PlanSchema, int, str], LevelView] = field(default_factory=dict)
    ups: dict[tuple[SchemaAction, int], tuple[SchemaAction | None, SchemaView | None]] = field(
        default_factory=dict
    )
    downs: dict[tuple[str, tuple[frozenset[str], ...]], SchemaAction] = field(default_factory=dict)


_MEMOS: OrderedDict[tuple[Any, ...], tuple[AnnotatedGraph, Hierarchy, _Memos]] = OrderedDict()
_MEMOS_LOCK = threading.Lock()


def _memos(
    ground: AnnotatedGraph, person: Hierarchy, domain: Domain, init: frozenset[Fact]
) -> _Memos:
    """The memories shared by the reporters of ``person`` over ``ground`` (one per process;
    :data:`MEMOS_KEPT` kept)."""
    key = (id(ground), id(person), domain.name, init)
    with _MEMOS_LOCK:
        found = _MEMOS.get(key)
        if found is not None and found[0] is ground and found[1] is person:
            _MEMOS.move_to_end(key)
            return found[2]
        made = _Memos()
        _MEMOS[key] = (ground, person, made)
        while len(_MEMOS) > MEMOS_KEPT:
            _MEMOS.popitem(last=False)
        return made
