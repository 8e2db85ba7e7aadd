"""``multihier translations``: the two shipped worlds and the symbol translations of the text.

For the office world (Sec. III-B), the planner's first abstract plan is ``(GO c1 c2)`` at level 3
of the planning hierarchy; its parameters, refined to the ground and abstracted up the mail
clerk's communication hierarchy, give the parameter sets of Fig. 7. For the wheelchair world
(Sec. IV), the user's "Room 9" is refined to the ground and abstracted up the planning hierarchy.
Both use :meth:`MultiAHGraph.translate` (through the common ground level).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence

from rich.console import Console
from rich.table import Table
from rich.text import Text

from multihier.cli.common import stdout_console
from multihier.cli.summary import print_summary
from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.model import Hierarchy, HierarchyKind, MultiAHGraph
from multihier.world import World, load_example

OFFICE = "office"
WHEELCHAIR = "wheelchair"


def resolve_symbol(hierarchy: Hierarchy, words: str) -> str:
    """The one symbol of ``hierarchy`` whose id or label is ``words``.

    Raises :class:`UnknownSymbolError` (with close labels as suggestions) when there is none,
    and :class:`HierarchyError` when several symbols answer to ``words``.
    """
    found = hierarchy.find(words)
    if len(found) == 1:
        return found[0]
    if not found:
        names = sorted({hierarchy.label(s) for level in hierarchy.levels for s in level.vertices})
        raise UnknownSymbolError(
            words, f"hierarchy {hierarchy.name!r}", difflib.get_close_matches(words, names)
        )
    raise HierarchyError(
        f"hierarchy {hierarchy.name!r}: {words!r} names several symbols: {', '.join(found)}"
    )


def symbol_name(hierarchy: Hierarchy, symbol: str) -> str:
    """How ``symbol`` is shown: its label in a communication hierarchy (the person's words);
    in a planning hierarchy its id, followed by its label when it has one."""
    label = hierarchy.label(symbol)
    if hierarchy.kind is HierarchyKind.COMMUNICATION or label == symbol:
        return label
    return f"{symbol} ({label})"


def translated(model: MultiAHGraph, symbol: str, source: str, target: str, level: int) -> list[str]:
    """The symbols at ``level`` of ``target`` that cover ``symbol`` of ``source``, in the
    order of that level."""
    found = model.translate(symbol, source, target, level)
    return [s for s in model.hierarchy(target).symbols(level) if s in found]


def _set_text(hierarchy: Hierarchy, symbols: Iterable[str]) -> Text:
    return Text("{" + ", ".join(symbol_name(hierarchy, s) for s in symbols) + "}")


def _level_name(hierarchy: Hierarchy, level: int) -> str:
    name = hierarchy.level_names[level]
    return name if name in ("ground", f"L{level}") else f"L{level} {name}"


def translation_table(
    model: MultiAHGraph,
    source: str,
    symbols: Sequence[str],
    target: str,
    levels: Iterable[int],
) -> Table:
    """A table with one row per level of ``target`` and one column per symbol of ``source``:
    the symbols of that level that cover it."""
    src, tgt = model.hierarchy(source), model.hierarchy(target)
    owner = f" ({tgt.owner}'s words)" if tgt.owner else ""
    table = Table(
        title=Text(f"{source} → {target}{owner}"), title_justify="left", title_style="bold"
    )
    table.add_column(f"{target} level")
    for s in symbols:
        table.add_column(Text(symbol_name(src, s)))
    notes = []
    for level in levels:
        cells = [_set_text(tgt, translated(model, s, source, target, level)) for s in symbols]
        table.add_row(Text(_level_name(tgt, level)), *cells)
        if not any(e.type == "nav" for e in tgt.levels[level].edges.values()):
            notes.append(
                f"{_level_name(tgt, level)} has no nav edge: GO cannot be abstracted "
                "there (Fig. 7: N/A)"
            )
    if notes:
        table.caption = Text("\n".join(notes))
        table.caption_justify = "left"
    return table


def _describe(hierarchy: Hierarchy, symbol: str) -> Text:
    level = hierarchy.level_of(symbol)
    if level == 0:
        return Text(f"{symbol_name(hierarchy, symbol)} is a ground vertex")
    subs = [s for s in hierarchy.symbols(level - 1) if s in hierarchy.subvertices(symbol)]
    return Text(
        f"{symbol_name(hierarchy, symbol)} is on level {_level_name(hierarchy, level)} of "
        f"{hierarchy.name} and groups "
    ) + _set_text(hierarchy, subs)


def print_office_translations(world: World, out: Console) -> None:
    """Fig. 7: the parameters c1, c2 of (GO c1 c2) in the employee's hierarchy, level by level."""
    model = world.model
    planning = model.hierarchy("planning")
    symbols = [resolve_symbol(planning, s) for s in ("c1", "c2")]
    employee = model.hierarchy("employee")
    level = _level_name(planning, planning.level_of(symbols[0]))
    out.print(
        Text(
            f"The planner's first abstract plan in the text is (GO c1 c2), at level {level} of "
            "the planning hierarchy. Its parameters, refined to the ground and abstracted up "
            "the mail clerk's communication hierarchy:"
        )
    )
    for s in symbols:
        out.print(_describe(planning, s))
    out.print(
        translation_table(model, "planning", symbols, "employee", range(1, employee.height + 1))
    )


def print_wheelchair_translations(world: World, out: Console) -> None:
    """The user's "Room 9" in the planning hierarchy, from the ground up."""
    model = world.model
    user = model.hierarchy("user")
    room9 = resolve_symbol(user, "Room 9")
    planning = model.hierarchy("planning")
    out.print(
        Text(
            'The user commands "GO to Room 9". The symbol, refined to the ground and abstracted '
            "up the planning hierarchy:"
        )
    )
    out.print(_describe(user, room9))
    out.print(translation_table(model, "user", [room9], "planning", range(planning.height + 1)))


def translations() -> None:
    """Show the shipped worlds and the paper's symbol translations (Fig. 7)."""
    console = stdout_console()
    office, wheelchair = load_example(OFFICE), load_example(WHEELCHAIR)
    console.print(
        Text(
            "multihier demo: the two worlds of the paper, each one ground graph with a planning "
            "hierarchy and a person's communication hierarchy over it, and symbols translated "
            "from one hierarchy into the other through the common ground level.",
            style="bold",
        )
    )
    for world in (office, wheelchair):
        console.rule()
        print_summary(world, (), console)  # loaded, hence in CVAGraph*
    console.rule(Text("office: the planner's symbols in the employee's words"))
    print_office_translations(office, console)
    console.rule(Text("wheelchair: the user's Room 9 in the planner's symbols"))
    print_wheelchair_translations(wheelchair, console)
