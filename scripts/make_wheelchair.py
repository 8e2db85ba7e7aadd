"""Write the shipped world ``wheelchair`` (Sec. IV of the paper, Figs. 9-10).

Two wings of a building round a patio, 18 offices off one corridor ring, the robotic
wheelchair at office 6, office 9 locked, and four keys to it: one in the KeyBox of office 7,
the others held by Peter (office 1), Mark (office 11) and Mary (office 12).

The ring is a 36 m x 36 m square, offices outside it::

    north  y=36  (Corridor 1, west to east)   w1  e4  e3  e2  e1  w2
    east   x=36  (Corridor 3, north to south) w2  e10  door11  e11  e12
                 (Corridor 4)                 e13  w3
    south  y=0   (Corridor 4, east to west)   w3  e14  e15  e16  e17  e18  w4
    west   x=0   (Corridor 2, south to north) w4  e9  e8  e7  e6  e5  w1

The positions are chosen so that the plans of the paper are the cheapest ones (nav weights are
Euclidean distances): from office 6 the way round by Corridors 1 and 3 reaches office 12 first,
while from offices 11 and 12 the way back to office 9 by Corridor 4 is the shorter one.

Usage: ``python scripts/make_wheelchair.py [--check] [PATH]``; the default PATH is
``src/multihier/world/examples/wheelchair.yaml``. With ``--check`` nothing is written and the
exit status says whether PATH is up to date.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

DEFAULT_PATH = (
    Path(__file__).resolve().parent.parent / "src/multihier/world/examples/wheelchair.yaml"
)

SIDE = 36.0  # the ring is a SIDE x SIDE square
DOOR_DEPTH = 1.5  # from an entrance (corridor) to the door of its office
ROOM_DEPTH = 5.0  # from an entrance to the place inside the office

# Corridor places in ring order (the cyclic order of the paper's plans: 6, 5, ..., 1, 10, ...),
# with their positions on the ring.
RING: list[tuple[str, tuple[float, float]]] = [
    ("e6", (0.0, 24.0)),
    ("e5", (0.0, 30.0)),
    ("w1", (0.0, 36.0)),
    ("e4", (6.0, 36.0)),
    ("e3", (13.0, 36.0)),
    ("e2", (20.0, 36.0)),
    ("e1", (27.0, 36.0)),
    ("w2", (36.0, 36.0)),
    ("e10", (36.0, 31.0)),
    ("door11", (36.0, 27.5)),
    ("e11", (36.0, 24.0)),
    ("e12", (36.0, 17.0)),
    ("e13", (36.0, 9.0)),
    ("w3", (36.0, 0.0)),
    ("e14", (30.0, 0.0)),
    ("e15", (24.0, 0.0)),
    ("e16", (18.0, 0.0)),
    ("e17", (12.0, 0.0)),
    ("e18", (6.0, 0.0)),
    ("w4", (0.0, 0.0)),
    ("e9", (0.0, 6.0)),
    ("e8", (0.0, 12.0)),
    ("e7", (0.0, 18.0)),
]

JUNCTIONS = {
    "w1": "corner of Corridors 1 and 2",
    "w2": "junction of the wings (north)",
    "w3": "corner of Corridor 4",
    "w4": "junction of the wings (south)",
}

# Corridors (first level of the user's hierarchy): entrances, junction places, Door 11.
CORRIDORS: dict[int, list[str]] = {
    1: ["w1", "e4", "e3", "e2", "e1"],
    2: ["w4", "e9", "e8", "e7", "e6", "e5"],
    3: ["w2", "e10", "door11", "e11", "e12"],
    4: ["e13", "w3", "e14", "e15", "e16", "e17", "e18"],
}

DOOR_STATES = {9: "locked", 14: "closed"}  # every other door is open

OBJECT_TYPES = frozenset({"person", "key", "keybox"})

# Planning hierarchy: corridor segments of level 1, then level 2 and level 3 groupings.
SEGMENTS: list[list[str]] = [
    ["w4", "e9", "e8"],
    ["e7", "e6", "e5"],
    ["w1", "e4", "e3"],
    ["e2", "e1"],
    ["w2", "e10"],
    ["door11"],
    ["e11", "e12"],
    ["e13", "w3", "e14"],
    ["e15", "e16"],
    ["e17", "e18"],
]
# Level 2: (segments, offices) per symbol; level 3: level-2 symbols per symbol.
PLANNING_L2: list[tuple[list[int], list[int]]] = [
    ([0], [9, 8]),
    ([1], [7, 6, 5]),
    ([2], [4, 3]),
    ([3], [2, 1]),
    ([4, 5], [10]),
    ([6], [11, 12]),
    ([7], [13, 14]),
    ([8], [15, 16]),
    ([9], [17, 18]),
]
PLANNING_L3: list[list[int]] = [[0, 1], [2, 3, 4, 5, 6, 7, 8]]


@dataclass
class Builder:
    """Collects the lines of the world file."""

    vertices: list[str] = field(default_factory=list)
    edges: list[str] = field(default_factory=list)
    room_members: dict[int, list[str]] = field(default_factory=dict)
    objects: dict[str, str] = field(default_factory=dict)  # object vertex id -> label

    def vertex(
        self,
        vid: str,
        vtype: str,
        label: str,
        at: tuple[float, float],
        state: str | None = None,
        *,
        goal: bool = False,
    ) -> None:
        """Add a vertex line (``goal``: the place one goes to in its room, see docs/worlds.md)."""
        parts = [f"id: {vid}"]
        if vtype != "place":
            parts.append(f"type: {vtype}")
        parts.append(f"label: {_q(label)}")
        parts.append(f"at: [{at[0]:.1f}, {at[1]:.1f}]")
        if state is not None:
            parts.append(f"annotations: {{state: {state}}}")
        if goal:
            parts.append("annotations: {goal: true}")
        self.vertices.append("  - {" + ", ".join(parts) + "}")
        if vtype in OBJECT_TYPES:
            self.objects[vid] = label

    def between(self, a: str, b: str) -> None:
        """Add a navigable edge in both directions (weight: the Euclidean distance)."""
        self.edges.append(f"  - {{between: [{a}, {b}]}}")

    def relation(self, ini: str, ter: str, etype: str) -> None:
        """Add a directed relation edge of weight 0."""
        self.edges.append(f"  - {{from: {ini}, to: {ter}, type: {etype}, weight: 0}}")


def _q(text: str) -> str:
    """A YAML double-quoted scalar (JSON strings are valid YAML)."""
    return json.dumps(text)


def _office_positions(k: int) -> tuple[tuple[float, float], tuple[float, float]]:
    """The positions of the door and of the inside of office ``k``: outwards from the ring."""
    x, y = dict(RING)[f"e{k}"]
    if x == 0.0:
        dx, dy = -1.0, 0.0
    elif y == SIDE:
        dx, dy = 0.0, 1.0
    elif x == SIDE:
        dx, dy = 1.0, 0.0
    else:
        dx, dy = 0.0, -1.0
    door = (x + dx * DOOR_DEPTH, y + dy * DOOR_DEPTH)
    inside = (x + dx * ROOM_DEPTH, y + dy * ROOM_DEPTH)
    return door, inside


def _build() -> Builder:
    """The ground level: corridor ring, offices, the desk of office 9, people, keys."""
    b = Builder()
    b.vertices.append("  # the corridor ring, in ring order from the entrance of office 6")
    for vid, at in RING:
        if vid == "door11":
            b.vertex(vid, "door", "Door 11", at, state="open")
        elif vid in JUNCTIONS:
            b.vertex(vid, "place", JUNCTIONS[vid], at)
        else:
            b.vertex(vid, "place", f"entrance office {vid[1:]}", at)
    b.edges.append("  # the corridor ring")
    for (a, _), (c, _) in zip(RING, RING[1:] + RING[:1], strict=True):
        b.between(a, c)
    b.vertices.append("  # the offices: door and inside of each")
    b.edges.append("  # entrance <-> door <-> inside, for each office")
    for k in range(1, 19):
        door, inside = _office_positions(k)
        b.vertex(f"d{k}", "door", f"door of office {k}", door, DOOR_STATES.get(k, "open"))
        b.vertex(f"r{k}", "place", f"office {k}", inside)
        b.between(f"e{k}", f"d{k}")
        b.between(f"d{k}", f"r{k}")
        b.room_members[k] = [f"d{k}", f"r{k}"]
    b.vertices.append("  # the desk in office 9, the KeyBox, people and keys")
    b.edges.append("  # the desk; where the KeyBox and the people are; who holds which key")
    rx, ry = _office_positions(9)[1]
    b.vertex("desk", "place", "Desk", (rx - 2.0, ry + 1.0), goal=True)
    b.between("r9", "desk")
    b.room_members[9].append("desk")
    rx, ry = _office_positions(7)[1]
    b.vertex("keybox", "keybox", "KeyBox", (rx - 1.0, ry + 1.0))
    b.vertex("key4", "key", "key4", (rx - 1.0, ry + 1.0))
    b.relation("keybox", "r7", "at")
    b.relation("key4", "keybox", "in")
    b.room_members[7] += ["keybox", "key4"]
    for person, room, key in (("Peter", 1, "key3"), ("Mark", 11, "key2"), ("Mary", 12, "key1")):
        pid = person.lower()
        rx, ry = _office_positions(room)[1]
        b.vertex(pid, "person", person, (rx + 0.5, ry + 0.5))
        b.vertex(key, "key", key, (rx + 0.5, ry + 0.5))
        b.relation(pid, f"r{room}", "at")
        b.relation(pid, key, "holds")
        b.room_members[room] += [pid, key]
    b.edges.append("  # every key opens the door of office 9")
    for key in ("key1", "key2", "key3", "key4"):
        b.relation(key, "d9", "opens")
    return b


def _group(gid: str, members: list[str], label: str | None = None) -> str:
    label_part = f", label: {_q(label)}" if label is not None else ""
    return f"          - {{id: {gid}{label_part}, members: [{', '.join(members)}]}}"


def _planning(b: Builder) -> list[str]:
    """The planning hierarchy: rooms and corridor segments, then coarser regions."""
    lines = ["  - name: planning", "    kind: planning", "    levels:"]
    l1: list[str] = []
    room_symbol: dict[int, str] = {}
    segment_symbol: list[str] = []
    n = 0
    for k in range(1, 19):
        n += 1
        room_symbol[k] = f"a{n}"
        l1.append(_group(f"a{n}", b.room_members[k]))
    for seg in SEGMENTS:
        n += 1
        segment_symbol.append(f"a{n}")
        l1.append(_group(f"a{n}", seg))
    l2 = []
    for i, (segs, rooms) in enumerate(PLANNING_L2, start=1):
        members = [segment_symbol[s] for s in segs] + [room_symbol[k] for k in rooms]
        l2.append(_group(f"b{i}", members))
    l3 = [_group(f"c{i}", [f"b{j + 1}" for j in group]) for i, group in enumerate(PLANNING_L3, 1)]
    for name, groups in (("L1", l1), ("L2", l2), ("L3", l3)):
        lines += [f"      - name: {name}", "        groups:", *groups]
    return lines


def _object_symbol(vertex_id: str) -> str:
    """The id of the user's level-1 symbol that stands for the object ``vertex_id`` alone."""
    return f"obj-{vertex_id}"


