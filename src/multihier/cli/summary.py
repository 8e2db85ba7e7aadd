"""The summary of a world that ``check`` and ``demo`` print: its levels and its CVAGraph* status.

One source of rows (:func:`level_rows`) feeds both the Rich tables and the ``--json`` form.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from rich.console import Console
from rich.table import Table
from rich.text import Text

from multihier.model import AnnotatedGraph, Hierarchy, Violation
from multihier.world import World


@dataclass(frozen=True, slots=True)
class LevelRow:
    """One level of a hierarchy (or the ground): its index, name and size."""

    index: int
    name: str
    vertices: int
    edges: int


def _row(index: int, name: str, graph: AnnotatedGraph) -> LevelRow:
    return LevelRow(index, name, len(graph.vertices), len(graph.edges))


def ground_row(world: World) -> LevelRow:
    """The ground level as a row: index 0, named "ground"."""
    return _row(0, "ground", world.model.ground)


def level_rows(hierarchy: Hierarchy) -> list[LevelRow]:
    """The levels 1..n of ``hierarchy`` (level 0 is the shared ground, see :func:`ground_row`)."""
    return [
        _row(i, hierarchy.level_names[i], hierarchy.levels[i])
        for i in range(1, hierarchy.height + 1)
    ]


def domain_text(world: World) -> str:
    """The world's domain as one line: a built-in name, or the PDDL file and its Γ mapping."""
    domain = world.domain
    if isinstance(domain, str):
        return domain
    mapping = f", mapping {domain.mapping}" if domain.mapping is not None else ""
    return f"pddl {domain.pddl}{mapping}"


def vertex_types(graph: AnnotatedGraph) -> dict[str, int]:
    """How many vertices of each type ``graph`` holds, most frequent first."""
    return dict(Counter(v.type for v in graph).most_common())


def summary_data(world: World, violations: Sequence[Violation]) -> dict[str, Any]:
    """The summary as plain data (for ``--json``): name, domain, robot, levels, CVAGraph*."""
    domain = world.domain
    return {
        "name": world.name,
        "description": world.description,
        "source": str(world.source) if world.source is not None else None,
        "domain": domain
        if isinstance(domain, str)
        else {
            "pddl": str(domain.pddl),
            "mapping": str(domain.mapping) if domain.mapping is not None else None,
        },
        "robot": world.robot,
        "facts": list(world.facts),
        "ground": {**asdict(ground_row(world)), "types": vertex_types(world.model.ground)},
        "hierarchies": [
            {
                "name": h.name,
                "kind": h.kind.value,
                "owner": h.owner,
                "levels": [asdict(row) for row in level_rows(h)],
            }
            for h in world.model.hierarchies.values()
        ],
        "cvagraph": {"ok": not violations, "violations": [str(v) for v in violations]},
    }


def _table(rows: Sequence[LevelRow]) -> Table:
    table = Table()
    table.add_column("level", justify="right")
    table.add_column("name")
    table.add_column("vertices", justify="right")
    table.add_column("edges", justify="right")
    for row in rows:
        table.add_row(str(row.index), Text(row.name), str(row.vertices), str(row.edges))
    return table


def print_summary(world: World, violations: Sequence[Violation], console: Console) -> None:
    """Print the summary of ``world``: header, one level table per hierarchy, CVAGraph* line."""
    ground = world.model.ground
    header = Text.assemble(("world ", "bold"), (world.name, "bold cyan"))
    if world.description:
        header.append(f" — {world.description}")
    console.print(header)
    robot = ground.vertices[world.robot].name if world.robot in ground.vertices else world.robot
    details = f"domain: {domain_text(world)}    robot: {world.robot}"
    if robot != world.robot:
        details += f" ({robot})"
    if world.facts:
        details += f"    initial facts: {len(world.facts)}"
    console.print(Text(details))
    types = ", ".join(f"{n} {t}" for t, n in vertex_types(ground).items())
    console.print(Text.assemble(("ground", "bold"), f"  ({types})"))
    console.print(_table([ground_row(world)]))
    for h in world.model.hierarchies.values():
        owner = f", owner {h.owner}" if h.owner else ""
        console.print(
            Text.assemble(("hierarchy ", "bold"), (h.name, "bold"), f"  ({h.kind.value}{owner})")
        )
        console.print(_table(level_rows(h)))
    if violations:
        console.print(Text(f"CVAGraph*: {len(violations)} violation(s)", style="bold red"))
    else:
        console.print(Text("CVAGraph*: ok", style="bold green"))
