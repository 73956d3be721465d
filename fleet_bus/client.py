"""The operator's side of the mission keys: submit, status, list, cancel, follow events.

Used by the CLI (`fleet mission | missions | cancel`), tests and benchmarks. Every reply is
decoded with the codec; an ErrorReply or silence becomes a PlannerError naming what happened.
"""

from __future__ import annotations

import queue
import time
from collections.abc import Iterator
from contextlib import contextmanager

import zenoh

from fleet_bus.provenance import Stamp
from protocol import messages as M
from protocol.codec import DecodeError, decode, encode
from protocol.errors import FleetError
from protocol.keys import Keys
from protocol.site import Site


class PlannerError(FleetError):
    """The planner refused a request, or no planner answered."""


class FleetClient:
    def __init__(self, session: zenoh.Session, keys: Keys, *, timeout_s: float = 5.0) -> None:
        self.keys = keys
        self._session = session
        self._timeout = timeout_s
        self._stamp: Stamp | None = None

    def _source(self) -> zenoh.SourceInfo:
        """Our session's id on submit and cancel, so the planner records who asked."""
        if self._stamp is None:  # a local entity lends its id (publishers cost no traffic)
            self._stamp = Stamp(self._session.declare_publisher(self.keys.mission_submit()))
        return self._stamp()

    def _ask(self, key: str, payload: bytes | None, expected: type, what: str, *,
             stamped: bool = False) -> list:
        out = []
        source = {"source_info": self._source()} if stamped else {}
        for rep in self._session.get(key, payload=payload, timeout=self._timeout, **source):
            try:
                if rep.ok is not None:
                    out.append(decode(rep.ok.payload.to_bytes(), expected))
                    continue
                err = decode(rep.err.payload.to_bytes(), M.ErrorReply)
            except DecodeError as exc:
                raise PlannerError(f"{what}: unreadable reply: {exc}") from None
            raise PlannerError(f"{what}: {err.code}: {err.message}")
        return out

    def _one(self, key: str, payload: bytes | None, expected: type, what: str, *,
             stamped: bool = False):
        replies = self._ask(key, payload, expected, what, stamped=stamped)
        if not replies:
            raise PlannerError(f"{what}: no planner answered on {key} within {self._timeout:g} s "
                               f"(is `fleet planner` running in namespace {self.keys.namespace}?)")
        return replies[0]

    def submit(self, request: M.MissionRequest) -> M.MissionAccepted:
        return self._one(self.keys.mission_submit(), encode(request), M.MissionAccepted,
                         "submit", stamped=True)

    def status(self, mission_id: str, *, with_events: bool = False) -> M.MissionStatus:
        return self._one(self.keys.mission_status(mission_id),
                         encode(M.StatusQuery(with_events=with_events)), M.MissionStatus,
                         f"status of {mission_id}")

    def missions(self) -> list[M.MissionStatus]:
        found = self._ask(self.keys.any_mission_status(),
                          encode(M.StatusQuery(with_events=False)), M.MissionStatus, "missions")
        return sorted(found, key=lambda s: s.created, reverse=True)

    def cancel(self, mission_id: str, reason: str = "cancelled by operator") -> M.Ack:
        return self._one(self.keys.mission_cancel(mission_id), encode(M.Cancel(reason=reason)),
                         M.Ack, f"cancel {mission_id}", stamped=True)

    def answer(self, mission_id: str, choice: int) -> M.Ack:
        """The operator's choice (1-based) for the question a mission asked."""
        return self._one(self.keys.mission_answer(mission_id), encode(M.Answer(choice=choice)),
                         M.Ack, f"answer {mission_id}", stamped=True)

    def site(self) -> Site:
        return self._one(self.keys.site(), None, Site, "site")

    def planner_info(self) -> M.PlannerInfo:
        """Which planner is active and what it knows; PlannerError when none answers."""
        return self._one(self.keys.planner_info(), None, M.PlannerInfo, "planner info")

    @contextmanager
    def events(self) -> Iterator[EventFeed]:
        """Every mission's events as they come, while open."""
        feed = EventFeed()
        with self._session.declare_subscriber(self.keys.any_mission_event(), feed.take):
            yield feed


class EventFeed:
    """Events received on a subscriber; decoded by the reader, bad ones skipped and counted."""

    def __init__(self) -> None:
        self._inbox: queue.SimpleQueue[bytes] = queue.SimpleQueue()
        self.bad = 0

    def take(self, sample: zenoh.Sample) -> None:  # the zenoh callback: enqueue only
        self._inbox.put(sample.payload.to_bytes())

    def get(self, timeout: float) -> M.MissionEvent | None:
        """The next event, or None after `timeout` seconds without one."""
        deadline = time.monotonic() + timeout
        while (left := deadline - time.monotonic()) > 0:
            try:
                data = self._inbox.get(timeout=left)
            except queue.Empty:
                return None
            try:
                return decode(data, M.MissionEvent)
            except DecodeError:
                self.bad += 1
        return None
