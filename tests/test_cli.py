"""The command line, run in-process: listing, checking, the demo, and every error path."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner, Result

import multihier.cli.common
from multihier.cli import app
from multihier.cli.translations import resolve_symbol, symbol_name, translated
from multihier.errors import HierarchyError, UnknownSymbolError
from multihier.world import example_path, load_example

WIDE = {"COLUMNS": "240", "MULTIHIER_DEBUG": None}


def invoke(*args: str, env: dict[str, str | None] | None = None) -> Result:
    return CliRunner().invoke(app, list(args), env={**WIDE, **(env or {})})


def error_lines(result: Result) -> list[str]:
    return result.stderr.strip().splitlines()


# -- help and listing -------------------------------------------------------------------------


def test_help_lists_every_command() -> None:
    result = invoke("--help")
    assert result.exit_code == 0
    for command in ("examples", "check", "translations", "plan", "pddl", "session", "demo"):
        assert re.search(rf"\b{command}\b", result.stdout)


def test_examples_lists_both_shipped_worlds_with_their_sizes() -> None:
    result = invoke("examples")
    assert result.exit_code == 0, result.output
    for name in ("office", "wheelchair"):
        ground = load_example(name).model.ground
        assert re.search(
            rf"\b{name}\b.*\b{len(ground.vertices)}\b.*\b{len(ground.edges)}\b", result.stdout
        ), result.stdout


# -- check ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["office", "wheelchair"])
def test_check_example_prints_the_level_tables(name: str) -> None:
    world = load_example(name)
    result = invoke("check", "--example", name)
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "CVAGraph*: ok" in out
    assert world.name in out
    assert world.robot in out
    ground = world.model.ground
    assert re.search(rf"\b0\W+ground\W+{len(ground.vertices)}\W+{len(ground.edges)}\b", out)
    for h in world.model.hierarchies.values():
        assert re.search(rf"hierarchy {h.name}\s+\({h.kind.value}", out)
        for i in range(1, h.height + 1):
            level = h.levels[i]
            row = rf"\b{i}\W+{re.escape(h.level_names[i])}\W+{len(level.vertices)}\W+"
            assert re.search(row + rf"{len(level.edges)}\b", out), (h.name, i)


def test_check_accepts_a_world_file_path() -> None:
    result = invoke("check", str(example_path("office")))
    assert result.exit_code == 0, result.output
    assert "CVAGraph*: ok" in result.stdout


@pytest.mark.parametrize("name", ["office", "wheelchair"])
def test_check_json_matches_the_model(name: str) -> None:
    world = load_example(name)
    result = invoke("check", "--example", name, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["name"] == world.name
    assert data["robot"] == world.robot
    assert data["ground"]["vertices"] == len(world.model.ground.vertices)
    assert data["ground"]["edges"] == len(world.model.ground.edges)
    assert data["cvagraph"] == {"ok": True, "violations": []}
    assert [h["name"] for h in data["hierarchies"]] == list(world.model.hierarchies)
    for h in data["hierarchies"]:
        model = world.model.hierarchy(h["name"])
        assert h["kind"] == model.kind.value
        assert h["owner"] == model.owner
        assert [(lv["index"], lv["vertices"], lv["edges"]) for lv in h["levels"]] == [
            (i, len(g.vertices), len(g.edges)) for i, g in enumerate(model.levels) if i > 0
        ]


MALFORMED_WORLD = """\
format: multihier-world/1
name: broken
domain: indoor
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [1, 0]}
edges:
  - {between: [a, b]}
  - {from: b, to: zz}
  - {from: a, to: yy}
