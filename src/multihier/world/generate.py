"""A generator of office buildings of any size, for tests and the benchmark of Fig. 3.

:func:`generate_building` lays out a building of about ``places`` ground vertices (within
10 %), deterministically for each seed:

- **Floors** stacked 4 m apart, joined by stairs and by a lift (nav edges of fixed cost
  :data:`STAIRS_COST` and :data:`LIFT_COST` between the stairs, resp. lift, places of
  consecutive floors). Each floor has a hall (with the stairs and the lift) and a lobby that
  leads into its **wings** A, B, C, D (2 to 4 per floor, parallel, stacked north-south).
- A wing is one **corridor** of distinctive places (waypoints every three rooms, and the
  entrance in front of each room) or, when it has more than :data:`ROOMS_PER_CORRIDOR` rooms, a
  spine corridor with junctions from which branch corridors leave north and south.
- A **room** is an entrance (a corridor place), a door (type ``door``, annotation ``state``:
  ``open``, ``closed`` or ``locked``) and 1 to 4 places inside; rooms alternate left and
  right of their corridor and are dead ends. Most doors are open, some closed, some locked.
- The **key** of each locked door lies in another room: in the key box of a wing (a ``keybox``
  at a place, the key ``in`` it) or held by a person (``person`` ``at`` a place, ``holds`` the
  key); each key ``opens`` its door. Sometimes the key lies behind another locked door. The
  locked doors are taken in a random order and a key only goes behind a door that comes
  earlier in that order, so the dependencies are acyclic and every goal is reachable: the key
  of each locked door can be fetched from the robot's start (the hall of floor 1) without
  passing that door.

Every vertex has coordinates ``(x, y, z)`` in metres; nav weights are Euclidean distances
(stairs and lift: fixed costs), relation edges weigh 0. Labels read like "Floor 2 / Wing B /
Room 14 / place 1", "corridor B2 waypoint 3", "door of room B2-14". The world holds one
communication hierarchy, ``occupant`` (owner "occupant"), with the levels ``rooms`` (rooms,
corridors and each floor's hall), ``wings`` (each wing, each floor's core) and ``floors``. It
holds no planning hierarchy: :mod:`multihier.planning.construct` builds one.

:func:`sample_tasks` draws goal places for a world, some of them behind locked doors.
"""

from __future__ import annotations

import itertools
import math
import random
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

from multihier.errors import MultihierError
from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph, Edge, Vertex
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.model.multiah import MultiAHGraph
from multihier.world.world import World

MIN_PLACES = 100
MAX_PLACES = 100_000
STAIRS_COST = 12.0
"""The weight of a flight of stairs between two consecutive floors."""
LIFT_COST = 8.0
"""The weight of a lift ride between two consecutive floors."""
ROOMS_PER_CORRIDOR = 16
FLOOR_HEIGHT = 4.0
P_LOCKED = 0.10
P_CLOSED = 0.15
P_KEYBOX = 0.5
ROBOT_START = "f1-hall"

_WINGS = "ABCD"
_PITCH = 1.6  # metres along a corridor between two consecutive rooms (alternating sides)
_NAMES = (
    "Ada", "Ben", "Carla", "David", "Elena", "Frank", "Grace", "Hugo", "Ines", "Jon",
    "Kira", "Luis", "Maya", "Nils", "Olga", "Pablo", "Rosa", "Sam", "Tara", "Victor",
)  # fmt: skip
# Inside places of a room, (along, across) the corridor from the entrance, and their nav links.
_INSIDE = ((0.0, 3.0), (0.0, 5.0), (-1.0, 4.0), (1.0, 4.0))
_INSIDE_LINKS = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3))


def generate_building(places: int, seed: int = 0) -> World:
    """A generated building of about ``places`` ground vertices, the same for the same seed.

    Returns a :class:`World` (domain ``indoor``, robot at the hall of floor 1) with one
    communication hierarchy ``occupant`` and no planning hierarchy. Raises
    :class:`MultihierError` when ``places`` is outside 100..100,000.
    """
    if not MIN_PLACES <= places <= MAX_PLACES:
        raise MultihierError(
            f"generate: places must be between {MIN_PLACES} and {MAX_PLACES}, got {places}"
        )
    b = _Building(places, seed)
    b.plan_rooms()
    b.lay_out()
    b.place_keys()
    ground = AnnotatedGraph(b.vertices, b.edges, name=f"building-{places}-s{seed}")
    occupant = b.communication(ground)
    model = MultiAHGraph(ground, [occupant])
    locked = sum(1 for r in b.rooms if r.state == "locked")
    description = (
        f"A generated building (seed {seed}): {b.floors} floor(s), {b.wings} wings per floor, "
        f"{len(b.rooms)} rooms, {locked} locked doors."
    )
    return World(
        name=f"building-{places}-s{seed}",
        description=description,
        model=model,
        domain="indoor",
        robot=ROBOT_START,
    )