def _communication(b: Builder) -> list[str]:
    """The user's hierarchy: Rooms 1-18, Corridors 1-4 (Fig. 9) and, on their own, the people
    and things the user talks about (Peter, Mark, Mary, the KeyBox, the keys); then the two
    wings, each with the objects in its rooms."""
    lines = [
        "  - name: user",
        "    kind: communication",
        "    owner: user",
        "    levels:",
        "      - name: L1",
        "        groups:",
    ]
    objects = {k: [v for v in b.room_members[k] if v in b.objects] for k in b.room_members}
    for k in range(1, 19):
        places = [v for v in b.room_members[k] if v not in b.objects]
        lines.append(_group(f"room{k}", places, f"Room {k}"))
    lines += [_group(f"corridor{c}", CORRIDORS[c], f"Corridor {c}") for c in CORRIDORS]
    # The people and things the user talks about are symbols of their own: "ASK Peter".
    for k in range(1, 19):
        lines += [_group(_object_symbol(v), [v], b.objects[v]) for v in objects[k]]
    west = ["corridor1", "corridor2"] + [f"room{k}" for k in range(1, 10)]
    east = ["corridor3", "corridor4"] + [f"room{k}" for k in range(10, 19)]
    west += [_object_symbol(v) for k in range(1, 10) for v in objects[k]]
    east += [_object_symbol(v) for k in range(10, 19) for v in objects[k]]
    lines += [
        "      - name: L2",
        "        groups:",
        _group("west-wing", west, "West Wing"),
        _group("east-wing", east, "East Wing"),
    ]
    return lines


