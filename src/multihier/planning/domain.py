"""Planning domains: PDDL text, operators, and the Γ mapping from graphs to facts (Sec. II-B).

A :class:`Domain` holds the PDDL domain text as written (handed to planners unchanged), what
multihier reads from it (types, predicates, functions, operators, parsed with the ``pddl``
package so that a person's own domain works too) and its Γ mapping
(:mod:`multihier.planning.gamma`: how a graph's edges and vertices become facts, who performs
each operator). Built-in domains live in ``multihier/planning/domains/``; a world names one, or
its own PDDL file and mapping file (``docs/domains.md``).

>>> indoor = builtin_domain("indoor")
>>> indoor.operator("go").performer, sorted(indoor.operator("go").predicates)
('robot', ['closed', 'nav', 'robot-at'])
>>> indoor.edge_gamma("nav")
EdgeGamma(edge_type='nav', ini=None, ter=None, relation='nav', local=False, weight='dist')
"""

from __future__ import annotations

import difflib
import functools
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any, Protocol

from multihier.errors import UnknownSymbolError
from multihier.planning._pddl_parse import DomainError, PddlLiteral, parse_domain_text
from multihier.planning.gamma import EdgeGamma, VertexRule, read_gamma

__all__ = [
    "Domain",
    "DomainError",
    "EdgeGamma",
    "Operator",
    "PddlLiteral",
    "VertexRule",
    "builtin_domain",
    "builtin_names",
    "domain_from_text",
    "is_pddl_name",
    "load_domain",
    "resolve_domain",
]

PDDL_KEYWORDS = frozenset((
    "and", "or", "not", "imply", "either", "exists", "forall", "when", "define", "domain",
    "problem", "object", "number", "increase", "decrease", "assign", "scale-up", "scale-down",
    "total-cost", "minimize", "maximize", "at", "over", "all", "start", "end", "always",
    "sometime", "within", "preference",
))  # fmt: skip


@dataclass(frozen=True, slots=True)
class Operator:
    """A planning operator: its parameters, who performs it, and the predicates it involves.

    ``predicates`` are the names of every predicate in pre ∪ eff (what ActionUp checks with τ).
    ``preconditions`` and ``effects`` are the literals when the operator is plain STRIPS with
    negation (a conjunction of literals), else None. ``cost_parameters`` are the parameters the
    action's cost depends on (the arguments of its cost function, e.g. ``?from ?to`` of
    ``(dist ?from ?to)``); empty for a constant cost.
    """

    name: str
    parameters: tuple[tuple[str, str], ...]
    performer: str
    predicates: frozenset[str]
    cost_parameters: tuple[str, ...] = ()
    preconditions: tuple[PddlLiteral, ...] | None = None
    effects: tuple[PddlLiteral, ...] | None = None


@dataclass(frozen=True)
class Domain:
    """A planning domain with its Γ mapping. Read-only; build with :func:`load_domain`."""

    name: str
    text: str
    requirements: frozenset[str]
    types: Mapping[str, str | None]
    predicates: Mapping[str, tuple[str, ...]]
    functions: Mapping[str, tuple[str, ...]]
    constants: Mapping[str, str]
    operators: Mapping[str, Operator]
    gamma: Mapping[str, EdgeGamma | None]
    vertex_rules: tuple[VertexRule, ...]
    robot_at: str
    root_type: str
    region_type: str
    type_map: Mapping[str, str] = field(default_factory=dict)
    cost_scale: int = 100
    source: str = ""

    def __hash__(self) -> int:
        return hash((self.name, self.text))

    def operator(self, name: str) -> Operator:
        """The operator called ``name``; raises UnknownSymbolError with suggestions."""
        try:
            return self.operators[name]
        except KeyError:
            raise UnknownSymbolError(
                name, f"the operators of domain {self.name!r}", _close(name, self.operators)
            ) from None

    def operator_table(self) -> Mapping[str, frozenset[str]]:
        """Action name -> names of the predicates in its pre ∪ eff (plan.py's OperatorTable)."""
        return MappingProxyType({n: op.predicates for n, op in self.operators.items()})

    def edge_gamma(self, edge_type: str) -> EdgeGamma | None:
        """Γe for ``edge_type``: the mapped one; else, when the domain has a binary predicate of
        that name (and the mapping does not set it to null), that predicate as Γe3, not local,
        without weight; else None (Γe is partial: such edges give no fact)."""
        if edge_type in self.gamma:
            return self.gamma[edge_type]
        if len(self.predicates.get(edge_type, ())) == 2:
            return EdgeGamma(edge_type, None, None, edge_type, local=False)
        return None

    @functools.cached_property
    def non_local_predicates(self) -> frozenset[str]:
        """Predicates that only the mapped non-local edge types yield (τ is defined for them
        only where an edge of such a type is abstracted). The default Γe of an unmapped edge
        type is non-local too; a state abstraction adds those of the types it meets."""
        local: set[str] = {self.robot_at}
        non_local: set[str] = set()
        for g in self.gamma.values():
            if g is not None:
                (local if g.local else non_local).update(g.predicates)
        for rule in self.vertex_rules:
            local.update(rule.facts)
        return frozenset(non_local - local)

    def pddl_type(self, vertex_type: str, *, abstract: bool = False) -> str:
        """The PDDL type of a vertex of ``vertex_type``: the mapped type, else the type of that
        name when the domain declares it, else the region type at an abstract level and the
        root type at the ground."""
        if vertex_type in self.type_map:
            return self.type_map[vertex_type]
        if vertex_type in self.types:
            return vertex_type
        return self.region_type if abstract else self.root_type

    def subtypes(self, pddl_type: str) -> frozenset[str]:
        """``pddl_type`` and every type declared below it."""
        out = {pddl_type}
        changed = True
        while changed:
            changed = False
            for t, parent in self.types.items():
                if parent in out and t not in out:
                    out.add(t)
                    changed = True
        return frozenset(out)

    @functools.cached_property
    def reserved_names(self) -> frozenset[str]:
        """Names an object must not take: PDDL keywords and the domain's own symbols."""
        return PDDL_KEYWORDS | frozenset(
            [
                self.name,
                *self.types,
                *self.predicates,
                *self.functions,
                *self.constants,
                *self.operators,
                "symbol",
            ]
        )