def sample_tasks(world: World, count: int, seed: int = 0) -> list[str]:
    """``count`` distinct goal places of ``world`` (fewer if it has fewer), the same per seed.

    Returns ground vertex ids of type ``place`` other than the robot's start. About a third
    of them (at least one, when there is any) lie behind locked doors: they cannot be reached
    from the robot's start without passing a door whose ``state`` is ``locked``.
    """
    if count <= 0:
        return []
    ground = world.model.ground
    locked = {v.id for v in ground if v.type == "door" and v.annotations.get("state") == "locked"}
    reach = {world.robot}
    queue = deque([world.robot])
    while queue:
        u = queue.popleft()
        for e in ground.out_edges(u):
            if e.type == "nav" and e.ter not in reach and e.ter not in locked:
                reach.add(e.ter)
                queue.append(e.ter)
    candidates = sorted(v.id for v in ground if v.type == "place" and v.id != world.robot)
    behind = [p for p in candidates if p not in reach]
    free = [p for p in candidates if p in reach]
    rng = random.Random(seed)
    want_behind = min(len(behind), max(1, count // 3)) if behind else 0
    chosen = rng.sample(behind, want_behind)
    chosen += rng.sample(free, min(len(free), count - want_behind))
    if len(chosen) < count:  # too few reachable places: more from behind locked doors
        rest = [p for p in behind if p not in set(chosen)]
        chosen += rng.sample(rest, min(len(rest), count - len(chosen)))
    rng.shuffle(chosen)
    return chosen


# -- the building --------------------------------------------------------------------------


@dataclass(slots=True)
class _Room:
    floor: int
    wing: int
    number: int
    inside: int
    state: str
    keybox: bool  # where its key goes, when locked: a key box (else a person)
    name: str = ""  # "B2-14"
    door: str = ""
    entrance: str = ""
    places: list[str] = field(default_factory=list)
    objects: list[str] = field(default_factory=list)
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class _Frame:
    """A corridor's frame: its start, its unit direction and the floor's height."""

    origin: tuple[float, float]
    direction: tuple[float, float]
    z: float

    def at(self, s: float, across: float = 0.0) -> tuple[float, float, float]:
        """The point ``s`` metres along the corridor and ``across`` metres to its left."""
        (ox, oy), (ux, uy) = self.origin, self.direction
        return (ox + s * ux - across * uy, oy + s * uy + across * ux, self.z)


@dataclass(slots=True)
class _Corridor:
    id: str  # comm symbol id
    label: str
    members: list[str] = field(default_factory=list)


class _Building:
    """The generator's state: the plan of floors, wings and rooms, then the ground graph."""

    def __init__(self, places: int, seed: int) -> None:
        self.target = places
        self.rng = random.Random(seed)
        self.floors = max(1, round(math.sqrt(places / 600)))
        per_floor = places / self.floors
        self.wings = 2 if per_floor < 600 else 3 if per_floor < 2000 else 4
        self.rooms: list[_Room] = []
        self.vertices: list[Vertex] = []
        self.edges: list[Edge] = []
        self.pos: dict[str, tuple[float, float, float]] = {}
        self.corridors: dict[tuple[int, int], list[_Corridor]] = {}
        self.halls: dict[int, list[str]] = {}
        self.wing_rooms: dict[tuple[int, int], list[_Room]] = {}
        self.floor_rooms: dict[int, list[_Room]] = {}
        self.rank: dict[str, int] = {}
        self.people = 0

    # -- plan ------------------------------------------------------------------------------

    def plan_rooms(self) -> None:
        """Draw rooms (size, door state, where a key goes) until the target count is met."""
        rng = self.rng
        nwings = self.floors * self.wings
        fixed = self.floors * (3 + self.wings) + nwings * 2
        total = float(fixed)
        k = 0
        while total < self.target or k < 2 * nwings:
            inside = rng.randint(1, 4)
            u = rng.random()
            state = "locked" if u < P_LOCKED else "closed" if u < P_LOCKED + P_CLOSED else "open"
            keybox = rng.random() < P_KEYBOX
            slot = k % nwings
            floor, wing = slot // self.wings + 1, slot % self.wings
            per_wing = self.wing_rooms.setdefault((floor, wing), [])
            room = _Room(floor, wing, len(per_wing) + 1, inside, state, keybox)
            per_wing.append(room)
            self.floor_rooms.setdefault(floor, []).append(room)
            self.rooms.append(room)
            # entrance, door, inside places, a share of the waypoints, and for a locked
            # door its key and (about half the time) a person or a key box
            total += 2.45 + inside + (1.6 if state == "locked" else 0.0)
            k += 1
        if not any(r.state == "locked" for r in self.rooms):
            self.rooms[rng.randrange(len(self.rooms))].state = "locked"

    # -- layout ----------------------------------------------------------------------------

    def _vertex(
        self,
        vid: str,
        label: str,
        position: tuple[float, float, float],
        vtype: str = "place",
        state: str | None = None,
    ) -> str:
        p = (round(position[0], 2), round(position[1], 2), round(position[2], 2))
        annotations = {"state": state} if state is not None else {}
        self.vertices.append(Vertex(vid, vtype, label, annotations, p))
        self.pos[vid] = p
        return vid

    def _nav(self, a: str, b: str, weight: float | None = None, label: str | None = None) -> None:
        w = math.dist(self.pos[a], self.pos[b]) if weight is None else weight
        self.edges.append(Edge(f"{a}->{b}", a, b, "nav", w, label))
        self.edges.append(Edge(f"{b}->{a}", b, a, "nav", w, label))

    def _relation(self, kind: str, a: str, b: str) -> None:
        self.edges.append(Edge(f"{kind}:{a}->{b}", a, b, kind, 0.0))

    def lay_out(self) -> None:
        """Place every floor, wing, corridor and room, with their nav edges."""
        max_rooms = max(len(rs) for rs in self.wing_rooms.values())
        if max_rooms <= ROOMS_PER_CORRIDOR:
            spacing = 16.0
        else:
            branch = 4.0 + _PITCH * ROOMS_PER_CORRIDOR
            spacing = 2 * (branch + 4.0) + 4.0
        for f in range(1, self.floors + 1):
            z = FLOOR_HEIGHT * (f - 1)
            hall = self._vertex(f"f{f}-hall", f"Floor {f} / hall", (0.0, 0.0, z))
            stairs = self._vertex(f"f{f}-stairs", f"Floor {f} / stairs", (-3.0, -1.0, z))
            lift = self._vertex(f"f{f}-lift", f"Floor {f} / lift", (-3.0, 1.0, z))
            self._nav(hall, stairs)
            self._nav(hall, lift)
            if f > 1:
                self._nav(f"f{f - 1}-stairs", stairs, STAIRS_COST, "stairs")
                self._nav(f"f{f - 1}-lift", lift, LIFT_COST, "lift")
            hall_members = [hall, stairs, lift]
            ys = [(w - (self.wings - 1) / 2) * spacing for w in range(self.wings)]
            lobbies = []
            for w, y in enumerate(ys):
                letter = _WINGS[w]
                lobby = self._vertex(
                    f"f{f}{letter}-lobby", f"Floor {f} / lobby at wing {letter}", (4.0, y, z)
                )
                lobbies.append(lobby)
                hall_members.append(lobby)
                if w > 0:
                    self._nav(lobbies[w - 1], lobby)
            nearest = min(abs(y) for y in ys)
            for lobby, y in zip(lobbies, ys, strict=True):
                if abs(y) == nearest:
                    self._nav(hall, lobby)
            self.halls[f] = hall_members
            for w, y in enumerate(ys):
                self._wing(f, w, y, z, lobbies[w])

    def _wing(self, f: int, w: int, y: float, z: float, lobby: str) -> None:
        letter = _WINGS[w]
        rooms = self.wing_rooms.get((f, w), [])
        tag = f"{letter}{f}"
        wing_prefix = f"f{f}{letter}"
        spine = _Corridor(f"corr-f{f}{letter}", f"corridor {tag}")
        corridors = [spine]
        self.corridors[(f, w)] = corridors
        if len(rooms) <= ROOMS_PER_CORRIDOR:
            self._corridor(
                spine, wing_prefix, tag, _Frame((8.0, y), (1.0, 0.0), z), rooms, attach=lobby
            )
            return
        start = self._vertex(f"f{f}{letter}-w1", f"corridor {tag} waypoint 1", (8.0, y, z))
        self._nav(lobby, start)
        spine.members.append(start)
        nbranches = math.ceil(len(rooms) / ROOMS_PER_CORRIDOR)
        chunk = math.ceil(len(rooms) / nbranches)
        previous = start
        for b in range(nbranches):
            j = b // 2
            if b % 2 == 0:
                x = 16.0 + 14.0 * j
                junction = self._vertex(
                    f"f{f}{letter}-w{j + 2}", f"corridor {tag} waypoint {j + 2}", (x, y, z)
                )
                self._nav(previous, junction)
                spine.members.append(junction)
                previous = junction
            side = 1.0 if b % 2 == 0 else -1.0
            branch = _Corridor(f"corr-f{f}{letter}.{b + 1}", f"corridor {tag}.{b + 1}")
            corridors.append(branch)
            self._corridor(
                branch,
                f"{wing_prefix}.{b + 1}",
                f"{tag}.{b + 1}",
                _Frame((x, y + 2.0 * side), (0.0, side), z),
                rooms[b * chunk : (b + 1) * chunk],
                attach=previous,
            )

    def _corridor(
        self,
        corridor: _Corridor,
        prefix: str,
        tag: str,
        frame: _Frame,
        rooms: Sequence[_Room],
        *,
        attach: str,
    ) -> None:
        """A corridor from the frame's origin along its direction, joined to ``attach``.

        Its places get ids ``<prefix>-w<k>``; its rooms are numbered within their wing.
        """
        at = frame.at
        waypoint = 1
        chain = [self._vertex(f"{prefix}-w1", f"corridor {tag} waypoint 1", at(0.0))]
        self._nav(attach, chain[0])
        s = 0.0
        for k, room in enumerate(rooms):
            s = 1.5 + _PITCH * k
            side = 1.0 if k % 2 == 0 else -1.0
            self._room(room, frame, s, side)
            chain.append(room.entrance)
            if (k + 1) % 3 == 0 or k == len(rooms) - 1:
                waypoint += 1
                chain.append(
                    self._vertex(
                        f"{prefix}-w{waypoint}",
                        f"corridor {tag} waypoint {waypoint}",
                        at(s + _PITCH / 2),
                    )
                )
        for a, b in itertools.pairwise(chain):
            self._nav(a, b)
        corridor.members.extend(chain)

    def _room(self, room: _Room, frame: _Frame, s: float, side: float) -> None:
        """A room whose entrance lies ``s`` metres along a corridor, on ``side`` (+1 or -1)."""
        letter, f, r = _WINGS[room.wing], room.floor, room.number
        prefix = f"f{f}{letter}"
        at = frame.at
        room.name = f"{letter}{f}-{r}"
        room.entrance = self._vertex(f"{prefix}-e{r}", f"entrance of room {room.name}", at(s))
        room.door = self._vertex(
            f"{prefix}-d{r}",
            f"door of room {room.name}",
            at(s, 1.5 * side),
            "door",
            room.state,
        )
        self._nav(room.entrance, room.door)
        base = f"Floor {f} / Wing {letter} / Room {r}"
        for k in range(room.inside):
            along, across = _INSIDE[k]
            room.places.append(
                self._vertex(
                    f"{prefix}-r{r}-{k + 1}",
                    f"{base} / place {k + 1}",
                    at(s + along, across * side),
                )
            )
        self._nav(room.door, room.places[0])
        for i, j in _INSIDE_LINKS:
            if j < room.inside:
                self._nav(room.places[i], room.places[j])
        room.position = self.pos[room.places[0]]

    # -- keys ------------------------------------------------------------------------------

    def place_keys(self) -> None:
        """Put the key of every locked door in a key box or in a person's hands elsewhere.

        The locked doors are ranked at random; the key of the door of rank i goes into a room
        whose door is not locked or has a rank below i, never into the door's own room. So
        the keys can be fetched in rank order, each without passing its own door.
        """
        rng = self.rng
        locked = [r for r in self.rooms if r.state == "locked"]
        rng.shuffle(locked)
        self.rank = {r.door: i for i, r in enumerate(locked)}
        done: dict[int, list[_Room]] = {}  # locked rooms of a floor whose key is placed
        keyboxes: dict[tuple[int, int], tuple[str, _Room]] = {}
        people: dict[str, str] = {}  # room door -> the first person placed in that room
        chained = False
        for i, room in enumerate(locked):
            force = i == len(locked) - 1 and not chained and i > 0
            earlier = done.get(room.floor, [])
            behind: _Room | None = None
            if earlier and (force or rng.random() < 0.25):
                behind = earlier[rng.randrange(len(earlier))]
            elif force:
                behind = locked[rng.randrange(i)]
            box = keyboxes.get((room.floor, room.wing))
            if behind is None and room.keybox and box is None:
                wing = self.wing_rooms[(room.floor, room.wing)]
                fit = [r for r in wing if self._may_hold(r, i, room)]
                if fit:
                    box_room = fit[rng.randrange(len(fit))]
                    box = keyboxes[(room.floor, room.wing)] = (self._keybox(box_room), box_room)
            if behind is None and room.keybox and box is not None:
                key = self._key(room, box[0])
                self._relation("in", key, box[0])
                box[1].objects.append(key)
                chained = chained or box[1].state == "locked"
            else:
                holder = behind if behind is not None else self._random_room(i, room)
                person = people.get(holder.door)
                if person is None or rng.random() < 0.5:
                    person = self._person(holder)
                    people.setdefault(holder.door, person)
                key = self._key(room, person)
                self._relation("holds", person, key)
                holder.objects.append(key)
                chained = chained or holder.state == "locked"
            done.setdefault(room.floor, []).append(room)

    def _may_hold(self, r: _Room, i: int, target: _Room) -> bool:
        """Whether room ``r`` may hold the key of ``target``, the locked door of rank ``i``."""
        return r is not target and (r.state != "locked" or self.rank[r.door] < i)

    def _random_room(self, i: int, target: _Room) -> _Room:
        """A random room of ``target``'s floor that may hold the key of rank ``i``."""
        rooms = self.floor_rooms[target.floor]
        for _ in range(64):
            r = rooms[self.rng.randrange(len(rooms))]
            if self._may_hold(r, i, target):
                return r
        return next(r for r in self.rooms if self._may_hold(r, i, target))

    def _key(self, room: _Room, holder: str) -> str:
        key = self._vertex(f"key-{room.door}", f"key of room {room.name}", self.pos[holder], "key")
        self._relation("opens", key, room.door)
        return key

    def _keybox(self, room: _Room) -> str:
        place = room.places[0]
        x, y, z = self.pos[place]
        box = self._vertex(
            f"keybox-{room.door}", f"key box in room {room.name}", (x + 0.5, y, z), "keybox"
        )
        self._relation("at", box, place)
        room.objects.append(box)
        return box

    def _person(self, room: _Room) -> str:
        self.people += 1
        n = self.people
        place = room.places[self.rng.randrange(len(room.places))]
        x, y, z = self.pos[place]
        label = f"{_NAMES[(n - 1) % len(_NAMES)]} (room {room.name})"
        person = self._vertex(f"p{n}", label, (x + 0.3, y + 0.3, z), "person")
        self._relation("at", person, place)
        room.objects.append(person)
        return person

    # -- the occupant's communication hierarchy ---------------------------------------------

    def communication(self, ground: AnnotatedGraph) -> Hierarchy:
        """The hierarchy ``occupant``: rooms, corridors and halls; wings and cores; floors."""
        rooms: dict[str, list[str]] = {}
        labels: dict[str, str] = {}
        types: dict[str, str] = {}
        wings: dict[str, list[str]] = {}
        floors: dict[str, list[str]] = {}
        for f in range(1, self.floors + 1):
            hall, core, floor = f"hall-f{f}", f"core-f{f}", f"floor-{f}"
            rooms[hall] = self.halls[f]
            labels[hall], types[hall] = f"Floor {f} / hall", "hall"
            wings[core] = [hall]
            labels[core], types[core] = f"Floor {f} / core", "core"
            floors[floor] = [core]
            labels[floor], types[floor] = f"Floor {f}", "floor"
            for w in range(self.wings):
                letter = _WINGS[w]
                wing = f"wing-f{f}{letter}"
                wings[wing] = []
                labels[wing], types[wing] = f"Floor {f} / Wing {letter}", "wing"
                floors[floor].append(wing)
                for c in self.corridors[(f, w)]:
                    rooms[c.id] = c.members
                    labels[c.id], types[c.id] = c.label, "corridor"
                    wings[wing].append(c.id)
                for r in self.wing_rooms.get((f, w), []):
                    rid = f"room-f{f}{letter}-{r.number}"
                    rooms[rid] = [r.door, *r.places, *r.objects]
                    labels[rid], types[rid] = f"Floor {f} / Wing {letter} / Room {r.number}", "room"
                    wings[wing].append(rid)
        a1 = Abstraction.from_grouping(
            ground, rooms, labels=labels, types=types, name="occupant/rooms"
        )
        a2 = Abstraction.from_grouping(
            a1.upper, wings, labels=labels, types=types, name="occupant/wings"
        )
        a3 = Abstraction.from_grouping(
            a2.upper, floors, labels=labels, types=types, name="occupant/floors"
        )
        return Hierarchy(
            "occupant",
            HierarchyKind.COMMUNICATION,
            [a1, a2, a3],
            owner="occupant",
            level_names=["ground", "rooms", "wings", "floors"],
        )