hierarchies: []
"""

BAD_FILES = {
    "empty": "",
    "not-yaml": "name: [unclosed\nvertices: {\n",
    "a-list": "- office\n- wheelchair\n",
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_check_bad_file_is_one_line_naming_the_file(tmp_path: Path, case: str) -> None:
    path = tmp_path / f"{case}.yaml"
    path.write_text(BAD_FILES[case], encoding="utf-8")
    result = invoke("check", str(path))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = error_lines(result)
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    assert path.name in lines[0]
    assert result.stdout == ""


def test_check_missing_file_is_one_line_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.yaml"
    result = invoke("check", str(path))
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    lines = error_lines(result)
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    assert "nowhere.yaml" in lines[0]


def test_check_malformed_world_reports_each_problem_on_its_own_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.yaml"
    path.write_text(MALFORMED_WORLD, encoding="utf-8")
    result = invoke("check", str(path))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = error_lines(result)
    assert all(line.startswith("error: ") and "broken.yaml" in line for line in lines), lines
    assert any("zz" in line for line in lines), lines
    assert any("yy" in line and "zz" not in line for line in lines), lines


def test_check_unknown_example_suggests_the_closest_name() -> None:
    result = invoke("check", "--example", "ofice")
    assert result.exit_code == 2
    lines = error_lines(result)
    assert len(lines) == 1
    assert "'ofice'" in lines[0]
    assert "did you mean" in lines[0]
    assert "'office'" in lines[0]


def test_check_refuses_both_a_world_file_and_an_example() -> None:
    result = invoke("check", str(example_path("office")), "--example", "office")
    assert result.exit_code == 2
    lines = error_lines(result)
    assert len(lines) == 1
    assert lines[0].startswith("error: ")
    assert "not both" in lines[0]
    assert result.stdout == ""


def test_check_needs_a_world_file_or_an_example() -> None:
    result = invoke("check")
    assert result.exit_code == 2
    lines = error_lines(result)
    assert len(lines) == 1
    assert "--example" in lines[0]


# -- the guard --------------------------------------------------------------------------------


def _raise(exc: Exception) -> None:
    raise exc


def test_guard_turns_a_multihier_error_into_exit_2(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(
        multihier.cli.common, "load_example", lambda _name: _raise(HierarchyError("bad level"))
    )
    result = invoke("check", "--example", "office")
    assert result.exit_code == 2
    assert result.stderr == "error: bad level\n"


def test_guard_turns_any_other_exception_into_exit_1(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(
        multihier.cli.common, "load_example", lambda _name: _raise(RuntimeError("boom\nagain"))
    )
    result = invoke("check", "--example", "office")
    assert result.exit_code == 1
    assert result.stderr == "internal error: RuntimeError: boom again\n"
    assert "Traceback" not in result.output


def test_guard_shows_the_traceback_in_debug_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(
        multihier.cli.common, "load_example", lambda _name: _raise(RuntimeError("boom"))
    )
    result = invoke("check", "--example", "office", env={"MULTIHIER_DEBUG": "1"})
    assert result.exit_code == 1
    assert "Traceback" in result.stderr
    assert result.stderr.rstrip().endswith("internal error: RuntimeError: boom")


# -- demo -------------------------------------------------------------------------------------

FIG7_LEVEL1 = {
    "c1": {"Hall", "East Corridor", "West Corridor", "Room 3"},
    "c2": {"Sam's Office", "East Corridor", "West Corridor", "Room 1", "Room 2", "Room 4"},
}


@pytest.mark.parametrize("symbol", ["c1", "c2"])
def test_office_translations_are_those_of_fig_7(symbol: str) -> None:
    model = load_example("office").model
    employee = model.hierarchy("employee")

    def words(level: int) -> set[str]:
        return {
            symbol_name(employee, s)
            for s in translated(model, symbol, "planning", "employee", level)
        }

    assert words(1) == FIG7_LEVEL1[symbol]
    assert words(2) == {"West", "Middle", "East"}


def test_room_9_refines_to_its_door_inside_and_desk() -> None:
    model = load_example("wheelchair").model
    room9 = resolve_symbol(model.hierarchy("user"), "Room 9")
    assert set(translated(model, room9, "user", "planning", 0)) == {"d9", "r9", "desk"}
    planning = model.hierarchy("planning")
    top = translated(model, room9, "user", "planning", planning.height)
    assert top
    assert set(top) <= set(planning.symbols(planning.height))


def test_resolve_symbol_suggests_close_labels() -> None:
    user = load_example("wheelchair").model.hierarchy("user")
    with pytest.raises(UnknownSymbolError) as info:
        resolve_symbol(user, "Room 99")
    assert "Room 9" in info.value.suggestions


def test_translations_show_both_worlds_and_fig7() -> None:
    result = invoke("translations")
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert out.count("CVAGraph*: ok") == 2
    for name in ("office", "wheelchair"):
        assert f"world {name}" in out
    assert "{West, Middle, East}" in out
    level1 = next(line for line in out.splitlines() if re.search(r"\bL1\b.*\{Hall", line))
    for labels in FIG7_LEVEL1.values():
        assert all(label in level1 for label in labels), level1
    assert "N/A" in out
    assert "Room 9" in out
    assert "d9" in out


def test_serve_default_store_is_the_services() -> None:
    from multihier.cli.serve import DEFAULT_DB
    from multihier.service.store import DEFAULT_DB as SERVICE_DEFAULT

    assert DEFAULT_DB == SERVICE_DEFAULT
