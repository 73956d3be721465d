"""The agent runtime: one robot on the bus (DESIGN.md, 'Key expressions').

It declares `NS/robot/{name}/alive` last (so a robot that is visible is ready), serves its card,
one queryable per skill and a cancel queryable, and publishes its state every `state_period_s`
and on every change. One skill runs at a time: a call while busy gets an ErrorReply `busy`.

Threads: queries are decided on zenoh's callback thread (fleet_bus.serve, inline: validate,
refuse or accept, none of it blocks), so a call reaches the worker thread, which runs the driver
and replies, in one hand-off; the state thread publishes.
Replies: an executed call gets a SkillResult (ok or a SkillErrorCode); a call refused before
running gets an ErrorReply (decode_error, bad_request, busy, unavailable) via `reply_err`.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import zenoh
from pydantic import ValidationError

from fleet_bus.badinput import BadInput
from fleet_bus.provenance import Stamp
from fleet_bus.serve import QueryServer, reply
from fleet_bus.serve import payload as payload_bytes
from fleet_bus.serve import refuse as reply_error
from protocol import names as N
from protocol.codec import DEFAULT_MAX_BYTES, DecodeError, decode, encode
from protocol.keys import DEFAULT_NAMESPACE, Keys
from protocol.messages import (
    Ack,
    Cancel,
    ErrorCode,
    RobotState,
    SkillErrorCode,
    SkillResult,
    ToolCall,
)
from protocol.site import RobotCard

from .driver import Driver, SkillOutcome
from .linkloss import LinkWatch, RecentResults, policy_for

log = logging.getLogger(__name__)

_ARG_CHECKS = {
    "object": (N.is_object, "an object name (obj_*)"),
    "position": (N.is_position, "a position (position#k)"),
    "object_or_none": (lambda a: a == N.NONE or N.is_object(a), "an object name or none"),
}
_JOIN_S = 5.0  # how long stop() waits for a thread before it gives up on it


@dataclass(slots=True)
class _Job:
    call: ToolCall
    query: zenoh.Query
    key: str
    cancel: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)
    timed_out: bool = False
    cancel_reason: str = ""
    link_policy: str = ""  # "stop" or "finish" once the link was lost during the call
    deadline: float = field(init=False, default=0.0)  # monotonic; the watchdog's

    def __post_init__(self) -> None:
        self.deadline = time.monotonic() + self.call.timeout_s


class Agent:
    """One robot: card, skills, cancel, state. Use as a context manager around an open session."""

    def __init__(self, session: zenoh.Session, card: RobotCard, driver: Driver, *,
                 namespace: str = DEFAULT_NAMESPACE, state_period_s: float = 1.0,
                 stop_grace_s: float = 2.0, max_payload: int = DEFAULT_MAX_BYTES,
                 on_disconnect: str | None = None) -> None:
        self.card = card
        self._on_disconnect = on_disconnect  # None: motion stops, other skills finish
        self._recent = RecentResults()
        self.bad_input = BadInput(log)  # bad payloads: counted, logged at a bounded rate
        self._link: LinkWatch | None = None
        self._outage: list[str] = []  # what the agent did while the link was down
        self._up_since: float | None = None
        self.keys = Keys(namespace)
        self._session = session
        self._driver = driver
        self._period = state_period_s
        self._grace = stop_grace_s
        self._max_payload = max_payload
        self._jobs: queue.SimpleQueue[_Job | None] = queue.SimpleQueue()
        self._lock = threading.Lock()
        # zenoh entities are not safe to use from two threads at once ("Already borrowed"):
        # the state publisher is shared by start(), the state loop and stop().
        self._pub_lock = threading.Lock()
        self._running: _Job | None = None
        self._stopping = threading.Event()
        self._closed = threading.Event()
        self._changed = threading.Event()
        self._server = QueryServer(session, card.name)  # queryables and the state publisher
        self._token: zenoh.LivelinessToken | None = None
        self._threads: list[threading.Thread] = []
        self._seq = 0
        self._started = False

    @property
    def name(self) -> str:
        return self.card.name

    @property
    def busy(self) -> bool:
        return self._running is not None

    # lifecycle

    def start(self) -> Agent:
        self._driver.attach(self._session, self.keys)
        self._driver.open(self.card)
        self._started = True
        keys, name, s = self.keys, self.name, self._session
        self._publisher = s.declare_publisher(keys.robot_state(name))
        self._stamp = Stamp(self._publisher)  # receivers take our state/card only from us
        self._server.add(self._publisher)
        # One queryable for every skill key, so a skill this robot lacks gets not_found at once.
        self._declare(keys.any_robot_skill(name), self._on_skill)
        self._declare(keys.any_robot_result(name), self._on_result)
        self._declare(keys.robot_card(name), self._on_card)
        self._declare(keys.robot_cancel(name), self._on_cancel)
        for target, label in ((self._work, "work"), (self._publish_loop, "state")):
            thread = threading.Thread(target=target, name=f"{name}-{label}", daemon=True)
            thread.start()
            self._threads.append(thread)
        s.put(keys.robot_card(name), encode(self.current_card()), source_info=self._stamp())
        self._publish_state()
        self._up_since = time.time()
        self._token = s.liveliness().declare_token(keys.robot_alive(name))
        self._link = LinkWatch(s, name, self._link_lost, self._link_back).start()
        log.info("%s ready: %d skills on %s", name, len(self.card.skills), keys.namespace)
        return self

    def _declare(self, key: str, handler: Callable[[str, zenoh.Query], None]) -> None:
        # inline: no handler blocks; each finalises its query itself (a call's, when it ends)
        self._server.serve(key, partial(handler, ""), inline=True, finalize=False)

    def stop(self) -> None:
        """Finish the running skill (up to stop_grace_s), else cancel it; then withdraw."""
        if not self._started or self._stopping.is_set():
            return
        self._stopping.set()
        if self._link is not None:
            self._link.stop()
        job = self._running
        if job is not None and not job.done.wait(self._grace):
            job.cancel_reason = "agent stopping"
            job.cancel.set()
            job.done.wait(_JOIN_S)
        self._withdraw()
        self._jobs.put(None)
        self._closed.set()
        self._changed.set()
        for thread in self._threads:
            thread.join(_JOIN_S)
        self._driver.close()
        log.info("%s stopped", self.name)

    def _withdraw(self) -> None:
        """Token first (the planner sees the robot go), then every other entity."""
        with self._pub_lock:
            if self._token is not None:
                try:
                    self._token.undeclare()
                except zenoh.ZError as exc:  # the session may already be closed
                    log.debug("undeclare failed: %s", exc)
            self._token = None
            self._server.close()

    def __enter__(self) -> Agent:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # serving

    def _on_card(self, _arg: str, query: zenoh.Query) -> None:
        reply(query, self.keys.robot_card(self.name), self.current_card())

    def _on_cancel(self, _arg: str, query: zenoh.Query) -> None:
        try:
            cancel = decode(payload_bytes(query), Cancel, max_bytes=self._max_payload)
        except DecodeError as exc:
            self.bad_input.report("cancel", f"{self.name}: bad cancel payload dropped: {exc}")
            return reply_error(query, ErrorCode.DECODE_ERROR, str(exc), exc.field)
        job = self._running
        if job is None or cancel.call_id not in (None, job.call.call_id):
            what = f"call {cancel.call_id}" if cancel.call_id else "call"
            return reply(query, self.keys.robot_cancel(self.name),
                         Ack(ok=False, message=f"no {what} is running on {self.name}"))
        job.cancel_reason = cancel.reason
        job.cancel.set()
        reply(query, self.keys.robot_cancel(self.name),
              Ack(ok=True, message=f"cancelling {job.call.call_id} ({job.call.skill})"))

    def _on_skill(self, _arg: str, query: zenoh.Query) -> None:
        skill = str(query.key_expr).rsplit("/", 1)[-1]
        if self.card.skill(skill) is None:
            return reply_error(query, ErrorCode.NOT_FOUND, f"{self.name} has no skill {skill!r}; "
                               f"it has {', '.join(self.card.skill_names)}", "d.skill")
        try:
            call = decode(payload_bytes(query), ToolCall, max_bytes=self._max_payload)
        except DecodeError as exc:
            self.bad_input.report(skill, f"{self.name}: bad {skill} call dropped: {exc}")
            return reply_error(query, ErrorCode.DECODE_ERROR, str(exc), exc.field)
        problem = self.check_call(call, skill)
        if problem is not None:
            self.bad_input.report(skill, f"{self.name}: refused {skill} call {call.call_id}: "
                                  f"{problem[1]}")
            return reply_error(query, ErrorCode.BAD_REQUEST, problem[1], problem[0])
        if self._stopping.is_set():
            return reply_error(query, ErrorCode.UNAVAILABLE, f"{self.name} is shutting down")
        job = _Job(call, query, self.keys.robot_skill(self.name, skill))
        with self._lock:
            running, accepted = self._running, self._running is None
            if accepted:
                self._running = job
        if not accepted:
            return reply_error(query, ErrorCode.BUSY, f"{self.name} is busy with call "
                               f"{running.call.call_id} ({running.call.skill})")
        self._changed.set()
        self._jobs.put(job)

    def check_call(self, call: ToolCall, skill: str) -> tuple[str, str] | None:
        """(field, reason) when the call cannot be for this robot's skill, else None."""
        if call.robot != self.name:
            return "d.robot", f"call for {call.robot} reached {self.name}"
        if call.skill != skill:
            return "d.skill", f"call for skill {call.skill} sent to the {skill} key"
        schema = self.card.skill(skill)
        kinds = schema.arg_kinds if schema else ()
        if len(call.args) != len(kinds):
            return "d.args", (f"{skill} takes {len(kinds)} argument(s) "
                              f"({', '.join(kinds) or 'none'}), got {len(call.args)}")
        for i, (arg, kind) in enumerate(zip(call.args, kinds, strict=True)):
            check = _ARG_CHECKS.get(kind)
            if check is not None and not check[0](arg):
                return f"d.args.{i}", f"argument {i + 1} of {skill} must be {check[1]}, got {arg!r}"
        return None

    # executing

    def _work(self) -> None:
        while (job := self._jobs.get()) is not None:
            started = time.monotonic()
            outcome = self._execute(job)
            result = self._result(job, outcome, time.monotonic() - started)
            with self._lock:
                self._running = None
                waiting = self._recent.add(result)
            self._changed.set()
            job.done.set()
            reply(job.query, job.key, result)
            for query in waiting:  # planners that lost the link meanwhile and asked again
                reply(query, self.keys.robot_result(self.name, result.call_id), result)
            log.info("%s: %s(%s) -> %s in %.3f s", self.name, job.call.skill,
                     ", ".join(job.call.args), "ok" if result.ok else result.code,
                     result.duration_s)

    def _execute(self, job: _Job) -> SkillOutcome:
        # the state thread is the watchdog (_overrun), in case a driver overruns its timeout
        try:
            outcome = self._driver.execute(job.call.skill, list(job.call.args), job.cancel,
                                           job.call.timeout_s)
        except Exception as exc:  # the driver's failure is the call's failure, not ours
            log.exception("%s: driver failed in %s", self.name, job.call.skill)
            outcome = SkillOutcome.failure(SkillErrorCode.DRIVER_ERROR,
                                           f"{type(exc).__name__}: {exc}")
        if job.timed_out and not outcome.ok:
            return SkillOutcome.failure(SkillErrorCode.TIMEOUT,
                                        f"{job.call.skill} ran past {job.call.timeout_s} s")
        if job.cancel.is_set() and not outcome.ok and job.cancel_reason:
            outcome.message = f"{outcome.message} ({job.cancel_reason})".strip()
        if job.link_policy:
            outcome.message = (f"{outcome.message} [link lost during the call; on_disconnect: "
                               f"{job.link_policy}]").strip()
        return outcome

    # link loss (LinkWatch thread)

    def _on_result(self, _arg: str, query: zenoh.Query) -> None:
        """The outcome of a recent call, by id; the running call answers when it ends."""
        call_id = str(query.key_expr).rsplit("/", 1)[-1]
        job = self._running
        with self._lock:
            found = self._recent.get_or_wait(call_id, job.call.call_id if job else None, query)
        if found is None:
            return reply_error(query, ErrorCode.NOT_FOUND,
                               f"{self.name} has no recent call {call_id!r}")
        if found != "waiting":
            reply(query, self.keys.robot_result(self.name, call_id), found)

    def _link_lost(self) -> None:
        job = self._running
        if job is None:
            log.warning("%s: link to the router lost (idle)", self.name)
            self._outage = ["was idle"]
            return
        job.link_policy = policy_for(job.call.skill, self._on_disconnect)
        log.warning("%s: link to the router lost during %s (call %s): on_disconnect %s",
                    self.name, job.call.skill, job.call.call_id, job.link_policy)
        self._outage = [f"{job.link_policy} call {job.call.call_id} ({job.call.skill})"]
        if job.link_policy == "stop":
            job.cancel_reason = "link lost, stopped (on_disconnect: stop)"
            job.cancel.set()

    def _link_back(self, outage_s: float) -> None:
        done = "; ".join(self._outage) or "nothing to do"
        log.warning("%s: link to the router back after %.1f s; meanwhile: %s", self.name,
                    outage_s, done)
        self._outage = []
        self._changed.set()  # publish the state at once

    def _result(self, job: _Job, outcome: SkillOutcome, elapsed: float) -> SkillResult:
        outcome.message, outcome.duration_s = outcome.message[:4000], elapsed
        try:
            return outcome.to_wire(job.call.call_id, self.state_message(busy=False))
        except ValidationError as exc:
            return SkillResult(call_id=job.call.call_id, ok=False, code=SkillErrorCode.INTERNAL,
                               message=f"driver returned an invalid outcome: {exc.errors()[0]}",
                               duration_s=elapsed)

    # state

    def current_card(self) -> RobotCard:
        try:
            position = self._driver.state().position
            return self.card.model_copy(update={"position": position}) \
                if position != self.card.position else self.card
        except Exception:  # a card is always servable, even from a confused driver
            return self.card

    def state_message(self, *, busy: bool | None = None) -> RobotState:
        s = self._driver.state()
        job = self._running
        return RobotState(name=self.name, position=s.position, holding=s.holding,
                          busy=self.busy if busy is None else busy,
                          call_id=job.call.call_id if job and busy is not False else None,
                          pose=s.pose, battery=s.battery, armed=s.armed, mode=s.mode,
                          gps_fix=s.gps_fix, up_since=self._up_since, seq=self._seq)

    def _publish_state(self) -> None:
        try:
            state = self.state_message()
            with self._pub_lock:
                if self._publisher not in self._server:
                    return  # withdrawn: the agent is stopping
                self._publisher.put(encode(state), source_info=self._stamp())
                self._seq += 1
        except (ValidationError, zenoh.ZError) as exc:
            log.warning("%s: state not published: %s", self.name, exc)

    def _publish_loop(self) -> None:
        while not self._closed.is_set():
            self._changed.wait(self._watch())
            self._changed.clear()
            if not self._closed.is_set():
                self._publish_state()

    def _watch(self) -> float:
        """Watchdog of the running call (no thread per call): past its deadline it is cancelled
        as timed out; else how long the state thread may sleep."""
        job = self._running
        if job is None or job.done.is_set():
            return self._period
        left = job.deadline - time.monotonic()
        if left <= 0 and not job.timed_out:
            job.timed_out = True
            job.cancel.set()
        return min(self._period, max(left, 0.0) + 0.005) if left > 0 else self._period
