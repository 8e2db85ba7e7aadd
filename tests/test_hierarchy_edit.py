"""Building a communication hierarchy step by step (world/hierarchy_edit.py, Sec. II-C): ground
symbols created at places, relations, groups with carried symbols, ungroup, rename; and the
person's world built with their ground symbols (service/worldtext.py). A property test runs
random sequences of steps: every accepted step leaves a world in CVAGraph*, every refused one
leaves the spec as it was."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import event, given, settings
from hypothesis import strategies as st

from multihier.errors import HierarchyError, MultihierError, UnknownSymbolError
from multihier.service.errors import InvalidError
from multihier.service.worldtext import check_hierarchy, person_world_text
from multihier.world import World, example_path, loads_world
from multihier.world import hierarchy_edit as edit
from multihier.world.hierarchy_edit import CARRIED, CREATED_AT, SymbolExistsError
from strategies import PROPERTY

OFFICE_TEXT = example_path("office").read_text(encoding="utf-8")
OFFICE = loads_world(OFFICE_TEXT)
TINY_TEXT = (Path(__file__).parent / "tiny_world.yaml").read_text(encoding="utf-8")
TINY = loads_world(TINY_TEXT)


def empty(name: str = "mine") -> dict[str, Any]:
    return {"name": name, "kind": "communication", "owner": "ann", "levels": []}


def person_world(world_text: str, spec: dict[str, Any]) -> World:
    """The person's world of ``spec``, checked (raises InvalidError when refused)."""
    return loads_world(check_hierarchy(world_text, spec))


def groups_of(spec: dict[str, Any], level: int) -> dict[str, dict[str, Any]]:
    return {g["id"]: g for g in spec["levels"][level - 1]["groups"]}


def office_workplace() -> dict[str, Any]:
    """Ground: the door of my workplace at l1; L1: my workplace, the Hall, the rest carried;
    L2: the middle (workplace and Hall), the rest carried."""
    spec = edit.create_symbol(empty(), OFFICE, label="the door of my workplace", at="l1")
    spec = edit.group(
        spec, OFFICE, members=["l1", "l3", "l2", "the-door-of-my-workplace"], label="my workplace"
    )
    spec = edit.group(spec, OFFICE, level=0, members=["h1", "h2", "h3"], label="Hall")
    return edit.group(spec, OFFICE, level="L1", members=["my-workplace", "hall"], label="Middle")


# -- creating ground symbols ----------------------------------------------------------------------


def test_a_created_symbol_takes_the_place_its_position_and_nav_both_ways() -> None:
    spec = empty()
    out = edit.create_symbol(spec, OFFICE, label="the door of my workplace", at="l1")
    assert spec == empty()  # the spec given is not changed
    (vertex,) = edit.personal_vertices(out)
    assert vertex["id"] == "the-door-of-my-workplace"
    assert vertex["annotations"] == {CREATED_AT: "l1"}
    world = person_world(OFFICE_TEXT, out)
    ground = world.model.ground
    new = ground.vertices["the-door-of-my-workplace"]
    assert new.label == "the door of my workplace"
    assert new.position == ground.vertices["l1"].position
    there = [(e.ini, e.ter, e.type, e.weight) for e in ground.edges.values()]
    assert ("l1", new.id, "nav", 0.0) in there
    assert (new.id, "l1", "nav", 0.0) in there
    assert world.model.check() == []
    assert len(ground) == len(OFFICE.model.ground) + 1


def test_a_created_symbol_joins_every_planning_level_of_its_place() -> None:
    out = edit.create_symbol(empty(), OFFICE, label="my corner", at="wc3", symbol="corner")
    planning = person_world(OFFICE_TEXT, out).model.hierarchy("planning")
    for level in range(1, planning.height + 1):
        assert planning.supervertex("corner", level) == planning.supervertex("wc3", level)
    assert OFFICE.model.hierarchy("planning").supervertex("wc3", 1) == "a8"
    assert planning.subvertices("a8") == {"wc3", "wc4", "wc5", "corner"}


def test_a_created_symbol_joins_the_persons_group_of_its_place() -> None:
    spec = office_workplace()
    out = edit.create_symbol(spec, OFFICE, label="my chair", at="l3")
    assert "my-chair" in groups_of(out, 1)["my-workplace"]["members"]
    mine = person_world(OFFICE_TEXT, out).model.hierarchy("mine")
    assert mine.supervertex("my-chair", 2) == "middle"


