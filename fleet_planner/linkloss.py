"""A robot lost mid-step: wait a grace period for it, then ask what became of the call.

When a robot's token vanishes during a call (or the call's query ends unanswered), the executor
hands the call here instead of failing it at once. `LinkLoss.recover` waits up to `grace_s`
(default: the lease + 5 s) for the robot to rejoin, then asks `NS/robot/{name}/result/{call_id}`:
the agent keeps its recent results, and a call still running answers when it ends. The real
outcome (ok, or how it failed) becomes the step's result, so the belief follows what the robot
did. A robot that stays away, or that no longer knows the call (it restarted), gives a reason
string; the executor turns it into a ROBOT_LOST failure. Loss and return are logged with times.
"""

from __future__ import annotations

import logging
import threading
import time

import zenoh

from fleet_bus.registry import FleetRegistry
from fleet_bus.zenoh_config import DEFAULT_LEASE_S
from protocol.codec import DecodeError, decode
from protocol.keys import Keys
from protocol.messages import ErrorCode, ErrorReply, SkillResult, ToolCall

log = logging.getLogger(__name__)

GRACE_AFTER_LEASE_S = 5.0
DEFAULT_GRACE_S = DEFAULT_LEASE_S + GRACE_AFTER_LEASE_S
_POLL_S = 0.1
MIN_ASK_S = 2.0  # a result query waits at least this long (the agent answers in milliseconds)


class LinkLoss:
    """Recovery of calls whose robot dropped out; thread-safe (one call per caller thread)."""

    def __init__(self, session: zenoh.Session, keys: Keys, registry: FleetRegistry, *,
                 grace_s: float = DEFAULT_GRACE_S) -> None:
        self._session = session
        self.keys = keys
        self.registry = registry
        self.grace_s = grace_s

    def recover(self, call: ToolCall, deadline: float,
                cancel: threading.Event | None = None) -> SkillResult | str:
        """The call's real outcome, or why it cannot be known. `deadline` (monotonic) bounds
        the wait for a call that is still running once its robot is back."""
        t0 = time.monotonic()
        log.warning("planner: lost %s during %s (call %s); waiting up to %.1f s for it",
                    call.robot, call.skill, call.call_id, self.grace_s)
        while True:
            if not self._wait_back(call.robot, t0 + self.grace_s, cancel):
                why = "cancelled" if cancel is not None and cancel.is_set() else \
                    f"did not come back within {self.grace_s:.1f} s"
                log.warning("planner: %s %s (call %s)", call.robot, why, call.call_id)
                return why
            log.warning("planner: %s back after %.1f s; asking what became of call %s",
                        call.robot, time.monotonic() - t0, call.call_id)
            answer = self._ask(call, max(deadline - time.monotonic(), MIN_ASK_S))
            if answer is not None:
                if isinstance(answer, SkillResult):
                    log.warning("planner: call %s on %s %s after the outage (%.1f s in all)",
                                call.call_id, call.robot, "succeeded" if answer.ok else
                                f"failed ({answer.code})", time.monotonic() - t0)
                return answer
            if time.monotonic() >= deadline:  # lost again while it ran, and out of time
                return "no answer about the call before its deadline"
            t0 = time.monotonic()  # lost again: a new grace period

    def _wait_back(self, robot: str, until: float, cancel: threading.Event | None) -> bool:
        while time.monotonic() < until:
            if cancel is not None and cancel.is_set():
                return False
            if self.registry.wait_for(lambda r: robot in r, min(_POLL_S, until - time.monotonic())):
                return True
        return self.registry.card(robot) is not None

    def _ask(self, call: ToolCall, timeout: float) -> SkillResult | str | None:
        """The agent's answer for the call; None when the query ended unanswered."""
        key = self.keys.robot_result(call.robot, call.call_id)
        try:
            replies = list(self._session.get(key, timeout=timeout))
        except zenoh.ZError as exc:
            return f"cannot ask for the call's result: {exc}"
        for rep in replies:
            try:
                if rep.ok is not None:
                    result = decode(rep.ok.payload.to_bytes(), SkillResult)
                    if result.call_id == call.call_id:
                        return result
                    continue
                error = decode(rep.err.payload.to_bytes(), ErrorReply)
            except DecodeError as exc:
                return f"unreadable answer about the call: {exc}"
            if error.code == ErrorCode.NOT_FOUND:
                return f"back, but has no record of call {call.call_id} (it restarted?)"
            return f"answered {error.code}: {error.message}"
        return None
