"""Loading world files: read, parse, check, build the multi-AH-graph, check CVAGraph*.

Every problem of a file is collected before anything is raised, in four stages, each on what
the previous ones found sound: the YAML itself; the structure and types of every element; the
references between elements (edge ends, group members, the robot's vertex); and the model:
the ground graph, one :meth:`Abstraction.from_grouping` per hierarchy level, and
:meth:`MultiAHGraph.check` (every level connected, every abstraction complete and covered),
whose violations point at the line of the hierarchy level concerned. Bad input of any kind
raises :class:`WorldFileError` and nothing else.

>>> w = loads_world('''
... format: multihier-world/1
... name: tiny
... initial: {robot: a}
... vertices: [{id: a}, {id: b}]
... edges: [{between: [a, b]}]
... ''')
>>> sorted(w.model.ground.edges)
['a->b', 'b->a']
>>> loads_world("format: multihier-world/1\\nname: x\\nvertice: []\\n")
Traceback (most recent call last):
...
multihier.errors.WorldFileError: <string>:1: world: missing required key 'initial' (and 2 more)
"""

from __future__ import annotations

from pathlib import Path

from multihier.errors import MultihierError, WorldFileError
from multihier.model import Abstraction, AnnotatedGraph, Hierarchy, MultiAHGraph
from multihier.world.problems import Problems
from multihier.world.spec import HierarchySpec, WorldSpec
from multihier.world.validate import validate
from multihier.world.world import GROUND_LEVEL, World
from multihier.world.yaml_lines import NO_DOCUMENT, gc_paused, parse


def load_world(path: str | Path) -> World:
    """The world in the file at ``path``.

    Raises :class:`WorldFileError` with every problem found, one line each, when the file
    cannot be read or is no valid world file.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except (OSError, ValueError) as e:  # ValueError: a NUL character in the path
        reason = (e.strerror if isinstance(e, OSError) else None) or str(e)
        if path.is_dir():
            reason = "is a directory, not a world file"
        raise WorldFileError([f"{path}:1: world file: cannot read: {reason}"]) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise WorldFileError(
            [f"{path}:{line}: world file: not UTF-8 text (byte {e.start})"]
        ) from None
    return _load(text, str(path), path)


def loads_world(text: str, source: str = "<string>") -> World:
    """The world written in ``text``; ``source`` names it in error messages.

    Relative domain paths are kept as written. Raises :class:`WorldFileError` with every
    problem found, one line each.
    """
    return _load(text, source, None)


def _load(text: str, source: str, path: Path | None) -> World:
    problems = Problems(source)
    with gc_paused():
        doc, yaml_problems = parse(text)
        for yp in yaml_problems:
            problems.add(yp.line, "YAML", yp.message)
        if doc is NO_DOCUMENT:
            problems.add(1, "world file", "is empty (no YAML document)")
        if doc is NO_DOCUMENT or (yaml_problems and doc is None):
            raise WorldFileError(problems.lines())
        spec = validate(doc, problems, path.parent if path is not None else None)
        model = _build(spec, problems)
        if len(problems) or model is None:
            raise WorldFileError(problems.lines())
        return World(
            name=spec.name,
            description=spec.description,
            model=model,
            domain=spec.domain,
            robot=spec.robot,
            facts=spec.facts,
            source=path,
        )


def _build(spec: WorldSpec, problems: Problems) -> MultiAHGraph | None:
    """The multi-AH-graph of the sound parts of ``spec``; its CVAGraph* violations reported.

    Returns None when the ground level itself is unsound (nothing can be built on it).
    """
    if not spec.ground_ok:
        return None
    try:
        ground = AnnotatedGraph(spec.vertices, spec.edges, name=GROUND_LEVEL)
    except MultihierError as e:
        problems.add(spec.ground_line, "ground level", str(e))
        return None
    built: list[tuple[Hierarchy, HierarchySpec]] = []
    for h in spec.hierarchies:
        if not h.ok:
            continue
        hierarchy = _hierarchy(h, ground, problems)
        if hierarchy is not None:
            built.append((hierarchy, h))
    model = MultiAHGraph(ground, [hierarchy for hierarchy, _ in built])
    specs = {h.name: h for _, h in built}
    for v in model.check():
        if v.hierarchy is None:
            problems.add(spec.ground_line, "ground level", v.message)
            continue
        h = specs[v.hierarchy]
        level = h.levels[v.level - 1] if 0 < v.level <= len(h.levels) else None
        if level is None:
            problems.add(h.line, f"hierarchy {h.name!r}", v.message)
        else:
            problems.add(level.line, f"hierarchy {h.name!r} level {level.name!r}", v.message)
    return model


def _hierarchy(h: HierarchySpec, ground: AnnotatedGraph, problems: Problems) -> Hierarchy | None:
    """The hierarchy of ``h`` up to its last sound level (all of them when all are sound)."""
    abstractions: list[Abstraction] = []
    names = [GROUND_LEVEL]
    below = ground
    for level in h.levels:
        if not level.ok:
            break
        groups = {g.id: g.members for g in level.groups}
        try:
            a = Abstraction.from_grouping(
                below,
                groups,
                labels={g.id: g.label for g in level.groups if g.label is not None},
                types={g.id: g.type for g in level.groups if g.type is not None},
                annotations={g.id: g.annotations for g in level.groups if g.annotations},
                name=f"{h.name}/{level.name}",
            )
        except MultihierError as e:
            problems.add(level.line, f"hierarchy {h.name!r} level {level.name!r}", str(e))
            break
        abstractions.append(a)
        names.append(level.name)
        below = a.upper
    try:
        return Hierarchy(
            h.name,
            h.kind,
            abstractions,
            ground=ground,
            owner=h.owner,
            level_names=names,
            ground_labels=h.ground_labels,
        )
    except MultihierError as e:
        problems.add(h.line, f"hierarchy {h.name!r}", str(e))
        return None
