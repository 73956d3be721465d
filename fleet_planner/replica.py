"""A standby planner's copy of the active one's state, kept over zenoh (not a shared file).

While standing by, a planner follows what the active planner publishes into its own store
(durable.py): every MissionEvent on `NS/mission/*/event`, the belief put on `NS/planner/belief`,
and, for a mission it has not seen asked for, that mission's status (its request and full
history) from `NS/mission/{id}/status`. At start it catches up with one wildcard status query
and one belief query. On takeover the standby restores from that store exactly as a restarted
planner restores from its file.

Threads: zenoh callbacks only enqueue; one worker decodes, stores and asks.
"""

from __future__ import annotations

import logging

import zenoh

from fleet_bus.badinput import BadInput
from fleet_bus.serve import InboxWorker
from protocol import messages as M
from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys

from .durable import PlannerStore

log = logging.getLogger(__name__)

STATUS_TIMEOUT_S = 3.0


class Replica(InboxWorker):
    """Use as a context manager on an open session, until this planner takes over. Closing
    returns once everything received so far is stored."""

    thread_name = "replica"

    def __init__(self, session: zenoh.Session, keys: Keys, store: PlannerStore) -> None:
        super().__init__()
        self.keys = keys
        self.store = store
        self.events = 0
        self._session = session
        self._asked: set[str] = set()
        self._bad = BadInput(log)

    def _declare(self) -> None:
        s, k = self._session, self.keys
        self._entities.add(s.declare_subscriber(
            k.any_mission_event(), lambda x: self._inbox.put(("event", x.payload.to_bytes()))))
        self._entities.add(s.declare_subscriber(
            k.planner_belief(), lambda x: self._inbox.put(("belief", x.payload.to_bytes()))))
        self._ask(k.any_mission_status(), with_events=True)
        self._ask(k.planner_belief())

    def _ask(self, key: str, *, with_events: bool | None = None) -> None:
        payload = encode(M.StatusQuery(with_events=with_events)) if with_events else None
        kind = "belief" if key == self.keys.planner_belief() else "status"
        try:
            self._session.get(key, zenoh.handlers.Callback(
                lambda rep: self._inbox.put((kind, rep.ok.payload.to_bytes()))
                if rep.ok is not None else None), payload=payload, timeout=STATUS_TIMEOUT_S)
        except zenoh.ZError as exc:
            log.warning("standby: query on %s failed: %s", key, exc)

    def _run(self) -> None:
        handlers = {"event": self._take_event, "belief": self._take_belief,
                    "status": self._take_status}
        while (item := self._inbox.get()) is not None:
            try:
                handlers[item[0]](item[1])
            except DecodeError as exc:
                self._bad.report(item[0], f"standby: bad {item[0]} dropped: {exc}")
            except Exception:  # one bad record must not stop the copy
                log.exception("standby: %s not stored", item[0])

    def _take_event(self, data: bytes) -> None:
        event = decode(data, M.MissionEvent)
        if isinstance(event.event, M.Accepted):  # the request travels with the first event
            self.store.add_mission(event.mission_id, event.event.request, event.stamp)
        self.events += self.store.add_event(event)
        mid = event.mission_id
        if mid not in self._asked and not self.store.known(mid):
            self._asked.add(mid)  # its request and the events before we listened
            self._ask(self.keys.mission_status(mid), with_events=True)

    def _take_status(self, data: bytes) -> None:
        status = decode(data, M.MissionStatus)
        self.store.add_mission(status.mission_id, status.request, status.created)
        for event in status.events:
            self.events += self.store.add_event(event)

    def _take_belief(self, data: bytes) -> None:
        snapshot, kept = decode(data, M.BeliefSnapshot), self.store.belief()
        if kept is None or snapshot.version >= kept.version or snapshot.stamp > kept.stamp:
            self.store.save_belief(snapshot)  # a catch-up reply older than a put is dropped
