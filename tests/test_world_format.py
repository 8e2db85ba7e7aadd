"""World files (multihier-world/1): loading, the format's defaults, errors, dumping, examples."""

from __future__ import annotations

import math
import re
import string
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multihier.errors import UnknownSymbolError, WorldFileError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, MultiAHGraph, Vertex
from multihier.world import (
    DomainRef,
    World,
    dump_world,
    example_path,
    list_examples,
    load_example,
    load_world,
    loads_world,
    save_world,
    yaml_lines,
)
from multihier.world.yaml_lines import NO_DOCUMENT, LineDict, LineList, parse

TINY = Path(__file__).parent / "tiny_world.yaml"

#: ``<file>:<line>: <element>: <problem>``
PROBLEM = re.compile(r"^(?P<file>[^:\n]+):(?P<line>[1-9]\d*): (?P<element>\S[^\n]*?): \S[^\n]*$")


# Strategies for values that world files hold (tricky strings included).
_IDS = st.text(string.ascii_letters + string.digits + "_.-", min_size=1, max_size=6)
_TEXT = st.sampled_from(["", "yes", "null", "1.5", "0o17", "a: b", "- x", "#", "Sam's", '"q"'])
_TEXTS = _TEXT | st.text(max_size=12)
_SCALARS = (
    st.none() | st.booleans() | st.integers(-(10**20), 10**20) | _TEXTS | st.floats(allow_nan=False)
)
_VALUES = st.recursive(
    _SCALARS,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(_IDS, inner, max_size=3),
    max_leaves=6,
)
_ANNOTATIONS = st.dictionaries(_IDS, _VALUES, max_size=3)
_COORD = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


def problems_of(text: str, source: str = "w.yaml") -> tuple[str, ...]:
    """The problems that loading ``text`` reports (the test fails if it loads)."""
    with pytest.raises(WorldFileError) as info:
        loads_world(text, source)
    return info.value.problems


def world_text(vertices: str, edges: str = "", rest: str = "", robot: str = "a") -> str:
    """A world file with the given vertices, edges and further top-level text."""
    return (
        "format: multihier-world/1\nname: w\n"
        f"initial: {{robot: {robot}}}\n"
        f"vertices:\n{vertices}" + (f"edges:\n{edges}" if edges else "") + rest
    )


def test_the_example_of_the_format_reference_loads_as_it_says() -> None:
    doc = (Path(__file__).parent.parent / "docs" / "world-format.md").read_text()
    example = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    w = loads_world(example, "world-format.md")
    assert (len(w.model.ground), len(w.model.ground.edges)) == (7, 11)
    l1 = w.model.hierarchy("planning").levels[1]
    assert [v.type for v in l1.vertices.values()] == ["place", "region", "region"]
    assert set(l1.edges) == {"nav:a1>a2", "nav:a2>a1", "nav:a2>a3", "nav:a3>a2", "opens:a3>a2"}
    assert w.model.ground.edges["door->room"].weight == 3.0
    assert set(w.model.ground.edges) >= {"d-out", "d-out~", "at:ann->room", "opens:key->door"}


# -- loading: the tiny fixture world ---------------------------------------------------------


def test_tiny_world_loads_with_its_context() -> None:
    w = load_world(TINY)
    assert w.name == "tiny"
    assert w.description.startswith("A corridor")
    assert w.domain == "indoor"
    assert w.robot == "c1"
    assert w.facts == ("(free robot)",)
    assert w.source == TINY
    assert w.model.check() == []


def test_tiny_world_ground_vertices_keep_order_types_labels_positions_annotations() -> None:
    g = load_world(TINY).model.ground
    assert list(g.vertices) == ["c1", "c2", "c3", "door", "room", "ann", "key"]
    assert g.vertices["c1"].type == "place"
    assert g.vertices["door"].type == "door"
    assert g.vertices["door"].annotations == {"state": "locked"}
    assert g.vertices["room"].annotations == {"area": 12.5, "colours": ["white", "blue"]}
    assert g.vertices["c3"].label == "East end"
    assert g.vertices["c2"].label is None
    assert g.vertices["c2"].position == (3.0, 4.0)
    assert g.vertices["ann"].position is None