# -- loading ----------------------------------------------------------------------------------

_BUILTIN = {"indoor": ("indoor.pddl", "indoor.yaml")}


def builtin_names() -> list[str]:
    """The names of the built-in domains."""
    return sorted(_BUILTIN)


@functools.cache
def builtin_domain(name: str = "indoor") -> Domain:
    """The built-in domain ``name`` (shipped in ``multihier/planning/domains/``)."""
    if name not in _BUILTIN:
        raise UnknownSymbolError(name, "the built-in domains", _close(name, _BUILTIN))
    pddl_file, mapping_file = _BUILTIN[name]
    folder = resources.files("multihier.planning").joinpath("domains")
    text = folder.joinpath(pddl_file).read_text(encoding="utf-8")
    mapping = folder.joinpath(mapping_file).read_text(encoding="utf-8")
    return domain_from_text(text, mapping, source=f"built-in domain {name!r}")


def load_domain(pddl_path: str | Path, mapping_path: str | Path | None = None) -> Domain:
    """A domain read from a PDDL domain file and, optionally, its Γ mapping (YAML).

    Raises :class:`DomainError` naming the file for a missing or malformed file.
    """
    text = _read(Path(pddl_path))
    mapping = _read(Path(mapping_path)) if mapping_path is not None else None
    return domain_from_text(text, mapping, source=str(pddl_path))


def domain_from_text(text: str, mapping: str | None = None, *, source: str = "<string>") -> Domain:
    """A domain from PDDL text and the YAML text of its Γ mapping (None: the defaults)."""
    parsed = parse_domain_text(text, source)
    gamma = read_gamma(parsed, mapping, f"{source} mapping")
    operators = {
        name: Operator(
            name=name,
            parameters=op.parameters,
            performer=gamma.performers.get(name, "robot"),
            predicates=op.predicates,
            cost_parameters=op.cost_parameters,
            preconditions=op.preconditions,
            effects=op.effects,
        )
        for name, op in parsed.operators.items()
    }
    return Domain(
        name=parsed.name,
        text=text,
        requirements=parsed.requirements,
        types=MappingProxyType(dict(parsed.types)),
        predicates=MappingProxyType(dict(parsed.predicates)),
        functions=MappingProxyType(dict(parsed.functions)),
        constants=MappingProxyType(dict(parsed.constants)),
        operators=MappingProxyType(operators),
        gamma=gamma.edges,
        vertex_rules=gamma.vertex_rules,
        robot_at=gamma.robot_at,
        root_type=gamma.root_type,
        region_type=gamma.region_type,
        type_map=gamma.type_map,
        cost_scale=gamma.cost_scale,
        source=source,
    )


def _read(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DomainError(f"{path}: cannot read ({exc.strerror or exc})") from None


def _close(word: str, choices: Mapping[str, Any] | list[str]) -> list[str]:
    return difflib.get_close_matches(word, list(choices), n=3, cutoff=0.6)


# -- the domain of a world ---------------------------------------------------------------------


class _WorldLike(Protocol):
    @property
    def domain(self) -> Any: ...


def resolve_domain(world: _WorldLike) -> Domain:
    """The domain a world names: a built-in domain by name, or its own PDDL file and mapping
    file (a DomainRef, whose paths the world loader has already joined to the world file's
    folder)."""
    ref = world.domain
    if isinstance(ref, str):
        return builtin_domain(ref)
    if isinstance(ref, Domain):
        return ref
    return load_domain(ref.pddl, ref.mapping)


_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")


def is_pddl_name(word: str) -> bool:
    """True for a name PDDL readers accept: a letter, then letters, digits, ``_`` or ``-``."""
    return bool(_NAME.match(word))
