"""A simulated drone that speaks MAVLink: `fleet sim --mavlink ro_drone1=tcp:127.0.0.1:5760`.

The vehicle joins the world like any robot (hot-add over NS/sim/..., the sim driver's link and
lockstep, handed in by `fleet sim` so this package imports nothing of the edge), then runs an
ArduCopter-like firmware (mavlink_copter.py) on the quadrotor's physics and serves it on real
sockets, as ArduPilot SITL does:
- `tcp:HOST:PORT` (or `tcpin:`): listens; every client that connects gets the telemetry and may
  command (SITL's serial0 is tcp:5760);
- `udpout:HOST:PORT`: sends to a ground station there and hears its replies (MAVProxy,
  QGroundControl and Mission Planner listen on udp 14550);
- `udpin:HOST:PORT` (or `udp:`): listens; answers whoever sent last.
Options beside the endpoints: `at=position#k` (where it stands, default the site's first
position), `workload=GRAMS` (default 500), `sysid=N` (default 1), `autopilot=px4` (PX4's modes
and offboard rules, mavlink_px4.py; default ArduCopter's).

Threads: the radio thread turns bytes into MAVLink messages (a parser per peer, so garbage from
one peer never corrupts another's stream) and queues them, and streams the telemetry at its
wall-clock rates; the flight thread handles the queued messages (and answers them) and answers
every world tick while the motors run (the world steps in lockstep with it). The firmware is
entered by one thread at a time (a lock), so its encoder's sequence numbers stay in order.
"""

from __future__ import annotations

import contextlib
import logging
import math
import queue
import selectors
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mav

from protocol.errors import FleetError
from protocol.sim import SpawnRequest
from protocol.site import RobotKind

from .mavlink_copter import Copter
from .robots import G

log = logging.getLogger(__name__)

KINDS = ("tcp", "tcpin", "udpout", "udpin", "udp")
MAX_TCP_CLIENTS = 8
READ_BYTES = 4096


class VehicleSpecError(FleetError, ValueError):
    """A --mavlink value that cannot be used; the message says which part and why."""


@dataclass(slots=True)
class VehicleSpec:
    robot: str
    endpoints: list[tuple[str, str, int]] = field(default_factory=list)  # (kind, host, port)
    position: str | None = None
    workload: int = 500
    sysid: int = 1
    autopilot: str = "ardupilot"  # or px4: the same copter with PX4's modes and offboard rules


def parse_vehicle_specs(values: list[str]) -> list[VehicleSpec]:
    """`NAME=ENDPOINT[,ENDPOINT...][,at=position#k][,workload=G][,sysid=N]`; a name given twice
    gathers the endpoints of both."""
    specs: dict[str, VehicleSpec] = {}
    for value in values:
        name, sep, rest = value.partition("=")
        name = name.strip()
        if not sep or not name.startswith("ro_") or not rest:
            raise VehicleSpecError(f"--mavlink {value!r}: give NAME=ENDPOINT, e.g. "
                                   "ro_drone1=tcp:127.0.0.1:5760")
        spec = specs.setdefault(name, VehicleSpec(name))
        for part in (p.strip() for p in rest.split(",") if p.strip()):
            _apply(spec, part, value)
    for spec in specs.values():
        if not spec.endpoints:
            raise VehicleSpecError(f"--mavlink {spec.robot}: no endpoint (tcp:, udpout:, udpin:)")
    return list(specs.values())


def _apply(spec: VehicleSpec, part: str, whole: str) -> None:
    key, _, val = part.partition("=")
    try:
        if key == "at":
            spec.position = val
        elif key == "workload":
            spec.workload = int(val)
            if not 0 <= spec.workload <= 100_000:
                raise ValueError("grams between 0 and 100000")
        elif key == "autopilot":
            if val not in ("ardupilot", "px4"):
                raise ValueError("autopilot=ardupilot or autopilot=px4")
            spec.autopilot = val
        elif key == "sysid":
            spec.sysid = int(val)
            if not 1 <= spec.sysid <= 250:
                raise ValueError("a system id between 1 and 250")
        else:
            kind, host, port = part.split(":")
            if kind not in KINDS or not 0 < int(port) < 65536 or not host:
                raise ValueError(f"an endpoint {'|'.join(KINDS)}:HOST:PORT")
            spec.endpoints.append((kind, host, int(port)))
    except ValueError as exc:
        raise VehicleSpecError(f"--mavlink {whole!r}: {part!r}: expected {exc}") from None


