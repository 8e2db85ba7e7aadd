"""World files (``multihier-world/1``): load, check, save; the shipped example worlds.

A world file holds a ground level, hierarchies over it, a planning domain and the robot's
initial vertex (docs/world-format.md). :func:`load_world` reads one into a :class:`World`,
reporting every problem of the file at once; :func:`dump_world` writes one back.
"""

from multihier.world.dump import dump_world, save_world
from multihier.world.examples import example_path, list_examples, load_example
from multihier.world.load import load_world, loads_world
from multihier.world.world import FORMAT, DomainRef, World

__all__ = [
    "FORMAT",
    "DomainRef",
    "World",
    "dump_world",
    "example_path",
    "list_examples",
    "load_example",
    "load_world",
    "loads_world",
    "save_world",
]
