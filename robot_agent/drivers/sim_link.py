"""The sim driver's line to the world process: NS/sim/... keys only (protocol.sim).

`SimLink` speaks on a session it is given (a sim driver's: its agent's, so one session per
robot from the one config path, TLS included) or, given a zenoh.Config (fleet_bus.zenoh_config
built it), on a session of its own that it closes. It spawns the robot, keeps the latest
observation, queries the world, and runs `Lockstep` control sessions: activate, answer each
observation with the command of its tick, release.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time

import zenoh
from pydantic import BaseModel

from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys
from protocol.messages import ErrorReply, SkillErrorCode
from protocol.sim import (
    Command,
    Layout,
    Observation,
    ProbeReply,
    ProbeRequest,
    RobotDescription,
    SpawnReply,
    SpawnRequest,
)

log = logging.getLogger(__name__)

OBS_TIMEOUT_S = 30.0  # longer than the world waits for a slow controller (10 s)


class SkillAbort(Exception):
    """Ends a skill early with an error code (cancelled, timed out, world gone, ...)."""

    def __init__(self, code: SkillErrorCode, message: str) -> None:
        self.code = code
        super().__init__(message)


class SimLink:
    def __init__(self, keys: Keys, bus: zenoh.Session | zenoh.Config,
                 query_timeout_s: float = 10.0) -> None:
        self.keys = keys
        self._bus = bus  # a Session is borrowed; a Config opens one this link owns
        self._timeout = query_timeout_s
        self._session: zenoh.Session | None = None
        self._sub = None
        self._pub = None
        self._cond = threading.Condition()
        self._latest: bytes | None = None
        self._seq = 0
        self.robot = ""
        self.last: Observation | None = None

    def open(self, req: SpawnRequest) -> SpawnReply:
        self._session = zenoh.open(self._bus) if isinstance(self._bus, zenoh.Config) \
            else self._bus
        self.robot = req.robot
        self._sub = self._session.declare_subscriber(
            self.keys.sim("robot", req.robot, "obs"), self._on_obs)
        self._pub = self._session.declare_publisher(self.keys.sim("robot", req.robot, "cmd"))
        reply = self._query("spawn", req, SpawnReply)
        self.last = reply.first
        return reply

    def close(self) -> None:
        for entity in (self._sub, self._pub):
            if entity is not None:
                with contextlib.suppress(zenoh.ZError):
                    entity.undeclare()
        self._sub = self._pub = None
        if self._session is not None and self._session is not self._bus:
            self._session.close()
        self._session = None

    def _on_obs(self, sample: zenoh.Sample) -> None:
        with self._cond:  # the callback only keeps the newest bytes (a one-slot ring)
            self._latest = sample.payload.to_bytes()
            self._seq += 1
            self._cond.notify_all()

    def observe(self, after_tick: int, timeout_s: float = OBS_TIMEOUT_S) -> Observation:
        """The next observation newer than `after_tick`."""
        deadline = time.monotonic() + timeout_s
        seen = -1
        while True:
            with self._cond:
                while self._seq == seen or self._latest is None:
                    left = deadline - time.monotonic()
                    if left <= 0:
                        raise SkillAbort(SkillErrorCode.ROBOT_LOST,
                                         f"no observation from the world for {timeout_s:.0f} s")
                    self._cond.wait(left)
                data, seen = self._latest, self._seq
            try:
                obs = decode(data, Observation)
            except DecodeError as exc:
                log.warning("%s: bad observation: %s", self.robot, exc)
                continue
            if obs.tick > after_tick:
                self.last = obs
                return obs

    def latest(self) -> Observation | None:
        with self._cond:
            data = self._latest
        if data is not None:
            try:
                obs = decode(data, Observation)
                if self.last is None or obs.tick >= self.last.tick:
                    self.last = obs
            except DecodeError:
                pass
        return self.last

    def send(self, cmd: Command) -> None:
        if self._pub is None:
            raise SkillAbort(SkillErrorCode.DRIVER_ERROR, "the sim link is closed")
        self._pub.put(encode(cmd))

    def probe(self, position: str, ignore: str | None = None) -> ProbeReply:
        return self._query("probe", ProbeRequest(position=position, ignore=ignore), ProbeReply)

    def layout(self) -> Layout:
        from protocol.sim import LayoutQuery

        return self._query("layout", LayoutQuery(), Layout)

    def _query[T: BaseModel](self, leaf: str, request: BaseModel, expected: type[T]) -> T:
        if self._session is None:
            raise SkillAbort(SkillErrorCode.DRIVER_ERROR, "the sim link is closed")
        replies = self._session.get(self.keys.sim(leaf), payload=encode(request),
                                    timeout=self._timeout)
        for reply in replies:
            if reply.ok is not None:
                return decode(reply.ok.payload.to_bytes(), expected)
            try:
                err = decode(reply.err.payload.to_bytes(), ErrorReply)
                message = f"{err.code}: {err.message}"
            except DecodeError as exc:
                message = f"unreadable error reply: {exc}"
            raise SkillAbort(SkillErrorCode.DRIVER_ERROR, f"world refused {leaf}: {message}")
        raise SkillAbort(SkillErrorCode.ROBOT_LOST,
                         f"no world process answered on {self.keys.sim(leaf)} within "
                         f"{self._timeout:.0f} s (is `fleet sim` running?)")


class Lockstep:
    """One control session. `step(**controls)` answers the current observation, returns the
    next; leaving the block releases the robot to the world's hold."""

    def __init__(self, link: SimLink, cancel: threading.Event, deadline: float,
                 desc: RobotDescription) -> None:
        self.link = link
        self.cancel = cancel
        self.deadline = deadline
        self.desc = desc
        self.obs: Observation = link.last  # type: ignore[assignment]
        self.t0 = 0.0

    def __enter__(self) -> Lockstep:
        tick = self.link.last.tick if self.link.last else 0
        self.link.send(Command(robot=self.link.robot, tick=tick, active=True))
        # The world answers an activation at the tick it is on, which may be the one we know.
        self.obs = self.link.observe(tick - 1)
        self.t0 = self.obs.t
        return self

    def step(self, **controls) -> Observation:
        if self.cancel.is_set():
            raise SkillAbort(SkillErrorCode.CANCELLED, "cancelled")
        if time.monotonic() > self.deadline:
            raise SkillAbort(SkillErrorCode.TIMEOUT, "the call's timeout passed")
        tick = self.obs.tick
        self.link.send(Command(robot=self.link.robot, tick=tick, active=True, **controls))
        self.obs = self.link.observe(tick)
        return self.obs

    @property
    def elapsed(self) -> float:
        return self.obs.t - self.t0

    def __exit__(self, *exc: object) -> None:
        try:
            self.link.send(Command(robot=self.link.robot, tick=self.obs.tick, active=False))
        except (SkillAbort, zenoh.ZError) as err:
            log.debug("release: %s", err)