def test_a_symbol_may_be_created_at_a_personal_symbol() -> None:
    spec = edit.create_symbol(empty(), OFFICE, label="a", at="r2", symbol="p1")
    spec = edit.create_symbol(spec, OFFICE, label="b", at="p1", symbol="p2")
    planning = person_world(OFFICE_TEXT, spec).model.hierarchy("planning")
    assert planning.supervertex("p2", 1) == planning.supervertex("r2", 1) == "a7"


def test_creating_refuses_a_taken_id_an_unknown_place_and_a_non_place() -> None:
    spec = edit.create_symbol(empty(), TINY, label="mine", at="c2", symbol="m")
    for taken in ("c1", "a1", "b1", "m"):  # a ground vertex, planning groups, a personal one
        with pytest.raises(SymbolExistsError, match=repr(taken)):
            edit.create_symbol(spec, TINY, label="x", at="c1", symbol=taken)
    with pytest.raises(UnknownSymbolError, match="'c11'") as error:
        edit.create_symbol(spec, TINY, label="x", at="c11")
    assert "c1" in error.value.suggestions
    with pytest.raises(HierarchyError, match="'ann' is a person, not a place"):
        edit.create_symbol(spec, TINY, label="x", at="ann")
    with pytest.raises(HierarchyError, match="'person' is no type of place"):
        edit.create_symbol(spec, TINY, label="x", at="c1", vertex_type="person")
    with pytest.raises(HierarchyError, match="not made of letters"):
        edit.create_symbol(spec, TINY, label="x", at="c1", symbol="a b")
    with pytest.raises(HierarchyError, match="blank"):
        edit.create_symbol(spec, TINY, label="  ", at="c1")


def test_a_created_door_is_a_type_the_world_navigates_to() -> None:
    assert edit.place_types(empty(), TINY) == {"place", "door"}
    assert edit.place_types(empty(), OFFICE) == {"place"}
    out = edit.create_symbol(empty(), TINY, label="my door", at="door", vertex_type="door")
    assert person_world(TINY_TEXT, out).model.ground.vertices["my-door"].type == "door"


def test_ids_made_from_labels_are_fresh() -> None:
    spec = edit.create_symbol(empty(), OFFICE, label="Sam's Spot", at="l3")
    spec = edit.create_symbol(spec, OFFICE, label="Sam's Spot", at="l2")
    assert [v["id"] for v in edit.personal_vertices(spec)] == ["sams-spot", "sams-spot-2"]
    spec = edit.create_symbol(spec, OFFICE, label="h1", at="l2")
    assert edit.personal_vertices(spec)[-1]["id"] == "h1-2"


# -- relations ----------------------------------------------------------------------------------


def test_relating_a_personal_symbol_adds_nav_both_ways() -> None:
    spec = edit.create_symbol(empty(), OFFICE, label="shortcut", at="r1", symbol="s")
    out = edit.relate(spec, OFFICE, ini="s", ter="r2")
    ground = person_world(OFFICE_TEXT, out).model.ground
    pairs = {(e.ini, e.ter) for e in ground.edges.values() if e.type == "nav"}
    assert {("s", "r2"), ("r2", "s")} <= pairs
    with pytest.raises(SymbolExistsError, match="already"):
        edit.relate(out, OFFICE, ini="r2", ter="s")
    with pytest.raises(SymbolExistsError):
        edit.relate(spec, OFFICE, ini="s", ter="r1")  # made when s was created


def test_relating_refuses_two_world_symbols_unknown_ends_and_types() -> None:
    spec = edit.create_symbol(empty(), TINY, label="shelf", at="room", symbol="shelf")
    with pytest.raises(HierarchyError, match="only an admin"):
        edit.relate(spec, TINY, ini="c1", ter="c3")
    with pytest.raises(UnknownSymbolError, match="'nowhere'"):
        edit.relate(spec, TINY, ini="shelf", ter="nowhere")
    with pytest.raises(HierarchyError, match="itself"):
        edit.relate(spec, TINY, ini="shelf", ter="shelf")
    with pytest.raises(HierarchyError, match="'sees' is not used"):
        edit.relate(spec, TINY, ini="shelf", ter="c1", edge_type="sees")


