"""`multihier pddl` and `multihier plan`: the exported problem and the plan agree.

The plan printed by ``multihier plan --json`` is checked by an independent validator
(unified-planning's PlanValidator) against the problem that ``multihier pddl`` writes.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from multihier.cli import app
from multihier.planning.planners import planner_names

runner = CliRunner()


def _validate(folder: Path, steps: list[str]) -> bool:
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.engines.results import ValidationResultStatus
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan

    problem = PDDLReader().parse_problem(str(folder / "domain.pddl"), str(folder / "problem.pddl"))
    actions = []
    for step in steps:
        name, *args = step.strip("()").split()
        action = problem.action(name)
        actions.append(ActionInstance(action, [problem.object(a) for a in args]))
    with SequentialPlanValidator() as validator:
        # The exported problem leaves (dist a b) undefined where no nav edge joins a and b;
        # unified-planning's kind check then refuses the problem, though no step reads them.
        validator.skip_checks = True
        result = validator.validate(problem, SequentialPlan(actions))
    return bool(result.status is ValidationResultStatus.VALID)


PLANNERS = ["fast-downward", "pyperplan", pytest.param("enhsp", marks=pytest.mark.slow)]


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize(
    ("example", "goal", "person_step"),
    [("wheelchair", "Desk", "unlock"), ("office", "Sam's Office", None)],
)
def test_flat_plan_validates_on_the_exported_problem(
    tmp_path: Path, example: str, goal: str, person_step: str | None, planner: str
) -> None:
    if planner not in planner_names():
        pytest.skip(f"planner {planner!r} is not registered")
    exported = runner.invoke(
        app, ["pddl", "--example", example, "--goal", goal, "--out", str(tmp_path)]
    )
    assert exported.exit_code == 0, exported.output
    args = ["plan", "--example", example, "--goal", goal, "--flat", "--planner", planner]
    planned = runner.invoke(app, [*args, "--json"])
    assert planned.exit_code == 0, planned.output
    data = json.loads(planned.stdout)
    assert data["status"] == "solved"
    assert {"status", "plan", "cost", "seconds", "planner"} <= data.keys()
    for step in data["plan"]:
        assert {"action", "args", "labels", "performer", "pddl"} <= step.keys()
    assert _validate(tmp_path, [step["pddl"] for step in data["plan"]])
    if person_step is not None:
        performers = {s["action"]: s["performer"] for s in data["plan"]}
        assert performers[person_step] == "person"
        assert performers["go"] == "robot"


def test_hpwa_plan_validates_on_the_exported_problem(tmp_path: Path) -> None:
    runner.invoke(
        app, ["pddl", "--example", "wheelchair", "--goal", "Desk", "--out", str(tmp_path)]
    )
    planned = runner.invoke(app, ["plan", "--example", "wheelchair", "--goal", "Desk", "--json"])
    assert planned.exit_code == 0, planned.output
    data = json.loads(planned.stdout)
    assert len(data["levels"]) > 1
    assert _validate(tmp_path, [step["pddl"] for step in data["plan"]])


def test_the_validator_refuses_a_broken_plan(tmp_path: Path) -> None:
    runner.invoke(
        app, ["pddl", "--example", "wheelchair", "--goal", "Desk", "--out", str(tmp_path)]
    )
    planned = runner.invoke(
        app, ["plan", "--example", "wheelchair", "--goal", "Desk", "--flat", "--json"]
    )
    steps = [s["pddl"] for s in json.loads(planned.stdout)["plan"]]
    unlock = next(i for i, s in enumerate(steps) if s.startswith("(unlock"))
    assert not _validate(tmp_path, steps[:unlock] + steps[unlock + 1 :])


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["plan", "--example", "office", "--goal", "Sams Ofice", "--flat"], "did you mean"),
        (["plan", "--example", "office", "--goal", "h1", "--planner", "nope"], "nope"),
        (["plan", "--example", "office"], "--goal"),
        (["pddl", "--example", "office", "--out", "x", "--dialect", "adl"], "dialect"),
        (["pddl", "--example", "office", "--out", "x", "--level", "2"], "--hierarchy"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args: list[str], fragment: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert fragment in result.stderr
    assert "Traceback" not in result.output


def test_a_level_of_a_hierarchy_exports_its_symbols(tmp_path: Path) -> None:
    args = ["pddl", "--example", "office", "--hierarchy", "planning", "--level", "3"]
    result = runner.invoke(app, [*args, "--goal", "Sam's Office", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    text = (tmp_path / "problem.pddl").read_text()
    assert "c1 c2 - " in text
    assert "(robot-at c2)" in text
