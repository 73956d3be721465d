"""Missions no planner knows any more: found so the observer can close them.

A planner that dies without a standby (or restarts without its store) leaves the missions it ran
"running" in the observer's records forever. Every `period_s` the check asks `NS/planner/info`;
only when the active planner answers that it is ready (it has restored what it keeps), it asks
which missions that planner knows (`NS/mission/*/status`, no events) and hands the ids to
`on_known(planner, ids)`; the observer closes its unfinished missions that are not among them.
No planner answering is an outage, not a verdict: nothing is closed then.

Thread: one, `observer-orphans`; it only queries and enqueues.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

import zenoh

from protocol import messages as M
from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys

log = logging.getLogger(__name__)

PERIOD_S = 5.0
QUERY_TIMEOUT_S = 3.0
ORPHAN_REASON = "no planner knows this mission any more"


class OrphanCheck:
    def __init__(self, session: zenoh.Session, keys: Keys,
                 on_known: Callable[[str, set[str]], None], period_s: float = PERIOD_S) -> None:
        self.keys = keys
        self._session = session
        self._on_known = on_known
        self._period = period_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="observer-orphans", daemon=True)

    def start(self) -> OrphanCheck:
        self._thread.start()
        return self

    def close(self) -> None:
        self._stop.set()
        self._thread.join(QUERY_TIMEOUT_S * 2 + 1)

    def _run(self) -> None:
        while not self._stop.wait(self._period):
            try:
                self.check()
            except (zenoh.ZError, DecodeError) as exc:
                log.info("observer: orphan check skipped: %s", exc)

    def check(self) -> bool:
        """One round; True when a ready planner answered (and on_known was called)."""
        info = None
        for rep in self._session.get(self.keys.planner_info(), timeout=QUERY_TIMEOUT_S):
            if rep.ok is not None:
                info = decode(rep.ok.payload.to_bytes(), M.PlannerInfo)
        if info is None or not info.ready:
            return False
        known = set()
        for rep in self._session.get(self.keys.any_mission_status(),
                                     payload=encode(M.StatusQuery(with_events=False)),
                                     timeout=QUERY_TIMEOUT_S):
            if rep.ok is not None:
                known.add(decode(rep.ok.payload.to_bytes(), M.MissionStatus).mission_id)
        self._on_known(info.planner, known)
        return True
