"""What the refinement of a segment needs at the ground: a narrow region and its support.

HPWA refines an abstract plan segment by segment (:mod:`.pddl_segments`). The ground problem
of a segment keeps, instead of every object under the abstract symbols it names:

- the **navigation vertices** (rooms) on shortest paths, in the ground's navigation graph,
  from where the agent is to where each object of the segment is
  (:meth:`Support.region`, a greedy Steiner tree; through the rooms under the segment's
  abstract symbols when those connect them, else through any room);
- the **gateways** of each of those vertices (:meth:`Support.gateways`): the objects that a
  navigation action (one whose precondition has a navigation predicate, ``gotoroom``) can
  bind next to it — a room's door places and their locations, not its other places;
- the **support** of every object kept (:meth:`Support.closure`): the objects that an action
  can bind next to it through the static relations of its precondition, without passing
  through a navigation vertex — a place's location, a location's place, a receptacle's
  location.

Both are computed by arc consistency over the static positive preconditions of the domain's
actions (constraints of one or two variables; others are ignored, which only keeps more), so
nothing is specific to a domain. An object whose binding wipes a domain out adds nothing (a
place that is not a door cannot be the start of a ``gotoroom``).

>>> from multihier.planning.pddl_graph import TINY_DOMAIN, TINY_PROBLEM, read_pddl
>>> s = Support(read_pddl(TINY_DOMAIN, TINY_PROBLEM))
>>> sorted(s.region(["r1"], ["r2"]))
['r1', 'r2']
>>> s.where("ball", s.problem_state())
'r1'
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass

from multihier.planning.pddl_graph import PddlProblem
from multihier.planning.planners.pddl_task import PddlTextError, literals, typed_list

__all__ = ["Support"]

Atom = tuple[str, ...]


@dataclass(frozen=True)
class _Schema:
    """An action as arc consistency sees it: parameter types, the static positive
    preconditions over variables only (one or two of them), and whether it navigates."""

    name: str
    types: Mapping[str, str]
    constraints: tuple[Atom, ...]
    navigates: bool


class Support:
    """Regions and supports over one PDDL problem (computed lazily, cached)."""

    def __init__(self, problem: PddlProblem) -> None:
        self.problem = problem
        self._facts: dict[str, set[Atom]] = {}
        self._index: dict[tuple[str, int, str], list[Atom]] = {}
        adjacency: dict[str, set[str]] = {}
        for entry in problem.init:
            if entry.numeric or entry.predicate not in problem.static:
                continue
            args = entry.objects
            self._facts.setdefault(entry.predicate, set()).add(args)
            for position, obj in enumerate(args):
                self._index.setdefault((entry.predicate, position, obj), []).append(args)
            if entry.predicate in problem.navigation and len(args) == 2 and args[0] != args[1]:
                adjacency.setdefault(args[0], set()).add(args[1])
                adjacency.setdefault(args[1], set()).add(args[0])
        self.adjacency: dict[str, tuple[str, ...]] = {
            v: tuple(sorted(ws)) for v, ws in adjacency.items()
        }
        self.navigation = frozenset(adjacency)
        every = {**problem.objects, **problem.constants}
        self.navigation_types = frozenset(every[v] for v in self.navigation if v in every)
        self._of_type: dict[str, set[str]] = {}
        for obj, kind in every.items():
            for t in (*problem.ancestors(kind), "object"):
                self._of_type.setdefault(t, set()).add(obj)
        self._schemas = tuple(self._schema(form) for form in problem.domain_sections[":action"])
        self._gateways: dict[str, frozenset[str]] = {}
        self._support: dict[str, frozenset[str]] = {}
        self._homes: dict[str, str] | None = None
        self._components: dict[tuple[str, str], tuple[frozenset[str], tuple[Atom, ...]]] = {}

    # -- states --------------------------------------------------------------------------

    def problem_state(self) -> set[Atom]:
        """Return the initial state of the problem as atoms (numeric entries left out)."""
        return {(e.predicate, *e.objects) for e in self.problem.init if not e.numeric}

    def where(self, obj: str, state: Iterable[Atom]) -> str | None:
        """Return the navigation vertex nearest to ``obj`` through the facts of ``state``
        (itself for a navigation vertex; ties by name), None when none is related."""
        if obj in self.navigation:
            return obj
        return self.where_all([obj], state).get(obj)

    def where_all(self, objects: Iterable[str], state: Iterable[Atom]) -> dict[str, str]:
        """Return :meth:`where` of each of ``objects`` (those related to no navigation vertex
        left out), reading ``state`` once."""
        linked: dict[str, set[str]] = {}
        for atom in state:
            args = atom[1:]
            for a in args:
                for b in args:
                    if a != b:
                        linked.setdefault(a, set()).add(b)
        found: dict[str, str] = {}
        for obj in objects:
            if obj in self.navigation:
                found[obj] = obj
                continue
            seen = {obj}
            layer = [obj]
            while layer and obj not in found:
                nxt: set[str] = set()
                for u in layer:
                    nxt.update(w for w in linked.get(u, ()) if w not in seen)
                hits = sorted(w for w in nxt if w in self.navigation)
                if hits:
                    found[obj] = hits[0]
                seen |= nxt
                layer = sorted(nxt)
        return found

    def homes(self) -> Mapping[str, str]:
        """Return :meth:`where` of every object through the static facts alone (an object
        that no static fact relates to a navigation vertex left out)."""
        if self._homes is None:
            facts = [(pred, *args) for pred, group in self._facts.items() for args in group]
            self._homes = self.where_all(sorted(self.problem.objects), facts)
        return self._homes

    # -- regions -------------------------------------------------------------------------

    def region(
        self,
        starts: Iterable[str],
        targets: Iterable[str],
        allowed: Collection[str] | None = None,
    ) -> frozenset[str]:
        """Return the navigation vertices of ``starts`` joined to each of ``targets`` by
        shortest paths (a greedy Steiner tree: the nearest target first), through
        ``allowed`` vertices when they connect it, else through any; a target that no path
        reaches is kept on its own."""
        tree = {s for s in starts if s in self.navigation}
        left = {t for t in targets if t in self.navigation} - tree
        if not tree and left:
            first = min(left)
            tree.add(first)
            left.discard(first)
        while left:
            path = self._nearest(tree, left, allowed)
            if path is None and allowed is not None:
                path = self._nearest(tree, left, None)
            if path is None:
                tree |= left
                break
            tree.update(path)
            left -= tree
        return frozenset(tree)

    def _nearest(
        self, tree: set[str], targets: set[str], allowed: Collection[str] | None
    ) -> list[str] | None:
        """The shortest path from ``tree`` to the nearest of ``targets`` (breadth first,
        neighbours by name), inside ``allowed`` (targets always allowed); None if none."""
        parent: dict[str, str | None] = dict.fromkeys(tree)
        queue = deque(sorted(tree))
        while queue:
            u = queue.popleft()
            if u in targets:
                path = []
                node: str | None = u
                while node is not None:
                    path.append(node)
                    node = parent[node]
                return path
            for w in self.adjacency.get(u, ()):
                if w in parent or (allowed is not None and w not in allowed and w not in targets):
                    continue
                parent[w] = u
                queue.append(w)
        return None

    # -- gateways and support ------------------------------------------------------------

    def gateways(self, vertex: str) -> frozenset[str]:
        """Return the objects a navigation action can bind next to the navigation vertex
        ``vertex`` (its door places and their locations), navigation vertices left out."""
        if vertex not in self._gateways:
            self._gateways[vertex] = self._bindings(vertex, navigating=True)
        return self._gateways[vertex]

    def support(self, obj: str) -> frozenset[str]:
        """Return the objects any action can bind next to ``obj`` through static relations
        without passing through a navigation vertex (navigation vertices left out)."""
        if obj not in self._support:
            self._support[obj] = self._bindings(obj, navigating=False)
        return self._support[obj]

    def closure(self, kept: Iterable[str]) -> set[str]:
        """Return ``kept`` with the gateways of its navigation vertices and the support of
        every other object added, transitively."""
        found = set(kept)
        todo = sorted(found)
        while todo:
            obj = todo.pop()
            more = self.gateways(obj) if obj in self.navigation else self.support(obj)
            for other in more:
                if other not in found:
                    found.add(other)
                    todo.append(other)
        return found

    def _bindings(self, obj: str, *, navigating: bool) -> frozenset[str]:
        kind = self.problem.objects.get(obj) or self.problem.constants.get(obj)
        if kind is None:
            return frozenset()
        kinds = {*self.problem.ancestors(kind), "object"}
        found: set[str] = set()
        for schema in self._schemas:
            if navigating and not schema.navigates:
                continue
            for var, var_type in schema.types.items():
                if var_type in kinds:
                    found |= self._bind(schema, var, obj)
        found.discard(obj)
        return frozenset(o for o in found if o not in self.navigation)

    def _bind(self, schema: _Schema, var: str, obj: str) -> set[str]:
        """The values arc consistency leaves to the variables linked to ``var`` (set to
        ``obj``) by static constraints, not expanding through navigation-typed variables."""
        component, mine = self._component(schema, var)
        if not mine:
            return set()
        # None stands for "every object of the variable's type", until a constraint narrows it
        domains: dict[str, set[str] | None] = dict.fromkeys(component)
        domains[var] = {obj}
        changed = True
        while changed:
            changed = False
            for c in mine:
                if self._revise(c, schema, domains):
                    changed = True
                    if any(d is not None and not d for d in domains.values()):
                        return set()
        return {
            o
            for v in component
            if v != var and not self._navigational(schema, v)
            for o in domains[v] or ()
        }

    def _component(self, schema: _Schema, var: str) -> tuple[frozenset[str], tuple[Atom, ...]]:
        """The variables linked to ``var`` by ``schema``'s static constraints (not expanding
        through navigation-typed variables) and the constraints among them (cached)."""
        key = (schema.name, var)
        if key not in self._components:
            component = {var}
            grown = True
            while grown:
                grown = False
                open_ = {v for v in component if v == var or not self._navigational(schema, v)}
                for c in schema.constraints:
                    vs = set(c[1:])
                    if vs & open_ and not vs <= component:
                        component |= vs
                        grown = True
            mine = tuple(c for c in schema.constraints if set(c[1:]) <= component)
            self._components[key] = (frozenset(component), mine)
        return self._components[key]

    def _revise(
        self, constraint: Atom, schema: _Schema, domains: dict[str, set[str] | None]
    ) -> bool:
        """Narrow the domains of ``constraint``'s variables to its facts; return whether a
        domain changed. A constraint between two unnarrowed variables waits."""
        predicate, args = constraint[0], constraint[1:]
        facts = self._facts.get(predicate, set())
        if len(args) == 1 or args[0] == args[1]:
            a = args[0]
            if domains[a] is None:
                return False
            arity = len(args)
            kept = {x for x in domains[a] or () if (x,) * arity in facts}
            changed = kept != domains[a]
            domains[a] = kept
            return changed
        a, b = args
        dom_a, dom_b = domains[a], domains[b]
        if dom_a is None and dom_b is None:
            return False
        type_a = self._of_type.get(schema.types[a], set())
        type_b = self._of_type.get(schema.types[b], set())
        if dom_b is None or (dom_a is not None and len(dom_a) <= len(dom_b)):
            assert dom_a is not None
            inside_b = dom_b if dom_b is not None else type_b
            pairs = [
                f for x in dom_a for f in self._index.get((predicate, 0, x), ()) if f[1] in inside_b
            ]
        else:
            inside_a = dom_a if dom_a is not None else type_a
            pairs = [
                f for y in dom_b for f in self._index.get((predicate, 1, y), ()) if f[0] in inside_a
            ]
        new_a = {f[0] for f in pairs}
        new_b = {f[1] for f in pairs}
        changed = new_a != dom_a or new_b != dom_b
        domains[a], domains[b] = new_a, new_b
        return changed

    def _navigational(self, schema: _Schema, var: str) -> bool:
        return schema.types[var] in self.navigation_types

    def _schema(self, form: object) -> _Schema:
        assert isinstance(form, list)
        assert isinstance(form[1], str)
        fields = {form[i]: form[i + 1] for i in range(2, len(form) - 1, 2)}
        params = fields.get(":parameters", [])
        types = dict(typed_list(params if isinstance(params, list) else []))
        constraints: list[Atom] = []
        navigates = False
        try:
            precondition = list(literals(fields.get(":precondition", []), f"action {form[1]!r}"))
        except PddlTextError:  # a richer formula: no constraint read, never a navigation
            return _Schema(form[1], types, (), False)
        for positive, atom in precondition:
            if not positive or not isinstance(atom, list) or not atom:
                continue
            head, args = atom[0], atom[1:]
            if not isinstance(head, str) or not all(isinstance(a, str) for a in args):
                continue
            names = tuple(a for a in args if isinstance(a, str))
            if head in self.problem.navigation:
                navigates = True
                continue
            if (
                head in self.problem.static
                and 1 <= len(names) <= 2
                and all(a in types for a in names)
            ):
                constraints.append((head, *names))
        return _Schema(form[1], types, tuple(constraints), navigates)
