"""The person's words (Sec. III-B): command words and the person's own labels for symbols.

A command is a command word and, for some words, symbols: ``go to Sam's Office``, ``avoid West
Corridor, Room 2``, ``via Hall, East Corridor, Sam's Office``, ``choose Mary``. Reading is
forgiving:

- case, surrounding quotes, curly apostrophes and punctuation do not matter (``"sams office"``,
  ``East-Corridor``, ``room3`` all name what the labels "Sam's Office", "East Corridor", "Room 3"
  name);
- a list of symbols may be separated by commas, by "and", or by nothing at all
  (``avoid west corridor room 2``) when the words split into known labels in one way;
- a small typo in a label is corrected when one label alone is close and has the same digits
  (``Sam's Ofice``; never ``Room 1`` for ``Room 7``), and said so; otherwise the answer is
  "unknown symbol … (did you mean …?)";
- a small typo in the command word is corrected the same way (``acept``); an unknown command
  word is refused with the closest words.

A word names, in this order: a symbol of the person's communication hierarchy above the ground
(by label, the lowest level first), a ground symbol (by the person's own label for it, or its
label), and, written exactly, the id of a symbol of any hierarchy or of the ground (``b4``,
``l2``). Reading never changes anything; a :class:`CommandError` or
:class:`~multihier.errors.UnknownSymbolError` says what is wrong.

>>> parse_command("Go to 'Sam's Office'.")
Command(verb=<Verb.GO: 'go'>, words=("Sam's Office",), text="Go to 'Sam's Office'.", note='')
>>> parse_command("avoid West Corridor, Room 2").words
('West Corridor', 'Room 2')
>>> normalise("Room3's door"), normalise("East-Corridor")
('room 3 s door', 'east corridor')
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum

from multihier.errors import MultihierError, UnknownSymbolError
from multihier.model.hierarchy import Hierarchy
from multihier.model.multiah import MultiAHGraph


class CommandError(MultihierError):
    """A command that cannot be read: an unknown command word, a missing or extra argument."""

    def __init__(self, message: str, suggestions: Sequence[str] = ()) -> None:
        self.suggestions = tuple(suggestions)
        super().__init__(message)


class Verb(StrEnum):
    """The command words (Sec. III-B's operations, plus the session's own)."""

    GO = "go"
    DETAIL = "detail"
    DEEPER = "deeper"
    AVOID = "avoid"
    VIA = "via"
    ANOTHER = "another"
    CHOOSE = "choose"
    ACCEPT = "accept"
    FINISH = "finish"
    UNDO = "undo"
    SHOW = "show"
    TABLE = "table"
    HELP = "help"


#: What each verb says, for ``help``: (usage, what it does).
HELP: dict[Verb, tuple[str, str]] = {
    Verb.GO: ("go to X", "a new goal: X is a place in your words (any level), e.g. Room 9"),
    Verb.DETAIL: ("detail", "the same plan in more detailed words of yours (one level down)"),
    Verb.DEEPER: ("deeper", "plan again one level lower in the planner's hierarchy"),
    Verb.AVOID: ("avoid X, Y", "reject places or things; the plan is made without them"),
    Verb.VIA: ("via X, Y, Z", "suggest a way: plan only over what X, Y, Z hold"),
    Verb.ANOTHER: ("another", "the next different plan, by cost, as you would see it"),
    Verb.CHOOSE: ("choose X", "keep only the possibilities of the plan that have X, and refine"),
    Verb.ACCEPT: ("accept", "accept the plan and refine it down to the ground"),
    Verb.FINISH: ("finish", "stop talking: the final plan, step by step, in your words"),
    Verb.UNDO: ("undo", "go back to before the last command"),
    Verb.SHOW: ("show", "the current plan again"),
    Verb.TABLE: ("table", "the current plan at every level of your words (Fig. 7)"),
    Verb.HELP: ("help", "this list"),
}

#: Words read as a verb (after normalising). Multi-word forms are matched first.
SYNONYMS: dict[str, Verb] = {
    "go to": Verb.GO,
    "go": Verb.GO,
    "goto": Verb.GO,
    "more detail": Verb.DETAIL,
    "detail": Verb.DETAIL,
    "details": Verb.DETAIL,
    "deeper": Verb.DEEPER,
    "avoid": Verb.AVOID,
    "reject": Verb.AVOID,
    "via": Verb.VIA,
    "suggest": Verb.VIA,
    "another": Verb.ANOTHER,
    "alternative": Verb.ANOTHER,
    "choose": Verb.CHOOSE,
    "pick": Verb.CHOOSE,
    "accept": Verb.ACCEPT,
    "finish": Verb.FINISH,
    "done": Verb.FINISH,
    "undo": Verb.UNDO,
    "show": Verb.SHOW,
    "table": Verb.TABLE,
    "help": Verb.HELP,
    "?": Verb.HELP,
}

#: Verbs that take symbols, and whether they take several (``avoid X, Y``) or one (``go to X``).
TAKES_SYMBOLS: dict[Verb, bool] = {
    Verb.GO: False,
    Verb.AVOID: True,
    Verb.VIA: True,
    Verb.CHOOSE: True,
}

#: How close a typed word must be to one label for it to be taken as that label.
AUTO_CORRECT = 0.85
#: How close a label must be to be suggested.
SUGGEST = 0.6

_QUOTES = str.maketrans({"\u2018": "'", "\u2019": "'", "\u201c": '"', "\u201d": '"', "`": "'"})
_APOSTROPHE = re.compile(r"'")
_NON_WORD = re.compile(r"[^a-z0-9]+")
_LETTER_DIGIT = re.compile(r"(?<=[a-z])(?=[0-9])|(?<=[0-9])(?=[a-z])")
_DIGITS = re.compile(r"[0-9]+")
_SEPARATORS = re.compile(r"[,;]+")
_AND = re.compile(r"\s+(?:and|&)\s+", re.IGNORECASE)


def normalise(text: str) -> str:
    """``text`` as compared: lower case, apostrophes dropped, other punctuation and runs of
    white space turned into one space, a space between letters and digits (``room3`` is
    ``room 3``)."""
    s = _APOSTROPHE.sub("", text.translate(_QUOTES).lower())
    s = _NON_WORD.sub(" ", s)
    s = _LETTER_DIGIT.sub(" ", s)
    return " ".join(s.split())


def _clean(piece: str) -> str:
    """A piece as typed, without surrounding white space, quotes and final punctuation."""
    s = piece.translate(_QUOTES).strip()
    while s and s[-1] in ".!?;:,":
        s = s[:-1].rstrip()
    while len(s) >= 2 and s[0] == s[-1] and s[0] in "'\"":
        s = s[1:-1].strip()
    return s


@dataclass(frozen=True, slots=True)
class Command:
    """A command as read: its verb, the argument pieces as typed (cleaned), the text, and a
    note when the command word was corrected."""

    verb: Verb
    words: tuple[str, ...]
    text: str
    note: str = ""


def _verb(words: list[str]) -> tuple[Verb, int, str]:
    """The verb at the start of the normalised ``words``, how many words it takes, a note."""
    for n in (2, 1):
        head = " ".join(words[:n])
        if len(words) >= n and head in SYNONYMS:
            return SYNONYMS[head], n, ""
    first = words[0]
    close = difflib.get_close_matches(first, list(SYNONYMS), n=3, cutoff=0.5)
    best = difflib.get_close_matches(first, list(SYNONYMS), n=2, cutoff=0.8)
    guessable = len(first) >= 4 and bool(best) and SYNONYMS[best[0]] is not Verb.FINISH
    if guessable and (len(best) == 1 or SYNONYMS[best[0]] is SYNONYMS[best[1]]):
        return SYNONYMS[best[0]], 1, f"read {first!r} as {best[0]!r}"
    suggestions = list(dict.fromkeys(SYNONYMS[c].value for c in close))
    if not suggestions:
        words_ = ", ".join(v.value for v in Verb)
        raise CommandError(f"unknown command {first!r}: the commands are {words_} ('help')")
    hint = ", ".join(repr(s) for s in suggestions)
    raise CommandError(f"unknown command {first!r} (did you mean {hint}?)", suggestions)


def parse_command(text: str) -> Command:
    """The command that ``text`` holds. Raises :class:`CommandError` for an empty text, an
    unknown command word (with the closest words), a missing or an extra argument."""
    raw = text.translate(_QUOTES).strip()
    if raw == "?":
        return Command(Verb.HELP, (), text)
    words = normalise(raw).split()
    if words[:1] == ["please"]:
        words = words[1:]
        raw = raw.split(None, 1)[1] if len(raw.split(None, 1)) > 1 else ""
    if not words:
        raise CommandError("say something: a command such as 'go to Room 9', or 'help'")
    verb, n, note = _verb(words)
    rest = raw
    for _ in range(n):  # drop the verb's words from the raw text
        parts = rest.split(None, 1)
        rest = parts[1] if len(parts) > 1 else ""
    if verb is Verb.GO and normalise(rest).split()[:1] == ["to"]:
        rest = rest.split(None, 1)[1] if len(rest.split(None, 1)) > 1 else ""
    if verb in TAKES_SYMBOLS:
        pieces = [
            _clean(p) for p in ([rest] if not TAKES_SYMBOLS[verb] else _SEPARATORS.split(rest))
        ]
        pieces = [p for p in pieces if normalise(p)]
        if not pieces:
            usage = HELP[verb][0]
            raise CommandError(f"{verb.value!r} needs what it is about: {usage!r}")
        return Command(verb, tuple(pieces), text, note)
    if normalise(rest):
        usage = HELP[verb][0]
        raise CommandError(f"{verb.value!r} takes nothing more, got {_clean(rest)!r} ({usage!r})")
    return Command(verb, (), text, note)


def help_text() -> str:
    """Every command word, its usage and what it does, one line each."""
    width = max(len(usage) for usage, _ in HELP.values())
    return "\n".join(f"{usage.ljust(width)}  {what}" for usage, what in HELP.values())


# -- symbols ----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SymbolMatch:
    """A symbol a person named: where it lives (``hierarchy`` None for the ground), its id and
    level, the person's label for it, what was typed, and a note when a typo was corrected."""

    typed: str
    hierarchy: str | None
    symbol: str
    level: int
    label: str
    note: str = ""


