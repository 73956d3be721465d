"""What an agent does about a lost link (DESIGN.md: 'A robot lost mid-step gets a grace period').

`RecentResults` keeps the outcome of the last calls by call id, so a planner that lost sight of
the robot during a step can ask `NS/robot/{name}/result/{call_id}` when the link is back; a call
still running answers when it ends.

`LinkWatch` (one thread) polls the session's routers: when none is left the link is lost, and
the `on_disconnect` policy says what happens to the running skill: `stop` cancels it, `finish`
lets it end; by default motion stops (a robot should not drive on blind) and other skills
finish. Both the loss and the return are logged, with what was done meanwhile.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import OrderedDict
from collections.abc import Callable

import zenoh

from protocol.messages import SkillResult

log = logging.getLogger(__name__)

KEEP_RESULTS = 64
LINK_POLL_S = 0.25
MOTION_SKILLS = frozenset({"moveto", "move", "goto", "navigate", "fly", "takeoff", "land"})
POLICIES = ("stop", "finish")


def policy_for(skill: str, on_disconnect: str | None) -> str:
    """`stop` or `finish` for this skill under the robot's configured policy (None: default)."""
    if on_disconnect is not None:
        return on_disconnect
    return "stop" if skill in MOTION_SKILLS else "finish"


class RecentResults:
    """The last KEEP_RESULTS outcomes by call id, and queries waiting for a running call."""

    def __init__(self, keep: int = KEEP_RESULTS) -> None:
        self._keep = keep
        self._results: OrderedDict[str, SkillResult] = OrderedDict()
        self._waiting: dict[str, list[zenoh.Query]] = {}
        self._lock = threading.Lock()

    def add(self, result: SkillResult) -> list[zenoh.Query]:
        """Keep a finished call's result; returns the queries that were waiting for it."""
        with self._lock:
            self._results[result.call_id] = result
            self._results.move_to_end(result.call_id)
            while len(self._results) > self._keep:
                self._results.popitem(last=False)
            return self._waiting.pop(result.call_id, [])

    def get_or_wait(self, call_id: str, running: str | None,
                    query: zenoh.Query) -> SkillResult | str | None:
        """The result if kept; "waiting" if `call_id` is the running call (query parked until
        add()); None if this robot does not know the call."""
        with self._lock:
            if call_id in self._results:
                return self._results[call_id]
            if call_id == running:
                self._waiting.setdefault(call_id, []).append(query)
                return "waiting"
            return None


class LinkWatch:
    """Polls `session.info.routers_zid()`; calls on_lost() / on_back(outage_s) on changes."""

    def __init__(self, session: zenoh.Session, name: str, on_lost: Callable[[], None],
                 on_back: Callable[[float], None], poll_s: float = LINK_POLL_S) -> None:
        self._session = session
        self._name = name
        self._on_lost = on_lost
        self._on_back = on_back
        self._poll = poll_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"{name}-link", daemon=True)

    def start(self) -> LinkWatch:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)

    def _connected(self) -> bool | None:
        try:
            return bool(self._session.info.routers_zid())
        except zenoh.ZError:  # the session is closing
            return None

    def _run(self) -> None:
        connected = self._connected()
        lost_at = 0.0
        while not self._stop.wait(self._poll):
            now = self._connected()
            if now is None or now == connected:
                continue
            connected = now
            if not now:
                lost_at = time.monotonic()
                self._safely(self._on_lost)
            else:
                outage = time.monotonic() - lost_at
                self._safely(lambda outage=outage: self._on_back(outage))

    def _safely(self, fn: Callable[[], None]) -> None:
        try:
            fn()
        except Exception:  # a policy bug must not end the watch
            log.exception("%s: link handler failed", self._name)