def test_edge_ids_follow_the_format() -> None:
    edges = load_world(TINY).model.ground.edges
    assert set(edges) == {
        "c1->c2",
        "c2->c1",
        "c2->c3",
        "c3->c2",
        "d-out",
        "d-out~",
        "door->room",
        "room->door",
        "at:ann->room",
        "holds-key",
        "opens:key->door",
    }
    assert (edges["d-out~"].ini, edges["d-out~"].ter) == ("door", "c3")
    assert edges["at:ann->room"].type == "at"
    assert edges["room->door"].label == "way out"
    assert edges["room->door"].annotations == {"slow": True}


def test_edge_weights_default_to_distance_else_one() -> None:
    edges = load_world(TINY).model.ground.edges
    assert edges["c1->c2"].weight == 5.0  # (0,0)-(3,4)
    assert edges["c2->c3"].weight == 2.5  # explicit, both directions of a between
    assert edges["c3->c2"].weight == 2.5
    assert edges["holds-key"].weight == 0.0
    w = loads_world(world_text("  - {id: a}\n  - {id: b, at: [1, 1]}\n", "  - {between: [a, b]}\n"))
    assert w.model.ground.edges["a->b"].weight == 1.0


def test_distance_uses_the_coordinates_both_ends_have() -> None:
    w = loads_world(
        world_text(
            "  - {id: a, at: [0, 0, 7]}\n  - {id: b, at: [3, 4]}\n", "  - {from: a, to: b}\n"
        )
    )
    assert w.model.ground.edges["a->b"].weight == 5.0


def test_hierarchies_are_built_with_levels_labels_types_and_owner() -> None:
    model = load_world(TINY).model
    planning = model.hierarchy("planning")
    assert planning.kind.value == "planning"
    assert planning.level_names == ("ground", "L1", "L2")
    assert planning.abstractions[0].upper.name == "planning/L1"
    assert planning.ground_vertices("a3") == {"room", "ann", "key"}
    assert planning.levels[1].vertices["a1"].type == "place"  # the members' common type
    assert planning.levels[1].vertices["a2"].type == "region"  # place and door
    ann = model.hierarchy("ann")
    assert ann.owner == "Ann"
    assert ann.level_names == ("ground", "places")
    assert ann.label("room") == "my room"  # ground label
    assert ann.label("corridor") == "the corridor"
    assert ann.levels[1].vertices["corridor"].type == "corridor"  # explicit type
    assert ann.levels[1].vertices["my-room"].annotations == {"floor": 1}


def test_superedges_are_derived_not_written() -> None:
    planning = load_world(TINY).model.hierarchy("planning")
    l1 = planning.levels[1]
    assert set(l1.edges) == {"nav:a1>a2", "nav:a2>a1", "nav:a2>a3", "nav:a3>a2", "opens:a3>a2"}
    assert l1.edges["nav:a2>a3"].weight == 3.0  # the least weight of its subedges
    assert planning.abstractions[0].is_complete()
    assert planning.abstractions[0].is_covered()


def test_level_names_default_to_l_and_index() -> None:
    text = world_text(
        "  - {id: a}\n  - {id: b}\n",
        "  - {between: [a, b]}\n",
        "hierarchies:\n  - name: h\n    kind: planning\n    levels:\n"
        "      - groups: [{id: x, members: [a, b]}]\n",
    )
    assert loads_world(text).model.hierarchy("h").level_names == ("ground", "L1")


def test_a_hierarchy_may_have_no_level() -> None:
    text = world_text(
        "  - {id: a}\n",
        rest="hierarchies:\n  - {name: sam, kind: communication, owner: Sam,"
        " ground_labels: {a: my desk}}\n",
    )
    sam = loads_world(text).model.hierarchy("sam")
    assert sam.height == 0
    assert sam.label("a") == "my desk"


def test_domain_defaults_to_indoor_and_file_paths_are_joined_to_the_world_folder(
    tmp_path: Path,
) -> None:
    assert loads_world(world_text("  - {id: a}\n")).domain == "indoor"
    text = world_text("  - {id: a}\n", rest="domain: {pddl: d/domain.pddl, mapping: gamma.yaml}\n")
    assert loads_world(text).domain == DomainRef(Path("d/domain.pddl"), Path("gamma.yaml"))
    f = tmp_path / "w.yaml"
    f.write_text(text)
    assert load_world(f).domain == DomainRef(tmp_path / "d/domain.pddl", tmp_path / "gamma.yaml")
    only = world_text("  - {id: a}\n", rest="domain: {pddl: /abs/domain.pddl}\n")
    f.write_text(only)
    assert load_world(f).domain == DomainRef(Path("/abs/domain.pddl"), None)