def test_a_relation_of_another_type_goes_one_way() -> None:
    spec = edit.create_symbol(empty(), TINY, label="shelf", at="room", symbol="shelf")
    out = edit.relate(spec, TINY, ini="ann", ter="shelf", edge_type="at")
    assert edit.personal_edges(out)[-1] == {"from": "ann", "to": "shelf", "type": "at", "weight": 0}
    ground = person_world(TINY_TEXT, out).model.ground
    assert ground.edges["at:ann->shelf"].weight == 0
    assert "at:shelf->ann" not in ground.edges


def test_relating_one_missing_direction_adds_only_that_one() -> None:
    spec = edit.create_symbol(empty(), TINY, label="nook", at="c1", symbol="nook")
    spec = edit.relate(spec, TINY, ini="nook", ter="c2", edge_type="nav")
    spec["ground"]["edges"][-1] = {"from": "nook", "to": "c2"}  # as if only one way were there
    out = edit.relate(spec, TINY, ini="c2", ter="nook")
    assert edit.personal_edges(out)[-1] == {"from": "c2", "to": "nook"}
    person_world(TINY_TEXT, out)


# -- groups -------------------------------------------------------------------------------------


def test_grouping_from_nothing_makes_a_level_with_every_other_symbol_carried() -> None:
    out = edit.group(empty(), OFFICE, members=["h1", "h2", "h3"], label="Hall")
    (level,) = out["levels"]
    assert level["name"] == "L1"
    groups = {g["id"]: g for g in level["groups"]}
    assert groups["hall"] == {"id": "hall", "label": "Hall", "members": ["h1", "h2", "h3"]}
    assert groups["r1.L1"] == {
        "id": "r1.L1",
        "label": "Room1's desk",
        "members": ["r1"],
        "annotations": {CARRIED: True},
    }
    assert len(groups) == len(OFFICE.model.ground) - 3 + 1
    mine = person_world(OFFICE_TEXT, out).model.hierarchy("mine")
    assert mine.height == 1
    assert mine.level(1).vertices["r1.L1"].annotations[CARRIED] is True
    assert mine.label("r1.L1") == "Room1's desk"


def test_a_carried_symbol_keeps_the_persons_ground_label() -> None:
    spec = edit.rename(empty(), OFFICE, "r1", "the copier room")
    out = edit.group(spec, OFFICE, members=["h1"], label="desk", level_name="rooms")
    assert out["levels"][0]["name"] == "rooms"
    assert groups_of(out, 1)["r1.rooms"]["label"] == "the copier room"


def test_members_leave_their_groups_and_an_emptied_group_disappears() -> None:
    spec = office_workplace()
    before = groups_of(spec, 2)["middle"]["members"]
    assert before == ["my-workplace", "hall"]
    # the Hall's three places are regrouped: 'hall' is left empty and disappears
    out = edit.group(spec, OFFICE, members=["h1", "h2"], label="Front", symbol="front")
    out = edit.group(out, OFFICE, members=["h3"], label="Door", symbol="way-in")
    l1, l2 = groups_of(out, 1), groups_of(out, 2)
    assert "hall" not in l1
    assert l1["front"]["members"] == ["h1", "h2"]
    assert l2["middle"]["members"] == ["my-workplace", "front", "way-in"]
    world = person_world(OFFICE_TEXT, out)
    assert world.model.hierarchy("mine").supervertex("h3", 2) == "middle"


def test_a_carried_singleton_vanishes_when_its_symbol_is_grouped() -> None:
    spec = office_workplace()
    assert "r1.L1" in groups_of(spec, 1)
    out = edit.group(spec, OFFICE, members=["r1", "wc4"], label="Room 1 and its door")
    l1, l2 = groups_of(out, 1), groups_of(out, 2)
    assert {"r1.L1", "wc4.L1"}.isdisjoint(l1)
    assert {"r1.L1.L2", "wc4.L1.L2"}.isdisjoint(l2)  # their carried singletons above go too
    # above them were carried singletons only: the new group is carried up itself
    assert l2["room-1-and-its-door.L2"] == {
        "id": "room-1-and-its-door.L2",
        "label": "Room 1 and its door",
        "members": ["room-1-and-its-door"],
        "annotations": {CARRIED: True},
    }
    person_world(OFFICE_TEXT, out)


