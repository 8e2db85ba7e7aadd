"""Writing values as YAML text, quickly: the inverse of :mod:`multihier.world.yaml_lines`.

:func:`scalar` writes a string plain when it is made of id characters, starts with a letter,
and YAML's safe resolver reads it back as that string (``h1``, ``office``); double-quoted
otherwise (``"Hall's desk"``, ``"yes"``, ``"12"``), escaping what YAML would not read back as
written (``\\``, ``"``, control characters, the characters YAML takes for line breaks).
Numbers, booleans and null are written as PyYAML writes them. :func:`flow` writes lists and
mappings in flow style on one line. Values of other kinds (dates, bytes...) are left to
PyYAML's safe dumper.

PyYAML's dumper would do all of this too, but at about a tenth of the speed, which matters for
worlds of 100,000 vertices.

>>> scalar("h1"), scalar("Hall's desk"), scalar("yes"), scalar(1e16), scalar(None)
('h1', '"Hall\\'s desk"', '"yes"', '1.0e+16', 'null')
>>> flow({"id": "a", "at": [0.0, 2.5], "annotations": {"state": "open"}})
'{id: a, at: [0.0, 2.5], annotations: {state: open}}'
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import yaml

# Plain strings start with a letter, so that no YAML reader takes them for numbers.
_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_./+-]*")
# What may stand in a double-quoted scalar as it is: printable characters other than '"' and
# '\', without the ones YAML reads as line breaks (\x85, \u2028, \u2029) or drops (\ufeff).
_NEEDS_ESCAPE = re.compile(
    r"[^\x20\x21\x23-\x5b\x5d-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufefe\uff00-\ufffd"
    r"\U00010000-\U0010ffff]"
)
_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r", "\x00": "\\0"}
_RESOLVERS: dict[Any, list[tuple[str, Any]]] = yaml.SafeLoader.yaml_implicit_resolvers
_STR = "tag:yaml.org,2002:str"


def _escape(match: re.Match[str]) -> str:
    c = match.group()
    if c in _ESCAPES:
        return _ESCAPES[c]
    code = ord(c)
    if code < 0x100:
        return f"\\x{code:02X}"
    if code < 0x10000:
        return f"\\u{code:04X}"
    return f"\\U{code:08X}"


def _reads_as_string(text: str) -> bool:
    """True when YAML's safe resolver takes the plain scalar ``text`` for a string."""
    resolvers = _RESOLVERS.get(text[:1], []) + _RESOLVERS.get(None, [])
    return not any(regexp.match(text) for _, regexp in resolvers)


def quoted(text: str) -> str:
    """``text`` as a double-quoted YAML scalar."""
    return '"' + _NEEDS_ESCAPE.sub(_escape, text) + '"'


def scalar(value: Any) -> str:
    """A string, number, boolean or None as a YAML scalar that reads back as ``value``."""
    if isinstance(value, str):
        if _PLAIN.fullmatch(value) and _reads_as_string(value):
            return value
        return quoted(value)
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        text = repr(value).lower()
        # YAML 1.1 needs a dot in a float: PyYAML writes 1e+16 as 1.0e+16.
        if "." not in text and "e" in text:
            text = text.replace("e", ".0e", 1)
        return text
    return _by_pyyaml(value)


def flow(value: Any) -> str:
    """``value`` on one line: mappings and lists in flow style, scalars by :func:`scalar`."""
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{scalar(k)}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    return scalar(value)


def _by_pyyaml(value: Any) -> str:
    """A value of another kind (a date, bytes...) as PyYAML's safe dumper writes it.

    Raises ``yaml.YAMLError`` for a value that it cannot write.
    """
    text = yaml.safe_dump([value], default_flow_style=True, width=2**30, allow_unicode=True)
    return text.strip()[1:-1]
