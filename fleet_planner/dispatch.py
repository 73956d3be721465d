"""The Zenoh executor: a tool call goes to `NS/robot/{name}/skill/{skill}`, a SkillResult comes back.

It implements the planning loop's Executor. A step fails (never hangs) when the robot's token
vanishes while it runs and, given a LinkLoss (linkloss.py), it does not come back within the
grace period or cannot say what became of the call (ROBOT_LOST), when no reply comes by the
call's timeout plus a margin (TIMEOUT, and the robot is told to cancel), or when the robot refuses
the call (its ErrorReply mapped to a SkillErrorCode). A cancelled mission cancels the call on the
robot and waits briefly for its CANCELLED result.
"""

from __future__ import annotations

import logging
import queue
import threading
import time

import zenoh

from fleet_bus.registry import FleetRegistry
from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys
from protocol.messages import (
    Ack,
    Cancel,
    ErrorCode,
    ErrorReply,
    SkillErrorCode,
    SkillResult,
    ToolCall,
)
from protocol.results import SkillOutcome

from .linkloss import LinkLoss

log = logging.getLogger(__name__)

REPLY_MARGIN_S = 2.0  # on top of the call's own timeout: the agent's TIMEOUT reply comes first
CANCEL_GRACE_S = 3.0  # after a cancel, how long the robot has to confirm
_POLL_S = 0.05  # how often a waiting call looks at the mission's cancel flag
LOST_GRACE_S = 1.0  # a query that ends unanswered waits this long for the token's withdrawal

_REFUSALS = {
    ErrorCode.BUSY: SkillErrorCode.BUSY,
    ErrorCode.OVERLOADED: SkillErrorCode.BUSY,
    ErrorCode.BAD_REQUEST: SkillErrorCode.BAD_ARGS,
    ErrorCode.DECODE_ERROR: SkillErrorCode.BAD_ARGS,
    ErrorCode.NOT_FOUND: SkillErrorCode.UNKNOWN_SKILL,
    ErrorCode.UNAVAILABLE: SkillErrorCode.ROBOT_LOST,
    ErrorCode.INTERNAL: SkillErrorCode.INTERNAL,
}


def _fail(code: SkillErrorCode, message: str) -> SkillOutcome:
    return SkillOutcome.failure(code, message)