def test_the_new_group_joins_the_one_group_of_the_persons_own_above() -> None:
    spec = office_workplace()
    # l3 lies in 'my-workplace' (in 'middle'), r4 in the carried 'r4.L1' (in 'r4.L1.L2')
    out = edit.group(spec, OFFICE, members=["l3", "r4"], label="inner door", symbol="inner")
    assert groups_of(out, 2)["middle"]["members"] == ["my-workplace", "hall", "inner"]
    assert "r4.L1.L2" not in groups_of(out, 2)
    assert person_world(OFFICE_TEXT, out).model.hierarchy("mine").supervertex("r4", 2) == "middle"


def test_grouping_members_of_different_groups_above_is_refused_naming_them() -> None:
    spec = office_workplace()
    spec = edit.group(spec, OFFICE, level="L1", members=["r1.L1", "wc4.L1"], label="West")
    with pytest.raises(HierarchyError, match=r"different groups at level 'L2'") as error:
        edit.group(spec, OFFICE, members=["l3", "r1"], label="x")
    assert "('middle', 'west')" in str(error.value)
    assert "'l3', 'r1'" in str(error.value)


def test_a_group_of_the_persons_own_left_empty_disappears() -> None:
    spec = office_workplace()
    spec = edit.group(spec, OFFICE, level="L2", members=["r1.L1.L2"], label="West")
    assert [lv["name"] for lv in spec["levels"]] == ["L1", "L2", "L3"]
    assert groups_of(spec, 3)["west"]["members"] == ["r1.L1.L2"]
    # r1 joins the workplace: r1.L1 and r1.L1.L2 are left empty, and so is 'west' above them;
    # L3 is then made of carried singletons only and goes
    out = edit.group(spec, OFFICE, members=["r1", "l3"], label="desks", symbol="desks")
    assert [lv["name"] for lv in out["levels"]] == ["L1", "L2"]
    assert groups_of(out, 2)["middle"]["members"] == ["my-workplace", "hall", "desks"]
    assert groups_of(out, 1)["desks"]["members"] == ["r1", "l3"]
    assert person_world(OFFICE_TEXT, out).model.check() == []


def test_grouping_refuses_bad_members() -> None:
    spec = office_workplace()
    with pytest.raises(HierarchyError, match="'hall' is at level 1"):
        edit.group(spec, OFFICE, level=0, members=["h1", "hall"], label="x")
    with pytest.raises(HierarchyError, match="twice"):
        edit.group(spec, OFFICE, members=["h1", "h1"], label="x")
    with pytest.raises(UnknownSymbolError, match="'h9'"):
        edit.group(spec, OFFICE, members=["h9"], label="x")
    with pytest.raises(UnknownSymbolError, match="'L7'"):
        edit.group(spec, OFFICE, level="L7", members=["h1"], label="x")
    with pytest.raises(SymbolExistsError, match="'hall'"):
        edit.group(spec, OFFICE, members=["r1"], label="x", symbol="hall")
    with pytest.raises(HierarchyError, match="taken"):
        edit.group(spec, OFFICE, level="L2", members=["middle"], label="x", level_name="L1")
    with pytest.raises(HierarchyError, match="at least one"):
        edit.group(spec, OFFICE, members=[], label="x")


def test_a_group_of_unconnected_members_is_kept() -> None:
    # The paper's cleaner groups offices that share their dirtiness ("hard work area"): a
    # group need not be connected; CVAGraph* asks that every level be connected, and is.
    out = edit.group(empty(), OFFICE, members=["r1", "r3"], label="hard work area")
    assert person_world(OFFICE_TEXT, out).model.check() == []


# -- ungroup ------------------------------------------------------------------------------------


def test_ungrouping_carries_the_members_into_the_groups_place() -> None:
    spec = office_workplace()
    out = edit.ungroup(spec, OFFICE, "hall")
    l1, l2 = groups_of(out, 1), groups_of(out, 2)
    assert "hall" not in l1
    for m in ("h1", "h2", "h3"):
        assert l1[f"{m}.L1"]["members"] == [m]
        assert edit.is_carried(l1[f"{m}.L1"])
    assert l2["middle"]["members"] == ["my-workplace", "h1.L1", "h2.L1", "h3.L1"]
    person_world(OFFICE_TEXT, out)


