"""One active planner among several: the oldest live candidate on `NS/planner/leader/*`.

Every planner declares a candidacy token `NS/planner/leader/{id}`, its id starting with its
start time in milliseconds (ids sort by age). The planner whose token is the oldest alive is
active; the others stand by. A token dies with its planner's session (a kill, a crash, a lost
link: within the lease), so the next oldest takes over; a planner started later, a restarted
one included, stands by behind those already up.

Threads: the liveliness subscriber's callback only updates the candidate set under a lock and
wakes waiters.
"""

from __future__ import annotations

import logging
import threading
import time
import uuid

import zenoh

from fleet_bus.serve import Entities
from protocol.keys import Keys

log = logging.getLogger(__name__)

HISTORY_TIMEOUT_S = 5.0  # the get ends at the router's final reply; a loaded router can take seconds


def new_planner_id() -> str:
    return f"{int(time.time() * 1000):013d}-{uuid.uuid4().hex[:6]}"


class Leadership:
    """Use as a context manager on an open session."""

    def __init__(self, session: zenoh.Session, keys: Keys, planner_id: str | None = None) -> None:
        self.keys = keys
        self.planner_id = planner_id or new_planner_id()
        self._session = session
        self._prefix = keys.any_planner_leader()[:-1]
        self._candidates: set[str] = set()
        self._gone: dict[str, float] = {}  # candidate -> when its token was seen going
        self._changed = threading.Condition()
        self._entities = Entities()
        self._stood_by = False  # an older planner was seen: confirm before taking over

    def start(self) -> Leadership:
        # Changes first, then the snapshot, so nothing falls between them. Not `history=True`:
        # with such a subscriber in the session, a client's liveliness get on the same keys
        # comes back empty most of the time (zenoh 1.x; measured: 2 of 10 answered), and a
        # planner that misses the active one's token becomes a second active planner.
        self._entities.add(self._session.liveliness().declare_subscriber(
            self.keys.any_planner_leader(), self._on_token, history=False))
        self._snapshot()
        self._entities.add(self._session.liveliness().declare_token(
            self.keys.planner_leader(self.planner_id)))
        with self._changed:
            self._candidates.add(self.planner_id)
        return self

    def _snapshot(self) -> set[str]:
        """Ask the router which candidates are alive and add them; returns their ids. One that
        the subscriber saw go while the answer was on its way is not taken back."""
        asked = time.monotonic()
        ids = {str(rep.ok.key_expr)[len(self._prefix):] for rep in
               self._session.liveliness().get(self.keys.any_planner_leader(),
                                              timeout=HISTORY_TIMEOUT_S)
               if rep.ok is not None and str(rep.ok.key_expr).startswith(self._prefix)}
        with self._changed:
            ids = {c for c in ids if self._gone.get(c, -1.0) < asked}
            self._candidates |= ids
            self._changed.notify_all()
        return ids

    def close(self) -> None:
        self._entities.close()

    def __enter__(self) -> Leadership:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def leader(self) -> str:
        with self._changed:
            return min(self._candidates | {self.planner_id})

    @property
    def active(self) -> bool:
        return self.leader == self.planner_id

    def wait_active(self, stop: threading.Event, poll_s: float = 0.1) -> bool:
        """Block until this planner is the active one (True) or `stop` is set (False)."""
        while not stop.is_set():
            with self._changed:
                if min(self._candidates | {self.planner_id}) != self.planner_id:
                    self._stood_by = True
                    self._changed.wait(poll_s)
                    continue
            if not self._stood_by or self._confirmed():
                return True
        return False

    def _confirmed(self) -> bool:
        """Our own lost link also makes every other candidate vanish: take over only while
        connected, and after asking the router again who is there."""
        try:
            if not self._session.info.routers_zid() and not self._session.info.peers_zid():
                time.sleep(HISTORY_TIMEOUT_S / 2)
                return False
            return not any(c < self.planner_id for c in self._snapshot())
        except zenoh.ZError:
            return False

    def _on_token(self, sample: zenoh.Sample) -> None:
        cid = str(sample.key_expr)[len(self._prefix):]
        with self._changed:
            if sample.kind == zenoh.SampleKind.DELETE:
                self._gone[cid] = time.monotonic()
                self._candidates.discard(cid)
            else:  # declared (again: a link of ours that came back brings tokens back)
                self._gone.pop(cid, None)
                self._candidates.add(cid)
            self._changed.notify_all()
        if sample.kind == zenoh.SampleKind.DELETE:
            log.info("planner candidate %s gone", cid)
