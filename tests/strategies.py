"""Hypothesis strategies for the multi-AH-graph model (Sec. II-A).

- :func:`graphs`: random annotated graphs (typed, weighted, labelled, some with positions),
  optionally weakly connected;
- :func:`groupings`: random groupings of a graph's vertices into supervertices;
- :func:`grouping_abstractions`: abstractions built from such groupings;
- :func:`abstractions`: arbitrary abstractions satisfying (1): ν and ε partial, parallel
  superedges, supervertices and superedges with nothing below them;
- :func:`chain_over` / :func:`chains`: chains of abstractions ``A1: L0 -> L1, ..., An``.

Vertex ids are ``v0, v1...`` on the ground and ``<prefix><k>.<i>`` on level ``k``, so they are
unique across the levels of one chain, as a hierarchy requires.
"""

from __future__ import annotations

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from multihier.model import Abstraction, AnnotatedGraph, Edge, Vertex

#: Settings for the property tests: no deadline (the machine may be loaded), 100 examples.
PROPERTY = settings(deadline=None, max_examples=100, suppress_health_check=[HealthCheck.too_slow])

VERTEX_TYPES = ("place", "door", "object")
EDGE_TYPES = ("nav", "in")

weights = st.floats(min_value=0.0, max_value=100.0, allow_nan=False, allow_infinity=False)
labels = st.none() | st.sampled_from(["kitchen", "Sam's office", "door", "hall"])
positions = st.none() | st.tuples(
    st.floats(min_value=-50, max_value=50, allow_nan=False),
    st.floats(min_value=-50, max_value=50, allow_nan=False),
)


@st.composite
def _other_index(draw: st.DrawFn, n: int, i: int) -> int:
    """An index in ``0..n-1`` other than ``i`` (``n >= 2``)."""
    j = draw(st.integers(0, n - 2))
    return j if j < i else j + 1


@st.composite
def graphs(
    draw: st.DrawFn,
    *,
    min_vertices: int = 1,
    max_vertices: int = 8,
    max_edges: int = 14,
    connected: bool = False,
    prefix: str = "v",
    name: str = "ground",
) -> AnnotatedGraph:
    """A random annotated graph with vertices ``<prefix>0...``; weakly connected if asked."""
    n = draw(st.integers(min_vertices, max_vertices))
    vids = [f"{prefix}{i}" for i in range(n)]
    vertices = [
        Vertex(
            vid,
            draw(st.sampled_from(VERTEX_TYPES)),
            draw(labels),
            draw(st.sampled_from([{}, {"colour": "red"}, {"state": "open"}])),
            draw(positions),
        )
        for vid in vids
    ]
    ends: list[tuple[int, int]] = []
    if connected:
        for k in range(1, n):
            parent = draw(st.integers(0, k - 1))
            ends.append((parent, k) if draw(st.booleans()) else (k, parent))
    if n >= 2:
        for _ in range(draw(st.integers(0, max_edges))):
            i = draw(st.integers(0, n - 1))
            ends.append((i, draw(_other_index(n, i))))
    edges = [
        Edge(
            f"{prefix}e{k}",
            vids[i],
            vids[j],
            draw(st.sampled_from(EDGE_TYPES)),
            draw(weights),
        )
        for k, (i, j) in enumerate(ends)
    ]
    return AnnotatedGraph(vertices, edges, name=name)


@st.composite
def groupings(
    draw: st.DrawFn,
    graph: AnnotatedGraph,
    *,
    total: bool = True,
    allow_empty: bool = False,
    min_groups: int = 1,
    max_groups: int = 4,
    prefix: str = "g1.",
) -> dict[str, list[str]]:
    """Groups ``<prefix>0...`` of the vertices of ``graph``, each vertex in one group at most.

    With ``total`` every vertex is grouped; without ``allow_empty`` every group has a member
    (then ``min_groups`` must not exceed the number of vertices).
    """
    vids = draw(st.permutations(list(graph.vertices)))
    high = max_groups if allow_empty else min(max_groups, len(vids))
    k = draw(st.integers(min_groups, max(min_groups, high)))
    groups: dict[str, list[str]] = {f"{prefix}{i}": [] for i in range(k)}
    names = list(groups)
    rest = vids
    if not allow_empty:
        for sup, vid in zip(names, vids, strict=False):
            groups[sup].append(vid)
        rest = vids[k:]
    for vid in rest:
        choice = draw(st.integers(0 if total else -1, k - 1))
        if choice >= 0:
            groups[names[choice]].append(vid)
    return groups


