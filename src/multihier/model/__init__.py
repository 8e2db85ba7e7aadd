"""The multi-AH-graph (Sec. II-A): annotated graphs, abstractions, hierarchies. Pure, no I/O."""

from multihier.model.abstraction import Abstraction
from multihier.model.graph import AnnotatedGraph, Edge, Vertex
from multihier.model.hierarchy import Hierarchy, HierarchyKind
from multihier.model.multiah import MultiAHGraph, Violation

__all__ = [
    "Abstraction",
    "AnnotatedGraph",
    "Edge",
    "Hierarchy",
    "HierarchyKind",
    "MultiAHGraph",
    "Vertex",
    "Violation",
]