class Vocabulary:
    """The words a person may use for symbols: their hierarchy's labels at every level, the
    ground labels (theirs first) and, exactly, every id. Built once per person and world."""

    def __init__(self, model: MultiAHGraph, person: Hierarchy) -> None:
        self._model = model
        self._person = person
        by_key: dict[str, list[SymbolMatch]] = {}
        display: dict[str, str] = {}

        def add(key_text: str, match: SymbolMatch) -> None:
            key = normalise(key_text)
            if not key:
                return
            found = by_key.setdefault(key, [])
            if all((m.hierarchy, m.symbol) != (match.hierarchy, match.symbol) for m in found):
                found.append(match)
            display.setdefault(key, key_text)

        for level in range(1, person.height + 1):
            for s in person.level(level):
                label = person.label(s.id)
                add(label, SymbolMatch(label, person.name, s.id, level, label))
        for v in model.ground:
            label = person.label(v.id)
            add(label, SymbolMatch(label, None, v.id, 0, label))
            if v.label and v.label != label:
                add(v.label, SymbolMatch(v.label, None, v.id, 0, label))
        self._labels = dict(by_key)
        self._display = display
        ids: dict[str, SymbolMatch] = {}
        for vid in model.ground.vertices:
            ids.setdefault(vid, SymbolMatch(vid, None, vid, 0, person.label(vid)))
        for h in (person, *(h for h in model.hierarchies.values() if h is not person)):
            for level in range(1, h.height + 1):
                for sid in h.level(level).vertices:
                    label = h.label(sid) if h is person else sid
                    ids.setdefault(sid, SymbolMatch(sid, h.name, sid, level, label))
        self._ids = ids

    @property
    def person(self) -> Hierarchy:
        return self._person

    def labels(self) -> list[str]:
        """Every label a person may type, as written in the world (for completion), sorted."""
        return sorted(set(self._display.values()), key=str.lower)

    def ground_of(self, match: SymbolMatch) -> frozenset[str]:
        """The ground vertices ``match`` stands for."""
        if match.hierarchy is None:
            return frozenset([match.symbol])
        return self._model.hierarchy(match.hierarchy).ground_vertices(match.symbol)

    def resolve(self, typed: str) -> SymbolMatch:
        """The symbol ``typed`` names (module notes). Raises UnknownSymbolError with close
        labels as suggestions when it names none."""
        word = _clean(typed)
        if word in self._ids and normalise(word) not in self._labels:
            return _retyped(self._ids[word], typed)
        key = normalise(word)
        if key not in self._labels and key.split()[:1] == ["the"]:
            key = key[4:]  # "the Hall"
        if key in self._labels:
            return _retyped(self._labels[key][0], typed)
        if word in self._ids:
            return _retyped(self._ids[word], typed)
        scored = sorted(
            ((difflib.SequenceMatcher(None, key, k).ratio(), k) for k in self._labels),
            reverse=True,
        )
        close = [(r, k) for r, k in scored[:3] if r >= SUGGEST]
        if (
            close
            and close[0][0] >= AUTO_CORRECT
            and _DIGITS.findall(key) == _DIGITS.findall(close[0][1])
        ):
            unique = len(close) == 1 or close[1][0] < close[0][0] - 0.05
            if unique:
                m = self._labels[close[0][1]][0]
                note = f"read {word!r} as {m.label!r}"
                return SymbolMatch(typed, m.hierarchy, m.symbol, m.level, m.label, note)
        suggestions = [self._display[k] for _, k in close]
        raise UnknownSymbolError(word, f"the words of {self._person.owner!r}", suggestions)

    def resolve_all(self, pieces: Iterable[str]) -> tuple[SymbolMatch, ...]:
        """The symbols a list of pieces names. A piece that names nothing is split at "and",
        then into consecutive known labels; if that fails too, the piece's error is raised."""
        out: list[SymbolMatch] = []
        for piece in pieces:
            try:
                out.append(self.resolve(piece))
                continue
            except UnknownSymbolError as first_error:
                error = first_error
            parts = [p for p in _AND.split(piece) if normalise(p)]
            if len(parts) > 1:
                try:
                    out.extend(self.resolve_all(parts))
                    continue
                except UnknownSymbolError:
                    pass
            split = self._segment(normalise(piece).split())
            if split is None:
                raise error
            out.extend(_retyped(self._labels[k][0], self._display[k]) for k in split)
        return tuple(out)

    def _segment(self, words: list[str]) -> list[str] | None:
        """``words`` cut into consecutive known labels (normalised), the fewest pieces; None
        when there is no such cut or when there are several of that size."""
        n = len(words)
        best: list[list[list[str]]] = [[] for _ in range(n + 1)]
        best[0] = [[]]
        for end in range(1, n + 1):
            options: list[list[str]] = []
            for start in range(end):
                key = " ".join(words[start:end])
                if key in self._labels:
                    options += [[*cut, key] for cut in best[start]]
            if options:
                fewest = min(len(o) for o in options)
                best[end] = [o for o in options if len(o) == fewest][:2]
        if len(best[n]) != 1 or len(best[n][0]) < 2:
            return None
        return best[n][0]


def _retyped(match: SymbolMatch, typed: str) -> SymbolMatch:
    return SymbolMatch(typed, match.hierarchy, match.symbol, match.level, match.label, match.note)
