"""Test support for plans: a state abstraction straight from a graph abstraction, and the
indoor domain's operator table (action name -> predicates of its pre ∪ post conditions) and
the number of parameters of each operator."""

from __future__ import annotations

from dataclasses import dataclass, field

from multihier.model import Abstraction
from multihier.planning.domain import builtin_domain

INDOOR = builtin_domain("indoor")
OPERATORS = dict(INDOOR.operator_table())
ARITY = {name: len(INDOOR.operator(name).parameters) for name in OPERATORS}


@dataclass(frozen=True)
class GraphStateAbstraction:
    """κ = ν, κ⁻¹ = ν⁻¹ of a graph abstraction; τ the identity except on ``undefined``."""

    abstraction: Abstraction
    undefined: frozenset[str] = field(default_factory=frozenset)

    def kappa(self, param: str) -> str | None:
        return self.abstraction.supervertex(param)

    def kappa_inverse(self, param: str) -> frozenset[str]:
        return self.abstraction.subvertices(param)

    def tau(self, predicate: str) -> str | None:
        return None if predicate in self.undefined else predicate
