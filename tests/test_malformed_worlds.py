"""The corpus of malformed world files in tests/malformed/: each reports what it says it does.

Every file opens with comment lines that state what loading it must report:

- ``# expect: <fragment>``: some problem line contains the fragment;
- ``# expect-line: <n>``: (after an ``expect``) a problem containing that fragment is on line n;
- ``# expect-count: <n>``: exactly n problems are reported (no derived, repeated ones).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from multihier.errors import WorldFileError
from multihier.world import load_world

CORPUS = Path(__file__).parent / "malformed"
FILES = sorted(CORPUS.glob("*.yaml"))
PROBLEM = re.compile(r"^(?P<file>[^:\n]+):(?P<line>[1-9]\d*): (?P<rest>\S[^\n]*?: \S[^\n]*)$")


@dataclass
class Expectation:
    fragment: str
    line: int | None = None


@dataclass
class Expected:
    problems: list[Expectation] = field(default_factory=list)
    count: int | None = None


def expected(path: Path) -> Expected:
    """The expectations stated in the leading comment lines of ``path``."""
    out = Expected()
    for raw in path.read_text(encoding="utf-8").splitlines():
        if not raw.startswith("#"):
            break
        key, _, value = raw[1:].strip().partition(": ")
        if key == "expect":
            out.problems.append(Expectation(value))
        elif key == "expect-line":
            out.problems[-1].line = int(value)
        elif key == "expect-count":
            out.count = int(value)
    return out


def test_the_corpus_is_large_and_every_file_states_what_it_expects() -> None:
    assert len(FILES) >= 20
    for path in FILES:
        e = expected(path)
        assert e.problems, f"{path.name} states no '# expect:'"
        assert all(x.line is not None for x in e.problems), path.name


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_malformed_world_reports_what_it_says(path: Path) -> None:
    with pytest.raises(WorldFileError) as info:
        load_world(path)
    found = info.value.problems
    for problem in found:
        m = PROBLEM.match(problem)
        assert m, f"not '<file>:<line>: <element>: <problem>': {problem!r}"
        assert m["file"] == str(path)
    e = expected(path)
    for x in e.problems:
        hits = [p for p in found if x.fragment in p]
        assert hits, f"no problem contains {x.fragment!r}: {found}"
        if x.line is not None:
            lines = [int(p[len(str(path)) + 1 :].split(":", 1)[0]) for p in hits]
            assert x.line in lines, f"{x.fragment!r} on lines {lines}, expected {x.line}"
    if e.count is not None:
        assert len(found) == e.count, found


def test_several_independent_errors_in_one_file_are_all_reported() -> None:
    with pytest.raises(WorldFileError) as info:
        load_world(CORPUS / "many-errors.yaml")
    found = info.value.problems
    assert len(found) == 6
    kinds = ["initial.robot", "vertex 'b'", "edge 'a->zz'", "group 'y'", "hierarchy 'sam'", "world"]
    for kind in kinds:
        assert any(kind in p for p in found), (kind, found)
    assert str(info.value).endswith("(and 5 more)")