def render() -> str:
    """The text of ``wheelchair.yaml``."""
    b = _build()
    head = [
        "# Generated by scripts/make_wheelchair.py -- edit the script, not this file.",
        "# The scenario of Sec. IV of the paper (Figs. 9-10); reconstruction notes in",
        "# docs/worlds.md.",
        "format: multihier-world/1",
        "name: wheelchair",
        "description: >-",
        "  Sec. IV of the paper: the robotic wheelchair SENA takes its user from his office",
        "  (office 6) to the desk in office 9, which is locked; a key is in the KeyBox of",
        "  office 7, and Peter, Mark and Mary hold one each.",
        "domain: indoor",
        "initial:",
        "  robot: r6",
        "",
        "vertices:",
    ]
    body = [*head, *b.vertices, "", "edges:", *b.edges, "", "hierarchies:"]
    body += _planning(b)
    body.append("")
    body += _communication(b)
    return "\n".join(body) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write (or, with --check, compare) the world file; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("path", nargs="?", type=Path, default=DEFAULT_PATH)
    parser.add_argument("--check", action="store_true", help="only check that PATH is current")
    args = parser.parse_args(argv)
    path: Path = args.path
    text = render()
    if args.check:
        current = path.read_text(encoding="utf-8") if path.exists() else ""
        if current != text:
            print(f"{path} is out of date: run scripts/make_wheelchair.py", file=sys.stderr)
            return 1
        return 0
    path.write_text(text, encoding="utf-8")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