def test_yaml_anchors_and_merge_keys_work() -> None:
    text = world_text(
        "  - &room {id: a, type: room, annotations: {floor: 2}}\n  - <<: *room\n    id: b\n",
        "  - {between: [a, b]}\n",
    )
    b = loads_world(text).model.ground.vertices["b"]
    assert (b.type, b.annotations) == ("room", {"floor": 2})


# -- the line-keeping YAML reader -------------------------------------------------------------

_YAML_KEYS = st.text(max_size=5) | st.integers() | st.booleans() | st.none()
_YAML_SCALARS = _SCALARS | st.sampled_from(
    ["1e5", "1.5e3", "1.5e+3", "010", "0x1F", "1_000", ".inf", "-.nan", "~", "2008-07-01", "1:30"]
)
_YAML_DATA = st.recursive(
    _YAML_SCALARS,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(_YAML_KEYS, inner, max_size=3),
    max_leaves=10,
)


def _same(a: Any, b: Any) -> bool:
    """Equal, with NaN equal to NaN and dict subclasses equal to dicts."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


@settings(max_examples=200, deadline=None)
@given(_YAML_DATA, st.sampled_from([None, True, False]))
def test_the_reader_reads_what_safe_load_reads(data: Any, flow: bool | None) -> None:

    text = yaml.safe_dump(data, default_flow_style=flow, allow_unicode=True)
    for candidate in (text, text.replace("'", "")):  # unquoted: plain scalars resolved
        try:  # with the parser the reader uses: libyaml and PyYAML differ on odd input
            expected = yaml.load(candidate, Loader=yaml_lines._Loader)
        except yaml.YAMLError:
            continue
        value, found = parse(candidate)
        if value is NO_DOCUMENT:
            value = None
        if found:  # a collection as a mapping key: refused here, allowed by PyYAML
            assert all(p.message == "a mapping key must be a scalar" for p in found)
            continue
        assert _same(value, expected), (candidate, value, expected)


def test_the_reader_keeps_lines_anchors_and_merges() -> None:
    text = (
        "a: 1\n"  # 1
        "b:\n"  # 2
        "  - x\n"  # 3
        "  - {k: 1, l: [2,\n      3]}\n"  # 4, 5
        "base: &base {p: 1, q: 2}\n"  # 6
        "c:\n"  # 7
        "  <<: *base\n"  # 8
        "  q: 3\n"  # 9
        "a: 2\n"  # 10: a duplicate key
    )
    value, found = parse(text)
    assert found == []
    assert isinstance(value, LineDict)
    assert value == {"a": 2, "b": ["x", {"k": 1, "l": [2, 3]}], "base": {"p": 1, "q": 2},
                     "c": {"p": 1, "q": 3}}  # fmt: skip
    assert (value.line, value.line_of("b"), value.line_of("c")) == (1, 2, 7)
    assert value.duplicates == (("a", 10),)
    b = value["b"]
    assert isinstance(b, LineList)
    assert (b.line, b.line_of(0), b.line_of(1)) == (3, 3, 4)
    assert b[1]["l"].line_of(1) == 5
    assert value["c"].line_of("q") == 9
    assert value["c"].line_of("p") == 6


def test_the_pure_python_parser_gives_the_same_results(monkeypatch: pytest.MonkeyPatch) -> None:
    with_libyaml = load_world(TINY)
    bad = Path(__file__).parent / "malformed" / "many-errors.yaml"
    with pytest.raises(WorldFileError) as fast:
        load_world(bad)
    monkeypatch.setattr(yaml_lines, "_Loader", yaml.SafeLoader)
    assert load_world(TINY) == with_libyaml
    with pytest.raises(WorldFileError) as slow:
        load_world(bad)
    assert slow.value.problems == fast.value.problems


# -- errors ----------------------------------------------------------------------------------


def test_every_problem_has_the_one_line_format() -> None:
    text = world_text(
        "  - {id: a}\n  - {id: a}\n  - {id: b, at: [1]}\n",
        "  - {from: a, to: zz}\n",
        "hierarchies: [{name: h, kind: maybe}]\nextra: 1\n",
        robot="q",
    )
    found = problems_of(text)
    assert len(found) >= 5
    for problem in found:
        assert PROBLEM.match(problem), problem
        assert problem.startswith("w.yaml:")
        assert "\n" not in problem


def test_several_independent_problems_are_all_reported() -> None:
    text = world_text(
        "  - {id: a, at: [0, 0]}\n"  # line 5
        "  - {id: b, label: [x]}\n"  # 6: a list label
        "  - {id: c}\n",
        "  - {between: [a, c]}\n"  # 9
        "  - {from: a, to: zz}\n"  # 10: unknown vertex
        "  - {from: c, to: b, weight: '5'}\n",  # 11: a string weight
        "hierarchies:\n"  # 12
        "  - name: p\n"
        "    kind: planning\n"
        "    levels:\n"
        "      - groups:\n"  # 16
        "          - {id: g1, members: [a, b]}\n"
        "          - {id: g2, members: [b]}\n"  # 18: b in two groups, c in none
        "  - {name: e, kind: communication}\n",  # 19: no owner
        robot="nowhere",  # line 3
    )
    found = problems_of(text)
    expected = [
        ("w.yaml:3:", "initial.robot: unknown vertex 'nowhere'"),
        ("w.yaml:6:", "vertex 'b': label must be a string, got a list"),
        ("w.yaml:10:", "edge 'a->zz': unknown vertex 'zz'"),
        ("w.yaml:11:", "edge 'c->b': weight must be a number, got a string '5'"),
        ("w.yaml:16:", "1 symbol(s) of level 'ground' in no group: 'c'"),
        ("w.yaml:18:", "symbol 'b' is in two groups of this level: 'g1' (line 17) and 'g2'"),
        ("w.yaml:19:", "hierarchy 'e': a communication hierarchy needs an owner"),
    ]
    for where, fragment in expected:
        assert any(p.startswith(where) and fragment in p for p in found), (fragment, found)
    assert len(found) == len(expected)


def test_problems_are_ordered_by_line() -> None:
    text = world_text("  - {id: a}\n", "  - {from: a, to: x}\n  - {from: a, to: y}\n", robot="r")
    lines = [int(p.split(":")[1]) for p in problems_of(text)]
    assert lines == sorted(lines)
    assert len(lines) == 3


def test_a_disconnected_level_points_at_the_level() -> None:
    # A grouping of a connected level is connected: only a disconnected ground gives
    # disconnected levels above it. Here c hangs on by an "in" edge only, then by nothing.
    text = world_text(
        "  - {id: a}\n  - {id: b}\n  - {id: c}\n",
        "  - {between: [a, b]}\n  - {from: c, to: b, type: in}\n",
        "hierarchies:\n  - name: p\n    kind: planning\n    levels:\n"
        "      - name: top\n"
        "        groups: [{id: x, members: [a]}, {id: y, members: [b]}, {id: z, members: [c]}]\n"
        "  - name: q\n    kind: planning\n    levels:\n"
        "      - name: L1\n        groups: [{id: x, members: [a, b, c]}]\n",
    )
    assert loads_world(text).model.check() == []
    found = problems_of(text.replace("  - {from: c, to: b, type: in}\n", ""))
    assert found == (
        "w.yaml:4: ground level: level 0 is not connected: c cannot be reached from 'a'",
        "w.yaml:14: hierarchy 'p' level 'top': level 1 is not connected: z cannot be reached "
        "from 'x'",
    )


def test_suggestions_for_misspelt_keys_and_ids() -> None:
    text = world_text("  - {id: hall, lable: x}\n", "  - {from: hall, to: hal}\n", robot="hall")
    found = "\n".join(problems_of(text))
    assert "unknown key 'lable' (did you mean 'label'?)" in found
    assert "unknown vertex 'hal' (did you mean 'hall'?)" in found


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("", "w.yaml:1: world file: is empty"),
        ("# nothing\n", "w.yaml:1: world file: is empty"),
        ("- 1\n- 2\n", "w.yaml:1: world: a world file must hold a mapping, got a list"),
        ("just text\n", "w.yaml:1: world: a world file must hold a mapping, got a string"),
        ("a: [1, 2\nb: 3\n", "w.yaml:2: YAML: "),
        ("a: 1\n---\nb: 2\n", "w.yaml:2: YAML: expected a single document"),
        ("a: *nowhere\n", "w.yaml:1: YAML: found undefined alias 'nowhere'"),
        ("a: !!python/object:os.system x\n", "w.yaml:1: YAML: "),
        ("a: !!set {x, y}\n", "w.yaml:1: YAML: the tag 'tag:yaml.org,2002:set' is not supported"),
        ("a: !!int nope\n", "w.yaml:1: YAML: cannot read 'nope'"),
        ("\x00", "w.yaml:1: YAML: "),
    ],
)
def test_bad_yaml_is_a_world_file_error(text: str, fragment: str) -> None:
    found = problems_of(text)
    assert any(p.startswith(fragment) for p in found), found


def test_missing_file_directory_and_bad_bytes(tmp_path: Path) -> None:
    with pytest.raises(WorldFileError, match=r"nope\.yaml:1: world file: cannot read"):
        load_world(tmp_path / "nope.yaml")
    with pytest.raises(WorldFileError, match="is a directory"):
        load_world(tmp_path)
    f = tmp_path / "latin1.yaml"
    f.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(WorldFileError, match=r"latin1\.yaml:1: world file: not UTF-8"):
        load_world(f)
    f.write_bytes(b"")
    with pytest.raises(WorldFileError, match="is empty"):
        load_world(f)


def test_numbers_too_large_for_a_float_are_refused_not_crashed() -> None:
    big = "1" + "0" * 400
    vertices = f"  - {{id: a, at: [{big}, 0]}}\n  - {{id: b}}\n"
    found = problems_of(world_text(vertices, f"  - {{from: a, to: b, weight: {big}}}\n"))
    assert any("vertex 'a': at must hold finite numbers" in p for p in found), found
    assert any("edge 'a->b': weight must be a finite number >= 0" in p for p in found), found


def test_a_path_with_a_nul_character_is_a_world_file_error() -> None:
    with pytest.raises(WorldFileError, match="cannot read"):
        load_world("bad\x00name.yaml")


def test_deeply_nested_annotations_are_refused_not_crashed() -> None:
    deep = "[" * 300 + "]" * 300
    found = problems_of(world_text(f"  - {{id: a, annotations: {{k: {deep}}}}}\n"))
    assert any("annotations must not nest deeper than" in p for p in found), found


def test_annotations_that_contain_themselves_are_refused() -> None:
    found = problems_of(world_text("  - {id: a, annotations: &x {k: *x}}\n"))
    assert any("vertex 'a': annotations must not contain themselves" in p for p in found)


_VALID = TINY.read_text()


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.data(),
    st.lists(
        st.sampled_from(
            [
                "",
                "x",
                "-",
                ":",
                "[",
                "]",
                "{",
                "}",
                ",",
                "#",
                "&a",
                "*a",
                "!!int",
                "\n",
                "  ",
                "null",
                "1e999",
                "-3",
                "'",
                '"',
                "<<: ",
                "? ",
                "|",
                "\t",
                "\x85",
                "zz",
                "a1",
            ]
        ),
        min_size=1,
        max_size=6,
    ),
)
def test_any_mangled_world_loads_or_raises_world_file_error(
    data: st.DataObject, pieces: list[str]
) -> None:
    """Whatever the text, loading gives a World or a WorldFileError, never another error."""
    text = _VALID
    for piece in pieces:
        at = data.draw(st.integers(0, len(text)))
        cut = data.draw(st.integers(0, 3))
        text = text[:at] + piece + text[at + cut :]
    try:
        world: World | None = loads_world(text, "m.yaml")
        found: tuple[str, ...] = ()
    except WorldFileError as e:
        world, found = None, e.problems
    assert world is not None or found
    for problem in found:
        assert problem.startswith("m.yaml:"), problem
        assert "\n" not in problem


_WEIRD = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.sampled_from([10**400, -(10**400), "", "12", "a->b"])
    | st.floats()
    | st.text(max_size=4)
    | st.lists(st.integers() | st.just(10**400), max_size=3)
    | st.dictionaries(st.text(max_size=3), st.integers(), max_size=2)
)


def _paths(value: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value inside nested dicts and lists."""
    out = [path]
    if isinstance(value, dict):
        for k, v in value.items():
            out += _paths(v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out += _paths(v, (*path, i))
    return out


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_any_value_in_the_wrong_place_gives_world_file_errors(data: st.DataObject) -> None:
    """Values of every kind in every place: a World or a WorldFileError, never another error."""
    doc = yaml.safe_load(_VALID)
    for _ in range(data.draw(st.integers(1, 4))):
        path = data.draw(st.sampled_from(_paths(doc)[1:]))
        parent = doc
        for step in path[:-1]:
            parent = parent[step]
        if data.draw(st.booleans()) and isinstance(parent, dict):
            del parent[path[-1]]
        else:
            parent[path[-1]] = data.draw(_WEIRD)
    try:
        world: World | None = loads_world(yaml.safe_dump(doc), "m.yaml")
        found: tuple[str, ...] = ()
    except WorldFileError as e:
        world, found = None, e.problems
    assert world is not None or found
    assert all(PROBLEM.match(p) for p in found), found


# -- dumping ---------------------------------------------------------------------------------


def test_dump_collapses_mirrored_pairs_and_omits_defaults() -> None:
    text = dump_world(load_world(TINY))
    assert "  - {between: [c1, c2]}\n" in text
    assert "  - {between: [c2, c3], weight: 2.5}\n" in text
    assert "  - {id: d-out, between: [c3, door]}\n" in text
    assert "  - {from: door, to: room}\n" in text  # its reverse differs: no between
    assert '  - {from: room, to: door, label: "way out", annotations: {slow: true}}\n' in text
    assert "  - {from: ann, to: room, type: at, weight: 0.0}\n" in text
    assert "type: place" not in text
    assert "type: nav" not in text
    assert "nav:a1>a2" not in text  # superedges are derived, never written
    assert "- {id: c2, at: [3.0, 4.0]}\n" in text


def test_dump_keeps_vertex_order_and_member_order() -> None:
    w = load_world(TINY)
    back = loads_world(dump_world(w))
    assert list(back.model.ground.vertices) == list(w.model.ground.vertices)
    assert "members: [room, ann, key]" in dump_world(w)


def test_round_trip_of_the_tiny_world_and_the_examples() -> None:
    for w in [load_world(TINY), *(load_example(n) for n in list_examples())]:
        text = dump_world(w)
        back = loads_world(text)
        assert back == w
        assert dump_world(back) == text


def test_world_equality_is_content_equality() -> None:
    a, b = load_world(TINY), loads_world(TINY.read_text())
    assert a == b
    assert a.source != b.source
    renamed = loads_world(TINY.read_text().replace('label: "East end"', 'label: "East"'))
    assert renamed != a
    relabelled = loads_world(TINY.read_text().replace('"my room"}', '"our room"}'))
    assert relabelled != a


def test_save_world_writes_a_file_that_loads_equal(tmp_path: Path) -> None:
    w = load_world(TINY)
    out = tmp_path / "sub" / "saved.yaml"
    out.parent.mkdir()
    save_world(w, out)
    assert load_world(out) == w
    with pytest.raises(WorldFileError, match="cannot write"):
        save_world(w, tmp_path / "missing-folder" / "x.yaml")


def test_save_world_keeps_domain_files_reachable(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    text = world_text("  - {id: a}\n", rest="domain: {pddl: dom.pddl, mapping: map.yaml}\n")
    (tmp_path / "a" / "w.yaml").write_text(text)
    w = load_world(tmp_path / "a" / "w.yaml")
    save_world(w, tmp_path / "b" / "w.yaml")
    assert 'pddl: "../a/dom.pddl"' in (tmp_path / "b" / "w.yaml").read_text()
    moved = load_world(tmp_path / "b" / "w.yaml")
    assert isinstance(moved.domain, DomainRef)
    assert moved.domain.pddl.resolve() == (tmp_path / "a" / "dom.pddl").resolve()
    assert moved.domain.mapping is not None
    assert moved.domain.mapping.resolve() == (tmp_path / "a" / "map.yaml").resolve()


def test_dump_of_an_unwritable_annotation_is_a_world_file_error() -> None:
    ground = AnnotatedGraph([Vertex("a", annotations={"k": object()})])
    w = World("w", "", MultiAHGraph(ground), "indoor", "a")
    with pytest.raises(WorldFileError, match="YAML cannot write"):
        dump_world(w)


# -- random worlds round-trip ----------------------------------------------------------------


@st.composite
def _vertices(draw: st.DrawFn, n: int) -> list[Vertex]:
    out = []
    for i in range(n):
        position = draw(st.none() | st.tuples(_COORD, _COORD) | st.tuples(_COORD, _COORD, _COORD))
        out.append(
            Vertex(
                f"v{i}",
                draw(st.sampled_from(["place", "door", "key", "x y"])),
                draw(st.none() | _TEXTS),
                draw(st.just({}) | _ANNOTATIONS),
                position,
            )
        )
    return out


def _default_weight(a: Vertex, b: Vertex) -> float:
    if a.position is None or b.position is None:
        return 1.0
    n = min(len(a.position), len(b.position))
    return math.dist(a.position[:n], b.position[:n])


@st.composite
def _edges(draw: st.DrawFn, vertices: list[Vertex]) -> list[Edge]:
    n = len(vertices)
    ends = [(draw(st.integers(0, k - 1)), k) for k in range(1, n)]  # a spanning tree
    if n >= 2:
        for _ in range(draw(st.integers(0, 6))):
            i = draw(st.integers(0, n - 1))
            j = draw(st.integers(0, n - 2))
            ends.append((i, j if j < i else j + 1))
    edges: list[Edge] = []
    used: set[str] = set()
    for k, (i, j) in enumerate(ends):
        a, b = vertices[i], vertices[j]
        etype = draw(st.sampled_from(["nav", "nav", "in"]))
        default = a.id + "->" + b.id if etype == "nav" else f"{etype}:{a.id}->{b.id}"
        eid = draw(st.sampled_from([default, f"e{k}", default]))
        if eid in used:
            eid = f"e{k}"
        weight = draw(st.just(_default_weight(a, b)) | st.floats(0, 100))
        label = draw(st.none() | _TEXT)
        annotations = draw(st.just({}) | _ANNOTATIONS)
        edge = Edge(eid, a.id, b.id, etype, weight, label, annotations)
        edges.append(edge)
        used.add(eid)
        if draw(st.booleans()):  # the mirrored edge, as a between entry would make it
            back = f"{b.id}->{a.id}" if etype == "nav" else f"{etype}:{b.id}->{a.id}"
            if eid == f"e{k}":
                back = eid + "~"
            if back not in used:
                edges.append(Edge(back, b.id, a.id, etype, weight, label, annotations))
                used.add(back)
    return edges


@st.composite
def _hierarchy(draw: st.DrawFn, ground: AnnotatedGraph, index: int) -> Hierarchy:
    abstractions: list[Abstraction] = []
    below = ground
    names = ["ground"]
    for level in range(1, draw(st.integers(0, 3)) + 1):
        symbols = list(below.vertices)
        k = draw(st.integers(1, len(symbols)))
        owners = [draw(st.integers(0, k - 1)) for _ in symbols]
        used = sorted(set(owners))
        groups = {
            f"h{index}l{level}g{g}": [s for s, o in zip(symbols, owners, strict=True) if o == g]
            for g in used
        }
        a = Abstraction.from_grouping(
            below,
            groups,
            labels={g: draw(_TEXTS) for g in groups if draw(st.booleans())},
            types={
                g: draw(st.sampled_from(["region", "room"])) for g in groups if draw(st.booleans())
            },
            annotations={g: draw(_ANNOTATIONS) for g in groups if draw(st.booleans())},
            name=f"h{index}/L{level}",
        )
        abstractions.append(a)
        names.append(draw(st.sampled_from([f"L{level}", f"level-{level}"])))
        below = a.upper
    kind = draw(st.sampled_from(["planning", "communication"]))
    owner = draw(_IDS) if kind == "communication" else None
    labels = {v: draw(_TEXTS) for v in ground.vertices if draw(st.booleans())}
    return Hierarchy(
        f"h{index}",
        kind,
        abstractions,
        ground=ground,
        owner=owner,
        level_names=names,
        ground_labels=labels,
    )


@st.composite
def worlds(draw: st.DrawFn) -> World:
    """A random small world that a file can hold: connected, every level a partition."""
    vertices = draw(_vertices(draw(st.integers(1, 7))))
    ground = AnnotatedGraph(vertices, draw(_edges(vertices)), name="ground")
    hierarchies = [draw(_hierarchy(ground, i)) for i in range(draw(st.integers(0, 2)))]
    domains: list[str | DomainRef] = [
        "indoor",
        DomainRef(Path("d.pddl")),
        DomainRef(Path("a/d.pddl"), Path("m.yaml")),
    ]
    domain = draw(st.sampled_from(domains))
    return World(
        name=draw(_IDS),
        description=draw(st.just("") | _TEXTS),
        model=MultiAHGraph(ground, hierarchies),
        domain=domain,
        robot=draw(st.sampled_from(list(ground.vertices))),
        facts=tuple(draw(st.lists(st.sampled_from(["(open d1)", "(holding key4)"]), max_size=2))),
    )


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_random_worlds_round_trip(world: World) -> None:
    assert world.model.check() == []
    text = dump_world(world)
    back = loads_world(text)
    ground, again = world.model.ground, back.model.ground
    assert list(again.vertices.values()) == list(ground.vertices.values())
    assert dict(again.edges) == dict(ground.edges)
    for name, h in world.model.hierarchies.items():
        other = back.model.hierarchy(name)
        assert other.levels == h.levels
        assert (other.kind, other.owner, other.level_names) == (h.kind, h.owner, h.level_names)
        assert dict(other.ground_labels) == dict(h.ground_labels)
        assert other.abstractions == h.abstractions
    assert (back.robot, back.facts, back.domain) == (world.robot, world.facts, world.domain)
    assert back == world
    assert dump_world(back) == text


# -- shipped examples ------------------------------------------------------------------------


def test_examples_are_listed_found_and_loaded() -> None:
    names = list_examples()
    assert names == sorted(names)
    assert {"office", "wheelchair"} <= set(names)
    for name in names:
        path = example_path(name)
        assert path.is_file()
        assert path.name == f"{name}.yaml"
        w = load_example(name)
        assert w.name == name
        assert w.source == path
        assert w.model.check() == []


def test_an_unknown_example_suggests_close_names() -> None:
    with pytest.raises(UnknownSymbolError) as info:
        load_example("ofice")
    assert info.value.suggestions[0] == "office"
    assert "did you mean 'office'" in str(info.value)


# -- a large world ---------------------------------------------------------------------------


def big_world_text(n: int) -> str:
    """A world of ``n`` places on a comb (rows joined at their west end), with three levels."""
    side = max(2, math.isqrt(n))
    out = ["format: multihier-world/1", "name: big", "initial: {robot: v0}", "vertices:"]
    out += [f"  - {{id: v{i}, at: [{i % side * 1.5}, {i // side * 1.5}]}}" for i in range(n)]
    out.append("edges:")
    out += [f"  - {{between: [v{i}, v{i + 1}]}}" for i in range(n - 1) if (i + 1) % side]
    out += [f"  - {{between: [v{i}, v{i + side}]}}" for i in range(0, n - side, side)]
    blocks: dict[str, list[str]] = {}
    for i in range(n):
        blocks.setdefault(f"a{i % side // 10}_{i // side // 10}", []).append(f"v{i}")
    regions: dict[str, list[str]] = {}
    for block in blocks:
        x, y = (int(c) for c in block[1:].split("_"))
        regions.setdefault(f"b{x // 10}_{y // 10}", []).append(block)
    out += ["hierarchies:", "  - name: planning", "    kind: planning", "    levels:"]
    for name, groups in (("L1", blocks), ("L2", regions), ("L3", {"top": list(regions)})):
        out += [f"      - name: {name}", "        groups:"]
        out += [f"          - {{id: {g}, members: [{', '.join(m)}]}}" for g, m in groups.items()]
    return "\n".join(out) + "\n"


def test_a_generated_world_of_a_few_thousand_places_loads() -> None:
    w = loads_world(big_world_text(2500))
    assert len(w.model.ground) == 2500
    assert len(w.model.ground.edges) == 2 * 2499
    assert w.model.hierarchy("planning").height == 3


@pytest.mark.slow
def test_a_world_of_100k_vertices_and_200k_edges_loads() -> None:
    w = loads_world(big_world_text(100_000))
    assert len(w.model.ground) == 100_000
    assert len(w.model.ground.edges) == 199_998
    assert w.model.hierarchy("planning").levels[3].vertices.keys() == {"top"}
