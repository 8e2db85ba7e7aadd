"""Plans, plan schemas, ActionUp/PlanUp and ActionDown/PlanDown on hand-built levels (Sec. III)."""

from __future__ import annotations

from collections.abc import Iterable

import pytest

from multihier.errors import AbstractionError, MultihierError, UnknownSymbolError
from multihier.model import Abstraction, AnnotatedGraph, Edge, Hierarchy, Vertex
from multihier.planning.plan import (
    Action,
    Plan,
    PlanError,
    TooManyPlansError,
    action_down,
    action_up,
    iter_plan_down,
    plan_down,
    plan_down_count,
    plan_refinements,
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
from state_abstractions import OPERATORS, GraphStateAbstraction


def act(text: str) -> Action:
    name, *args = text.split()
    return Action(name, tuple(args))


def plan(*actions: str) -> Plan:
    return Plan(tuple(act(a) for a in actions))


def sets(*members: Iterable[str]) -> tuple[frozenset[str], ...]:
    return tuple(frozenset(m) for m in members)


def office_levels() -> Hierarchy:
    """Levels L2 (b1..b5, a key box k1 in b1, a person p1 in b5) and L3 (c1, c2) shaped as the
    office world's planning hierarchy, and a top level L4 with the single symbol d1."""
    places = [Vertex(b, "place") for b in ("b1", "b2", "b3", "b4", "b5")]
    nav = [("b1", "b2"), ("b2", "b3"), ("b3", "b4"), ("b3", "b5"), ("b4", "b5")]
    edges = [Edge(f"{i}-{j}", i, j, "nav") for i, j in nav]
    edges += [Edge(f"{j}-{i}", j, i, "nav") for i, j in nav]
    edges += [Edge("k1@b1", "k1", "b1", "at"), Edge("p1@b5", "p1", "b5", "at")]
    l2 = AnnotatedGraph([*places, Vertex("k1", "keybox"), Vertex("p1", "person")], edges)
    a3 = Abstraction.from_grouping(l2, {"c1": ["b1", "b2", "k1"], "c2": ["b3", "b4", "b5", "p1"]})
    a4 = Abstraction.from_grouping(a3.upper, {"d1": ["c1", "c2"]})
    return Hierarchy("planning", "planning", [a3, a4], level_names=["L2", "L3", "L4"])


@pytest.fixture
def l2_l3() -> GraphStateAbstraction:
    return GraphStateAbstraction(office_levels().abstraction("L2", "L3"))


PAPER_SIX = {
    plan("GO b1 b3"),
    plan("GO b1 b4"),
    plan("GO b1 b5"),
    plan("GO b2 b3"),
    plan("GO b2 b4"),
    plan("GO b2 b5"),
}

GO_C1_C2 = plan("GO c1 c2")

PAPER_SCHEMA = "(GO {b1, b2} {b3, b4, b5})"


def only_places(_i: int, _j: int, b: str) -> bool:
    return b.startswith("b")


# -- values ----------------------------------------------------------------------------------------


def test_action_keeps_its_name_in_lower_case_and_prints_it_upper_case() -> None:
    a = Action("GO", ("b1", "b3"))
    assert a == Action("go", ("b1", "b3"))
    assert a.name == "go"
    assert str(a) == "(GO b1 b3)"
    assert hash(a) == hash(Action("Go", ("b1", "b3")))


def test_malformed_actions_are_refused_naming_the_culprit() -> None:
    with pytest.raises(PlanError, match="'b 1'"):
        Action("go", ("b 1", "b3"))
    with pytest.raises(PlanError, match="action name"):
        Action("", ())
    with pytest.raises(PlanError, match="holds actions"):
        Plan(("go b1 b3",))  # type: ignore[arg-type]


def test_plans_print_in_the_paper_notation() -> None:
    assert str(plan("GO b1 b2", "GO b2 b3")) == "(GO b1 b2) (GO b2 b3)"
    assert str(Plan()) == "{}"
    assert plan("GO b1 b2", "GO b2 b3").symbols() == {"b1", "b2", "b3"}


def test_schema_actions_print_sorted_sets_and_singletons_bare() -> None:
    a = SchemaAction("go", sets({"b5", "b3", "b4"}, {"b2"}))
    assert str(a) == "(GO {b3, b4, b5} b2)"
    assert str(SchemaAction("ask", sets({"p2", "p1"}, {"k1"}, set()))) == "(ASK {p1, p2} k1 {})"
    assert str(PlanSchema((a, a))) == "(GO {b3, b4, b5} b2) (GO {b3, b4, b5} b2)"
    assert str(PlanSchema()) == "{}"


def test_a_schema_counts_and_covers_its_plans() -> None:
    s = PlanSchema((SchemaAction("GO", sets({"b1", "b2"}, {"b3", "b4", "b5"})),))
    assert s.count == 6
    assert set(expand(s)) == PAPER_SIX
    assert s.covers(plan("GO b2 b4"))
    assert not s.covers(plan("GO b3 b4"))
    assert not s.covers(plan("OPEN b1 b3"))
    assert not s.covers(plan("GO b1 b3", "GO b1 b3"))
    assert PlanSchema.from_plan(plan("GO b1 b3")).count == 1
    assert list(expand(PlanSchema.from_plan(plan("GO b1 b3")))) == [plan("GO b1 b3")]


# -- the paper's example (Sec. III-B) --------------------------------------------------------------


def test_plan_down_of_go_c1_c2_is_the_six_plans_of_the_paper(l2_l3: GraphStateAbstraction) -> None:
    down = plan_down(GO_C1_C2, l2_l3, allowed=only_places)
    assert down == PAPER_SIX
    assert plan_down_count(GO_C1_C2, l2_l3, allowed=only_places) == 6


def test_the_six_plans_compress_to_the_paper_schema(l2_l3: GraphStateAbstraction) -> None:
    schemas = compress(plan_down(GO_C1_C2, l2_l3, allowed=only_places))
    assert [str(s) for s in schemas] == [PAPER_SCHEMA]
    assert str(plan_down_schema(GO_C1_C2, l2_l3, allowed=only_places)) == PAPER_SCHEMA
    assert schemas == (plan_down_schema(GO_C1_C2, l2_l3, allowed=only_places),)


def test_without_a_type_filter_objects_inside_a_region_are_refinements_too(
    l2_l3: GraphStateAbstraction,
) -> None:
    down = plan_down(GO_C1_C2, l2_l3)
    assert len(down) == 3 * 4
    assert plan("GO k1 p1") in down
    assert str(plan_down_schema(GO_C1_C2, l2_l3)) == "(GO {b1, b2, k1} {b3, b4, b5, p1})"


def test_plan_up_undoes_plan_down_on_the_paper_example(l2_l3: GraphStateAbstraction) -> None:
    for p in PAPER_SIX:
        assert plan_up(p, l2_l3, OPERATORS) == GO_C1_C2


def test_go_is_not_abstracted_to_a_level_with_one_symbol() -> None:
    # Fig. 7, level 3 "N/A": no nav edge crosses between supervertices of L4, so τ(nav) is
    # undefined; the local predicates of ASK are still abstracted.
    top = GraphStateAbstraction(office_levels().abstraction("L3", "L4"), frozenset({"nav"}))
    assert action_up(act("GO c1 c2"), top, OPERATORS) is None
    assert action_up(act("ASK c2 c2 c2"), top, OPERATORS) == act("ASK d1 d1 d1")
    result = plan_up_partial(plan("GO c1 c2", "ASK c2 c2 c2"), top, OPERATORS)
    assert result.undefined == (0,)
    assert result.plan is None
    assert result.defined == plan("ASK d1 d1 d1")
    assert str(result) == "N/A (ASK d1 d1 d1)"
    assert plan_up(plan("GO c1 c2", "ASK c2 c2 c2"), top, OPERATORS) is None


def test_action_up_is_undefined_where_kappa_is() -> None:
    l2 = office_levels().levels[0]
    half = GraphStateAbstraction(Abstraction.from_grouping(l2, {"c1": ["b1", "b2"]}))
    assert action_up(act("GO b1 b2"), half, OPERATORS) == act("GO c1 c1")
    assert action_up(act("GO b2 b3"), half, OPERATORS) is None
    assert plan_up_partial(plan("GO b1 b2", "GO b2 b3"), half, OPERATORS).undefined == (1,)


def test_action_up_names_an_unknown_operator(l2_l3: GraphStateAbstraction) -> None:
    with pytest.raises(UnknownSymbolError, match=r"'goo'.*'go'"):
        action_up(act("GOO b1 b3"), l2_l3, OPERATORS)
    upper_case = {k.upper(): v for k, v in OPERATORS.items()}
    assert action_up(act("GO b1 b3"), l2_l3, upper_case) == act("GO c1 c2")


def test_plan_up_composes_along_the_hierarchy() -> None:
    h = office_levels()
    step2 = GraphStateAbstraction(h.abstraction("L2", "L3"))
    step3 = GraphStateAbstraction(h.abstraction("L3", "L4"))
    both = GraphStateAbstraction(h.abstraction("L2", "L4"))
    p = plan("GO b1 b2", "TAKE k1 k1 b1", "GO b2 b3")
    once = plan_up(p, step2, OPERATORS)
    assert once == plan("GO c1 c1", "TAKE c1 c1 c1", "GO c1 c2")
    assert plan_up(once, step3, OPERATORS) == plan_up(p, both, OPERATORS)
    assert plan_up(p, both, OPERATORS) == plan("GO d1 d1", "TAKE d1 d1 d1", "GO d1 d1")


# -- ActionDown and PlanDown -----------------------------------------------------------------------


def test_action_down_refines_repeated_parameters_alike(l2_l3: GraphStateAbstraction) -> None:
    down = action_down(act("ASK c2 c1 c2"), l2_l3)
    assert len(down) == 4 * 3
    assert all(a.args[0] == a.args[2] for a in down)
    assert act("ASK p1 k1 p1") in down
    assert act("ASK p1 k1 b3") not in down


def test_action_down_filters_by_position(l2_l3: GraphStateAbstraction) -> None:
    def no_b4_as_target(j: int, b: str) -> bool:
        return b.startswith("b") and not (j == 1 and b == "b4")

    down = action_down(act("GO c1 c2"), l2_l3, no_b4_as_target)
    assert down == {p.actions[0] for p in PAPER_SIX} - {act("GO b1 b4"), act("GO b2 b4")}
    assert action_down(act("GO c1 c2"), l2_l3, lambda _j, _b: False) == frozenset()


def test_plan_down_refines_one_symbol_alike_across_the_plan(l2_l3: GraphStateAbstraction) -> None:
    there_and_back = plan("GO c1 c2", "GO c2 c1")
    down = plan_down(there_and_back, l2_l3, allowed=only_places)
    assert len(down) == 6
    assert plan("GO b1 b4", "GO b4 b1") in down
    assert plan("GO b1 b4", "GO b5 b1") not in down
    assert all(p.actions[0].args == p.actions[1].args[::-1] for p in down)
    # The compact form cannot say "alike": it contains more plans than PlanDown ...
    schema = plan_down_schema(there_and_back, l2_l3, allowed=only_places)
    assert str(schema) == "(GO {b1, b2} {b3, b4, b5}) (GO {b3, b4, b5} {b1, b2})"
    assert schema.count == 36
    assert down < set(expand(schema))
    # ... while compressing PlanDown is exact.
    schemas = compress(down)
    assert {p for s in schemas for p in expand(s)} == down
    assert sum(s.count for s in schemas) == 6


def test_plan_down_filter_rejects_a_symbol(l2_l3: GraphStateAbstraction) -> None:
    # Sec. III-B, 2): the user rejects b4.
    def not_b4(i: int, j: int, b: str) -> bool:
        return only_places(i, j, b) and b != "b4"

    down = plan_down(GO_C1_C2, l2_l3, allowed=not_b4)
    assert down == PAPER_SIX - {plan("GO b1 b4"), plan("GO b2 b4")}
    assert str(plan_down_schema(GO_C1_C2, l2_l3, allowed=not_b4)) == "(GO {b1, b2} {b3, b5})"
    assert plan_refinements(GO_C1_C2, l2_l3, allowed=not_b4) == {
        "c1": ("b1", "b2"),
        "c2": ("b3", "b5"),
    }


def test_plan_down_refuses_to_enumerate_past_the_limit(l2_l3: GraphStateAbstraction) -> None:
    long_plan = plan(*["GO c1 c2", "GO c2 c1"] * 3)
    assert plan_down_count(long_plan, l2_l3) == 12
    assert len(plan_down(long_plan, l2_l3, limit=12)) == 12
    wide = Plan((Action("go", ("c1", "c2")), Action("ask", ("c2", "c1", "c1"))))
    assert plan_down_count(wide, l2_l3) == 12
    with pytest.raises(TooManyPlansError, match=r"yields 12 plans, more than the limit of 5"):
        plan_down(wide, l2_l3, limit=5)
    with pytest.raises(MultihierError):
        plan_down(GO_C1_C2, l2_l3, limit=0)


def test_iter_plan_down_is_lazy_and_ordered(l2_l3: GraphStateAbstraction) -> None:
    plans = iter_plan_down(GO_C1_C2, l2_l3, allowed=only_places)
    assert next(plans) == plan("GO b1 b3")
    assert list(plans) == sorted(PAPER_SIX)[1:]


def test_refining_a_symbol_without_subsymbols_is_an_error(l2_l3: GraphStateAbstraction) -> None:
    with pytest.raises(AbstractionError, match=r"'b1' \(parameter 1 of \(GO b1 c2\)\)"):
        action_down(act("GO b1 c2"), l2_l3)
    with pytest.raises(AbstractionError, match=r"'zz' \(parameter 2 of action 2, \(GO c2 zz\)\)"):
        plan_down(plan("GO c1 c2", "GO c2 zz"), l2_l3)
    with pytest.raises(AbstractionError, match="'zz'"):
        iter_plan_down(plan("GO zz c2"), l2_l3)


def test_the_empty_plan_refines_and_abstracts_to_itself(l2_l3: GraphStateAbstraction) -> None:
    assert plan_down(Plan(), l2_l3) == {Plan()}
    assert plan_up(Plan(), l2_l3, OPERATORS) == Plan()
    assert compress([Plan()]) == (PlanSchema(),)
    assert compress([]) == ()


# -- schemas ---------------------------------------------------------------------------------------


def test_compress_keeps_plans_of_other_names_or_lengths_apart() -> None:
    plans = {plan("GO b1 b3"), plan("GO b2 b3"), plan("OPEN b1 b3"), plan("GO b1 b3", "GO b3 b4")}
    assert [str(s) for s in compress(plans)] == [
        "(GO {b1, b2} b3)",
        "(OPEN b1 b3)",
        "(GO b1 b3) (GO b3 b4)",
    ]


def test_compress_of_a_set_that_is_no_product_is_exact_and_disjoint() -> None:
    plans = {plan("GO b1 b3"), plan("GO b1 b4"), plan("GO b2 b3")}
    schemas = compress(plans)
    assert len(schemas) == 2
    assert [p for s in schemas for p in expand(s)].count(plan("GO b1 b3")) == 1
    assert {p for s in schemas for p in expand(s)} == plans
    assert compress(sorted(plans, reverse=True)) == schemas
    diagonal = {plan("GO b1 b3"), plan("GO b2 b4")}
    assert {str(s) for s in compress(diagonal)} == {"(GO b1 b3)", "(GO b2 b4)"}


def test_schema_up_translates_a_schema_as_a_whole(l2_l3: GraphStateAbstraction) -> None:
    s = PlanSchema(
        (
            SchemaAction("go", sets({"b1", "b2"}, {"b2", "b3"})),
            SchemaAction("take", sets({"k1"}, {"k1"}, {"b1"})),
        )
    )
    up = schema_up(s, l2_l3, OPERATORS)
    assert up is not None
    assert str(up) == "(GO c1 {c1, c2}) (TAKE c1 c1 c1)"
    assert set(expand(up)) == {plan_up(p, l2_l3, OPERATORS) for p in expand(s)}
    no_nav = GraphStateAbstraction(l2_l3.abstraction, frozenset({"nav"}))
    assert schema_up(s, no_nav, OPERATORS) is None
    outside = PlanSchema((SchemaAction("go", sets({"b1", "c1"}, {"b3"})),))
    assert schema_up(outside, l2_l3, OPERATORS) is None


# -- the office world ------------------------------------------------------------------------------


def test_paper_example_on_the_office_world() -> None:
    from multihier.world import load_example

    h = load_example("office").model.hierarchy("planning")
    sa = GraphStateAbstraction(h.abstraction("L2", "L3"))
    assert plan_down(GO_C1_C2, sa) == PAPER_SIX
    assert [str(s) for s in compress(plan_down(GO_C1_C2, sa))] == [PAPER_SCHEMA]


def test_fig_7_translations_of_go_c1_c2_on_the_office_world() -> None:
    # (GO c1 c2) of planning L3 refined to the ground, then abstracted up the employee's
    # hierarchy with the real Ψa and the indoor domain's operators.
    from multihier.planning.domain import resolve_domain
    from multihier.planning.plan import StateAbstractionLike
    from multihier.planning.state import psi_a
    from multihier.world import load_example

    world = load_example("office")
    domain = resolve_domain(world)
    operators = domain.operator_table()
    planning = world.model.hierarchy("planning")
    employee = world.model.hierarchy("employee")
    down: StateAbstractionLike = psi_a(planning.abstraction(0, "L3"), domain)
    ground = plan_down(GO_C1_C2, down, limit=1000)
    assert len(ground) == plan_down_count(GO_C1_C2, down) == 7 * 13
    schema = plan_down_schema(GO_C1_C2, down)
    assert set(expand(schema)) == ground

    def translations(level: int) -> list[str]:
        up: StateAbstractionLike = psi_a(employee.abstraction(0, level), domain)
        images = {plan_up(p, up, operators) for p in ground}
        direct = schema_up(schema, up, operators)
        if None in images:
            assert images == {None}
            assert direct is None
            return ["N/A"]
        assert direct is not None
        assert compress(p for p in images if p is not None) == (direct,)
        return [
            ", ".join(sorted(employee.label(s) for s in members))
            for members in direct.actions[0].args
        ]

    assert translations(1) == [
        "East Corridor, Hall, Room 3, West Corridor",
        "East Corridor, Room 1, Room 2, Room 4, Sam's Office, West Corridor",
    ]
    assert translations(2) == ["East, Middle, West", "East, Middle, West"]
    assert translations(3) == ["N/A"]
