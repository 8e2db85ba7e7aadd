"""The planning layer (Sec. II-B, III-A): planning domains, the graph-state functor Ψ,
planning problems and their PDDL text, plans and plan schemas, embedded planners.

- ``domain``: a planning domain (PDDL text, operators, who performs them).
- ``gamma``: its Γ mapping (edge types and vertex annotations to predicates).
- ``state``: facts, Γv, Γe, β, Ψo, and Ψa (the state abstraction: κ, τ).
- ``problem``: planning problems built from any graph, the name map.
- ``pddl_text``: the PDDL text of a problem (three dialects), unified-planning, plan validation.
- ``goal``: a person's goal, read and refined to the ground.
- ``plan``: actions, plans, plan schemas, ActionUp/PlanUp, ActionDown/PlanDown.
- ``planners``: the embedded planners.
"""
