"""An ArduCopter-like flight stack for a simulated quadrotor: flight modes, arming checks,
failsafes, the MAVLink commands ground stations and companion computers send, the telemetry an
autopilot streams. `mavlink_vehicle.py` puts it on real sockets and on the world's physics.

No I/O here: `handle(msg)` takes one decoded MAVLink message and answers through the encoder it
was given (a pymavlink `MAVLink` whose file broadcasts to every link); `control(obs)` turns the
latest observation into four rotor thrusts (None once the motors are off and the airframe is at
rest); `telemetry(obs)` (mavlink_telemetry.py) streams what is due. Flight logic runs on
simulated time (obs.t); the link (streams, the GCS failsafe) on wall time. One thread calls all
three.

Frames: the world is ENU (x east, y north, z up). Local NED has its origin at the world's origin
(the EKF origin): north = y, east = x, down = -z. The geodetic origin is the SIM_ORIGIN_* params.

ArduCopter semantics kept: custom modes STABILIZE 0, GUIDED 4, LOITER 5, RTL 6, LAND 9, BRAKE 17;
arming refused (COMMAND_ACK FAILED and a "PreArm:" STATUSTEXT) without a 3D GPS fix, on a low
battery, or in a mode that cannot arm; MAV_CMD_NAV_TAKEOFF only in GUIDED, armed, on the ground;
SET_POSITION_TARGET_LOCAL_NED obeyed in GUIDED only; disarm refused in flight unless forced
(param2 21196); LAND and RTL disarm after touchdown; GCS failsafe (no HEARTBEAT from SYSID_MYGCS
for FS_GCS_TIMEOUT s while flying) and battery failsafe (below BATT_LOW_VOLT) switch to RTL or LAND.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mav

from .mavlink_telemetry import STREAMS, TelemetryMixin

STABILIZE, AUTO, GUIDED, LOITER, RTL, LAND, BRAKE = 0, 3, 4, 5, 6, 9, 17
MODE_NAMES = {STABILIZE: "STABILIZE", AUTO: "AUTO", GUIDED: "GUIDED", LOITER: "LOITER",
              RTL: "RTL", LAND: "LAND", BRAKE: "BRAKE"}
FLYABLE = {GUIDED, LOITER, RTL, LAND, BRAKE}  # STABILIZE needs a pilot's sticks: ground only
ARMABLE = {STABILIZE, GUIDED, LOITER}
FORCE_DISARM = 21196
LAND_THRUST = 0.8  # of the airframe's weight: below it, a hovering vehicle would sink fast
ACCEL = 0.5  # m/s^2 of the position reference (ArduCopter WPNAV_ACCEL 50 cm/s/s: indoors)

# name: (value, ArduCopter meaning). Units as ArduCopter's: cm, cm/s, volts, seconds.
DEFAULT_PARAMS: dict[str, float] = {
    "SYSID_THISMAV": 1, "SYSID_MYGCS": 255, "FRAME_CLASS": 1, "ARMING_CHECK": 1,
    "FS_GCS_ENABLE": 1, "FS_GCS_TIMEOUT": 5, "BATT_LOW_VOLT": 10.5, "BATT_FS_LOW_ACT": 2,
    "BATT_ARM_VOLT": 10.8, "DISARM_DELAY": 10, "RTL_ALT": 150, "LAND_SPEED": 50,
    "WPNAV_SPEED": 80, "WPNAV_SPEED_UP": 60, "WPNAV_SPEED_DN": 40,
    "SIM_GPS_DISABLE": 0, "SIM_BATT_VOLTAGE": 12.6, "SIM_BATT_DRAIN": 0.05,  # volts per minute
    "SIM_ORIGIN_LAT": -35.363261, "SIM_ORIGIN_LON": 149.165230, "SIM_ORIGIN_ALT": 584.0,
}
BATT_FULL, BATT_EMPTY = 12.6, 10.0


@dataclass(slots=True)
class Ref:
    """The position reference the controller tracks: moves toward `target` with speed limits."""

    pos: list[float]
    vel: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    target: list[float] = field(default_factory=list)

    def step(self, dt: float, v_h: float, v_up: float, v_dn: float) -> None:
        dx, dy = self.target[0] - self.pos[0], self.target[1] - self.pos[1]
        dist = math.hypot(dx, dy)
        speed = min(v_h, math.sqrt(2 * ACCEL * dist))
        want = [dx / dist * speed, dy / dist * speed] if dist > 1e-4 else [0.0, 0.0]
        dz = self.target[2] - self.pos[2]
        want.append(max(-v_dn, min(v_up, math.copysign(math.sqrt(2 * ACCEL * abs(dz)), dz))))
        for i in range(3):
            dv = max(-ACCEL * dt, min(ACCEL * dt, want[i] - self.vel[i]))
            self.vel[i] += dv
            self.pos[i] += self.vel[i] * dt


class Copter(TelemetryMixin):
    """One vehicle's firmware. `controller_factory()` gives a fresh position controller with
    `command(base, vel, goal, dt, goal_vel) -> rotors` (the sim driver's DroneController).
    Modes are ArduCopter's numbers inside; a personality (mavlink_px4.py) maps them on the wire."""

    AUTOPILOT = mav.MAV_AUTOPILOT_ARDUPILOTMEGA

    def __init__(self, out: mav.MAVLink, controller_factory: Callable[[], object],
                 control_dt: float, max_thrust: float, weight_n: float,
                 params: dict[str, float] | None = None,
                 wall: Callable[[], float] = time.monotonic) -> None:
        self.out = out
        self.max_thrust = max_thrust
        self.weight_n = weight_n  # the empty airframe's weight: the land detector's thrust scale
        self.new_controller = controller_factory
        self.dt = control_dt
        self.params = {**DEFAULT_PARAMS, **(params or {})}
        self.wall = wall
        self.boot = wall()
        self.mode = STABILIZE
        self.armed = False
        self.flying = False
        self.ctl = None
        self.ref: Ref | None = None
        self.rtl_phase = ""
        self.home: list[float] | None = None
        self.battery_v = float(self.params["SIM_BATT_VOLTAGE"])
        self.gcs_seen_at: float | None = None
        self.failsafe = ""  # the active failsafe's name, "" when none
        self._touch_since: float | None = None
        self._landed_at: float | None = None
        self._spool: tuple[float, list[float]] | None = None  # spool-down start, last thrusts
        self._last_t: float | None = None
        self._last_rotors = [0.0] * 4
        self._due: dict[str, float] = dict.fromkeys(STREAMS, 0.0)
        self.periods = dict(STREAMS)

    # --- state ---------------------------------------------------------------------------------
    @property
    def gps_fix(self) -> int:
        return mav.GPS_FIX_TYPE_NO_FIX if self.params["SIM_GPS_DISABLE"] else mav.GPS_FIX_TYPE_3D_FIX

    @property
    def battery_pct(self) -> int:
        return max(0, min(100, round(100 * (self.battery_v - BATT_EMPTY) / (BATT_FULL - BATT_EMPTY))))

    def text(self, severity: int, message: str) -> None:
        self.out.statustext_send(severity, message[:50].encode())

    def _ms(self) -> int:
        return int((self.wall() - self.boot) * 1000) & 0xFFFFFFFF

    # --- commands ------------------------------------------------------------------------------
    def handle(self, msg, obs) -> None:
        """Act on one message from a link (already checked to be addressed to this vehicle)."""
        kind = msg.get_type()
        if kind == "HEARTBEAT":
            if msg.get_srcSystem() == int(self.params["SYSID_MYGCS"]):
                self.gcs_seen_at = self.wall()
        elif kind in ("COMMAND_LONG", "COMMAND_INT"):
            result = self._command(msg, obs)
            self.out.command_ack_send(msg.command, result, 0, 0, msg.get_srcSystem(),
                                      msg.get_srcComponent())
        elif kind == "SET_MODE":
            ok = bool(msg.base_mode & mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) and \
                self.set_mode(self.decode_custom(msg.custom_mode), obs)
            result = mav.MAV_RESULT_ACCEPTED if ok else mav.MAV_RESULT_FAILED
            self.out.command_ack_send(mav.MAVLINK_MSG_ID_SET_MODE, result, 0, 0,
                                      msg.get_srcSystem(), msg.get_srcComponent())
        elif kind == "SET_POSITION_TARGET_LOCAL_NED":
            self._position_target(msg, obs)
        elif kind.startswith("PARAM_"):
            self._param(msg)
        elif kind.startswith("MISSION_"):
            self._mission(msg)
        elif kind == "REQUEST_DATA_STREAM":
            pass  # everything streams already; rates are set per message (SET_MESSAGE_INTERVAL)

    def _command(self, msg, obs) -> int:
        c, p = msg.command, (msg.param1, msg.param2, msg.param3, msg.param4)
        if c == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            return self.arm(obs) if p[0] == 1 else self.disarm(force=int(p[1]) == FORCE_DISARM)
        if c == mav.MAV_CMD_DO_SET_MODE:
            ok = int(p[0]) & mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED and \
                self.set_mode(self.decode_mode(p[1], p[2]), obs)
            return mav.MAV_RESULT_ACCEPTED if ok else mav.MAV_RESULT_FAILED
        if c == mav.MAV_CMD_NAV_TAKEOFF:
            return self.takeoff(float(_param7(msg)), obs)
        if c == mav.MAV_CMD_NAV_LAND:
            return _result(self.set_mode(LAND, obs))
        if c == mav.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return _result(self.set_mode(RTL, obs))
        if c == mav.MAV_CMD_DO_CHANGE_SPEED and p[1] > 0:
            self.params["WPNAV_SPEED"] = min(2000.0, float(p[1]) * 100)
            return mav.MAV_RESULT_ACCEPTED
        if c == mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._interval(int(p[0]), float(p[1]))
        if c in (mav.MAV_CMD_REQUEST_MESSAGE, mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
                 mav.MAV_CMD_GET_HOME_POSITION):
            wanted = {mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: 148,
                      mav.MAV_CMD_GET_HOME_POSITION: 242}.get(c, int(p[0]))
            return _result(self.send_message(wanted, obs))
        return mav.MAV_RESULT_UNSUPPORTED

    def base_mode(self) -> int:
        base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_STABILIZE_ENABLED
        base |= mav.MAV_MODE_FLAG_GUIDED_ENABLED if self.mode == GUIDED else 0
        return base | (mav.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)

    # the wire's mode numbers (ArduCopter's are the internal ones)
    def custom_mode(self) -> int:
        return self.mode

    def decode_mode(self, param2: float, param3: float) -> int:
        return int(param2)

    def decode_custom(self, custom_mode: int) -> int:
        return custom_mode

    def arm(self, obs) -> int:
        if self.armed:
            return mav.MAV_RESULT_ACCEPTED
        why = self._prearm()
        if why:
            self.text(mav.MAV_SEVERITY_CRITICAL, why)
            return mav.MAV_RESULT_FAILED
        self.armed, self.flying, self.failsafe = True, False, ""
        self.home = list(obs.base[:3])
        self._landed_at = obs.t
        self.text(mav.MAV_SEVERITY_INFO, "Arming motors")
        return mav.MAV_RESULT_ACCEPTED

    def _prearm(self) -> str:
        if self.mode not in ARMABLE:
            return f"Arm: Mode {MODE_NAMES.get(self.mode, self.mode)} not armable"
        if not self.params["ARMING_CHECK"]:
            return ""
        if self.gps_fix < mav.GPS_FIX_TYPE_3D_FIX:
            return "PreArm: GPS 1: Bad fix"
        if self.battery_v < self.params["BATT_ARM_VOLT"]:
            return f"PreArm: Battery 1 below minimum arming voltage ({self.battery_v:.1f}V)"
        return ""

    def disarm(self, force: bool = False) -> int:
        if self.flying and not force:
            self.text(mav.MAV_SEVERITY_CRITICAL, "Disarm: vehicle is flying (force to disarm)")
            return mav.MAV_RESULT_FAILED
        if self.armed:
            self.text(mav.MAV_SEVERITY_INFO, "Disarming motors")
        self.armed, self.flying, self.ctl, self.ref = False, False, None, None
        self._spool = None
        return mav.MAV_RESULT_ACCEPTED

    def set_mode(self, mode: int, obs) -> bool:
        if mode not in MODE_NAMES or mode == AUTO:  # AUTO needs a mission: none can be loaded
            return False
        if self.flying and mode not in FLYABLE:
            return False
        if mode != self.mode:
            self.mode = mode
            self.rtl_phase = "climb" if mode == RTL else ""
            if self.flying:
                self._hold_here(obs, brake=True)
        return True

    def takeoff(self, alt_m: float, obs) -> int:
        if self.mode != GUIDED or not self.armed or self.flying or not 0.1 <= alt_m <= 100:
            return mav.MAV_RESULT_FAILED
        self.flying = True
        self.ctl = self.new_controller()
        self._hold_here(obs)
        self.ref.target = [obs.base[0], obs.base[1], self.home[2] + alt_m]
        self.text(mav.MAV_SEVERITY_INFO, f"Takeoff to {alt_m:.1f} m")
        return mav.MAV_RESULT_ACCEPTED

    def _position_target(self, msg, obs) -> None:
        if self.mode != GUIDED or not self.flying or self.ref is None:
            return  # ArduCopter ignores setpoints outside GUIDED
        if msg.type_mask & 0b111:  # position ignored: velocity-only setpoints are not flown here
            return
        x, y, z = float(msg.x), float(msg.y), float(msg.z)
        if not all(map(math.isfinite, (x, y, z))) or max(abs(x), abs(y), abs(z)) > 10_000:
            return
        if msg.coordinate_frame == mav.MAV_FRAME_LOCAL_NED:
            self.ref.target = [y, x, -z]
        elif msg.coordinate_frame == mav.MAV_FRAME_LOCAL_OFFSET_NED:
            self.ref.target = [obs.base[0] + y, obs.base[1] + x, obs.base[2] - z]

    def _interval(self, msg_id: int, interval_us: float) -> int:
        name = next((n for n in STREAMS if getattr(mav, f"MAVLINK_MSG_ID_{n}", -1) == msg_id), None)
        if name is None:
            return mav.MAV_RESULT_DENIED
        if interval_us > 0:
            self.periods[name] = max(0.02, interval_us / 1e6)
        elif interval_us == 0:
            self.periods[name] = STREAMS[name]
        return mav.MAV_RESULT_ACCEPTED

    # --- parameters and missions (what ground stations ask on connect) --------------------------
    def _param(self, msg) -> None:
        kind, names = msg.get_type(), list(self.params)
        if kind == "PARAM_REQUEST_LIST":
            for i in range(len(names)):
                self._param_value(i)
        elif kind == "PARAM_REQUEST_READ":
            name = _text(msg.param_id)
            index = names.index(name) if name in names else msg.param_index
            if 0 <= index < len(names):
                self._param_value(index)
        elif kind == "PARAM_SET":
            name = _text(msg.param_id)
            if name in self.params and math.isfinite(msg.param_value):
                self.params[name] = float(msg.param_value)
                if name == "SIM_BATT_VOLTAGE":
                    self.battery_v = float(msg.param_value)
                self._param_value(names.index(name))

    def _param_value(self, index: int) -> None:
        name = list(self.params)[index]
        self.out.param_value_send(name.encode(), float(self.params[name]),
                                  mav.MAV_PARAM_TYPE_REAL32, len(self.params), index)

    def _mission(self, msg) -> None:
        kind, src = msg.get_type(), (msg.get_srcSystem(), msg.get_srcComponent())
        mtype = getattr(msg, "mission_type", 0)
        if kind == "MISSION_REQUEST_LIST":
            # ArduPilot's mission always holds item 0, home; fences and rally points: none
            self.out.mission_count_send(*src, 1 if mtype == 0 else 0, mtype)
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST") and msg.seq == 0 and mtype == 0:
            lat, lon, alt = self._geodetic(self.home or [0.0, 0.0, 0.0])
            self.out.mission_item_int_send(*src, 0, mav.MAV_FRAME_GLOBAL, mav.MAV_CMD_NAV_WAYPOINT,
                                           0, 1, 0, 0, 0, 0, lat, lon, alt / 1000, mtype)
        elif kind in ("MISSION_COUNT", "MISSION_ITEM_INT", "MISSION_ITEM"):
            self.out.mission_ack_send(*src, mav.MAV_MISSION_UNSUPPORTED, mtype)  # no AUTO here
        elif kind == "MISSION_CLEAR_ALL":
            self.out.mission_ack_send(*src, mav.MAV_MISSION_ACCEPTED, mtype)

    # --- flight --------------------------------------------------------------------------------
    def needs_physics(self, obs) -> bool:
        """True while the vehicle must answer every tick: motors on, or still falling/settling."""
        return self.armed or self._spool is not None or not _at_rest(obs)

    def control(self, obs) -> list[float]:
        self._drain(obs.t)
        self._failsafes(obs)
        if self._spool is not None:
            return self._spool_down(obs)
        if not self.armed or not self.flying:
            if self.armed and obs.t - (self._landed_at or obs.t) > self.params["DISARM_DELAY"]:
                self.text(mav.MAV_SEVERITY_INFO, "Auto disarm: landed")
                self.disarm()
            return [0.0] * 4
        self._mode_logic(obs)
        speed = self.params["WPNAV_SPEED"] / 100
        v_dn = self.params["LAND_SPEED"] / 100 if self._landing() else self.params["WPNAV_SPEED_DN"] / 100
        self.ref.step(self.dt, speed, self.params["WPNAV_SPEED_UP"] / 100, v_dn)
        if self._landing():  # descend through the surface: the land detector ends it
            self.ref.pos[2] = max(self.ref.pos[2], obs.base[2] - 0.3)
        if math.hypot(*self.ref.vel[:2]) > 0.05:  # no horizontal wind-up while it travels
            self.ctl.integral[0] = self.ctl.integral[1] = 0.0
        rotors = self.ctl.command(obs.base, obs.base_vel, self.ref.pos, self.dt, self.ref.vel)
        self._last_rotors = rotors
        self._land_detector(obs)
        return rotors

    def _landing(self) -> bool:
        return self.mode == LAND or (self.mode == RTL and self.rtl_phase == "land")

    def _mode_logic(self, obs) -> None:
        r = self.ref
        if self._landing():
            r.target = [r.target[0], r.target[1], obs.base[2] - 5.0]
        elif self.mode == RTL:
            home = self.home or list(obs.base[:3])
            alt = max(home[2] + self.params["RTL_ALT"] / 100, r.target[2])
            if self.rtl_phase == "climb":
                r.target = [r.target[0], r.target[1], alt]
                if abs(obs.base[2] - alt) < 0.15:
                    self.rtl_phase = "return"
            if self.rtl_phase == "return":
                r.target = [home[0], home[1], alt]
                if math.dist(obs.base[:2], home[:2]) < 0.1 and math.hypot(*obs.base_vel[:3]) < 0.15:
                    self.rtl_phase = "land"

    def _hold_here(self, obs, brake: bool = False) -> None:
        """Reference at the airframe, target at its stopping point (BRAKE/LOITER/mode changes)."""
        pos, vel = list(obs.base[:3]), list(obs.base_vel[:3])
        stop = list(pos)
        if brake:
            for i in range(3):
                stop[i] += vel[i] * abs(vel[i]) / (2 * ACCEL)
        self.ref = Ref(pos=pos, vel=vel if brake else [0.0, 0.0, 0.0], target=stop)

    def _land_detector(self, obs) -> None:
        # ArduCopter's test: the motors near their lower limit yet no descent. Thrust well under
        # the airframe's weight with no vertical motion is only possible on a surface; the
        # reference alone is not enough (a hover that overshot its altitude after a climb sits
        # above its reference, slowly, and was once taken for a landing mid-air).
        low_thrust = sum(self._last_rotors) < LAND_THRUST * self.weight_n
        pressing = (self.ref.pos[2] < obs.base[2] - 0.12 and abs(obs.base_vel[2]) < 0.08
                    and low_thrust)
        if not pressing:
            self._touch_since = None
            return
        self._touch_since = self._touch_since if self._touch_since is not None else obs.t
        if obs.t - self._touch_since < 0.5:
            return
        self.flying, self._touch_since, self._landed_at = False, None, obs.t
        self._spool = (obs.t, list(self._last_rotors))
        self.text(mav.MAV_SEVERITY_INFO, "Land complete" if self._landing() else "Landed")

    def _spool_down(self, obs) -> list[float]:
        t0, last = self._spool
        s = 1.0 - (obs.t - t0) / 0.4
        if s > 0:
            return [f * s for f in last]
        self._spool = None
        if self.mode in (LAND, RTL) and self.armed:
            self.disarm()
        self.ctl = self.ref = None
        return [0.0] * 4

    def _drain(self, t: float) -> None:
        if self._last_t is not None and self.flying:
            self.battery_v -= self.params["SIM_BATT_DRAIN"] / 60 * max(0.0, t - self._last_t)
        self._last_t = t

    def _failsafes(self, obs) -> None:
        if not self.flying:
            return
        if self.failsafe != "battery" and self.battery_v < self.params["BATT_LOW_VOLT"]:
            self.failsafe = "battery"
            self.text(mav.MAV_SEVERITY_CRITICAL, f"Battery 1 is low {self.battery_v:.2f}V")
            self.set_mode(RTL if self.params["BATT_FS_LOW_ACT"] == 2 else LAND, obs)
        timeout = self.params["FS_GCS_TIMEOUT"]
        lost = self.gcs_seen_at is not None and self.wall() - self.gcs_seen_at > timeout
        if lost and self.failsafe != "gcs" and self.params["FS_GCS_ENABLE"]:
            self.failsafe = "gcs"
            self.text(mav.MAV_SEVERITY_CRITICAL, "GCS Failsafe")
            self.set_mode(RTL if self.params["FS_GCS_ENABLE"] == 1 else LAND, obs)
        elif not lost and self.failsafe == "gcs":
            self.failsafe = ""
            self.text(mav.MAV_SEVERITY_INFO, "GCS Failsafe Cleared")

def _result(ok: bool) -> int:
    return mav.MAV_RESULT_ACCEPTED if ok else mav.MAV_RESULT_FAILED


def _param7(msg) -> float:
    return msg.param7 if msg.get_type() == "COMMAND_LONG" else msg.z


def _text(raw) -> str:
    value = raw.decode(errors="replace") if isinstance(raw, bytes) else str(raw)
    return value.split("\x00")[0]


def _at_rest(obs) -> bool:
    return math.hypot(*obs.base_vel[:3]) < 0.02
