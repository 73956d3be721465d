"""The mavlink driver: a drone flown through its autopilot (ArduPilot Copter or PX4) over MAVLink.

Robot file (the `[mavlink]` extra installs pymavlink; it is imported only when the driver opens):

```yaml
driver:
  type: mavlink
  connection: tcp:127.0.0.1:5760      # as pymavlink takes it: udpin:0.0.0.0:14550, /dev/ttyUSB0
  baud: 57600                         # serial links (telemetry radios)
  autopilot: ardupilot                # or px4
  system_id: 1                        # leave out: the first vehicle heard
  altitude_m: 1.5                     # cruise height above the local origin (-down)
  positions: {position#1: [0.0, 0.0, 0.0], position#2: [2.0, 1.5, -0.75]}   # local NED, m
  # or geodetic points with an origin: {position#3: {lat: .., lon: .., alt: ..}}, origin: {...}
  site: ../sites/office.yaml          # object weights (or payloads: {obj_box: 300})
```

`moveto(cargo, position)`: a payload heavier than the workload is refused before take-off; on
the ground it takes off (ArduCopter: GUIDED, arm, MAV_CMD_NAV_TAKEOFF; PX4: setpoints streamed,
OFFBOARD, arm, climb by setpoint), flies at `altitude_m` to the position
(SET_POSITION_TARGET_LOCAL_NED), arrives when LOCAL_POSITION_NED is within `tolerance_m` and
slow, and lands there (MAV_CMD_NAV_LAND; both autopilots disarm after touchdown). Every command's
COMMAND_ACK is checked and a refusal names its MAV_RESULT and the autopilot's STATUSTEXT. Cancel
holds position (ArduCopter BRAKE or LOITER, PX4 AUTO.LOITER). A lost heartbeat, a mode change the
driver did not ask for (a failsafe: RTL, LAND...), a low battery or a disarm in flight end the
skill with that cause.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from protocol import names as N
from protocol.messages import SkillErrorCode as E
from protocol.site import RobotCard

from ..driver import Driver, DriverState, SkillOutcome
from .mavlink_modes import AUTOPILOTS, Autopilot

POLL_S = 0.05
EARTH_R = 6378137.0


class FlightAbort(Exception):
    def __init__(self, code: E, message: str) -> None:
        self.code = code
        super().__init__(message)


def _number(value: Any, what: str, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not lo <= value <= hi:
        raise ValueError(f"{what}: give a number from {lo} to {hi}, got {value!r}")
    return float(value)


@dataclass(slots=True)
class MavlinkConfig:
    """The `driver:` section of a robot file (every field checked here)."""

    connection: str
    positions: dict[str, Any]
    baud: int = 57600
    autopilot: str = "ardupilot"
    system_id: int | None = None
    component_id: int = 1
    source_system: int = 255
    source_component: int = 191
    altitude_m: float = 1.5
    origin: dict[str, float] | None = None
    tolerance_m: float = 0.1
    land_tolerance_m: float = 0.25
    heartbeat_timeout_s: float = 3.0
    connect_timeout_s: float = 30.0
    ack_timeout_s: float = 3.0
    min_battery: float = 0.2
    hold_mode: str = "brake"
    payloads: dict[str, int] = field(default_factory=dict)
    site: str | None = None
    ned: dict[str, tuple[float, float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.connection, str) or not self.connection.strip():
            raise ValueError("connection: give a pymavlink connection string, e.g. "
                             "tcp:127.0.0.1:5760, udpin:0.0.0.0:14550 or /dev/ttyUSB0")
        if self.autopilot not in AUTOPILOTS:
            raise ValueError(f"autopilot {self.autopilot!r}: use {' or '.join(AUTOPILOTS)}")
        if self.hold_mode not in AUTOPILOTS[self.autopilot].hold_modes:
            raise ValueError(f"hold_mode {self.hold_mode!r}: use one of "
                             f"{', '.join(AUTOPILOTS[self.autopilot].hold_modes)}")
        _number(self.baud, "baud", 1200, 4_000_000)
        for what in ("component_id", "source_system", "source_component"):
            _number(getattr(self, what), what, 0, 255)
        if self.system_id is not None:
            _number(self.system_id, "system_id", 1, 255)
        _number(self.altitude_m, "altitude_m", 0.3, 500)
        for what in ("tolerance_m", "land_tolerance_m"):
            _number(getattr(self, what), what, 0.05, 50)
        for what in ("heartbeat_timeout_s", "connect_timeout_s", "ack_timeout_s"):
            _number(getattr(self, what), what, 0.2, 600)
        _number(self.min_battery, "min_battery", 0, 1)
        self.ned = _positions(self.positions, self.origin)
        if not isinstance(self.payloads, Mapping) or not all(
                isinstance(v, int) and v >= 0 for v in self.payloads.values()):
            raise ValueError("payloads: map object names to grams")
        if self.site is not None:
            self.payloads = {**_site_weights(self.site), **self.payloads}


def _positions(raw: Any, origin: Any) -> dict[str, tuple[float, float, float]]:
    if not isinstance(raw, Mapping) or not raw:
        raise ValueError("positions: map each position#k the drone may fly to to local NED "
                         "[north, east, down] in metres (or {lat, lon, alt} with an origin)")
    out = {}
    for name, value in raw.items():
        if not N.is_position(str(name)):
            raise ValueError(f"positions: {name!r} is not a position name (position#k)")
        if isinstance(value, Mapping):
            if not isinstance(origin, Mapping):
                raise ValueError(f"positions.{name}: a geodetic point needs origin: "
                                 "{lat, lon, alt}")
            out[str(name)] = _geodetic_to_ned(value, origin, f"positions.{name}")
        elif isinstance(value, list | tuple) and len(value) == 3:
            out[str(name)] = tuple(_number(v, f"positions.{name}", -1e5, 1e5) for v in value)
        else:
            raise ValueError(f"positions.{name}: give [north, east, down] or {{lat, lon, alt}}")
    return out


def _geodetic_to_ned(p: Mapping, origin: Mapping, what: str) -> tuple[float, float, float]:
    try:
        lat, lon, alt = (_number(p[k], f"{what}.{k}", -1e4, 1e5) for k in ("lat", "lon", "alt"))
        lat0, lon0, alt0 = (_number(origin[k], f"origin.{k}", -1e4, 1e5)
                            for k in ("lat", "lon", "alt"))
    except KeyError as exc:
        raise ValueError(f"{what}: missing {exc.args[0]} (give lat, lon, alt)") from None
    north = math.radians(lat - lat0) * EARTH_R  # flat earth: fine over a site's few km
    east = math.radians(lon - lon0) * EARTH_R * math.cos(math.radians(lat0))
    return north, east, alt0 - alt


def _site_weights(path: str) -> dict[str, int]:
    import yaml

    from protocol.site import Site

    try:
        site = Site.model_validate(yaml.safe_load(Path(path).read_text(encoding="utf-8")))
    except (OSError, yaml.YAMLError, ValueError) as exc:
        raise ValueError(f"site {path!r}: {str(exc)[:200]}") from None
    return {o.name: o.weight for o in site.objects}


class MavlinkDriver(Driver):
    kind = "mavlink"

    def __init__(self, **options: Any) -> None:
        self.config = MavlinkConfig(**options)
        self.autopilot: Autopilot = AUTOPILOTS[self.config.autopilot]
        self.link = None
        self._card: RobotCard | None = None
        self._position = "position#0"
        self._lock = threading.Lock()

    # --- lifecycle -----------------------------------------------------------------------------
    def open(self, card: RobotCard) -> None:
        from .mavlink_link import LinkError, VehicleLink

        c = self.config
        self._card, self._position = card, card.position
        link = VehicleLink(c.connection, baud=c.baud, system_id=c.system_id,
                           component_id=c.component_id, source_system=c.source_system,
                           source_component=c.source_component, ack_timeout_s=c.ack_timeout_s)
        try:
            link.open(c.connect_timeout_s)
        except LinkError as exc:
            link.close()
            raise RuntimeError(f"{card.name}: {exc}") from None
        self.link = link

    def close(self) -> None:
        if self.link is not None:
            self.link.close()
            self.link = None

    # --- state ---------------------------------------------------------------------------------
    def state(self) -> DriverState:
        s = DriverState(position=self._position)
        if self.link is None:
            return s
        t = self.link.telemetry
        if t.local is not None:
            s.pose = [*t.local[:3], t.yaw or 0.0]  # local NED metres, yaw from north
        s.battery, s.gps_fix = t.battery, t.gps_fix
        if t.heartbeat_at is not None:
            s.armed, s.mode = t.armed, self.autopilot.mode_name(t)
        return s

    # --- skills --------------------------------------------------------------------------------
    def execute(self, skill: str, args: list[str], cancel: threading.Event,
                timeout_s: float) -> SkillOutcome:
        if skill != "moveto":
            return SkillOutcome.failure(E.UNKNOWN_SKILL, f"the mavlink driver flies moveto only, "
                                                         f"not {skill!r}")
        if len(args) != 2 or not (args[0] == N.NONE or N.is_object(args[0])):
            return SkillOutcome.failure(E.BAD_ARGS, "moveto takes an object or none, and a "
                                                    "position")
        if self.link is None:
            return SkillOutcome.failure(E.DRIVER_ERROR, "the mavlink driver is not open")
        with self._lock:
            from .mavlink_flight import Flight

            flight = Flight(self, cancel, time.monotonic() + timeout_s)
            try:
                return flight.moveto(args[0], args[1])
            except FlightAbort as exc:
                return SkillOutcome.failure(exc.code, str(exc), **flight.measured())
