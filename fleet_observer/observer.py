"""The observer: records every mission event and every robot's comings, goings and state.

Subscribes to `NS/mission/*/event` and, through a FleetRegistry, to liveliness, cards and
states; one writer thread batches everything into SQLite (store.py). Nothing is lost across its
own restarts: at start it asks the planner for the status of every mission (`NS/mission/*/status`
with events) and stores what it missed; later, a mission it has not seen before, or a gap in a
mission's event numbers, makes it ask that mission's status again.

Events are stored only from a planner: the session (fleet_bus.provenance) that answered a
mission status query. An event from any other session (or unstamped) is dropped, counted in
`stats.unverified` and makes the observer ask that mission's status: a real planner's events
then arrive through its reply, a forger's never do.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import zenoh

from fleet_bus.provenance import replier, sender
from fleet_bus.readiness import declare_ready
from fleet_bus.registry import Change, FleetRegistry, RegistryEvent
from fleet_bus.serve import Entities
from protocol import messages as M
from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys
from protocol.site import Site

from .orphans import ORPHAN_REASON, OrphanCheck
from .store import Store

log = logging.getLogger(__name__)

BATCH_MAX = 2000
FLUSH_S = 0.05
STATUS_TIMEOUT_S = 5.0
REASK_S = 1.0  # at most one status query per mission this often
HELD_MAX, HELD_SESSIONS = 1000, 16  # events kept from sessions not (yet) known as planners


@dataclass(slots=True)
class ObserverStats:
    events: int = 0
    duplicates: int = 0
    dropped: int = 0
    statuses: int = 0
    robot_updates: int = 0
    unverified: int = 0  # events from a session that is not a planner
    orphans: int = 0  # missions closed because no planner knows them any more


class Observer:
    """Use as a context manager on an open session."""

    def __init__(self, session: zenoh.Session, keys: Keys, db: str | Path, *,
                 catch_up: bool = True) -> None:
        self.keys = keys
        self.stats = ObserverStats()
        self._session = session
        self._store = Store(db)
        self._catch_up = catch_up
        self._inbox: queue.SimpleQueue[tuple | None] = queue.SimpleQueue()
        self._expected: dict[str, int] = {}  # mission -> next seq in an unbroken run
        self._asked: dict[str, float] = {}
        self._planners: set[str] = set()  # sessions that answered a status query
        self._held: dict[str, list[tuple[str, bytes]]] = {}  # unknown session -> its events
        self._registry = FleetRegistry(session, keys)
        self._orphans = OrphanCheck(session, keys, lambda planner, known: self._inbox.put(
            ("orphans", planner, known)))
        self._entities = Entities()  # events feed the one db writer thread through the inbox
        self._thread: threading.Thread | None = None
        self._idle = threading.Event()
        self._site: Site | None = None

    def start(self) -> Observer:
        self._thread = threading.Thread(target=self._write_loop, name="observer-db", daemon=True)
        self._thread.start()
        self._entities.add(self._session.declare_subscriber(
            self.keys.any_mission_event(),
            lambda s: self._inbox.put(("event", str(s.key_expr), s.payload.to_bytes(),
                                       sender(s)))))
        self._registry.add_listener(self._on_robot)
        self._registry.start()
        self._ask_site()
        if self._catch_up:
            self._ask_status(self.keys.any_mission_status())
        self._orphans.start()
        return self

    def close(self) -> None:
        self._orphans.close()
        self._registry.close()
        self._entities.close()
        self._inbox.put(None)
        if self._thread is not None:
            self._thread.join(10.0)
        self._store.close()
        log.info("observer closed: %s", self.stats)

    def __enter__(self) -> Observer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def wait_idle(self, timeout: float) -> bool:
        """Block until everything received so far is committed (tests, benchmarks)."""
        self._idle.clear()
        self._inbox.put(("flush",))
        return self._idle.wait(timeout)

    # inputs (zenoh and registry threads: enqueue only)

    def _on_robot(self, event: RegistryEvent) -> None:
        entry = self._registry.entry(event.robot)
        self._inbox.put(("robot", event, entry))

    def _ask_status(self, key: str) -> None:
        def on_reply(rep: zenoh.Reply) -> None:
            if rep.ok is not None:
                self._inbox.put(("status", rep.ok.payload.to_bytes(), replier(rep)))

        try:
            self._session.get(key, zenoh.handlers.Callback(on_reply),
                              payload=encode(M.StatusQuery(with_events=True)),
                              timeout=STATUS_TIMEOUT_S)
        except zenoh.ZError as exc:
            log.warning("observer: status query on %s failed: %s", key, exc)

    def _ask_site(self) -> None:
        def on_reply(rep: zenoh.Reply) -> None:
            if rep.ok is not None:
                self._inbox.put(("site", rep.ok.payload.to_bytes()))

        try:
            self._session.get(self.keys.site(), zenoh.handlers.Callback(on_reply),
                              timeout=STATUS_TIMEOUT_S)
        except zenoh.ZError as exc:
            log.warning("observer: site query failed: %s", exc)

    # the writer

    def _write_loop(self) -> None:
        while True:
            item = self._inbox.get()
            batch = [item]
            deadline = time.monotonic() + FLUSH_S
            while item is not None and len(batch) < BATCH_MAX:
                try:
                    item = self._inbox.get(timeout=max(0.0, deadline - time.monotonic()))
                except queue.Empty:
                    break
                batch.append(item)
            with self._store.batch():
                for entry in batch:
                    if entry is not None:
                        self._handle(entry)
            if batch[-1] is None or None in batch:
                return

    def _handle(self, item: tuple) -> None:
        kind = item[0]
        try:
            if kind == "event":
                self._take_event(item[1], item[2], item[3])
            elif kind == "status":
                self._take_status(item[1], item[2])
            elif kind == "robot":
                self._take_robot(item[1], item[2])
            elif kind == "site":
                self._take_site(item[1])
            elif kind == "orphans":
                self._close_orphans(item[1], item[2])
            elif kind == "flush":
                self._idle.set()
        except Exception:  # one bad record must not stop the recorder
            log.exception("observer: %s not stored", kind)

    def _take_event(self, key: str, data: bytes, sid: str | None) -> None:
        try:
            event = decode(data, M.MissionEvent)
        except DecodeError as exc:
            self.stats.dropped += 1
            log.warning("observer: bad event on %s dropped: %s", key, exc)
            return
        parsed = self.keys.parse_mission_key(key)
        if parsed is None or parsed[0] != event.mission_id:
            self.stats.dropped += 1
            log.warning("observer: event of %s arrived on %s, dropped", event.mission_id, key)
            return
        if sid is None or sid not in self._planners:
            self._hold(key, data, sid, event)
            return
        if self._store.add_event(event):
            self.stats.events += 1
        else:
            self.stats.duplicates += 1
        self._check_gap(event)

    def _hold(self, key: str, data: bytes, sid: str | None, event: M.MissionEvent) -> None:
        """Keep an event from an unknown session until a status reply says it is a planner."""
        self.stats.unverified += 1
        log.warning("observer: event %d of %s from session %s, not known as a planner: held "
                    "(asking the mission's status)", event.seq, event.mission_id, sid)
        if sid is not None:
            held = self._held.setdefault(sid, [])
            if len(held) < HELD_MAX:
                held.append((key, data))
            while len(self._held) > HELD_SESSIONS:
                self._held.pop(next(iter(self._held)))
        self._reask(event.mission_id)

    def _check_gap(self, event: M.MissionEvent) -> None:
        mid = event.mission_id
        expected = self._expected.get(mid)
        if expected is None:
            expected = _unbroken(self._store.seqs(mid)) if event.seq else 0
            self._capture_env(mid, exact=event.seq == 0)
            if event.seq == 0:
                self._reask(mid)  # new mission: learn its task and reference plan
        if event.seq == expected:
            self._expected[mid] = expected + 1
        elif event.seq > expected:
            log.info("observer: %s jumped from seq %d to %d, asking its status", mid,
                     expected - 1, event.seq)
            self._reask(mid)

    def _reask(self, mission_id: str) -> None:
        now = time.monotonic()
        if now - self._asked.get(mission_id, 0.0) >= REASK_S:
            self._asked[mission_id] = now
            self._ask_status(self.keys.mission_status(mission_id))

    def _take_status(self, data: bytes, sid: str | None) -> None:
        try:
            status = decode(data, M.MissionStatus)
        except DecodeError as exc:
            self.stats.dropped += 1
            log.warning("observer: bad status reply dropped: %s", exc)
            return
        if sid is not None and sid not in self._planners:
            self._planners.add(sid)  # it serves missions: its events are the planner's
            for key, event_data in self._held.pop(sid, []):
                self.stats.unverified -= 1
                self._take_event(key, event_data, sid)
        if status.mission_id not in self._expected:
            self._capture_env(status.mission_id, exact=False)
        added = self._store.add_status(status)
        self.stats.statuses += 1
        self.stats.events += added
        self._expected[status.mission_id] = _unbroken(self._store.seqs(status.mission_id))
        if added:
            log.info("observer: caught up %d event(s) of mission %s", added, status.mission_id)

    def _capture_env(self, mission_id: str, *, exact: bool) -> None:
        if self._site is None:
            self._ask_site()
        self._store.set_env(mission_id, self._site, self._registry.cards(), time.time(), exact)

    def _take_site(self, data: bytes) -> None:
        try:
            self._site = decode(data, Site)
        except DecodeError as exc:
            log.warning("observer: bad site reply dropped: %s", exc)
            return
        self._store.fill_site(self._site)

    def _close_orphans(self, planner: str, known: set[str]) -> None:
        """Close the unfinished missions that the active planner does not know."""
        for mission_id in self._store.unfinished():
            if mission_id not in known:
                self._store.close_mission(mission_id, M.MissionState.FAILED,
                                          f"{ORPHAN_REASON} (planner {planner} answered)")
                self.stats.orphans += 1
                log.warning("observer: closed mission %s: %s (planner %s)", mission_id,
                            ORPHAN_REASON, planner)

    def _take_robot(self, event: RegistryEvent, entry) -> None:
        self.stats.robot_updates += 1
        if event.change == Change.LEFT:
            self._store.robot_left(event.robot, event.stamp)
        elif entry is not None and event.change in (Change.JOINED, Change.CARD):
            self._store.robot_joined(entry.card_now(), event.stamp)
        elif entry is not None and entry.state is not None:
            self._store.robot_state(entry.state)


def _unbroken(seqs: list[int]) -> int:
    """The next seq after the unbroken run 0, 1, 2, ... of stored events."""
    n = 0
    for s in seqs:
        if s != n:
            break
        n += 1
    return n


def serve_observer(db: str | Path, namespace: str, session: zenoh.Session,
                   stop: threading.Event) -> None:
    keys = Keys(namespace)
    with Observer(session, keys, db) as observer, \
            declare_ready(session, keys, "observer", str(session.zid())):
        log.info("observer ready: %s on %s", db, namespace)
        stop.wait()
        observer.wait_idle(5.0)