class ZenohExecutor:
    """Dispatch tool calls to robot agents over zenoh; thread-safe, one call per caller thread."""

    def __init__(self, session: zenoh.Session, keys: Keys, registry: FleetRegistry, *,
                 reply_margin_s: float = REPLY_MARGIN_S,
                 cancel_grace_s: float = CANCEL_GRACE_S,
                 link_loss: LinkLoss | None = None) -> None:
        self.link_loss = link_loss  # None: a robot lost mid-call fails the step at once
        self._session = session
        self.keys = keys
        self.registry = registry
        self._margin = reply_margin_s
        self._cancel_grace = cancel_grace_s

    def execute(self, call: ToolCall, cancel: threading.Event) -> SkillOutcome:
        # The world model checked the skill and its arguments, the agent checks them again at
        # its boundary (its answer maps to BAD_ARGS/UNKNOWN_SKILL): nothing to check here.
        if self.registry.card(call.robot) is None:
            return _fail(SkillErrorCode.ROBOT_LOST, f"{call.robot} is not in the fleet now")
        inbox: queue.SimpleQueue[tuple[str, zenoh.Reply | None]] = queue.SimpleQueue()
        unwatch = self.registry.watch(call.robot, lambda _n: inbox.put(("lost", None)))
        try:
            self._session.get(
                self.keys.robot_skill(call.robot, call.skill),
                zenoh.handlers.Callback(lambda r: inbox.put(("reply", r)),
                                        lambda: inbox.put(("done", None))),
                payload=encode(call), timeout=call.timeout_s + self._margin)
        except zenoh.ZError as exc:
            unwatch()
            return _fail(SkillErrorCode.INTERNAL, f"cannot send the call: {exc}")
        try:
            return self._await(call, inbox, cancel)
        finally:
            unwatch()

    def _await(self, call: ToolCall, inbox: queue.SimpleQueue,
               cancel: threading.Event) -> SkillOutcome:
        started = time.monotonic()
        cancelled_at: float | None = None
        while True:
            try:
                kind, rep = inbox.get(timeout=_POLL_S)
            except queue.Empty:
                if cancel.is_set() and cancelled_at is None:
                    cancelled_at = time.monotonic()
                    self.cancel_on_robot(call, "mission cancelled")
                if cancelled_at is not None and time.monotonic() - cancelled_at > self._cancel_grace:
                    return _fail(SkillErrorCode.CANCELLED,
                                 f"cancelled; {call.robot} did not confirm")
                continue
            if kind == "reply":
                return self._read_reply(call, rep)
            if kind == "lost":
                return self._lost(call, started, cancel)
            return self._no_reply(call, inbox, started)

    def _no_reply(self, call: ToolCall, inbox: queue.SimpleQueue, started: float) -> SkillOutcome:
        """The query finished without an answer: a lost robot, or a timeout."""
        deadline = started + call.timeout_s + self._margin
        # Ended early: the robot's queryable went away. Its token's withdrawal is on its way
        # (the same link carried both), so give the registry a moment to say so.
        wait = LOST_GRACE_S if time.monotonic() < deadline - _POLL_S else 0.0
        try:
            kind, rep = inbox.get(timeout=wait) if wait else inbox.get_nowait()
            if kind == "reply":
                return self._read_reply(call, rep)
            if kind == "lost":
                return self._lost(call, started)
        except queue.Empty:
            pass
        early = time.monotonic() < deadline - _POLL_S
        if not self.registry.alive(call.robot) or (early and self.link_loss is not None):
            return self._lost(call, started)  # a dropped query: the call may still be running
        if early:
            return _fail(SkillErrorCode.INTERNAL, f"{call.robot} dropped the call to "
                         f"{call.skill} without an answer")
        self.cancel_on_robot(call, "no reply in time")
        return _fail(SkillErrorCode.TIMEOUT, f"no reply from {call.robot} within "
                     f"{call.timeout_s + self._margin:.1f} s")

    def _lost(self, call: ToolCall, started: float,
              cancel: threading.Event | None = None) -> SkillOutcome:
        """The robot dropped out during the call: with a LinkLoss, wait its grace period for
        the robot and take the call's real outcome; without one, the step fails."""
        if self.link_loss is None:
            return _fail(SkillErrorCode.ROBOT_LOST, f"{call.robot}'s liveliness token vanished "
                         f"during {call.skill}")
        deadline = started + call.timeout_s + self._margin + self.link_loss.grace_s
        outcome = self.link_loss.recover(call, deadline, cancel)
        if isinstance(outcome, str):
            return _fail(SkillErrorCode.ROBOT_LOST, f"{call.robot} lost during {call.skill}: "
                         f"{outcome}")
        return SkillOutcome.from_wire(outcome)

    def _read_reply(self, call: ToolCall, rep: zenoh.Reply) -> SkillOutcome:
        try:
            if rep.ok is not None:
                result = decode(rep.ok.payload.to_bytes(), SkillResult)
            else:
                error = decode(rep.err.payload.to_bytes(), ErrorReply)
                code = _REFUSALS.get(error.code, SkillErrorCode.INTERNAL)
                return _fail(code, f"{call.robot} refused the call: {error.message}")
        except DecodeError as exc:
            log.warning("bad reply from %s dropped: %s", call.robot, exc)
            return _fail(SkillErrorCode.INTERNAL, f"unreadable reply from {call.robot}: {exc}")
        if result.call_id != call.call_id:
            return _fail(SkillErrorCode.INTERNAL, f"{call.robot} answered call {result.call_id} "
                         f"to call {call.call_id}")
        return SkillOutcome.from_wire(result)

    def cancel_on_robot(self, call: ToolCall, reason: str) -> bool:
        """Ask the robot to cancel this call; True if it said it is cancelling."""
        try:
            replies = self._session.get(self.keys.robot_cancel(call.robot),
                                        payload=encode(Cancel(call_id=call.call_id,
                                                              reason=reason)),
                                        timeout=self._cancel_grace)
            for rep in replies:
                if rep.ok is not None:
                    return decode(rep.ok.payload.to_bytes(), Ack).ok
        except (zenoh.ZError, DecodeError) as exc:
            log.info("cancel of %s on %s failed: %s", call.call_id, call.robot, exc)
        return False
