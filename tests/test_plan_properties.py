"""The laws of plan translation (Sec. III-A), on random abstractions and random plans."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from multihier.model import Abstraction, AnnotatedGraph
from multihier.planning.plan import (
    Action,
    Plan,
    action_down,
    action_up,
    plan_down,
    plan_down_count,
    plan_up,
    plan_up_partial,
)
from multihier.planning.schema import (
    PlanSchema,
    SchemaAction,
    compress,
    expand,
    plan_down_schema,
    schema_up,
)
from state_abstractions import ARITY, OPERATORS, GraphStateAbstraction
from strategies import graphs, grouping_abstractions

# -- strategies ------------------------------------------------------------------------------------


@st.composite
def abstractions(draw: st.DrawFn) -> Abstraction:
    return draw(grouping_abstractions(draw(graphs(max_vertices=7))))


def actions_over(symbols: list[str]) -> st.SearchStrategy[Action]:
    return st.sampled_from(sorted(ARITY)).flatmap(
        lambda name: st.lists(
            st.sampled_from(symbols), min_size=ARITY[name], max_size=ARITY[name]
        ).map(lambda args: Action(name, tuple(args)))
    )


def plans_over(symbols: list[str], max_size: int = 3) -> st.SearchStrategy[Plan]:
    return st.lists(actions_over(symbols), max_size=max_size).map(lambda a: Plan(tuple(a)))


@st.composite
def abstract_plans(draw: st.DrawFn) -> tuple[GraphStateAbstraction, Plan]:
    """A random abstraction and a random plan over the symbols of its upper level."""
    a = draw(abstractions())
    return GraphStateAbstraction(a), draw(plans_over(sorted(a.upper.vertices)))


@st.composite
def schemas(draw: st.DrawFn) -> PlanSchema:
    """A random schema with non-empty sets over a small alphabet."""
    alphabet = st.sampled_from(["a", "b", "c", "d"])
    names = draw(st.lists(st.sampled_from(sorted(ARITY)), max_size=3))
    return PlanSchema(
        tuple(
            SchemaAction(
                n,
                tuple(
                    frozenset(draw(st.sets(alphabet, min_size=1, max_size=3)))
                    for _ in range(ARITY[n])
                ),
            )
            for n in names
        )
    )


@st.composite
def two_level_plans(draw: st.DrawFn) -> tuple[tuple[Abstraction, Abstraction], Plan]:
    """Two abstractions in a row and a random plan over the symbols of the top level."""
    a1 = draw(abstractions())
    a2 = draw(grouping_abstractions(a1.upper, prefix="t."))
    return (a1, a2), draw(plans_over(sorted(a2.upper.vertices)))


@st.composite
def upper_actions(draw: st.DrawFn) -> tuple[Abstraction, Action]:
    """A random abstraction and a random action over the symbols of its upper level."""
    a = draw(abstractions())
    return a, draw(actions_over(sorted(a.upper.vertices)))


@st.composite
def lower_schemas(draw: st.DrawFn) -> tuple[Abstraction, PlanSchema]:
    """A random abstraction and a random schema over the symbols of its lower level."""
    a = draw(abstractions())
    symbols = st.sets(st.sampled_from(sorted(a.lower.vertices)), min_size=1, max_size=3)
    names = draw(st.lists(st.sampled_from(sorted(ARITY)), max_size=2))
    acts = [
        SchemaAction(n, tuple(frozenset(draw(symbols)) for _ in range(ARITY[n]))) for n in names
    ]
    return a, PlanSchema(tuple(acts))


# -- PlanUp undoes PlanDown ------------------------------------------------------------------------


@settings(deadline=None)  # generation dominates; keep a loaded machine from flaking
@given(abstract_plans())
def test_plan_up_of_every_refinement_is_the_abstract_plan(
    case: tuple[GraphStateAbstraction, Plan],
) -> None:
    sa, p = case
    down = plan_down(p, sa)
    assert down
    for q in down:
        assert plan_up(q, sa, OPERATORS) == p


# -- ActionDown meets the conditions of the paper --------------------------------------------------


@settings(deadline=None)
@given(upper_actions())
def test_action_down_meets_every_condition(case: tuple[Abstraction, Action]) -> None:
    abstraction, a = case
    sa = GraphStateAbstraction(abstraction)
    down = action_down(a, sa)
    refine = [sa.kappa_inverse(s) for s in a.args]
    for r in down:
        assert len(r.args) == len(a.args)  # same length
        assert r.name == a.name  # same name
        assert all(b in refine[j] for j, b in enumerate(r.args))  # SP(a')[j] ∈ κ⁻¹(SP(a)[j])
        for x1, x2 in ((x1, x2) for x1 in range(len(a.args)) for x2 in range(len(a.args))):
            if a.args[x1] == a.args[x2]:
                assert r.args[x1] == r.args[x2]  # repeated parameters alike
    # The union of the refined parameters is the union of the refinements of the parameters.
    assert {b for r in down for b in r.args} == set().union(*refine)
    # Every refinement of every parameter appears, at that parameter.
    for j, subs in enumerate(refine):
        assert {r.args[j] for r in down} == subs
    # All combinations: as many actions as choices of one subsymbol per distinct parameter.
    assert len(down) == math.prod(len(sa.kappa_inverse(s)) for s in set(a.args))


@settings(deadline=None)
@given(
    upper_actions(),
    st.sets(st.tuples(st.integers(0, 2), st.sampled_from([f"v{i}" for i in range(7)]))),
)
def test_action_down_with_a_filter_keeps_exactly_the_allowed_refinements(
    case: tuple[Abstraction, Action], forbidden: set[tuple[int, str]]
) -> None:
    abstraction, a = case
    sa = GraphStateAbstraction(abstraction)

    def allowed(j: int, b: str) -> bool:
        return (j, b) not in forbidden

    expected = {r for r in action_down(a, sa) if all(allowed(j, b) for j, b in enumerate(r.args))}
    assert action_down(a, sa, allowed) == expected


# -- PlanDown meets the conditions of the paper ----------------------------------------------------


@settings(deadline=None)
@given(abstract_plans())
def test_plan_down_meets_every_condition(case: tuple[GraphStateAbstraction, Plan]) -> None:
    sa, p = case
    down = plan_down(p, sa)
    for q in down:
        assert len(q) == len(p)
        for a_q, a_p in zip(q, p, strict=True):
            assert a_q in action_down(a_p, sa)
        # x1/x2: parameters that abstract to one symbol are one subsymbol.
        params = [b for a in q for b in a.args]
        for b1 in params:
            for b2 in params:
                if sa.kappa(b1) == sa.kappa(b2):
                    assert b1 == b2
    # Every refinement of every action appears at its position in some refined plan.
    for i, a_p in enumerate(p):
        assert {q.actions[i] for q in down} == action_down(a_p, sa)
    # All combinations, counted without enumerating.
    assert (
        len(down)
        == plan_down_count(p, sa)
        == math.prod(len(sa.kappa_inverse(s)) for s in p.symbols())
    )


@settings(deadline=None)
@given(abstract_plans(), st.sets(st.sampled_from([f"v{i}" for i in range(7)])))
def test_plan_down_with_a_filter_keeps_exactly_the_allowed_plans(
    case: tuple[GraphStateAbstraction, Plan], forbidden: set[str]
) -> None:
    sa, p = case

    def allowed(_i: int, _j: int, b: str) -> bool:
        return b not in forbidden

    expected = {q for q in plan_down(p, sa) if not q.symbols() & forbidden}
    assert plan_down(p, sa, allowed=allowed) == expected
    assert plan_down_count(p, sa, allowed=allowed) == len(expected)


@settings(deadline=None)
@given(two_level_plans())
def test_plan_down_and_plan_up_compose_along_abstractions(
    case: tuple[tuple[Abstraction, Abstraction], Plan],
) -> None:
    (a1, a2), p = case
    s1, s2, both = (GraphStateAbstraction(a) for a in (a1, a2, a2 @ a1))
    stepwise = {r for q in plan_down(p, s2) for r in plan_down(q, s1)}
    assert plan_down(p, both) == stepwise
    for r in stepwise:
        middle = plan_up(r, s1, OPERATORS)
        assert middle is not None
        assert plan_up(middle, s2, OPERATORS) == plan_up(r, both, OPERATORS) == p


# -- schemas ---------------------------------------------------------------------------------------


@settings(deadline=None)
@given(abstract_plans())
def test_plan_down_schema_is_the_smallest_product_containing_plan_down(
    case: tuple[GraphStateAbstraction, Plan],
) -> None:
    sa, p = case
    down = plan_down(p, sa)
    schema = plan_down_schema(p, sa)
    assert all(schema.covers(q) for q in down)
    for i, a in enumerate(schema):
        for j, members in enumerate(a.args):
            assert members == {q.actions[i].args[j] for q in down}
    args = [s for a in p for s in a.args]
    linked = any(args.count(s) > 1 and len(sa.kappa_inverse(s)) > 1 for s in args)
    # Containing PlanDown, the schema stands for exactly PlanDown iff it counts as many plans.
    assert (schema.count == len(down)) is not linked
    assert {r for s in compress(down) for r in expand(s)} == down


@settings(deadline=None)
@given(schemas())
def test_compress_of_an_expanded_schema_is_the_schema(s: PlanSchema) -> None:
    plans = list(expand(s))
    assert len(plans) == len(set(plans)) == s.count
    assert all(s.covers(q) for q in plans)
    assert compress(plans) == (s,)
    assert compress(reversed(plans)) == (s,)


@settings(deadline=None)
@given(st.sets(plans_over(["a", "b", "c"], max_size=2), max_size=30))
def test_compress_is_exact_and_disjoint_on_any_set(plans: set[Plan]) -> None:
    result = compress(plans)
    expanded = [q for s in result for q in expand(s)]
    assert set(expanded) == plans
    assert len(expanded) == len(plans) == sum(s.count for s in result)
    assert compress(sorted(plans, reverse=True)) == result


@settings(deadline=None)
@given(lower_schemas())
def test_schema_up_is_plan_up_of_every_plan_of_the_schema(
    case: tuple[Abstraction, PlanSchema],
) -> None:
    abstraction, s = case
    sa = GraphStateAbstraction(abstraction)
    up = schema_up(s, sa, OPERATORS)
    assert up is not None
    assert set(expand(up)) == {plan_up(q, sa, OPERATORS) for q in expand(s)}


# -- ActionUp is partial ---------------------------------------------------------------------------


@settings(deadline=None)
@given(abstractions(), st.data())
def test_action_up_is_undefined_when_tau_is_undefined_on_one_predicate(
    abstraction: Abstraction, data: st.DataObject
) -> None:
    sa = GraphStateAbstraction(abstraction)
    name = data.draw(st.sampled_from(sorted(OPERATORS)))
    lower = st.sampled_from(sorted(abstraction.lower.vertices))
    a = Action(name, tuple(data.draw(lower) for _ in range(ARITY[name])))
    up = action_up(a, sa, OPERATORS)
    assert up == Action(name, tuple(abstraction.nu[b] for b in a.args))
    missing = data.draw(st.sampled_from(sorted(OPERATORS[name])))
    others = data.draw(st.sets(st.sampled_from(["nav", "at", "holds", "in", "holding"])))
    partial = GraphStateAbstraction(abstraction, frozenset({missing, *others}))
    assert action_up(a, partial, OPERATORS) is None
    assert plan_up(Plan((a,)), partial, OPERATORS) is None
    assert plan_up_partial(Plan((a, a)), partial, OPERATORS).undefined == (0, 1)


@settings(deadline=None)
@given(graphs(max_vertices=7), st.data())
def test_action_up_is_undefined_exactly_where_kappa_is(
    g: AnnotatedGraph, data: st.DataObject
) -> None:
    grouped = data.draw(st.sets(st.sampled_from(sorted(g.vertices))))
    sa = GraphStateAbstraction(Abstraction.from_grouping(g, {"top": sorted(grouped)}))
    p = data.draw(plans_over(sorted(g.vertices), max_size=4))
    result = plan_up_partial(p, sa, OPERATORS)
    assert result.undefined == tuple(i for i, a in enumerate(p) if not set(a.args) <= grouped)
    assert (result.plan is None) == bool(result.undefined)
    assert result.defined == Plan(
        tuple(Action(a.name, ("top",) * len(a.args)) for a in p if set(a.args) <= grouped)
    )
    assert plan_up(p, sa, OPERATORS) == result.plan
