"""The planner's durable state: missions, their events and the world belief in SQLite (WAL).

Tables: `missions` (id, the MissionRequest as received, created, state, reason), `events`
((mission_id, seq) key, the MissionEvent; an event stored twice is stored once) and `belief`
(one row: the latest BeliefSnapshot). Messages are stored in the wire codec's envelope, so a
row is checked like a message when it is read back.

The active planner writes as it goes (service.py); a standby planner writes what the active one
publishes (replica.py) into its own file, so a takeover and a restart restore the same way. One
connection per store, used under a lock from any thread.
"""

from __future__ import annotations

import logging
import sqlite3
import threading
from dataclasses import dataclass, field, replace
from pathlib import Path

from protocol import messages as M
from protocol.codec import DecodeError, decode, encode
from protocol.errors import FleetError

from .world import ObjectInfo, WorldState

log = logging.getLogger(__name__)

SCHEMA = """
CREATE TABLE IF NOT EXISTS missions (
    id TEXT PRIMARY KEY, request BLOB, created REAL NOT NULL, state TEXT NOT NULL,
    reason TEXT NOT NULL DEFAULT ''
);
CREATE TABLE IF NOT EXISTS events (
    mission_id TEXT NOT NULL, seq INTEGER NOT NULL, body BLOB NOT NULL,
    PRIMARY KEY (mission_id, seq)
);
CREATE TABLE IF NOT EXISTS belief (id INTEGER PRIMARY KEY CHECK (id = 0), body BLOB NOT NULL);
"""


class PlannerStoreError(FleetError):
    """A planner database that cannot be opened; the message names the file."""


@dataclass(slots=True)
class StoredMission:
    mission_id: str
    request: M.MissionRequest | None
    created: float
    state: M.MissionState
    reason: str
    events: list[M.MissionEvent] = field(default_factory=list)


class PlannerStore:
    """Open on a file path, or ":memory:" for a planner that keeps nothing across restarts."""

    def __init__(self, path: str | Path = ":memory:") -> None:
        self.path = str(path)
        try:
            if self.path != ":memory:":
                Path(self.path).parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
            if self.path != ":memory:":
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(SCHEMA)
        except (sqlite3.Error, OSError) as exc:
            raise PlannerStoreError(f"{self.path}: cannot open the planner store: {exc}") from None
        self._lock = threading.Lock()

    def close(self) -> None:
        with self._lock:
            self._db.close()

    # writing

    def add_mission(self, mission_id: str, request: M.MissionRequest | None, created: float,
                    state: M.MissionState = M.MissionState.QUEUED) -> None:
        """Record a mission once; a known one keeps its row (only a missing request is filled)."""
        blob = encode(request) if request is not None else None
        with self._lock:
            self._db.execute("INSERT OR IGNORE INTO missions (id, request, created, state) "
                             "VALUES (?, ?, ?, ?)", (mission_id, blob, created, state.value))
            if blob is not None:
                self._db.execute("UPDATE missions SET request = ? WHERE id = ? AND request IS "
                                 "NULL", (blob, mission_id))

    def add_event(self, event: M.MissionEvent) -> bool:
        """Store an event (True if new); an Ended event also sets the mission's state."""
        with self._lock:
            cur = self._db.execute("INSERT OR IGNORE INTO events (mission_id, seq, body) "
                                   "VALUES (?, ?, ?)", (event.mission_id, event.seq,
                                                        encode(event)))
            self._db.execute("INSERT OR IGNORE INTO missions (id, created, state) VALUES "
                             "(?, ?, 'running')", (event.mission_id, event.stamp))
            body = event.event
            if isinstance(body, M.Ended):
                self._db.execute("UPDATE missions SET state = ?, reason = ? WHERE id = ?",
                                 (body.state.value, body.reason, event.mission_id))
            elif body.type == "dispatched":
                self._db.execute("UPDATE missions SET state = 'running' WHERE id = ? AND "
                                 "state = 'queued'", (event.mission_id,))
            return cur.rowcount > 0

    def save_belief(self, snapshot: M.BeliefSnapshot) -> None:
        with self._lock:
            self._db.execute("INSERT OR REPLACE INTO belief (id, body) VALUES (0, ?)",
                             (encode(snapshot),))

    # reading

    def missions(self) -> list[StoredMission]:
        """Every stored mission with its events in order, oldest mission first."""
        with self._lock:
            rows = self._db.execute("SELECT id, request, created, state, reason FROM missions "
                                    "ORDER BY created").fetchall()
            events = self._db.execute("SELECT mission_id, body FROM events "
                                      "ORDER BY mission_id, seq").fetchall()
        out = {r[0]: StoredMission(r[0], _decoded(r[1], M.MissionRequest), r[2],
                                   M.MissionState(r[3]), r[4]) for r in rows}
        for mission_id, blob in events:
            event = _decoded(blob, M.MissionEvent)
            if event is not None and mission_id in out:
                out[mission_id].events.append(event)
        return list(out.values())

    def known(self, mission_id: str) -> bool:
        """Whether the mission's request is stored (a standby asks for it otherwise)."""
        with self._lock:
            row = self._db.execute("SELECT request IS NOT NULL FROM missions WHERE id = ?",
                                   (mission_id,)).fetchone()
        return bool(row and row[0])

    def belief(self) -> M.BeliefSnapshot | None:
        with self._lock:
            row = self._db.execute("SELECT body FROM belief WHERE id = 0").fetchone()
        return _decoded(row[0], M.BeliefSnapshot) if row else None


def _decoded(blob: bytes | None, cls: type):
    if blob is None:
        return None
    try:
        return decode(blob, cls)
    except DecodeError as exc:  # a row from an older version: skipped, not fatal
        log.warning("planner store: unreadable %s row skipped: %s", cls.__name__, exc)
        return None


def belief_snapshot(state: WorldState, version: int = 0) -> M.BeliefSnapshot:
    """The wire form of a belief: where every object and robot is believed to be."""
    objects = [M.PlacedObject(name=o.name, position=o.position, held_by=o.held_by, on=o.on,
                              done=sorted(o.done)) for o in state.objects.values()]
    robots = [M.PlacedRobot(name=r.name, position=r.position, holding=r.holding)
              for r in state.robots.values() if r.position]
    return M.BeliefSnapshot(objects=objects, robots=robots, version=version)


def restored_world(base: WorldState, snapshot: M.BeliefSnapshot | None) -> WorldState:
    """The site's world with the objects where the snapshot says (objects the site no longer
    has are dropped, new ones stay where the site puts them). Robots come back with their own
    cards and reports, which the belief takes over."""
    if snapshot is None:
        return base
    objects = dict(base.objects)
    for placed in snapshot.objects:
        known: ObjectInfo | None = objects.get(placed.name)
        if known is None:
            continue
        if placed.position is not None and placed.position not in base.positions():
            continue  # the site changed under it: the site's placement stands
        objects[placed.name] = replace(known, position=placed.position, held_by=placed.held_by,
                                       on=placed.on, done=frozenset(placed.done))
    return replace(base, objects=objects)