class _Radio:
    """The vehicle's sockets. Reading happens in one thread; `write` (the encoder's file) sends
    one packed message to every peer."""

    def __init__(self, spec: VehicleSpec) -> None:
        self.spec = spec
        self.inbox: queue.SimpleQueue = queue.SimpleQueue()
        self._sel = selectors.DefaultSelector()
        self._lock = threading.Lock()
        self._tcp: dict[socket.socket, mav.MAVLink] = {}
        self._udp: list[tuple[socket.socket, list[tuple[str, int]], dict]] = []
        self._sockets: list[socket.socket] = []
        self.bad_bytes = 0
        for kind, host, port in spec.endpoints:
            self._open(kind, host, port)

    def _open(self, kind: str, host: str, port: int) -> None:
        if kind in ("tcp", "tcpin"):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            s.bind((host, port))
            s.listen(MAX_TCP_CLIENTS)
            s.setblocking(False)
            self._sel.register(s, selectors.EVENT_READ, ("listen", None))
        else:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            peers: list[tuple[str, int]] = []
            if kind == "udpout":
                peers.append((host, port))
            else:
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                s.bind((host, port))
            s.setblocking(False)
            entry = (s, peers, {})
            self._udp.append(entry)
            self._sel.register(s, selectors.EVENT_READ, ("udp", entry))
        self._sockets.append(s)

    def write(self, data: bytes) -> None:
        with self._lock:
            for s in list(self._tcp):
                try:
                    s.send(data)
                except BlockingIOError:
                    pass  # a slow peer loses this message, as on a saturated radio
                except OSError:
                    self._drop(s)
            for s, peers, _ in self._udp:
                for peer in peers:
                    with contextlib.suppress(OSError):
                        s.sendto(data, peer)

    def _drop(self, s: socket.socket) -> None:
        self._tcp.pop(s, None)
        with contextlib.suppress(KeyError, ValueError):
            self._sel.unregister(s)
        s.close()

    def poll(self, timeout: float) -> None:
        for key, _ in self._sel.select(timeout):
            what, entry = key.data
            if what == "listen":
                self._accept(key.fileobj)
            elif what == "tcp":
                self._read_tcp(key.fileobj)
            else:
                self._read_udp(entry)

    def _accept(self, listener: socket.socket) -> None:
        try:
            conn, addr = listener.accept()
        except OSError:
            return
        with self._lock:
            if len(self._tcp) >= MAX_TCP_CLIENTS:
                conn.close()
                return
            conn.setblocking(False)
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._tcp[conn] = _parser()
            self._sel.register(conn, selectors.EVENT_READ, ("tcp", None))
        log.info("%s: MAVLink client %s:%d connected", self.spec.robot, *addr[:2])

    def _read_tcp(self, conn: socket.socket) -> None:
        try:
            data = conn.recv(READ_BYTES)
        except BlockingIOError:
            return
        except OSError:
            data = b""
        with self._lock:
            parser = self._tcp.get(conn)
            if not data or parser is None:
                self._drop(conn)
                return
        self._parse(parser, data)

    def _read_udp(self, entry) -> None:
        s, peers, parsers = entry
        try:
            data, addr = s.recvfrom(65536)
        except OSError:
            return
        with self._lock:
            if addr not in peers:
                peers.append(addr)
                del peers[:-4]  # answer the few latest senders
        self._parse(parsers.setdefault(addr, _parser()), data)

    def _parse(self, parser: mav.MAVLink, data: bytes) -> None:
        try:
            messages = parser.parse_buffer(data) or []
        except mav.MAVError:
            self.bad_bytes += len(data)
            return
        for m in messages:
            if m.get_type() == "BAD_DATA":
                self.bad_bytes += len(getattr(m, "data", b""))
            else:
                self.inbox.put(m)

    def close(self) -> None:
        with self._lock:
            for s in [*self._tcp, *self._sockets]:
                with contextlib.suppress(OSError):
                    s.close()
            self._tcp.clear()
        self._sel.close()


def _parser() -> mav.MAVLink:
    p = mav.MAVLink(None)
    p.robust_parsing = True  # bad bytes become BAD_DATA messages, not exceptions
    return p


