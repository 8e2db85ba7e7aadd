"""YAML with line numbers: PyYAML's safe loading, where mappings and lists remember lines.

The text is parsed by PyYAML (its libyaml parser when present) and its events are assembled
into :class:`LineDict` and :class:`LineList` values that know the line they start on and the
line of each key or item. Scalars are resolved with the safe resolver and constructed as
``yaml.safe_load`` constructs them; anchors, aliases and merge keys (``<<``) work as there.
Duplicate keys, which PyYAML silently overwrites, are kept in :attr:`LineDict.duplicates` for
the validator to report. Explicit tags on collections other than ``!!map`` and ``!!seq`` are
refused: a world file is plain data.

The values are built from the parser's events, not from composed nodes: for a world of
100,000 vertices that costs about half as much, as no node objects are made. For the same
reason CPython's cyclic garbage collector is paused while a file is read (:func:`gc_paused`):
otherwise it scans the millions of new objects again and again, which tripled the time.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, cast

import yaml
from yaml.events import (
    AliasEvent,
    DocumentEndEvent,
    Event,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
)
from yaml.nodes import ScalarNode

_Loader: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_STR = "tag:yaml.org,2002:str"
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"
_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_MERGE = "tag:yaml.org,2002:merge"
_VALUE = "tag:yaml.org,2002:value"
_DIGITS = frozenset("0123456789")
_DECIMAL = frozenset("0123456789.eE+-")


#: What :func:`parse` gives for a text without a document (empty, or only comments).
class _NoDocument:
    def __repr__(self) -> str:
        return "NO_DOCUMENT"


NO_DOCUMENT: Any = _NoDocument()


class _Anything:
    """Contains everything: the first characters that need resolving, given a wildcard."""

    def __contains__(self, item: object) -> bool:
        return True


class LineDict(dict[Any, Any]):
    """A YAML mapping that remembers the line it starts on and the line of each key."""

    # Only ``line`` is set on every mapping; the rest keep their class defaults unless needed
    # (most mappings of a large world are written on one line, without a duplicate key).
    __slots__ = ("__dict__", "line")
    #: Keys given more than once, with the line of each repetition.
    duplicates: tuple[tuple[Any, int], ...] = ()
    #: The lines of the keys that are not on the mapping's own line.
    _key_lines: dict[Any, int] | None = None

    def __init__(self, line: int) -> None:
        self.line = line

    def line_of(self, key: Any) -> int:
        """The line of ``key``, or the mapping's own line when the key is absent."""
        if self._key_lines is None:
            return self.line
        return self._key_lines.get(key, self.line)

    def _set_line(self, key: Any, line: int) -> None:
        if line != self.line:
            if self._key_lines is None:
                self._key_lines = {}
            self._key_lines.setdefault(key, line)


class LineList(list[Any]):
    """A YAML sequence that remembers the line it starts on and the line of each item."""

    __slots__ = ("__dict__", "line")
    #: The line of each item, unless all are on the list's own line.
    _item_lines: list[int] | None = None

    def __init__(self, line: int) -> None:
        self.line = line

    def line_of(self, index: int) -> int:
        """The line of item ``index``."""
        if self._item_lines is None:
            return self.line
        return self._item_lines[index]


@dataclass(frozen=True, slots=True)
class YamlProblem:
    """Why a text could not be read as YAML, and where (1-based line)."""

    line: int
    message: str


@contextmanager
def gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector for the block (reference counting goes on)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def parse(text: str) -> tuple[Any, list[YamlProblem]]:
    """The value of a one-document YAML text, and the problems met reading it.

    Returns ``(NO_DOCUMENT, [])`` for a text with no document (empty, or only comments).
    When the YAML is malformed the value is None and the problem says why, with its line.
    A mapping key that is itself a collection is left out and reported as a problem.
    """
    loader = _Loader(text)
    reader = _Reader(loader)
    try:
        return reader.document(), reader.problems
    except yaml.MarkedYAMLError as e:
        return None, [_marked(e)]
    except yaml.YAMLError as e:
        return None, [YamlProblem(_position_line(text, e), _one_line(str(e)))]
    finally:
        loader.dispose()


class _Error(yaml.MarkedYAMLError):
    """A YAML problem found while assembling values."""

    def __init__(self, problem: str, event: Event) -> None:
        super().__init__(problem=problem, problem_mark=cast(Any, event.start_mark))


