"""Checking the hierarchies of a world file: headers, levels, groups and their members.

Every level's groups must partition the symbols of the level below (each in exactly one
group, no empty group) and group ids are unique across the levels of a hierarchy, the
ground's vertex ids included. A level is sound when it and every level below it are; only
sound levels are built into the model.
"""

from __future__ import annotations

from typing import Any

from multihier.model import HierarchyKind
from multihier.world.checker import Checker
from multihier.world.problems import describe, listing
from multihier.world.spec import GroupSpec, HierarchySpec, LevelSpec
from multihier.world.world import GROUND_LEVEL, default_level_name
from multihier.world.yaml_lines import LineDict

HIERARCHY_KEYS = ("name", "kind", "owner", "ground_labels", "levels")
LEVEL_KEYS = ("name", "groups")
GROUP_KEYS = frozenset(("id", "label", "type", "members", "annotations"))


class HierarchyChecker(Checker):
    """Checks of ``hierarchies``; their specs go into ``spec``."""

    def hierarchies(self, value: Any, line: int) -> None:
        """Check the ``hierarchies`` list; their specs go into the spec."""
        items = self.seq(value, line, "hierarchies", "hierarchies")
        if items is None:
            return
        seen: dict[str, int] = {}
        for i, item in enumerate(items):
            h = self.hierarchy(item, items.line_of(i), i)
            if h is None:
                continue
            if h.named and h.name in seen:
                self.p.add(
                    h.line,
                    h.element,
                    f"duplicate hierarchy name (first on line {seen[h.name]})",
                )
                h.ok = False
            elif h.named:
                seen[h.name] = h.line
            self.spec.hierarchies.append(h)

    def hierarchy(self, item: Any, line: int, index: int) -> HierarchySpec | None:
        """The spec of one hierarchy entry, None when it is no mapping at all."""
        element = f"hierarchies[{index}]"
        m = self.mapping(item, line, element, "a hierarchy")
        if m is None:
            return None
        if isinstance(m.get("name"), str) and m["name"]:
            element = f"hierarchy {m['name']!r}"
        before = len(self.p)
        self.keys(m, element, HIERARCHY_KEYS, ("name", "kind"))
        name = self.text(m, "name", element, required=True)
        kind: HierarchyKind | None = None
        raw_kind = m.get("kind")
        if "kind" in m:
            try:
                kind = HierarchyKind(raw_kind if isinstance(raw_kind, str) else "")
            except ValueError:
                self.p.add(
                    m.line_of("kind"),
                    element,
                    f"kind must be 'planning' or 'communication', got {describe(raw_kind)}",
                )
        owner = self.text(m, "owner", element)
        if kind is HierarchyKind.COMMUNICATION and m.get("owner") in (None, ""):
            self.p.add(
                m.line_of("owner"),
                element,
                "a communication hierarchy needs an owner (the person it belongs to)",
            )
        ground_labels = self.ground_labels(m, element)
        spec = HierarchySpec(
            name or element, kind or HierarchyKind.PLANNING, owner or None, ground_labels, m.line
        )
        spec.element = element
        spec.named = name is not None
        spec.ok = len(self.p) == before and kind is not None and name is not None
        if m.get("levels") is not None:
            self.levels(spec, m["levels"], m.line_of("levels"), element)
        return spec

    def ground_labels(self, m: LineDict, element: str) -> dict[str, str]:
        """The sound entries of a hierarchy's ``ground_labels``."""
        value = m.get("ground_labels")
        if value is None:
            return {}
        labels = self.mapping(value, m.line_of("ground_labels"), element, "ground_labels")
        if labels is None:
            return {}
        out: dict[str, str] = {}
        for k, kline in labels.duplicates:
            self.p.add(kline, element, f"ground_labels: duplicate key {k!r}")
        for vid, label in labels.items():
            kline = labels.line_of(vid)
            if not isinstance(vid, str) or vid not in self.vertex_ids:
                hint = self.p.did_you_mean(vid, self.vertex_ids) if isinstance(vid, str) else ""
                self.p.add(kline, element, f"ground_labels: unknown vertex {vid!r}{hint}")
            elif not isinstance(label, str):
                self.p.add(
                    kline,
                    element,
                    f"ground_labels: the label of {vid!r} must be a string, got {describe(label)}",
                )
            else:
                out[vid] = label
        return out

    def levels(self, h: HierarchySpec, value: Any, line: int, element: str) -> None:
        """Check the ``levels`` of ``h``, level 1 first; their specs go into ``h``."""
        items = self.seq(value, line, element, "levels")
        if items is None:
            h.ok = False
            return
        # Every symbol of the hierarchy, with the name of its level: ids are unique across
        # the levels of one hierarchy, the ground's included.
        level_of: dict[str, str] = dict.fromkeys(self.vertex_ids, GROUND_LEVEL)
        below: list[str] | None = list(self.vertex_ids)
        below_name = GROUND_LEVEL
        names: set[str] = {GROUND_LEVEL}
        sound = True  # every level so far can be built
        for i, item in enumerate(items, start=1):
            level, below = self.level(
                h,
                item,
                items.line_of(i - 1),
                i,
                below=below,
                below_name=below_name,
                level_of=level_of,
            )
            if level is None:
                sound = False
                below_name = default_level_name(i)
                continue
            if level.name in names:
                where = "of level 0" if level.name == GROUND_LEVEL else "of another level"
                self.p.add(
                    level.line,
                    f"{h.element} level {level.name!r}",
                    f"the name {level.name!r} is already the name {where}",
                )
                level.ok = False
            names.add(level.name)
            level.ok = level.ok and sound
            sound = level.ok
            below_name = level.name
            h.levels.append(level)

    def level(
        self,
        h: HierarchySpec,
        item: Any,
        line: int,
        index: int,
        *,
        below: list[str] | None,
        below_name: str,
        level_of: dict[str, str],
    ) -> tuple[LevelSpec | None, list[str] | None]:
        """The level's spec and the symbols it defines (None when they are unknown).

        ``below`` are the symbols of the level below, None when they are unknown; then the
        members are not checked against them.
        """
        element = f"{h.element} level {default_level_name(index)!r}"
        m = self.mapping(item, line, element, "a level")
        if m is None:
            return None, None
        name_raw = m.get("name")
        if isinstance(name_raw, str) and name_raw:
            element = f"{h.element} level {name_raw!r}"
        before = len(self.p)
        self.keys(m, element, LEVEL_KEYS, ("groups",))
        name = self.text(m, "name", element, required="name" in m) or default_level_name(index)
        level = LevelSpec(name, m.line)
        groups = None
        if "groups" in m:
            groups = self.seq(m["groups"], m.line_of("groups"), element, "groups")
        if groups is None:
            level.ok = False
            return level, None
        below_set = set(below) if below is not None else None
        group_lines: dict[str, int] = {}
        members_of: dict[str, tuple[str, int]] = {}
        defined: list[str] = []
        for i, entry in enumerate(groups):
            g = self.group(entry, groups.line_of(i), f"{element} groups[{i}]", element)
            if g is None:
                continue
            # A group whose id is wrong (and reported) defines nothing; its members are still
            # checked, so that they are not reported as in no group.
            gel = f"{element} group {g.id!r}" if g.ok else g.id
            if not g.ok:
                level.ok = False
            elif g.id in group_lines and level_of[g.id] == name:
                self.p.add(g.line, gel, f"duplicate group id (first on line {group_lines[g.id]})")
            elif g.id in level_of:
                self.p.add(
                    g.line,
                    gel,
                    f"id {g.id!r} is already a symbol of level {level_of[g.id]!r} "
                    "of this hierarchy",
                )
            else:
                level_of[g.id] = name
                group_lines[g.id] = g.line
                defined.append(g.id)
            if below_set is not None:
                self.members(
                    g,
                    gel,
                    below_set,
                    below_name=below_name,
                    level_of=level_of,
                    members_of=members_of,
                )
            level.groups.append(g)
        if below is not None:
            missing = [s for s in below if s not in members_of]
            if missing:
                self.p.add(
                    m.line_of("groups"),
                    element,
                    f"{len(missing)} symbol(s) of level {below_name!r} in no group: "
                    f"{listing(missing)}",
                )
        level.ok = len(self.p) == before
        return level, defined

    def group(self, item: Any, line: int, fallback: str, level_element: str) -> GroupSpec | None:
        """The spec of one group (``ok`` False when its id is wrong), None if no mapping."""
        m = self.mapping(item, line, fallback, "a group")
        if m is None:
            return None
        element = fallback
        if isinstance(m.get("id"), str):
            element = f"{level_element} group {m['id']!r}"
        self.keys(m, element, GROUP_KEYS, ("id", "members"))
        gid = self.text(m, "id", element, required=True, ident=True)
        label = self.text(m, "label", element)
        gtype = self.text(m, "type", element, required="type" in m)
        annotations = self.annotations(m, element) or {}
        members: list[str] = []
        member_lines: list[int] = []
        if "members" in m:
            mline = m.line_of("members")
            seq = self.seq(m["members"], mline, element, "members")
            if seq is not None and not seq:
                self.p.add(mline, element, "members must not be empty (a group needs a member)")
            for i, name in enumerate(seq or ()):
                if isinstance(name, str):
                    members.append(name)
                    member_lines.append(seq.line_of(i) if seq is not None else mline)
                else:
                    self.p.add(
                        seq.line_of(i) if seq is not None else mline,
                        element,
                        f"a member must be a symbol id, got {describe(name)}; quote it",
                    )
        g = GroupSpec(gid or fallback, members, member_lines, label, gtype, annotations, m.line)
        g.ok = gid is not None
        return g

    def members(
        self,
        g: GroupSpec,
        element: str,
        below: set[str],
        *,
        below_name: str,
        level_of: dict[str, str],
        members_of: dict[str, tuple[str, int]],
    ) -> None:
        """Report members that are no symbol of the level below or lie in two groups."""
        for name, line in zip(g.members, g.member_lines, strict=True):
            if name not in below:
                if name in level_of:
                    problem = (
                        f"member {name!r} is a symbol of level {level_of[name]!r}, "
                        f"not of the level below ({below_name!r})"
                    )
                else:
                    hint = self.p.did_you_mean(name, below)
                    problem = f"unknown member {name!r}{hint}"
                self.p.add(line, element, problem)
            elif name in members_of:
                other, other_line = members_of[name]
                if other == g.id:
                    self.p.add(line, element, f"member {name!r} is listed twice")
                else:
                    self.p.add(
                        line,
                        element,
                        f"symbol {name!r} is in two groups of this level: "
                        f"{other!r} (line {other_line}) and {g.id!r}",
                    )
            else:
                members_of[name] = (g.id, line)
