"""Planning domains: the built-in indoor domain, a person's own domain, the Γ mapping."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from multihier.errors import UnknownSymbolError
from multihier.planning.domain import (
    Domain,
    DomainError,
    EdgeGamma,
    builtin_domain,
    builtin_names,
    domain_from_text,
    is_pddl_name,
    load_domain,
    resolve_domain,
)
from multihier.planning.state import psi_o

PAPER_DOMAIN = """
(define (domain paper)
  (:requirements :strips :typing)
  (:types spot - object)
  (:predicates (location ?a - spot) (navigable ?a ?b - spot) (robot-at ?a - spot)
               (lit ?a - spot) (at ?a ?b - spot))
  (:action go
    :parameters (?a ?b - spot)
    :precondition (and (robot-at ?a) (navigable ?a ?b))
    :effect (and (not (robot-at ?a)) (robot-at ?b)))
  (:action switch
    :parameters (?a - spot)
    :precondition (robot-at ?a)
    :effect (lit ?a)))
"""

PAPER_MAPPING = """
edges:
  nav: {ini: location, ter: location, relation: navigable}
  at: {relation: at, local: true}
vertices:
  - {annotation: light, value: 'on', facts: [lit]}
performers: {switch: person}
"""


def test_builtin_indoor_operators_follow_the_agreed_interface() -> None:
    d = builtin_domain("indoor")
    assert builtin_names() == ["indoor"]
    assert list(d.operators) == ["go", "open", "unlock", "take", "ask"]
    params = {name: tuple(v for v, _ in op.parameters) for name, op in d.operators.items()}
    assert params == {
        "go": ("?from", "?to"),
        "open": ("?door", "?from"),
        "unlock": ("?door", "?key", "?from"),
        "take": ("?key", "?box", "?place"),
        "ask": ("?person", "?key", "?place"),
    }
    performers = {name: op.performer for name, op in d.operators.items()}
    assert performers == {
        "go": "robot",
        "open": "person",
        "unlock": "person",
        "take": "person",
        "ask": "person",
    }
    table = d.operator_table()
    assert table["go"] == {"robot-at", "nav", "closed"}
    assert table["open"] == {"robot-at", "nav", "closed", "locked"}
    assert table["unlock"] == {"robot-at", "nav", "locked", "holding", "opens", "closed"}
    assert table["take"] == {"robot-at", "at", "in", "holding"}
    assert table["ask"] == {"robot-at", "at", "holds", "holding"}
    assert d.operator("go").cost_parameters == ("?from", "?to")
    assert d.operator("ask").cost_parameters == ()


def test_builtin_indoor_types_and_gamma() -> None:
    d = builtin_domain("indoor")
    for t in ("place", "door", "person", "key", "keybox", "region"):
        assert d.types[t] == "symbol"
    assert d.robot_at == "robot-at"
    assert d.edge_gamma("nav") == EdgeGamma("nav", None, None, "nav", local=False, weight="dist")
    for t in ("at", "holds", "in", "opens"):
        g = d.edge_gamma(t)
        assert g is not None
        assert (g.ini, g.ter, g.relation, g.local, g.weight) == (None, None, t, True, None)
    assert d.edge_gamma("sees") is None
    assert d.non_local_predicates == {"nav"}
    assert d.pddl_type("door") == "door"
    assert d.pddl_type("desk") == "symbol"
    assert d.pddl_type("room", abstract=True) == "region"
    assert d.subtypes("symbol") >= {"symbol", "place", "region"}
    assert {"go", "nav", "place", "at", "and", "indoor", "total-cost"} <= d.reserved_names


def test_builtin_indoor_operator_literals_are_strips_with_negation() -> None:
    go = builtin_domain("indoor").operator("go")
    assert go.preconditions is not None
    assert go.effects is not None
    written = {(lit.positive, lit.predicate, lit.args) for lit in go.preconditions}
    assert written == {
        (True, "robot-at", ("?from",)),
        (True, "nav", ("?from", "?to")),
        (False, "closed", ("?to",)),
    }
    assert {(lit.positive, lit.predicate) for lit in go.effects} == {
        (False, "robot-at"),
        (True, "robot-at"),
    }


def test_unknown_operator_and_domain_suggest_the_closest() -> None:
    with pytest.raises(UnknownSymbolError) as err:
        builtin_domain("indoor").operator("unlok")
    assert err.value.suggestions[0] == "unlock"
    with pytest.raises(UnknownSymbolError) as err2:
        builtin_domain("indor")
    assert "indoor" in err2.value.suggestions


def _write(tmp_path: Path, pddl: str, mapping: str | None) -> tuple[Path, Path | None]:
    p = tmp_path / "paper.pddl"
    p.write_text(pddl)
    if mapping is None:
        return p, None
    m = tmp_path / "paper.yaml"
    m.write_text(mapping)
    return p, m


def test_load_a_persons_own_domain(tmp_path: Path) -> None:
    pddl, mapping = _write(tmp_path, PAPER_DOMAIN, PAPER_MAPPING)
    d = load_domain(pddl, mapping)
    assert d.name == "paper"
    assert list(d.operators) == ["go", "switch"]
    assert d.operator("go").performer == "robot"  # the default
    assert d.operator("switch").performer == "person"
    assert d.operator("switch").predicates == {"robot-at", "lit"}
    assert d.edge_gamma("nav") == EdgeGamma("nav", "location", "location", "navigable", False)
    assert d.non_local_predicates == {"location", "navigable"}
    assert d.vertex_rules[0].facts == ("lit",)
    assert d.root_type == "object"
    assert d.text == PAPER_DOMAIN


def test_without_mapping_edge_types_named_like_binary_predicates_map_to_them(
    tmp_path: Path,
) -> None:
    pddl, _ = _write(tmp_path, PAPER_DOMAIN, None)
    d = load_domain(pddl)
    assert d.edge_gamma("navigable") == EdgeGamma("navigable", None, None, "navigable", False)
    assert d.edge_gamma("nav") is None
    assert d.edge_gamma("location") is None  # unary: no relation
    assert all(op.performer == "robot" for op in d.operators.values())


def test_a_mapping_can_switch_an_edge_type_off() -> None:
    d = domain_from_text(PAPER_DOMAIN, "edges: {navigable: null}")
    assert d.edge_gamma("navigable") is None


@pytest.mark.parametrize(
    ("mapping", "fragment"),
    [
        ("edgez: {}", "unknown key 'edgez' (did you mean 'edges'?)"),
        ("edges: {nav: {relation: navigabel}}", "(did you mean 'navigable'?)"),
        ("edges: {nav: {relation: location}}", "no binary predicate 'location'"),
        ("edges: {nav: {ini: navigable}}", "edges.nav.ini: no unary predicate 'navigable'"),
        ("edges: {nav: {relation: navigable, local: maybe}}", "must be true or false"),
        ("edges: {nav: {relation: navigable, weight: dist}}", "no binary function 'dist'"),
        ("edges: {nav: {relation: navigable, lokal: true}}", "did you mean 'local'?"),
        ("vertices: [{facts: [navigable]}]", "vertices[0].facts: no unary predicate"),
        ("vertices: [{type: door}]", "vertices[0].facts: must be a non-empty list"),
        ("vertices: {a: b}", "vertices: must be a list"),
        ("performers: {go: cat}", "performers.go: must be robot or person"),
        (
            "performers: {swich: robot}",
            "no operator 'swich' in the domain (did you mean 'switch'?)",
        ),
        ("cost_scale: -3", "cost_scale: must be a positive integer"),
        ("robot_at: lit2", "robot_at: no unary predicate 'lit2'"),
        ("domain: other", "names 'other' but the PDDL domain is 'paper'"),
        ("types: {room: hall}", "types.room: no type 'hall'"),
        ("edges: [nav]", "edges: must be a mapping"),
        ("- just a list", "must be a YAML mapping"),
        ("edges: {nav: [", "not YAML"),
    ],
)
def test_malformed_mappings_name_the_element(mapping: str, fragment: str) -> None:
    with pytest.raises(DomainError) as err:
        domain_from_text(PAPER_DOMAIN, mapping, source="paper.pddl")
    message = str(err.value)
    assert fragment in message
    assert message.startswith("paper.pddl mapping")
    assert "\n" not in message


def test_unreadable_domain_files_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(DomainError, match=r"nowhere\.pddl: cannot read"):
        load_domain(tmp_path / "nowhere.pddl")
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain broken) (:action")
    with pytest.raises(DomainError, match=r"bad\.pddl: not a PDDL domain"):
        load_domain(bad)


@dataclass(frozen=True)
class _Ref:
    pddl: Path
    mapping: Path | None


@dataclass(frozen=True)
class _World:
    domain: object


def test_resolve_domain_of_a_world(tmp_path: Path) -> None:
    assert resolve_domain(_World("indoor")) is builtin_domain("indoor")
    pddl, mapping = _write(tmp_path, PAPER_DOMAIN, PAPER_MAPPING)
    own = resolve_domain(_World(_Ref(pddl, mapping)))
    assert isinstance(own, Domain)
    assert own.name == "paper"
    assert own.operator("switch").performer == "person"


def test_resolve_domain_of_the_shipped_worlds() -> None:
    world = pytest.importorskip("multihier.world")
    for name in ("office", "wheelchair"):
        assert resolve_domain(world.load_example(name)).name == "indoor"


def test_is_pddl_name() -> None:
    assert is_pddl_name("robot-at")
    assert is_pddl_name("e1")
    assert not is_pddl_name("1e")
    assert not is_pddl_name("Sam's")


def test_a_world_file_naming_its_own_domain(tmp_path: Path) -> None:
    world = pytest.importorskip("multihier.world")
    _write(tmp_path, PAPER_DOMAIN, PAPER_MAPPING)
    (tmp_path / "lab.yaml").write_text(
        "format: multihier-world/1\n"
        "name: lab\n"
        "domain: {pddl: paper.pddl, mapping: paper.yaml}\n"
        "initial: {robot: a}\n"
        "vertices: [{id: a}, {id: b, annotations: {light: 'on'}}]\n"
        "edges: [{between: [a, b]}]\n"
    )
    w = world.load_world(tmp_path / "lab.yaml")
    d = resolve_domain(w)
    assert d.name == "paper"
    assert d.operator("switch").performer == "person"
    facts = {str(f) for f in psi_o(w.model.ground, d)}
    assert facts == {
        "(location a)",
        "(location b)",
        "(navigable a b)",
        "(navigable b a)",
        "(lit b)",
    }
