"""Reservations: which mission holds which robots and objects, and who waits for them, in order.

A mission holds the robots and objects its current plan needs (`ReservationBook.hold`). A mission
that asks for something another one holds waits: first come, first served (a waiter is served
once all it asks for is free and no earlier waiter wants any of it), with a timeout and the
mission's cancel flag. While it waits, `on_wait` hears who holds what (once per change), so the
mission can publish a `waiting` event ("waiting for ro_arm1 (mission X)").

No deadlock: a mission that must wait first lets go of what it holds except `keep` (a robot of
its own holding one of its objects, and that object: handing those to another mission would let
it act on this mission's object). Two waiters whose `keep` sets each hold what the other wants
would wait for each other; the timeout ends that rare case with a reason naming both.

Resources are plain names (robot `ro_*` and object `obj_*` names cannot collide). One book per
planner, shared by its mission threads; no bus, no callbacks under the lock.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from itertools import count

from protocol.errors import FleetError

POLL_S = 0.1  # how often a waiter looks at its cancel flag


@dataclass(frozen=True, slots=True)
class WaitInfo:
    """What a waiting mission waits for: resource -> the mission holding it (or queued first)."""

    blockers: dict[str, str]

    @property
    def resources(self) -> list[str]:
        return sorted(self.blockers)

    @property
    def holder(self) -> str | None:
        """The mission it waits for first (the holder of the first resource)."""
        return self.blockers[self.resources[0]] if self.blockers else None

    def describe(self) -> str:
        by: dict[str, list[str]] = {}
        for res, who in sorted(self.blockers.items()):
            by.setdefault(who, []).append(res)
        return "waiting for " + "; ".join(f"{', '.join(rs)} (mission {who})"
                                         for who, rs in by.items())


class ReservationTimeout(FleetError):
    """A mission waited longer than its timeout; the message names what it waited for."""


@dataclass(slots=True)
class _Ticket:
    mission: str
    wants: frozenset[str]
    order: int
    granted: bool = False


WaitListener = Callable[[WaitInfo], None]


@dataclass
class ReservationBook:
    timeout_s: float = 300.0
    _owner: dict[str, str] = field(default_factory=dict, init=False)
    _queue: list[_Ticket] = field(default_factory=list, init=False)
    _cond: threading.Condition = field(default_factory=threading.Condition, init=False)
    _order: count = field(default_factory=count, init=False)

    # reading

    def holder(self, resource: str) -> str | None:
        with self._cond:
            return self._owner.get(resource)

    def held_by(self, mission: str) -> frozenset[str]:
        with self._cond:
            return frozenset(r for r, m in self._owner.items() if m == mission)

    def holders(self) -> dict[str, str]:
        """resource -> mission, for status pages and tests."""
        with self._cond:
            return dict(self._owner)

    def waiting(self) -> list[tuple[str, list[str]]]:
        """The queue, first first: (mission, what it waits for)."""
        with self._cond:
            return [(t.mission, sorted(t.wants)) for t in self._queue]

    # holding

    def hold(self, mission: str, wanted: Iterable[str], *, keep: Iterable[str] = (),
             cancel: threading.Event | None = None, on_wait: WaitListener | None = None,
             timeout_s: float | None = None) -> bool:
        """Make `mission` hold exactly `wanted` plus `keep` (what else it holds is released),
        waiting in order for what others hold. True when held; False when `cancel` was set
        while waiting (the mission then holds only `keep`). Raises ReservationTimeout."""
        wanted = frozenset(wanted)
        with self._cond:
            mine = {r for r, m in self._owner.items() if m == mission}
            keep = frozenset(keep) & mine
            self._drop(mission, mine - wanted - keep)
            missing = wanted - mine
            if not missing:
                return True
            if self._free(missing, None):
                self._take(mission, missing)
                return True
            self._drop(mission, (mine & wanted) - keep)  # wait empty-handed: no deadlock
            ticket = _Ticket(mission, wanted - keep, next(self._order))
            self._queue.append(ticket)
        return self._wait(ticket, cancel or threading.Event(), on_wait,
                          self.timeout_s if timeout_s is None else timeout_s)

    def release(self, mission: str) -> None:
        """Let go of everything (the mission ended); its pending wait, if any, is dropped."""
        with self._cond:
            self._drop(mission, {r for r, m in self._owner.items() if m == mission})
            self._queue = [t for t in self._queue if t.mission != mission]
            self._cond.notify_all()

    # internals (called with the lock held)

    def _drop(self, mission: str, resources: Iterable[str]) -> None:
        for res in resources:
            if self._owner.get(res) == mission:
                del self._owner[res]
        self._cond.notify_all()

    def _take(self, mission: str, resources: Iterable[str]) -> None:
        for res in resources:
            self._owner[res] = mission

    def _free(self, wants: frozenset[str], ticket: _Ticket | None) -> bool:
        """Nobody holds any of `wants`, and no waiter queued before `ticket` wants any of it."""
        if any(res in self._owner for res in wants):
            return False
        before = self._queue if ticket is None else self._queue[:self._queue.index(ticket)]
        return not any(t.wants & wants for t in before)

    def _blockers(self, ticket: _Ticket) -> dict[str, str]:
        out = {res: self._owner[res] for res in ticket.wants if res in self._owner}
        for earlier in self._queue[:self._queue.index(ticket)]:
            for res in earlier.wants & ticket.wants:
                out.setdefault(res, earlier.mission)
        return out

    def _wait(self, ticket: _Ticket, cancel: threading.Event, on_wait: WaitListener | None,
              timeout_s: float) -> bool:
        started = time.monotonic()
        told: dict[str, str] | None = None
        while True:
            with self._cond:
                if ticket not in self._queue:  # released meanwhile (mission ended)
                    return False
                if self._free(ticket.wants, ticket):
                    self._queue.remove(ticket)
                    self._take(ticket.mission, ticket.wants)
                    self._cond.notify_all()
                    return True
                blockers = self._blockers(ticket)
                waited = time.monotonic() - started
                if cancel.is_set() or waited >= timeout_s:
                    self._queue.remove(ticket)
                    self._cond.notify_all()
                    if cancel.is_set():
                        return False
                    raise ReservationTimeout(f"waited {waited:.0f} s; still "
                                             f"{WaitInfo(blockers).describe()}")
                if blockers == told or on_wait is None:
                    self._cond.wait(min(POLL_S, timeout_s - waited))
                    continue
            told = blockers
            on_wait(WaitInfo(blockers))  # outside the lock: it publishes an event
