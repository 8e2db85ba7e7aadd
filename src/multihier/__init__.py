"""multihier: multihierarchical interactive task planning.

One symbolic model of the world (an annotated ground graph) with several hierarchies of
abstraction over it: planning hierarchies that keep planning fast, and communication
hierarchies, one per person, in that person's own words (Galindo, Fernández-Madrigal,
González, IEEE T-SMC-B 2008).
"""

from multihier.errors import (
    AbstractionError,
    GraphError,
    HierarchyError,
    MultihierError,
    UnknownSymbolError,
    WorldFileError,
)

__version__ = "0.1.0"

__all__ = [
    "AbstractionError",
    "GraphError",
    "HierarchyError",
    "MultihierError",
    "UnknownSymbolError",
    "WorldFileError",
    "__version__",
]