@st.composite
def grouping_abstractions(
    draw: st.DrawFn,
    graph: AnnotatedGraph,
    *,
    total: bool = True,
    allow_empty: bool = False,
    min_groups: int = 1,
    max_groups: int = 4,
    prefix: str = "g1.",
) -> Abstraction:
    """``Abstraction.from_grouping`` over a random grouping of ``graph``.

    With ``total`` and without ``allow_empty`` the abstraction is complete and covered.
    """
    groups = draw(
        groupings(
            graph,
            total=total,
            allow_empty=allow_empty,
            min_groups=min_groups,
            max_groups=max_groups,
            prefix=prefix,
        )
    )
    return Abstraction.from_grouping(graph, groups, name=prefix)


@st.composite
def abstractions(
    draw: st.DrawFn,
    graph: AnnotatedGraph,
    *,
    max_supervertices: int = 4,
    prefix: str = "h1.",
) -> Abstraction:
    """An arbitrary abstraction of ``graph`` that satisfies (1), neither complete nor covered.

    ν leaves some vertices out; ε leaves some crossing edges out and sends the others to one
    of two parallel superedges; some supervertices and superedges have nothing below them.
    """
    k = draw(st.integers(1, max_supervertices))
    sups = [f"{prefix}{i}" for i in range(k)]
    nu: dict[str, str] = {}
    for vid in graph.vertices:
        choice = draw(st.integers(-1, k - 1))
        if choice >= 0:
            nu[vid] = sups[choice]
    superedges: dict[str, Edge] = {}
    eps: dict[str, str] = {}
    for z, e in graph.edges.items():
        ni, nt = nu.get(e.ini), nu.get(e.ter)
        if ni is None or nt is None or ni == nt:
            continue
        copy = draw(st.integers(-1, 1))
        if copy < 0:
            continue
        sid = f"{ni}>{nt}#{copy}"
        superedges.setdefault(sid, Edge(sid, ni, nt, e.type, e.weight))
        eps[z] = sid
    if k >= 2:
        for n in range(draw(st.integers(0, 2))):
            i = draw(st.integers(0, k - 1))
            j = draw(_other_index(k, i))
            sid = f"{prefix}extra{n}"
            superedges[sid] = Edge(sid, sups[i], sups[j])
    upper = AnnotatedGraph([Vertex(s) for s in sups], superedges.values(), name=prefix)
    return Abstraction(graph, upper, nu, eps)


@st.composite
def chain_over(
    draw: st.DrawFn,
    ground: AnnotatedGraph,
    *,
    min_length: int = 1,
    max_length: int = 3,
    complete_covered: bool = False,
    prefix: str = "g",
) -> list[Abstraction]:
    """A chain ``A1, ..., An`` from ``ground`` up, with level ``k`` ids ``<prefix><k>.<i>``.

    With ``complete_covered`` every step is ``from_grouping`` over a total grouping without
    empty groups; otherwise every step is drawn by :func:`abstractions`.
    """
    length = draw(st.integers(min_length, max_length))
    chain: list[Abstraction] = []
    below = ground
    for level in range(1, length + 1):
        level_prefix = f"{prefix}{level}."
        if complete_covered:
            a = draw(grouping_abstractions(below, prefix=level_prefix))
        else:
            a = draw(abstractions(below, prefix=level_prefix))
        chain.append(a)
        below = a.upper
    return chain


@st.composite
def chains(
    draw: st.DrawFn,
    *,
    min_length: int = 1,
    max_length: int = 3,
    complete_covered: bool = False,
    connected: bool = False,
) -> list[Abstraction]:
    """A random ground graph and a chain of abstractions over it (see :func:`chain_over`)."""
    ground = draw(graphs(connected=connected))
    return draw(
        chain_over(
            ground,
            min_length=min_length,
            max_length=max_length,
            complete_covered=complete_covered,
        )
    )
