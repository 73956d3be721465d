"""The observer's SQLite store (WAL): missions, steps, events, robots.

Events are the record: (mission_id, seq) is their key, so an event seen twice (live and again in
a catch-up status reply) is stored once, and steps are derived from events as they are inserted,
in any order. One writer connection per Store; readers open their own (`Store.reader`).
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from protocol import messages as M
from protocol.errors import FleetError
from protocol.results import SkillOutcome
from protocol.site import RobotCard, Site

SCHEMA = """
CREATE TABLE IF NOT EXISTS missions (
    id TEXT PRIMARY KEY, task TEXT NOT NULL DEFAULT '', state TEXT NOT NULL DEFAULT 'queued',
    reason TEXT NOT NULL DEFAULT '', created REAL, updated REAL, reference_plan TEXT,
    executed TEXT, events INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS events (
    mission_id TEXT NOT NULL, seq INTEGER NOT NULL, stamp REAL NOT NULL, type TEXT NOT NULL,
    step INTEGER, body TEXT NOT NULL, PRIMARY KEY (mission_id, seq)
);
CREATE TABLE IF NOT EXISTS steps (
    mission_id TEXT NOT NULL, step INTEGER NOT NULL, action TEXT, robot TEXT, skill TEXT,
    args TEXT, call_id TEXT, planned_at REAL, dispatched_at REAL, finished_at REAL, ok INTEGER,
    code TEXT, message TEXT, duration_s REAL, PRIMARY KEY (mission_id, step)
);
CREATE TABLE IF NOT EXISTS mission_env (
    mission_id TEXT PRIMARY KEY, site TEXT, robots TEXT NOT NULL, captured REAL NOT NULL,
    exact INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS robots (
    name TEXT PRIMARY KEY, kind TEXT, card TEXT, alive INTEGER NOT NULL DEFAULT 0, joined REAL,
    left_at REAL, position TEXT, holding TEXT, busy INTEGER, state TEXT, last_seen REAL
);
"""


class StoreError(FleetError):
    """A database that cannot be opened or read; the message names the file."""


@dataclass(frozen=True, slots=True)
class StepRow:
    step: int
    action: str | None
    robot: str | None
    skill: str | None
    args: list[str]
    call_id: str | None
    planned_at: float | None
    dispatched_at: float | None
    finished_at: float | None
    result: SkillOutcome | None  # None: no result recorded

    @property
    def ok(self) -> bool | None:
        return None if self.result is None else self.result.ok


@dataclass(frozen=True, slots=True)
class MissionRow:
    id: str
    task: str
    state: str
    reason: str
    created: float | None
    updated: float | None
    reference_plan: list[str] | None
    executed: list[str] | None
    events: int


def _connect(path: Path, readonly: bool) -> sqlite3.Connection:
    try:
        if readonly:
            if not path.exists():
                raise StoreError(f"{path}: no such database (run `fleet observer --db {path}`)")
            conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=10)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            conn = sqlite3.connect(path, timeout=10, check_same_thread=False)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")
            conn.executescript(SCHEMA)
        return conn
    except sqlite3.Error as exc:
        raise StoreError(f"{path}: {exc}") from exc


class Store:
    def __init__(self, path: str | Path, *, readonly: bool = False) -> None:
        self.path = Path(path)
        self._db = _connect(self.path, readonly)

    @classmethod
    def reader(cls, path: str | Path) -> Store:
        return cls(path, readonly=True)

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def batch(self) -> Iterator[Store]:
        """One transaction around many writes (the observer commits per batch)."""
        with self._db:
            yield self

    # writing

    def add_event(self, event: M.MissionEvent) -> bool:
        """Store one event and its effect on steps/missions; False if it was already there."""
        body = event.event
        step = getattr(body, "step", None)
        cur = self._db.execute(
            "INSERT OR IGNORE INTO events (mission_id, seq, stamp, type, step, body) "
            "VALUES (?, ?, ?, ?, ?, ?)",
            (event.mission_id, event.seq, event.stamp, body.type, step,
             body.model_dump_json()))
        if cur.rowcount == 0:
            return False
        self._touch_mission(event.mission_id, event.stamp)
        self._derive(event.mission_id, event.stamp, body)
        return True

    def _touch_mission(self, mission_id: str, stamp: float) -> None:
        self._db.execute(
            "INSERT INTO missions (id, state, created, updated, events) VALUES (?, 'running', ?, ?, 1) "
            "ON CONFLICT(id) DO UPDATE SET events = events + 1, "
            "updated = max(coalesce(updated, 0), excluded.updated), "
            "state = CASE WHEN state = 'queued' THEN 'running' ELSE state END",
            (mission_id, stamp, stamp))

    def _derive(self, mission_id: str, stamp: float, body: M.EventBody) -> None:
        if isinstance(body, M.Planned):
            self._step(mission_id, body.step, action=body.action, planned_at=stamp)
        elif isinstance(body, M.Dispatched):
            call = body.call
            self._step(mission_id, body.step, robot=call.robot, skill=call.skill,
                       args=json.dumps(call.args), call_id=call.call_id, dispatched_at=stamp)
        elif isinstance(body, M.Result):
            r = body.result
            self._step(mission_id, body.step, finished_at=stamp, ok=int(r.ok),
                       code=r.code.value if r.code else None, message=r.message,
                       duration_s=r.duration_s)
        elif isinstance(body, M.Ended):
            self._db.execute("UPDATE missions SET state = ?, reason = ? WHERE id = ?",
                             (body.state.value, body.reason, mission_id))

    def _step(self, mission_id: str, step: int, **values: Any) -> None:
        cols = ", ".join(values)
        updates = ", ".join(f"{c} = excluded.{c}" for c in values)
        self._db.execute(
            f"INSERT INTO steps (mission_id, step, {cols}) VALUES (?, ?, "
            f"{', '.join('?' * len(values))}) ON CONFLICT(mission_id, step) DO UPDATE SET {updates}",
            (mission_id, step, *values.values()))

    def add_status(self, status: M.MissionStatus) -> int:
        """Take a status reply (catch-up): mission facts, and every event not stored yet."""
        added = sum(self.add_event(e) for e in status.events)
        self._db.execute(
            "INSERT INTO missions (id, task, state, reason, created, updated, reference_plan, "
            "executed) VALUES (?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT(id) DO UPDATE SET "
            "task = CASE WHEN excluded.task = '' THEN task ELSE excluded.task END, "
            "created = min(coalesce(created, excluded.created), excluded.created), "
            "reference_plan = coalesce(excluded.reference_plan, reference_plan), "
            "executed = CASE WHEN excluded.executed = '[]' THEN executed ELSE excluded.executed END, "
            "state = CASE WHEN excluded.state IN ('queued', 'running') AND state NOT IN "
            "('queued', 'running') THEN state ELSE excluded.state END, "
            "reason = CASE WHEN excluded.reason = '' THEN reason ELSE excluded.reason END, "
            "updated = max(coalesce(updated, 0), excluded.updated)",
            (status.mission_id, status.task, status.state.value, status.reason, status.created,
             status.updated, _json(status.reference_plan), json.dumps(status.executed)))
        return added

    def set_env(self, mission_id: str, site: Site | None, robots: Iterable[RobotCard],
                stamp: float, exact: bool) -> None:
        """The environment a mission started in, as the observer saw it (exact: seen live at
        its first event; else captured later, on catch-up)."""
        self._db.execute(
            "INSERT OR IGNORE INTO mission_env (mission_id, site, robots, captured, exact) "
            "VALUES (?, ?, ?, ?, ?)",
            (mission_id, site.model_dump_json() if site else None,
             json.dumps([c.model_dump(mode="json") for c in robots]), stamp, int(exact)))

    def fill_site(self, site: Site) -> None:
        self._db.execute("UPDATE mission_env SET site = ? WHERE site IS NULL",
                         (site.model_dump_json(),))

    def env(self, mission_id: str) -> tuple[Site | None, list[RobotCard], bool] | None:
        row = self._db.execute("SELECT site, robots, exact FROM mission_env WHERE mission_id = ?",
                               (mission_id,)).fetchone()
        if row is None:
            return None
        site = Site.model_validate_json(row[0]) if row[0] else None
        return site, [RobotCard.model_validate(c) for c in json.loads(row[1])], bool(row[2])

    def robot_joined(self, card: RobotCard, stamp: float) -> None:
        self._db.execute(
            "INSERT INTO robots (name, kind, card, alive, joined, left_at, position, last_seen) "
            "VALUES (?, ?, ?, 1, ?, NULL, ?, ?) ON CONFLICT(name) DO UPDATE SET kind = excluded.kind, "
            "card = excluded.card, alive = 1, joined = excluded.joined, left_at = NULL, "
            "position = excluded.position, last_seen = excluded.last_seen",
            (card.name, card.kind.value, card.model_dump_json(), stamp, card.position, stamp))

    def robot_left(self, name: str, stamp: float) -> None:
        self._db.execute("UPDATE robots SET alive = 0, left_at = ?, busy = 0 WHERE name = ?",
                         (stamp, name))

    def robot_state(self, state: M.RobotState) -> None:
        self._db.execute(
            "UPDATE robots SET position = ?, holding = ?, busy = ?, state = ?, last_seen = ? "
            "WHERE name = ?",
            (state.position, state.holding, int(state.busy), state.model_dump_json(),
             state.stamp, state.name))

    # reading

    def missions(self, limit: int = 100) -> list[MissionRow]:
        rows = self._db.execute(
            "SELECT id, task, state, reason, created, updated, reference_plan, executed, events "
            "FROM missions ORDER BY coalesce(created, updated) DESC LIMIT ?", (limit,))
        return [_mission_row(r) for r in rows]

    def mission(self, mission_id: str) -> MissionRow | None:
        row = self._db.execute(
            "SELECT id, task, state, reason, created, updated, reference_plan, executed, events "
            "FROM missions WHERE id = ?", (mission_id,)).fetchone()
        return _mission_row(row) if row else None

    def close_mission(self, mission_id: str, state: M.MissionState, reason: str) -> None:
        """End a mission the events never ended (no planner knows it any more)."""
        self._db.execute("UPDATE missions SET state = ?, reason = ? WHERE id = ? AND state IN "
                         "('queued', 'running')", (state.value, reason[:4096], mission_id))

    def unfinished(self) -> list[str]:
        rows = self._db.execute("SELECT id FROM missions WHERE state IN ('queued', 'running')")
        return [r[0] for r in rows]

    def events(self, mission_id: str) -> list[M.MissionEvent]:
        rows = self._db.execute("SELECT seq, stamp, body FROM events WHERE mission_id = ? "
                                "ORDER BY seq", (mission_id,))
        return [M.MissionEvent.model_validate({"mission_id": mission_id, "seq": s, "stamp": t,
                                               "event": json.loads(b)}) for s, t, b in rows]

    def seqs(self, mission_id: str) -> list[int]:
        return [r[0] for r in self._db.execute(
            "SELECT seq FROM events WHERE mission_id = ? ORDER BY seq", (mission_id,))]

    def steps(self, mission_id: str) -> list[StepRow]:
        rows = self._db.execute(
            "SELECT step, action, robot, skill, args, call_id, planned_at, dispatched_at, "
            "finished_at, ok, code, message, duration_s FROM steps WHERE mission_id = ? "
            "ORDER BY step", (mission_id,))
        return [StepRow(r[0], r[1], r[2], r[3], json.loads(r[4]) if r[4] else [], r[5], r[6],
                        r[7], r[8], _outcome(r[9:])) for r in rows]

    def robots(self) -> list[dict[str, Any]]:
        cur = self._db.execute("SELECT name, kind, alive, joined, left_at, position, holding, "
                               "busy, last_seen FROM robots ORDER BY name")
        cols = [c[0] for c in cur.description]
        return [dict(zip(cols, r, strict=True)) for r in cur]

    def count(self, table: str) -> int:
        if table not in ("missions", "events", "steps", "robots"):
            raise ValueError(f"no table {table}")
        return self._db.execute(f"SELECT count(*) FROM {table}").fetchone()[0]


def _outcome(cols: tuple) -> SkillOutcome | None:
    ok, code, message, duration_s = cols
    if ok is None:
        return None
    return SkillOutcome(bool(ok), M.SkillErrorCode(code) if code else None, message or "",
                        duration_s=duration_s or 0.0)


def _json(value: Iterable[str] | None) -> str | None:
    return None if value is None else json.dumps(list(value))


def _mission_row(r: tuple) -> MissionRow:
    return MissionRow(r[0], r[1], r[2], r[3], r[4], r[5], json.loads(r[6]) if r[6] else None,
                      json.loads(r[7]) if r[7] else None, r[8])
