"""The world process on zenoh: steps one site's physics in lockstep with the robots' controllers.

Each tick the world publishes an Observation to every robot whose controller is active and waits
for that robot's Command of the same tick (up to `cmd_timeout_s` of wall time, then it holds the
robot and carries on), applies the commands and steps. Robots without a controller hold: their
joints keep their targets and their bases stop. Given a seed and the same commands, a run is
the same run on any machine.

`rtf` paces simulated time against the wall clock (1.0 = real time); `rtf=0` steps as fast as
the controllers answer, and not at all while none is active (tests, benchmarks, the demo).

Threads: zenoh callbacks only queue what arrives; this loop decodes, serves queries between
ticks (hot-add happens there), steps and publishes.
"""

from __future__ import annotations

import logging
import queue
import re
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import zenoh
from pydantic import BaseModel

from fleet_bus.serve import Entities, refuse, reply
from protocol.codec import DecodeError, decode, encode
from protocol.keys import DEFAULT_NAMESPACE, Keys
from protocol.messages import Ack, ErrorCode
from protocol.sim import (
    Command,
    LayoutQuery,
    ProbeRequest,
    SimClock,
    SimControl,
    SpawnReply,
    SpawnRequest,
)

from .world import World, WorldError

log = logging.getLogger(__name__)


_PNG_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,100}\.png$")


@dataclass(slots=True)
class ServerOptions:
    namespace: str = DEFAULT_NAMESPACE
    rtf: float = 1.0  # 0: as fast as possible
    cmd_timeout_s: float = 10.0
    clock_period_s: float = 0.1  # simulated seconds between clock and object-state messages
    idle_obs_period_s: float = 0.2  # observations of robots without an active controller
    record: Path | None = None
    fps: float = 5.0  # frames kept per simulated second when recording
    size: tuple[int, int] = (480, 300)

    def __post_init__(self) -> None:
        if not 0 <= self.rtf <= 1000:
            raise ValueError(f"rtf {self.rtf}: give 0 (as fast as possible) up to 1000")
        if not 0.05 <= self.cmd_timeout_s <= 600:
            raise ValueError(f"cmd_timeout_s {self.cmd_timeout_s}: give 0.05 to 600 seconds")
        if not 0.1 <= self.fps <= 60:
            raise ValueError(f"fps {self.fps}: give 0.1 to 60 frames per simulated second")


@dataclass(slots=True)
class _Control:
    """The world's view of one robot's controller."""

    publisher: zenoh.Publisher
    subscriber: zenoh.Subscriber
    active: bool = False
    answered: int = -1  # the last tick it answered


@dataclass(slots=True)
class _Rate:
    """Measured real-time factor over about a second of wall time."""

    wall0: float = field(default_factory=time.monotonic)
    sim0: float = 0.0
    value: float = 0.0

    def update(self, sim_t: float) -> float:
        now = time.monotonic()
        if now - self.wall0 >= 1.0:
            self.value = (sim_t - self.sim0) / (now - self.wall0)
            self.wall0, self.sim0 = now, sim_t
        return self.value


