"""Readiness on the bus: a role's member declares `NS/{role}/ready/{member}` (a liveliness token)
once it can do its job (the planner: once it can plan, after its backend warmed up), and anyone
waits for it (`fleet up`, `fleet mission`, the test harness) instead of reading log lines.

A token dies with its session, so a member that crashes or loses its link stops being ready
within its lease. No threads here: waiting polls a liveliness query.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import zenoh

from protocol.keys import Keys

POLL_S = 0.2
QUERY_TIMEOUT_S = 1.0


def declare_ready(session: zenoh.Session, keys: Keys, role: str,
                  member: str) -> zenoh.LivelinessToken:
    """Say that this member of `role` is ready; undeclare the token (or close the session) to
    take it back."""
    return session.liveliness().declare_token(keys.ready(role, member))


def ready_members(session: zenoh.Session, keys: Keys, role: str,
                  timeout: float = QUERY_TIMEOUT_S) -> list[str]:
    """The members of `role` ready now (their ids, sorted)."""
    prefix = keys.any_ready(role)[:-1]  # "NS/role/ready/"
    found = set()
    for rep in session.liveliness().get(keys.any_ready(role), timeout=timeout):
        if rep.ok is not None:
            found.add(str(rep.ok.key_expr)[len(prefix):])
    return sorted(found)


def wait_ready(session: zenoh.Session, keys: Keys, role: str, timeout: float, *,
               member: str | None = None,
               on_wait: Callable[[float], None] | None = None) -> list[str]:
    """Block until `role` has a ready member (`member` itself if given); returns the ready
    members, or [] after `timeout` seconds. `on_wait(elapsed_s)` is called between polls."""
    t0 = time.monotonic()
    while True:
        members = ready_members(session, keys, role, min(QUERY_TIMEOUT_S, max(timeout, 0.05)))
        if members and (member is None or member in members):
            return members
        elapsed = time.monotonic() - t0
        if elapsed >= timeout:
            return []
        if on_wait is not None:
            on_wait(elapsed)
        time.sleep(POLL_S)
