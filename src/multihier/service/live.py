"""Live sessions: the service keeps recent :class:`~multihier.interaction.Session` objects in
the process, so that a step does not rebuild its session from JSON and plan again what the
session's planner remembered.

- :class:`SharedMemo` is the embedded planner's memory shared by every session of one world
  text (a :class:`~multihier.interaction.planner.MemoPlanner` that is thread-safe, bounded,
  and solves a problem asked by several sessions at once only once).
- :class:`LiveSessions` holds the world of each world text (loaded once, even when many
  requests ask for it at once), its memo per planner, and a bounded LRU of live sessions keyed
  by session id with the step count each is at.

A live session is only a cache of what the database holds. :meth:`LiveSessions.take` hands
one out only when its step count is the one the database has just read (else the caller
rebuilds it from JSON, so a session written by another process, or any session after a
restart, is always the stored one), and it *removes* it from the cache: whoever took it owns
it, and it comes back (:meth:`LiveSessions.keep`) only after its step is committed. A request
that fails, or loses a race (409), keeps nothing.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from multihier.interaction import Session
from multihier.interaction.planner import MemoPlanner, make_planner
from multihier.planning.domain import builtin_domain, resolve_domain
from multihier.planning.planners import Planner, PlannerResult, PlannerStatus
from multihier.service.worldtext import WorldCache
from multihier.world import World

#: Live sessions kept per process.
LIVE_SESSIONS = 64
#: World texts whose world and planner memory are kept.
LIVE_WORLDS = 32
#: Planner results remembered per world text and planner.
MEMO_SIZE = 4096

_Key = tuple[str, str]

_DOMAINS = threading.Lock()  # held while a world's planning domain is first resolved


class SharedMemo(MemoPlanner):
    """A planner memory shared by the sessions of one world: thread-safe, at most ``size``
    results (least recently used forgotten first); a problem being solved for one session is
    waited for by the others that ask it meanwhile, not solved again."""

    def __init__(self, planner: Planner, size: int = MEMO_SIZE) -> None:
        super().__init__(planner, size)
        self._lock = threading.Lock()
        self._solving: dict[_Key, threading.Event] = {}

    def solve(self, domain_pddl: str, problem_pddl: str, timeout: float) -> PlannerResult:
        """The planner's result for the problem: from memory when it is known, else the one
        another thread is computing, else solved here."""
        key = (domain_pddl, problem_pddl)
        with self._lock:
            self.calls += 1
        while True:
            with self._lock:
                known = self._memo.get(key)
                if known is not None:
                    self.hits += 1
                    self._memo.move_to_end(key)
                    return replace(known, seconds=0.0)
                other = self._solving.get(key)
                if other is None:
                    mine = threading.Event()
                    self._solving[key] = mine
                    break
            other.wait(timeout)
        try:
            result = self.planner.solve(domain_pddl, problem_pddl, timeout)
            if result.status in (PlannerStatus.SOLVED, PlannerStatus.UNSOLVABLE):
                with self._lock:
                    self._memo[key] = result
                    while len(self._memo) > self.size:
                        self._memo.popitem(last=False)
            return result
        finally:
            with self._lock:
                del self._solving[key]
            mine.set()

    def __len__(self) -> int:
        with self._lock:
            return len(self._memo)


@dataclass
class _WorldShare:
    """What the sessions of one world text share: the world and a memo per planner."""

    world: World
    memos: dict[str, SharedMemo] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class _Live:
    steps: int
    session: Session


class LiveSessions:
    """Live sessions by id (at most ``size``), and per world text (at most ``worlds``) the
    loaded world and the planner memory its sessions share (thread-safe)."""

    def __init__(
        self,
        loader: WorldCache | None = None,
        *,
        size: int = LIVE_SESSIONS,
        worlds: int = LIVE_WORLDS,
        memo_size: int = MEMO_SIZE,
    ) -> None:
        self.loader = loader if loader is not None else WorldCache()
        self.size = size
        self.worlds = worlds
        self.memo_size = memo_size
        self._sessions: OrderedDict[int, _Live] = OrderedDict()
        self._shares: OrderedDict[str, _WorldShare] = OrderedDict()
        self._loading: dict[str, threading.Lock] = {}
        self._lock = threading.Lock()

    # -- worlds and their memory ----------------------------------------------------------

    def warm(self) -> None:
        """Parse the built-in planning domain now (at start-up) rather than in the first
        session's request."""
        with _DOMAINS:
            builtin_domain()

    def _share(self, text: str) -> _WorldShare:
        key = hashlib.sha256(text.encode("utf-8")).hexdigest()
        with self._lock:
            found = self._shares.get(key)
            if found is not None:
                self._shares.move_to_end(key)
                return found
            loading = self._loading.setdefault(key, threading.Lock())
        try:
            with loading:  # one request loads a world text; the others asking meanwhile wait
                with self._lock:
                    found = self._shares.get(key)
                if found is None:
                    world = self.loader.get(text)
                    with _DOMAINS:  # a built-in domain is parsed once (and cached)
                        resolve_domain(world)
                    found = _WorldShare(world)
                    with self._lock:
                        self._shares[key] = found
                        while len(self._shares) > self.worlds:
                            self._shares.popitem(last=False)
        finally:
            with self._lock:
                self._loading.pop(key, None)
        return found

    def world(self, text: str) -> World:
        """The world ``text`` holds (loaded once per distinct text)."""
        return self._share(text).world

    def memo(self, text: str, planner: str) -> SharedMemo:
        """The planner memory shared by the sessions of world ``text`` planning with
        ``planner`` (``session.planner`` of such a session)."""
        share = self._share(text)
        with self._lock:
            found = share.memos.get(planner)
            if found is not None:
                return found
        made = SharedMemo(make_planner(planner), self.memo_size)
        with self._lock:
            return share.memos.setdefault(planner, made)

    def _shared(self, text: str, session: Session) -> Session:
        session.planner = self.memo(text, session.planner_name)
        return session

    def new_session(self, text: str, person: str | None) -> Session:
        """A new session of ``person`` over the world ``text``, with the shared memory."""
        session = Session(self.world(text), person)
        return self._shared(text, session)

    def restore(self, text: str, state: Mapping[str, Any]) -> Session:
        """The session stored as ``state`` (``Session.to_json``) over the world ``text``,
        with the shared memory."""
        return self._shared(text, Session.from_json(self.world(text), state))

    # -- live sessions --------------------------------------------------------------------

    def take(self, session_id: int, steps: int) -> Session | None:
        """The live session ``session_id`` if it is at ``steps`` steps, removed from the cache
        (the caller owns it until :meth:`keep`); None otherwise (rebuild it)."""
        with self._lock:
            live = self._sessions.pop(session_id, None)
        if live is None or live.steps != steps:
            return None
        return live.session

    def keep(self, session_id: int, steps: int, session: Session) -> None:
        """Keep ``session``, at ``steps`` committed steps, as the live session ``session_id``
        (unless one further on is kept already); the least recently used beyond the size go."""
        session.history.clear()  # the history is in the database; a restored one has none
        with self._lock:
            found = self._sessions.get(session_id)
            if found is not None and found.steps > steps:
                return
            self._sessions[session_id] = _Live(steps, session)
            self._sessions.move_to_end(session_id)
            while len(self._sessions) > self.size:
                self._sessions.popitem(last=False)

    def drop(self, session_id: int) -> None:
        """Forget the live session ``session_id``."""
        with self._lock:
            self._sessions.pop(session_id, None)

    def steps_of(self, session_id: int) -> int | None:
        """The step count of the live session ``session_id`` (None when none is kept)."""
        with self._lock:
            live = self._sessions.get(session_id)
        return None if live is None else live.steps

    def __len__(self) -> int:
        with self._lock:
            return len(self._sessions)


__all__ = ["LIVE_SESSIONS", "LIVE_WORLDS", "MEMO_SIZE", "LiveSessions", "SharedMemo"]
