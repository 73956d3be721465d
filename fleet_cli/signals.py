"""SIGTERM and Ctrl-C for the long-running roles (router, agent, planner, observer).

Before `arm()`, a signal aborts start-up with SystemExit (a process still waiting for its router
stops at once); after it, the signal only sets `event` and the role shuts down in order.
"""

from __future__ import annotations

import logging
import signal
import threading

log = logging.getLogger("fleet.signals")


class StopSignal:
    def __init__(self) -> None:
        self.event = threading.Event()
        self._armed = False

    def install(self) -> StopSignal:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, signal.SIGINT):
                signal.signal(sig, self._handle)
        return self

    def arm(self, *_: object) -> None:
        self._armed = True

    def wait(self) -> None:
        self.arm()
        self.event.wait()

    def _handle(self, signum: int, _frame: object) -> None:
        log.info("got %s, stopping", signal.Signals(signum).name)
        self.event.set()
        if not self._armed:
            raise SystemExit(128 + signum)
