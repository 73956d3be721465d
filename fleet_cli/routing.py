"""`fleet router`: serve a zenoh router until SIGTERM; SIGHUP re-reads its settings and reopens.

The settings (and the zenoh file they name: the secure mode's ACL) are read again on every
(re)open, so `fleet join` adds a robot to the ACL by rewriting the router's file and sending
SIGHUP: the router's process, its Python start-up and its log stay; the clients see a router
restart and reconnect by themselves within about a second. `--program zenohd` serves the same
settings with Eclipse's binary (zenohd.py), restarted the same way.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections.abc import Callable

from fleet_bus.zenoh_config import ZenohSettings, open_session

log = logging.getLogger("fleet.router")
POLL_S = 0.05


def serve_router(make_settings: Callable[[], ZenohSettings], program: str,
                 stop: threading.Event) -> int:
    reload = threading.Event()
    signal.signal(signal.SIGHUP, lambda *_: reload.set())
    while not stop.is_set():
        settings = make_settings()
        reload.clear()
        if program == "zenohd":
            from .zenohd import run_zenohd

            run_zenohd(settings, stop, reload)
        else:
            with open_session(settings) as session:
                log.info("router %s listening on %s", session.zid(),
                         ", ".join(settings.listen_endpoints))
                while not (stop.is_set() or reload.is_set()):
                    stop.wait(POLL_S)
        if reload.is_set() and not stop.is_set():
            log.info("SIGHUP: reopening the router with its settings read again")
    return 0