def test_a_top_level_of_carried_singletons_only_is_removed() -> None:
    spec = office_workplace()
    out = edit.ungroup(spec, OFFICE, "middle")
    assert [lv["name"] for lv in out["levels"]] == ["L1"]
    out = edit.ungroup(out, OFFICE, "hall")
    out = edit.ungroup(out, OFFICE, "my-workplace")
    assert out["levels"] == []
    assert edit.personal_vertices(out) == edit.personal_vertices(spec)
    person_world(OFFICE_TEXT, out)


def test_ungrouping_refuses_carried_ground_and_unknown_symbols() -> None:
    spec = office_workplace()
    with pytest.raises(HierarchyError, match="carried up"):
        edit.ungroup(spec, OFFICE, "r1.L1")
    with pytest.raises(HierarchyError, match="ground symbol"):
        edit.ungroup(spec, OFFICE, "r1")
    with pytest.raises(UnknownSymbolError, match="'nothing'"):
        edit.ungroup(spec, OFFICE, "nothing")


# -- rename -------------------------------------------------------------------------------------


def test_renaming_a_ground_symbol_carries_the_label_up() -> None:
    spec = office_workplace()
    out = edit.rename(spec, OFFICE, "r1", "the copier room")
    assert out["ground_labels"] == {"r1": "the copier room"}
    assert groups_of(out, 1)["r1.L1"]["label"] == "the copier room"
    assert groups_of(out, 2)["r1.L1.L2"]["label"] == "the copier room"
    mine = person_world(OFFICE_TEXT, out).model.hierarchy("mine")
    assert mine.label("r1") == "the copier room"


def test_renaming_a_personal_symbol_changes_its_own_label() -> None:
    spec = office_workplace()
    out = edit.rename(spec, OFFICE, "the-door-of-my-workplace", "my door")
    assert edit.personal_vertices(out)[0]["label"] == "my door"
    assert "ground_labels" not in out
    ground = person_world(OFFICE_TEXT, out).model.ground
    assert ground.vertices["the-door-of-my-workplace"].label == "my door"


def test_a_renamed_carried_singleton_becomes_the_persons_own() -> None:
    spec = office_workplace()
    out = edit.rename(spec, OFFICE, "r1.L1", "Room 1")
    single = groups_of(out, 1)["r1.L1"]
    assert single == {"id": "r1.L1", "label": "Room 1", "members": ["r1"]}
    assert groups_of(out, 2)["r1.L1.L2"]["label"] == "Room 1"
    assert "r1.L1" in groups_of(edit.ungroup(out, OFFICE, "middle"), 1)
    with pytest.raises(UnknownSymbolError, match="'nowhere'"):
        edit.rename(spec, OFFICE, "nowhere", "x")


# -- the person's world -------------------------------------------------------------------------


def test_the_persons_world_leaves_the_world_file_and_other_people_alone() -> None:
    spec = office_workplace()
    text = person_world_text(OFFICE_TEXT, spec)
    world = loads_world(text)
    assert set(world.model.hierarchies) == {"planning", "mine"}
    entry = next(h for h in yaml.safe_load(text)["hierarchies"] if h["name"] == "mine")
    assert "ground" not in entry
    assert loads_world(OFFICE_TEXT) == OFFICE  # the world itself is not changed
    assert "the-door-of-my-workplace" not in OFFICE.model.ground.vertices
    assert world.model.ground.vertices["the-door-of-my-workplace"].annotations == {CREATED_AT: "l1"}


def test_a_hierarchy_with_no_levels_is_valid() -> None:
    world = person_world(OFFICE_TEXT, {**empty(), "ground_labels": {"h1": "my desk"}})
    assert world.model.hierarchy("mine").height == 0
    assert world.model.hierarchy("mine").label("h1") == "my desk"


