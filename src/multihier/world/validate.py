"""Checking the content of a world file: structure and types, then references.

:func:`validate` reads the value of a parsed world file (mappings and lists that know their
lines, see :mod:`multihier.world.yaml_lines`) into a :class:`WorldSpec`. Every problem is
recorded and none stops the checking: an element with a problem is left out and the others are
checked on. Where a problem would only cause further, derived problems (a level whose groups are
unreadable, say), the checks that depend on it are skipped.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from multihier.world.check_ground import GroundChecker
from multihier.world.check_hierarchies import HierarchyChecker
from multihier.world.problems import Problems, describe
from multihier.world.spec import WorldSpec
from multihier.world.world import DEFAULT_DOMAIN, FORMAT, DomainRef
from multihier.world.yaml_lines import LineDict, LineList

TOP_KEYS = (
    "format",
    "name",
    "description",
    "domain",
    "initial",
    "vertices",
    "edges",
    "hierarchies",
)
INITIAL_KEYS = ("robot", "facts")
DOMAIN_KEYS = ("pddl", "mapping")


def validate(doc: Any, problems: Problems, base: Path | None) -> WorldSpec:
    """The spec of the world file whose parsed value is ``doc``; problems go to ``problems``.

    ``base`` is the folder that relative domain paths are joined to (None: keep them).
    """
    return _Validator(problems, base).world(doc)


class _Validator(GroundChecker, HierarchyChecker):
    """The whole document: its top-level keys, domain, initial state, ground and hierarchies."""

    def world(self, doc: Any) -> WorldSpec:
        """The spec of the whole document ``doc``."""
        spec = self.spec
        if not isinstance(doc, LineDict):
            line = doc.line if isinstance(doc, LineList) else 1
            self.p.add(line, "world", f"a world file must hold a mapping, got {describe(doc)}")
            spec.ground_ok = False
            return spec
        if not self.keys(doc, "world", TOP_KEYS, ("format", "name", "initial", "vertices")):
            # A misspelt key leaves a part of the file unread: checking the model of the rest
            # (is it connected?) would only report what follows from that.
            spec.ground_ok = False
        fmt = doc.get("format")
        if "format" in doc and fmt != FORMAT:
            self.p.add(doc.line_of("format"), "format", f"expected {FORMAT!r}, got {fmt!r}")
        spec.name = self.text(doc, "name", "name", required=True, ident=True) or ""
        spec.description = self.text(doc, "description", "description") or ""
        if "domain" in doc:
            spec.domain = self.domain(doc["domain"], doc.line_of("domain"))
        spec.ground_line = doc.line_of("vertices")
        if "vertices" in doc:
            self.vertices(doc["vertices"], spec.ground_line)
        else:
            spec.ground_ok = False
        if doc.get("edges") is not None:
            self.edges(doc["edges"], doc.line_of("edges"))
        if "initial" in doc:
            self.initial(doc["initial"], doc.line_of("initial"))
        if doc.get("hierarchies") is not None:
            self.hierarchies(doc["hierarchies"], doc.line_of("hierarchies"))
        return spec

    def domain(self, value: Any, line: int) -> str | DomainRef:
        """The domain: a built-in name, or the files of a world's own domain."""
        if isinstance(value, str) and value:
            return value
        if not isinstance(value, LineDict):
            self.p.add(
                line,
                "domain",
                f"must be a built-in domain name or a mapping {{pddl: ..., mapping: ...}}, "
                f"got {describe(value)}",
            )
            return DEFAULT_DOMAIN
        self.keys(value, "domain", DOMAIN_KEYS, ("pddl",))
        pddl = self.text(value, "pddl", "domain", required=True)
        mapping = self.text(value, "mapping", "domain")
        if pddl is None:
            return DEFAULT_DOMAIN
        return DomainRef(self._path(pddl), self._path(mapping) if mapping else None)

    def _path(self, written: str) -> Path:
        path = Path(written)
        if self.base is not None and not path.is_absolute():
            return self.base / path
        return path

    def initial(self, value: Any, line: int) -> None:
        """Check ``initial``: the robot's vertex and the extra facts."""
        m = self.mapping(value, line, "initial", "initial")
        if m is None:
            return
        self.keys(m, "initial", INITIAL_KEYS, ("robot",))
        robot = self.text(m, "robot", "initial.robot", required=True)
        if robot is not None:
            if robot in self.vertex_ids:
                self.spec.robot = robot
            else:
                hint = self.p.did_you_mean(robot, self.vertex_ids)
                self.p.add(m.line_of("robot"), "initial.robot", f"unknown vertex {robot!r}{hint}")
        if m.get("facts") is None:
            return
        facts = self.seq(m["facts"], m.line_of("facts"), "initial.facts", "facts")
        if facts is None:
            return
        out = []
        for i, fact in enumerate(facts):
            element = f"initial.facts[{i}]"
            if not isinstance(fact, str):
                self.p.add(facts.line_of(i), element, f"must be a string, got {describe(fact)}")
            elif not (fact.strip().startswith("(") and fact.strip().endswith(")")):
                self.p.add(
                    facts.line_of(i), element, f"{fact!r} is no PDDL atom like '(holding key4)'"
                )
            else:
                out.append(fact.strip())
        self.spec.facts = tuple(out)
