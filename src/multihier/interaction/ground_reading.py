"""How a ground plan reads to a person (Sec. III-B): step by step, and abbreviated.

A ground plan is read step by step (``(GO "Hall's desk" to "Hall's door")``) and abbreviated:

- a door passed from inside its room to outside reads "GO out through door of office 6", from
  outside in "GO in through door of office 12" (inside = the door's symbol at level 1 of the
  person's hierarchy);
- the places between read as one "GO to …" whose numbered places of one kind form a series
  ("GO to entrance offices 7, 8, 9, 18"), leaving out a place of another kind met inside a
  series (the junction between entrances 9 and 18);
- the actions a person performs (performer from the domain) are requests: "ASK Mary for key1",
  "UNLOCK door of office 9".
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

from multihier.interaction.report import Step
from multihier.model.graph import AnnotatedGraph
from multihier.model.hierarchy import Hierarchy
from multihier.planning.domain import Domain
from multihier.planning.plan import Plan

#: How the actions of the indoor domain read; placeholders are the operator's parameters.
TEMPLATES: Mapping[str, str] = {
    "ask": "ASK {person} for {key}",
    "take": "TAKE {key} from the {box}",
    "unlock": "UNLOCK {door}",
    "open": "OPEN {door}",
}


_SERIES = re.compile(r"^(?P<kind>.*?\S)\s+(?P<number>\d+)$")
_PLACEHOLDER = re.compile(r"\{(\w+)\}")


class GroundReading:
    """Reads ground plans in the words of one person (module notes); the base of
    :class:`~multihier.interaction.reporter.Reporter`, which sets the ground, the person's
    hierarchy and the domain."""

    _ground: AnnotatedGraph
    _person: Hierarchy
    _domain: Domain

    def label(self, symbol: str) -> str:
        """The person's word for a symbol of their hierarchy or of the ground."""
        return self._person.label(symbol)

    def performer(self, action: str) -> str:
        """Who performs ``action``: the domain's performer, ``robot`` for an unknown one."""
        op = self._domain.operators.get(action)
        return op.performer if op is not None else "robot"

    def _phrase(self, name: str, words: Sequence[str]) -> str:
        template = TEMPLATES.get(name)
        op = self._domain.operators.get(name)
        if template is not None and op is not None and len(op.parameters) == len(words):
            slots = {v.lstrip("?"): w for (v, _), w in zip(op.parameters, words, strict=True)}
            if all(p in slots for p in _PLACEHOLDER.findall(template)):
                return _PLACEHOLDER.sub(lambda m: slots[m.group(1)], template)
        return " ".join([name.upper(), *words])

    # -- ground plans -----------------------------------------------------------------------

    def steps(self, plan: Plan) -> tuple[Step, ...]:
        """Every action of a ground plan in the person's labels, quoted:
        ``(GO "Hall's desk" to "Hall's door")``."""
        out = []
        for a in plan.actions:
            quoted = [f'"{self.label(s)}"' for s in a.args]
            if a.name == "go" and len(quoted) == 2:
                text = f"(GO {quoted[0]} to {quoted[1]})"
            else:
                text = "(" + self._phrase(a.name, quoted) + ")"
            out.append(Step(text, self.performer(a.name)))
        return tuple(out)

    def ground_reading(self, plan: Plan) -> tuple[Step, ...]:
        """A ground plan read with navigation abbreviated (module notes)."""
        out: list[Step] = []
        run: list[str] = []
        for a in plan.actions:
            if a.name == "go" and len(a.args) == 2:
                if not run:
                    run.append(a.args[0])
                run.append(a.args[1])
                continue
            out.extend(self._run(run))
            run = []
            out.append(
                Step(self._phrase(a.name, [self.label(s) for s in a.args]), self.performer(a.name))
            )
        out.extend(self._run(run))
        return tuple(out)

    def _inside(self, vertex: str) -> str | None:
        return self._person.supervertex(vertex, 1) if self._person.height >= 1 else None

    def _run(self, path: Sequence[str]) -> list[Step]:
        """A navigation run (vertices, the start first) as GO steps."""
        out: list[Step] = []
        go = self.performer("go")
        pending: list[str] = []
        i = 1
        while i < len(path):
            v = path[i]
            if self._ground.vertices[v].type == "door" and i + 1 < len(path):
                before, door, after = (self._inside(x) for x in (path[i - 1], v, path[i + 1]))
                way = (
                    "in" if after == door != before else "out" if before == door != after else None
                )
                if way is not None:
                    if pending:
                        out.append(Step("GO to " + self._series(pending), go))
                        pending = []
                    out.append(Step(f"GO {way} through {self.label(v)}", go))
                    i += 2
                    continue
            pending.append(v)
            i += 1
        if pending:
            out.append(Step("GO to " + self._series(pending), go))
        return out

    def _series(self, vertices: Sequence[str]) -> str:
        """Destinations in order, numbered places of one kind as a series."""
        items = [(v, self.label(v), _SERIES.match(self.label(v))) for v in vertices]
        kept = []
        for k, (v, label, m) in enumerate(items):
            if self._ground.vertices[v].type == "place" and 0 < k < len(items) - 1:
                left, right = items[k - 1][2], items[k + 1][2]
                own = m["kind"] if m else None
                if left and right and left["kind"] == right["kind"] != own:
                    continue  # a place of another kind inside a series
            kept.append((label, m))
        parts: list[str] = []
        k = 0
        while k < len(kept):
            label, m = kept[k]
            if m is None:
                parts.append(label)
                k += 1
                continue
            numbers = [m["number"]]
            k += 1
            while k < len(kept) and kept[k][1] is not None:
                nxt = kept[k][1]
                assert nxt is not None
                if nxt["kind"] != m["kind"]:
                    break
                numbers.append(nxt["number"])
                k += 1
            kind = m["kind"] if len(numbers) == 1 else _plural(m["kind"])
            parts.append(f"{kind} {', '.join(numbers)}")
        return ", ".join(parts)


def _plural(kind: str) -> str:
    head, _, last = kind.rpartition(" ")
    last = last if last.endswith("s") else last + "s"
    return f"{head} {last}" if head else last
