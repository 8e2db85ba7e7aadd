"""The worlds shipped with multihier, in ``multihier/world/examples/<name>.yaml``."""

from __future__ import annotations

import difflib
from importlib import resources
from pathlib import Path

from multihier.errors import UnknownSymbolError
from multihier.world.load import load_world
from multihier.world.world import World

_SUFFIX = ".yaml"


def _folder() -> Path:
    # The package is installed as plain files (a wheel or an editable install), so the
    # resource folder is a real directory.
    return Path(str(resources.files("multihier.world").joinpath("examples")))


def list_examples() -> list[str]:
    """The names of the shipped example worlds, sorted."""
    folder = _folder()
    if not folder.is_dir():
        return []
    return sorted(p.name[: -len(_SUFFIX)] for p in folder.iterdir() if p.name.endswith(_SUFFIX))


def example_path(name: str) -> Path:
    """The file of the shipped world ``name``.

    Raises :class:`UnknownSymbolError`, with close names as suggestions, for an unknown name.
    """
    names = list_examples()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
        raise UnknownSymbolError(name, "the shipped example worlds", close or names)
    return _folder() / f"{name}{_SUFFIX}"


def load_example(name: str) -> World:
    """The shipped world ``name``, loaded (see :func:`example_path` for unknown names)."""
    return load_world(example_path(name))