#: How many resolved plain scalars one reading remembers.
_MAX_RESOLVED = 100_000

_NO_KEY: Any = object()  # a mapping frame awaits its next key
_SKIP: Any = object()  # the key was refused: drop its value
_MERGE_KEY: Any = object()  # the key is ``<<``: its value is merged in


class _Reader:
    """Assembles the values of one document from the events of PyYAML's parser."""

    def __init__(self, loader: yaml.SafeLoader) -> None:
        self._loader = loader
        self._anchors: dict[str, Any] = {}
        self.problems: list[YamlProblem] = []
        # The resolver's implicit resolvers, by the first character of a plain scalar; a
        # plain scalar whose first character has none (and no wildcard applies) is a string.
        implicit: dict[Any, list[tuple[str, Any]]] = loader.yaml_implicit_resolvers
        wildcard = implicit.get(None, [])
        self._resolvers = {c: rs + wildcard for c, rs in implicit.items() if c is not None}
        self._wildcard = wildcard
        self._first: frozenset[Any] | _Anything = (
            _Anything() if wildcard else frozenset(self._resolvers)
        )

    def document(self) -> Any:
        get: Callable[[], Event] = self._loader.get_event
        get()  # the stream's start
        first = get()
        if type(first) is StreamEndEvent:
            return NO_DOCUMENT
        value = self._root()
        end = get()
        if type(end) is not DocumentEndEvent:  # pragma: no cover - the parser ensures it
            raise _Error("expected the end of the document", end)
        after = get()
        if type(after) is not StreamEndEvent:
            raise _Error("expected a single document in the stream, but found another", after)
        return value

    def _root(self) -> Any:  # noqa: PLR0915 - the hot loop of reading, kept flat
        # One pass over the events. The collection being filled, its pending key and the
        # lines of its items are local variables, and the suspended outer collections sit on
        # a stack of tuples: this loop runs once per event, millions of times for a large
        # world, so it makes no method call or object beyond the values themselves.
        get: Callable[[], Any] = self._loader.get_event
        scalar_event, alias_event = ScalarEvent, AliasEvent
        map_start, seq_start = MappingStartEvent, SequenceStartEvent
        map_end, seq_end = MappingEndEvent, SequenceEndEvent
        first_chars, no_key = self._first, _NO_KEY
        # Plain scalars that need resolving (numbers, booleans, null) and what they resolved
        # to: the same text always resolves the same way, and large worlds repeat coordinates
        # and weights a lot.
        resolved: dict[str, tuple[Any, str]] = {}
        new_dict, new_list = dict.__new__, list.__new__
        stack: list[tuple[Any, ...]] = []
        container: Any = None  # the collection being filled (None: none yet)
        in_list = False
        key: Any = no_key  # a mapping's key that awaits its value
        key_line = 0
        lines: list[int] = []  # a list's item lines
        merges: list[tuple[Any, Any]] | None = None  # a mapping's ``<<`` values
        while True:
            ev = get()
            cls = type(ev)
            if cls is scalar_event:
                text = ev.value
                if ev.tag is not None:
                    value, tag = self._scalar(ev)
                elif not ev.implicit[0] or text[:1] not in first_chars:
                    value, tag = text, _STR
                elif text in resolved:
                    value, tag = resolved[text]
                else:
                    value, tag = self._scalar(ev)
                    if len(resolved) < _MAX_RESOLVED:
                        resolved[text] = (value, tag)
                if ev.anchor is not None:
                    self._anchor(ev.anchor, value, ev)
                line = ev.start_mark.line + 1
            elif cls is map_end or cls is seq_end:
                value = container
                line = value.line
                tag = _STR
                if in_list:
                    if lines and (lines[0] != line or lines[-1] != line):
                        value._item_lines = lines
                elif merges:
                    self._merge(value, merges)
                if not stack:
                    return value
                container, in_list, key, key_line, lines, merges = stack.pop()
            elif cls is map_start or cls is seq_start:
                line = ev.start_mark.line + 1
                if ev.tag is not None:
                    self._collection_tag(ev, _MAP if cls is map_start else _SEQ)
                if container is not None:
                    stack.append((container, in_list, key, key_line, lines, merges))
                if cls is map_start:
                    container = new_dict(LineDict)
                    in_list = False
                    key, merges = no_key, None
                else:
                    container = new_list(LineList)
                    in_list = True
                    lines = []
                container.line = line
                if ev.anchor is not None:
                    self._anchor(ev.anchor, container, ev)
                continue
            elif cls is alias_event:
                if ev.anchor not in self._anchors:
                    raise _Error(f"found undefined alias {ev.anchor!r}", ev)
                value = self._anchors[ev.anchor]
                line = ev.start_mark.line + 1
                tag = _STR
            else:  # pragma: no cover - the parser emits no other event inside a document
                raise _Error(f"unexpected {cls.__name__}", ev)
            # ``value`` (on ``line``) goes into the collection being filled.
            if container is None:
                return value
            if in_list:
                container.append(value)
                lines.append(line)
            elif key is no_key:
                key_line = line
                if tag == _MERGE:
                    key = _MERGE_KEY
                elif isinstance(value, list | dict | set):
                    self.problems.append(YamlProblem(line, "a mapping key must be a scalar"))
                    key = _SKIP
                else:
                    key = value
            else:
                if key is _MERGE_KEY:
                    merges = [*(merges or []), (value, ev)]
                elif key is not _SKIP:
                    if key in container:
                        container.duplicates += ((key, key_line),)
                    container[key] = value
                    if key_line != container.line:
                        container._set_line(key, key_line)
                key = no_key

    def _merge(self, out: LineDict, merges: list[tuple[Any, Any]]) -> None:
        """Merge ``<<`` values into ``out`` as PyYAML does: them in order, then its own keys."""
        own = dict(out)
        out.clear()
        for value, ev in merges:
            sources = value if isinstance(value, list) else [value]
            for source in sources:
                if not isinstance(source, dict):
                    raise _Error("expected a mapping or list of mappings for merging (<<)", ev)
                for k, v in source.items():
                    out[k] = v
                    if isinstance(source, LineDict):
                        out._set_line(k, source.line_of(k))
        out.update(own)

    def _anchor(self, anchor: str, value: Any, ev: Event) -> None:
        if anchor in self._anchors:
            raise _Error(f"found duplicate anchor {anchor!r}", ev)
        self._anchors[anchor] = value

    def _collection_tag(self, ev: Any, default: str) -> None:
        tag = ev.tag
        if tag not in ("!", default):
            raise _Error(f"the tag {tag!r} is not supported in a world file", ev)

    def _scalar(self, ev: Any) -> tuple[Any, str]:
        """The value of a scalar event and its resolved tag."""
        text: str = ev.value
        tag = ev.tag
        if tag is None or tag == "!":
            tag = _STR
            if ev.implicit[0]:
                for candidate, regexp in self._resolvers.get(text[:1], self._wildcard):
                    if regexp.match(text):
                        tag = candidate
                        break
        if tag in (_STR, _MERGE, _VALUE):
            return text, tag
        # Plain decimal numbers are by far the commonest other scalars (coordinates,
        # weights); they are converted here as PyYAML would, the rest by PyYAML itself.
        try:
            if tag == _FLOAT and _DECIMAL.issuperset(text) and "." in text:
                return float(text), tag
            if (
                tag == _INT
                and text
                and _DIGITS.issuperset(text)
                and (text == "0" or text[0] != "0")
            ):
                return int(text), tag
        except ValueError:
            pass
        node = ScalarNode(tag, text, ev.start_mark, ev.end_mark, ev.style)
        try:
            return self._loader.construct_object(node, deep=True), tag
        except yaml.MarkedYAMLError:
            raise
        except Exception as e:  # PyYAML's constructors fail in many ways on bad tagged values
            reason = str(e) or type(e).__name__
            raise _Error(f"cannot read {text!r} as {tag}: {reason}", ev) from None


def _marked(e: yaml.MarkedYAMLError) -> YamlProblem:
    mark = e.problem_mark or e.context_mark
    line = mark.line + 1 if mark is not None else 1
    parts = [p for p in (e.context, e.problem) if p]
    return YamlProblem(line, _one_line("; ".join(parts) or str(e)))


def _position_line(text: str, e: yaml.YAMLError) -> int:
    position = getattr(e, "position", None)
    if isinstance(position, int):
        return text.count("\n", 0, position) + 1
    return 1


def _one_line(message: str) -> str:
    return " ".join(message.split())
