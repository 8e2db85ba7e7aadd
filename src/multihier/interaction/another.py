"""``another``: the next plan by cost that reads differently in the person's words.

The plans come from HPWA's alternatives (:mod:`multihier.planning.alternatives`) with the level
the person is shown of their hierarchy as the level of difference, within the restrictions in
force. ``another`` shows the cheapest one whose reading differs from every plan shown since the
last goal or restriction; further alternatives of the same cost whose readings have the same
steps are shown with it, as one schema ("ASK {Mark, Mary} for a Key"), up to
:data:`LOOKAHEAD` of them. Alternatives are reported from their ground plans.

The session keeps the search (:meth:`~multihier.interaction.planning.StatePlanning.
alternatives`), so the second ``another`` goes on where the first stopped; a plan is only looked
for when it could still matter: the plans after the first new one are searched while a lower
bound on their cost (:meth:`~multihier.planning.alternatives.AlternativeSearch.bound`) says
they could cost the same.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import TYPE_CHECKING

from multihier.interaction.commands import Command, CommandError
from multihier.interaction.state import Option, Reading
from multihier.planning.alternatives import DEFAULT_SEARCHES, AlternativeSearch
from multihier.planning.hpwa import HPWAResult

if TYPE_CHECKING:
    from multihier.interaction.operations import Outcome
    from multihier.interaction.session import Session

#: How many alternatives beyond the next one ``another`` looks at, to find plans of equal cost.
LOOKAHEAD = 1

_TIE = 1e-6


def another(s: Session, _command: Command) -> Outcome:
    """The next plan by cost that reads differently (module notes)."""
    state = s.state
    seen = set(state.seen) | {s.reading(state.with_(options=(o,))) for o in state.options}
    k = len(seen) + 1 + LOOKAHEAD  # as many as could be seen, the next one, the lookahead
    search = s.plans.alternatives(state, (s.person.name, state.shown))
    deadline = time.perf_counter() + s.timeout
    runs = search.searches + DEFAULT_SEARCHES

    def fetch(i: int) -> HPWAResult | None:
        left = max(deadline - time.perf_counter(), 0.0)
        return search.get(i, timeout=left, max_searches=max(runs - search.searches, 0))

    first: tuple[HPWAResult, Option] | None = None
    bundle: list[Option] = []
    readings: set[Reading] = set()
    for i in range(k):
        if first is not None and _above(search.bound(i, until=_margin(first[0])), first[0].cost):
            break  # nothing further can cost the same
        result = fetch(i)
        if result is None or result.plan is None:
            break
        option, reading = _option_and_reading(s, search, i, result)
        if reading in seen or reading in readings:
            continue
        readings.add(reading)
        if first is None:
            first = (result, option)
            bundle.append(option)
            continue
        if not _same_cost(first[0].cost, result.cost):
            break
        if s.mergeable(state, [*bundle, option]):
            bundle.append(option)
    if first is None:
        raise CommandError("there is no other plan that you would see as different")
    new = state.with_(
        options=tuple(replace(o, notes=()) for o in bundle),
        seen=tuple(sorted(seen)),
        accepted=False,
    )
    level = s.person.level_names[state.shown]
    note = f"the next plan by cost that reads differently in your words ({level})"
    if len(bundle) > 1:
        note += f"; {len(bundle)} plans of the same cost, shown as one"
    return s.answer(new, [note])


def _option_and_reading(
    s: Session, search: AlternativeSearch, i: int, result: HPWAResult
) -> tuple[Option, Reading]:
    """The ``i``-th alternative as an option and its reading at the level shown (kept with
    the search: the next ``another`` meets them again)."""
    key = ("reading", i, s.state.shown)
    found = search.memo.get(key)
    if found is None:
        option = s.plans.option(result)
        found = search.memo[key] = (option, s.reading(s.state.with_(options=(option,))))
    option, reading = found
    return option, reading


def _margin(result: HPWAResult) -> float:
    """Just above what costs the same as ``result``."""
    cost = result.cost if result.cost is not None else math.inf
    return cost + 2 * _TIE * max(1.0, abs(cost))


def _above(bound: float, cost: float | None) -> bool:
    """Whether every plan of cost at least ``bound`` costs more than ``cost``."""
    return cost is not None and bound > cost and not _same_cost(cost, bound)


def _same_cost(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return False
    return math.isclose(a, b, rel_tol=_TIE, abs_tol=_TIE)