class WorldServer:
    """Serve one World on a session until `stop` is set. Use `run()` in one thread."""

    def __init__(self, session: zenoh.Session, world: World, options: ServerOptions,
                 stop: threading.Event | None = None) -> None:
        self.session = session
        self.world = world
        self.options = options
        self.keys = Keys(options.namespace)
        self.stop = stop or threading.Event()
        self.paused = False
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()  # (kind, payload or query)
        self._deferred: list[tuple[str, zenoh.Query]] = []  # queries that came mid-tick
        self._controls: dict[str, _Control] = {}
        self._entities = Entities()  # publishers, queryables, each robot's control pair
        self._rate = _Rate(sim0=world.time)
        self._recorder = None
        self._render_failed = False
        self._next_frame = 0.0
        self._next_pub = 0.0
        self._next_idle_obs = 0.0
        self._wall_ref: tuple[float, float] | None = None
        self._bad_payloads = 0

    # --- set-up --------------------------------------------------------------------------------
    def start(self) -> WorldServer:
        s, k = self.session, self.keys
        self._clock = s.declare_publisher(k.sim("clock"))
        self._objects = s.declare_publisher(k.sim("objects"))
        self._entities.add(self._clock)
        self._entities.add(self._objects)
        # queries wait in the inbox for the world's thread: it alone touches the physics
        for leaf in ("spawn", "layout", "probe", "control", "objects"):
            self._entities.add(s.declare_queryable(
                k.sim(leaf), lambda q, leaf=leaf: self._inbox.put((leaf, q)), complete=True))
        if self.options.record is not None:
            from .render import Recorder

            self._recorder = Recorder(self.world, *self.options.size)
        log.info("sim world ready: site %s, %d objects, rtf %s", self.world.site.name,
                 len(self.world.objects), self.options.rtf or "as fast as possible")
        return self

    def close(self) -> None:
        # the media first: they need no bus (a fresh clone's demo test once lost them all: the
        # world, silent after SIGTERM, was killed at the 10 s stop timeout during its close)
        if self._recorder is not None:
            self._finish_recording()
            self._recorder.close()
            self._recorder = None
        self._entities.close()
        self._controls.clear()

    def __enter__(self) -> WorldServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the loop ------------------------------------------------------------------------------
    def run(self) -> None:
        while not self.stop.is_set():
            self._serve_inbox(block_s=0.0)
            active = [n for n, c in self._controls.items() if c.active]
            if self.paused or (self.options.rtf == 0 and not active):
                self._publish_clock()
                self._serve_inbox(block_s=0.05)
                continue
            for name in active:
                self._controls[name].publisher.put(encode(self.world.observe(name)))
            self._await_commands(active)
            self.world.step()
            self._after_step()
            self._pace()

    def _await_commands(self, active: list[str]) -> None:
        tick = self.world.tick
        deadline = time.monotonic() + self.options.cmd_timeout_s

        def unanswered() -> set[str]:
            return {n for n in active
                    if self._controls[n].active and self._controls[n].answered < tick}

        waiting = unanswered()  # a controller may have answered already (just after activation)
        while waiting and not self.stop.is_set():
            left = deadline - time.monotonic()
            if left <= 0:
                for name in waiting:
                    log.warning("%s did not answer tick %d in %.1f s: holding it", name, tick,
                                self.options.cmd_timeout_s)
                    self._deactivate(name)
                return
            self._serve_inbox(block_s=left, commands_only=True)
            waiting = unanswered()

    def _after_step(self) -> None:
        w, t = self.world, self.world.time
        if t >= self._next_pub:
            self._next_pub = t + self.options.clock_period_s
            self._objects.put(encode(w.object_states()))
            self._publish_clock()
        if t >= self._next_idle_obs:
            self._next_idle_obs = t + self.options.idle_obs_period_s
            for name, c in self._controls.items():
                if not c.active:
                    c.publisher.put(encode(w.observe(name)))
        if self._recorder is not None and t >= self._next_frame:
            self._next_frame = t + 1.0 / self.options.fps
            self._capture()

    def _publish_clock(self) -> None:
        w = self.world
        self._clock.put(encode(SimClock(t=w.time, tick=w.tick, rtf=self._rate.update(w.time),
                                        fast=self.options.rtf == 0, robots=list(w.robots))))

    def _pace(self) -> None:
        if self.options.rtf == 0:
            return
        now, t = time.monotonic(), self.world.time
        if self._wall_ref is None:
            self._wall_ref = (now, t)
        due = self._wall_ref[0] + (t - self._wall_ref[1]) / self.options.rtf
        if due > now:
            time.sleep(due - now)
        elif now - due > 0.5:  # far behind (a slow controller): do not sprint to catch up
            self._wall_ref = (now, t)

    # --- inbox ---------------------------------------------------------------------------------
    def _serve_inbox(self, block_s: float, commands_only: bool = False) -> None:
        """Handle what arrived; queries wait for a tick boundary (`commands_only` is mid-tick).
        Blocks up to `block_s` for the first item only."""
        if not commands_only:
            while self._deferred:
                self._on_query(*self._deferred.pop(0))
        first = True
        while True:
            try:
                item = self._inbox.get(timeout=block_s) if first and block_s > 0 \
                    else self._inbox.get_nowait()
            except queue.Empty:
                return
            first = False
            kind, payload = item
            if kind == "cmd":
                self._on_command(payload)
            elif commands_only:
                self._deferred.append(item)
            else:
                self._on_query(kind, payload)

    def _on_command(self, payload: bytes) -> None:
        try:
            cmd = decode(payload, Command)
        except DecodeError as exc:
            self._bad_payloads += 1
            if self._bad_payloads <= 5 or self._bad_payloads % 100 == 0:
                log.warning("bad command payload (%d so far): %s", self._bad_payloads, exc)
            return
        c = self._controls.get(cmd.robot)
        if c is None:
            return
        if cmd.active and not c.active:
            # Activation: the world waits for this robot's command of the current tick, and
            # sends it that tick's observation now (it may be mid-tick for other robots), so
            # the controller's first command always lands on the same tick: reproducible.
            c.active, c.answered = True, self.world.tick - 1
            c.publisher.put(encode(self.world.observe(cmd.robot)))
            return
        if cmd.active and cmd.tick != self.world.tick:
            return  # an answer to a tick we stopped waiting for, or a stray one
        try:
            self.world.apply(cmd)
        except WorldError as exc:
            log.warning("%s", exc)
        c.answered = self.world.tick
        if not cmd.active:
            self._deactivate(cmd.robot)

    def _deactivate(self, robot: str) -> None:
        self._controls[robot].active = False
        self.world.hold(robot)

    def _on_query(self, kind: str, query: zenoh.Query) -> None:
        key = str(query.key_expr)
        try:
            data = query.payload.to_bytes() if query.payload is not None else b""
            reply(query, key, self._answer(kind, data))
        except DecodeError as exc:
            refuse(query, ErrorCode.DECODE_ERROR, str(exc), exc.field)
        except WorldError as exc:
            refuse(query, ErrorCode.BAD_REQUEST, str(exc))
        except Exception as exc:  # a query must get an answer, and the world must keep running
            log.exception("serving %s", kind)
            refuse(query, ErrorCode.INTERNAL, f"{type(exc).__name__}: {exc}")

    def _answer(self, kind: str, data: bytes) -> BaseModel:
        w = self.world
        if kind == "spawn":
            req = decode(data, SpawnRequest)
            desc = w.add_robot(req)
            self._control_for(req.robot)
            self._objects.put(encode(w.object_states()))
            return SpawnReply(description=desc, layout=w.layout, first=w.observe(req.robot))
        if kind == "layout":
            if data:
                decode(data, LayoutQuery)
            return w.layout
        if kind == "objects":  # late joiners (observers, tests) ask for the current states
            return w.object_states()
        if kind == "probe":
            req = decode(data, ProbeRequest)
            return w.probe(req.position, req.ignore)
        req = decode(data, SimControl)
        return self._control_action(req)

    def _control_action(self, req: SimControl) -> Ack:
        if req.action == "stop":
            self.stop.set()
            return Ack(ok=True, message="stopping")
        if req.action in ("pause", "resume"):
            self.paused = req.action == "pause"
            return Ack(ok=True, message=req.action + "d")
        # A name from the wire is never a path: a frame goes into the folder the world's
        # operator chose (--record), under a bare file name.
        if self.options.record is None:
            raise WorldError("this world writes no frames: start it with a record folder")
        if req.path is None or not _PNG_NAME.match(req.path):
            raise WorldError(f"frame name {req.path!r}: give a bare file name such as step3.png")
        from .render import Recorder

        rec = self._recorder or Recorder(self.world, *self.options.size)
        self.options.record.mkdir(parents=True, exist_ok=True)
        path = rec.write_png(self.options.record / req.path)
        if rec is not self._recorder:
            rec.close()
        return Ack(ok=True, message=str(path))

    def _control_for(self, robot: str) -> None:
        if robot in self._controls:
            return
        sub = self._entities.add(self.session.declare_subscriber(
            self.keys.sim("robot", robot, "cmd"),
            lambda s: self._inbox.put(("cmd", s.payload.to_bytes()))))
        pub = self._entities.add(self.session.declare_publisher(
            self.keys.sim("robot", robot, "obs")))
        self._controls[robot] = _Control(pub, sub)

    # --- recording -----------------------------------------------------------------------------
    def _capture(self) -> None:
        # a world that cannot render (GL lost or absent) keeps simulating: the robots' missions
        # matter more than their pictures; what was kept so far is still written at the end
        from .render import RenderError

        try:
            self._recorder.capture()
        except RenderError as exc:
            log.warning("recording stops at t=%.1f s, the world goes on: %s", self.world.time, exc)
            self._render_failed = True
            self._next_frame = float("inf")

    def _finish_recording(self) -> None:
        from .render import RenderError

        out = self.options.record
        rec = self._recorder
        if out is None or rec is None:
            return
        out.mkdir(parents=True, exist_ok=True)
        try:
            rec.write_png(out / "final.png", None if not self._render_failed else rec.frames[-1])
        except RenderError as exc:
            log.warning("no final.png: %s", exc)
        except IndexError:
            log.warning("no final.png: no frame was rendered")
        for i, frame in enumerate(rec.frames[:: max(1, len(rec.frames) // 6)][:6]):
            rec.write_png(out / f"frame_{i:02d}.png", frame)
        gif = rec.write_gif(out / "mission.gif", fps=self.options.fps)
        log.info("recorded %d frames to %s (%s)", len(rec.frames), out, gif or "no GIF")