class SimVehicle:
    """One simulated drone on the MAVLink side and in the world.

    `link` is an unopened sim link (robot_agent.drivers.sim_link.SimLink); `lockstep(link,
    cancel, deadline, desc)` opens a control session (Lockstep); `controller(spec)` builds the
    quadrotor position controller (DroneController)."""

    def __init__(self, spec: VehicleSpec, link, lockstep: Callable, controller: Callable,
                 default_position: str) -> None:
        self.spec = spec
        self.link = link
        self.lockstep = lockstep
        self.controller = controller
        self.position = spec.position or default_position
        self.stop = threading.Event()
        self.ready = threading.Event()
        self.error: str | None = None
        self.radio: _Radio | None = None
        self.copter: Copter | None = None
        self._threads: list[threading.Thread] = []
        self._firmware = threading.Lock()  # one thread at a time in the copter (and its encoder)
        self._obs = None  # the latest observation, for the telemetry

    def start(self) -> SimVehicle:
        self.radio = _Radio(self.spec)  # bind now: a port in use fails the command at once
        for target, what in ((self._fly, "flight"), (self._read, "radio")):
            t = threading.Thread(target=target, name=f"{self.spec.robot}-{what}", daemon=True)
            t.start()
            self._threads.append(t)
        return self

    def close(self) -> None:
        self.stop.set()
        for t in self._threads:
            t.join(5.0)
        if self.radio is not None:
            self.radio.close()
        with contextlib.suppress(Exception):
            self.link.close()

    def _read(self) -> None:
        while not self.stop.is_set():
            try:
                self.radio.poll(0.02)
            except (OSError, ValueError) as exc:  # a socket closed under us: keep the others
                log.debug("%s radio: %s", self.spec.robot, exc)
            # Telemetry keeps the wall clock's pace here, whatever the physics' pace: an
            # autopilot's heartbeat does not wait for its sensors.
            if self.copter is not None and self._obs is not None:
                with self._firmware:
                    self.copter.telemetry(self._obs)

    def _join_world(self):
        req = SpawnRequest(robot=self.spec.robot, kind=RobotKind.DRONE,
                           workload=self.spec.workload, position=self.position)
        reply = self.link.open(req)
        desc = reply.description
        out = mav.MAVLink(self.radio, srcSystem=self.spec.sysid, srcComponent=1)
        firmware = Copter
        if self.spec.autopilot == "px4":
            from .mavlink_px4 import PX4Copter as firmware
        self.copter = firmware(out, lambda: self.controller(desc.drone), desc.control_dt,
                               desc.drone.max_thrust, desc.drone.mass * G,
                               {"SYSID_THISMAV": self.spec.sysid})
        ends = ", ".join(f"{k}:{h}:{p}" for k, h, p in self.spec.endpoints)
        log.info("%s: MAVLink vehicle (%s semantics, system %d) at %s on %s", self.spec.robot,
                 "PX4" if self.spec.autopilot == "px4" else "ArduCopter", self.spec.sysid,
                 self.position, ends)
        return desc, reply.first

    def _fly(self) -> None:
        try:
            desc, obs = self._join_world()
        except Exception as exc:  # the world refused or is not there: say so and stop
            self.error = f"{type(exc).__name__}: {exc}"
            log.error("%s: cannot join the world: %s", self.spec.robot, self.error)
            self.ready.set()
            return
        self.ready.set()
        never = threading.Event()
        while not self.stop.is_set():
            try:
                obs = self._flight_loop(desc, obs, never)
            except Exception as exc:  # the world stalled or went away: keep the link alive
                log.warning("%s: physics session ended: %s", self.spec.robot, exc)
                self.stop.wait(0.5)
                obs = self.link.latest() or obs

    def _flight_loop(self, desc, obs, never: threading.Event):
        c = self.copter
        if not c.needs_physics(obs):
            obs = self._obs = self.link.latest() or obs
            self._serve(obs, 0.05)
            return obs
        with self.lockstep(self.link, never, math.inf, desc) as ls:
            obs = self._obs = ls.obs
            while not self.stop.is_set():
                self._serve(obs, 0.0)
                if not c.needs_physics(obs):
                    break
                with self._firmware:
                    rotors = c.control(obs)
                obs = self._obs = ls.step(rotors=rotors)
        return obs

    def _serve(self, obs, block_s: float) -> None:
        inbox = self.radio.inbox
        first = True
        while True:
            try:
                msg = inbox.get(timeout=block_s) if first and block_s > 0 else inbox.get_nowait()
            except queue.Empty:
                return
            first = False
            if self._for_me(msg):
                try:
                    with self._firmware:
                        self.copter.handle(msg, obs)
                except Exception:  # one odd message must not ground the vehicle
                    log.exception("%s: handling %s", self.spec.robot, msg.get_type())

    def _for_me(self, msg) -> bool:
        system = getattr(msg, "target_system", None)
        component = getattr(msg, "target_component", None)
        return system in (None, 0, self.spec.sysid) and component in (None, 0, 1)


def ned_positions(layout) -> dict[str, list[float]]:
    """Local NED [north, east, down] of every position of a world's layout: what a robot file's
    `driver.positions` needs for a vehicle of this world (its EKF origin is the world's)."""
    return {p.name: [round(p.xyz[1], 3), round(p.xyz[0], 3), round(-p.xyz[2], 3)]
            for p in layout.positions}


def start_vehicles(specs: list[VehicleSpec], make_link: Callable[[], object], lockstep: Callable,
                   controller: Callable, default_position: str) -> list[SimVehicle]:
    vehicles = []
    try:
        for spec in specs:
            vehicles.append(SimVehicle(spec, make_link(), lockstep, controller,
                                       default_position).start())
    except OSError as exc:
        for v in vehicles:
            v.close()
        raise VehicleSpecError(f"--mavlink {spec.robot}: cannot open its endpoint: {exc}") from None
    return vehicles