def test_a_broken_spec_is_refused_by_the_check_with_every_violation() -> None:
    spec = office_workplace()
    spec["levels"][0]["groups"].pop()  # the last group's members are now in no group
    with pytest.raises(InvalidError) as error:
        check_hierarchy(OFFICE_TEXT, spec)
    assert error.value.problems
    assert "in no group" in str(error.value)


def test_level_index_reads_names_indexes_and_ground() -> None:
    spec = office_workplace()
    assert [edit.level_index(spec, x) for x in ("ground", 0, "1", "L1", 2, "L2")] == [
        0,
        0,
        1,
        1,
        2,
        2,
    ]
    with pytest.raises(UnknownSymbolError, match="'3'"):
        edit.level_index(spec, 3)


# -- random sequences of steps ------------------------------------------------------------------

LABELS = ("the door of my workplace", "my desk", "Hall", "x", "Sam's Office")


def _step(data: st.DataObject, spec: dict[str, Any], world: World) -> dict[str, Any]:
    """One random step over ``spec``; raises a MultihierError when it is refused."""
    ground = edit.ground_symbols(spec, world)
    groups = [g["id"] for lv in spec["levels"] for g in lv["groups"]]
    everything = [*ground, *groups, "a1", "nowhere"]
    kind = data.draw(st.sampled_from(["create", "group", "group", "ungroup", "rename", "relate"]))
    label = data.draw(st.sampled_from(LABELS))
    if kind == "create":
        at = data.draw(st.sampled_from(ground))
        symbol = data.draw(st.none() | st.sampled_from(everything))
        return edit.create_symbol(spec, world, label=label, at=at, symbol=symbol)
    if kind == "group":
        level = data.draw(st.integers(0, len(spec["levels"])))
        here = edit.level_symbols(spec, world, level)
        members = data.draw(st.lists(st.sampled_from(here), min_size=1, max_size=4, unique=True))
        if data.draw(st.booleans()) and len(everything) > len(here):
            members.append(data.draw(st.sampled_from(everything)))
        symbol = data.draw(st.none() | st.sampled_from(everything))
        return edit.group(spec, world, members=members, label=label, level=level, symbol=symbol)
    if kind == "ungroup":
        return edit.ungroup(spec, world, data.draw(st.sampled_from(everything)))
    if kind == "rename":
        return edit.rename(spec, world, data.draw(st.sampled_from(everything)), label)
    a, b = data.draw(st.lists(st.sampled_from(ground), min_size=2, max_size=2))
    return edit.relate(spec, world, ini=a, ter=b)


def _run_steps(data: st.DataObject, world: World, text: str, steps: int) -> None:
    """Up to ``steps`` random steps from an empty hierarchy over ``world`` (its file ``text``):
    each accepted one leaves a person's world the loader accepts and in CVAGraph*, each
    refused one leaves the spec as it was."""
    spec = empty()
    for _ in range(data.draw(st.integers(1, steps))):
        before = copy.deepcopy(spec)
        try:
            out = _step(data, spec, world)
        except MultihierError as error:
            event(f"refused: {type(error).__name__}")
            assert spec == before
            continue
        event("accepted")
        assert spec == before  # the spec given is never changed in place
        # what check_hierarchy does: the loader refuses a world outside CVAGraph*
        mine_world = loads_world(person_world_text(text, out))
        assert mine_world.model.check() == []
        mine = mine_world.model.hierarchy("mine")
        assert mine.height == len(out["levels"])
        planning = mine_world.model.hierarchy("planning")
        for v in edit.personal_vertices(out):
            place = v["annotations"][CREATED_AT]
            assert planning.supervertex(v["id"], 1) == planning.supervertex(place, 1)
        if out["levels"]:  # a top level of carried singletons only is never left
            assert not all(edit.is_carried(g) for g in out["levels"][-1]["groups"])
        spec = out


@settings(PROPERTY, max_examples=40)
@given(data=st.data())
def test_accepted_steps_stay_in_cvagraph_and_refused_ones_change_nothing(
    data: st.DataObject,
) -> None:
    _run_steps(data, TINY, TINY_TEXT, 8)


@pytest.mark.slow
@settings(PROPERTY, max_examples=60)
@given(data=st.data())
def test_long_random_edits_of_the_office_stay_in_cvagraph(data: st.DataObject) -> None:
    _run_steps(data, OFFICE, OFFICE_TEXT, 15)
