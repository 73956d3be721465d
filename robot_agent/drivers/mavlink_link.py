"""The mavlink driver's line to one autopilot, over pymavlink (`mavutil.mavlink_connection`).

It waits for the vehicle's HEARTBEAT, then keeps the latest telemetry (heartbeat age, mode,
armed, LOCAL_POSITION_NED, battery, GPS fix, landed state, recent STATUSTEXTs), sends commands
and waits for their COMMAND_ACK. Everything read is checked: bad bytes (pymavlink's BAD_DATA),
messages from another system or component, and a LOCAL_POSITION_NED older than the one kept are
counted and dropped; nothing received can stop the reader.

Threads: a reader (recv_match loop, updates the telemetry under a condition) and a sender
(HEARTBEAT at 1 Hz as a GCS, so ArduCopter's GCS failsafe sees us; the current position
setpoint at 10 Hz while one is set, as PX4's offboard mode requires). Commands are sent from the
driver's worker thread.
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from collections import deque
from dataclasses import dataclass, field

os.environ.setdefault("MAVLINK20", "1")  # pymavlink picks its wire version when first imported
from pymavlink import mavutil  # noqa: E402

mav = mavutil.mavlink
log = logging.getLogger(__name__)

POSITION_MASK = 0b0000_1101_1111_1000  # SET_POSITION_TARGET_*: position only, yaw ignored too
SETPOINT_PERIOD_S = 0.1
REBOOT_JUMP_MS = 10_000  # time_boot_ms this far back means a reboot, not a late packet


class LinkError(Exception):
    """The autopilot cannot be reached or refused to talk; the message says how."""


@dataclass(slots=True)
class Telemetry:
    heartbeat_at: float | None = None  # monotonic
    autopilot: int | None = None
    base_mode: int = 0
    custom_mode: int = 0
    system_status: int = 0
    local: tuple[float, float, float, float, float, float] | None = None  # n e d vn ve vd
    local_ms: int = -1
    yaw: float | None = None
    battery: float | None = None  # 0..1
    voltage: float | None = None
    gps_fix: int | None = None
    landed_state: int | None = None
    texts: deque = field(default_factory=lambda: deque(maxlen=20))  # (monotonic, severity, text)
    dropped: dict[str, int] = field(default_factory=dict)

    @property
    def armed(self) -> bool:
        return bool(self.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)

    def heartbeat_age(self, now: float) -> float:
        return math.inf if self.heartbeat_at is None else now - self.heartbeat_at


def result_name(result: int | None) -> str:
    if result is None:
        return "no COMMAND_ACK"
    entry = mav.enums["MAV_RESULT"].get(result)
    return entry.name if entry is not None else f"MAV_RESULT {result}"


def command_name(command: int) -> str:
    entry = mav.enums["MAV_CMD"].get(command)
    return entry.name if entry is not None else f"MAV_CMD {command}"


class VehicleLink:
    def __init__(self, connection: str, *, baud: int = 57600, system_id: int | None = None,
                 component_id: int = 1, source_system: int = 255, source_component: int = 191,
                 ack_timeout_s: float = 3.0, ack_retries: int = 2) -> None:
        self.connection = connection
        self._baud = baud
        self.system_id = system_id
        self.component_id = component_id
        self._source = (source_system, source_component)
        self._ack_timeout = ack_timeout_s
        self._retries = ack_retries
        self.telemetry = Telemetry()
        self._cond = threading.Condition()
        self._acks: dict[int, int] = {}  # command -> result, the latest ack of each
        self._setpoint: tuple[float, float, float] | None = None
        self._reboot_ms: int | None = None
        self._conn = None
        self._closed = threading.Event()
        self._threads: list[threading.Thread] = []
        self._send_lock = threading.Lock()

    # --- lifecycle -----------------------------------------------------------------------------
    def open(self, timeout_s: float) -> None:
        try:
            self._conn = mavutil.mavlink_connection(
                self.connection, baud=self._baud, source_system=self._source[0],
                source_component=self._source[1], autoreconnect=True, dialect="ardupilotmega")
        except (OSError, ValueError) as exc:
            raise LinkError(f"cannot open MAVLink connection {self.connection!r}: {exc}") from None
        for target, name in ((self._read, "reader"), (self._send_loop, "sender")):
            t = threading.Thread(target=target, name=f"mavlink-{name}", daemon=True)
            t.start()
            self._threads.append(t)
        with self._cond:
            if not self._cond.wait_for(lambda: self.telemetry.heartbeat_at is not None, timeout_s):
                who = f"system {self.system_id}" if self.system_id else "any vehicle"
                raise LinkError(f"no HEARTBEAT from {who} on {self.connection} within "
                                f"{timeout_s:.0f} s")
        log.info("MAVLink: vehicle system %d component %d on %s", self.system_id,
                 self.component_id, self.connection)

    def close(self) -> None:
        self._closed.set()
        for t in self._threads:
            t.join(2.0)
        if self._conn is not None:
            try:
                self._conn.close()
            except OSError as exc:
                log.debug("close: %s", exc)

    # --- reading -------------------------------------------------------------------------------
    def _read(self) -> None:
        while not self._closed.is_set():
            try:
                msg = self._conn.recv_match(blocking=True, timeout=0.2)
            except Exception as exc:  # pymavlink raises a few kinds on a broken stream
                self._drop("unreadable")
                log.debug("MAVLink read: %s", exc)
                time.sleep(0.05)
                continue
            if msg is not None:
                try:
                    self._accept(msg)
                except Exception:  # a malformed field must not kill the reader
                    self._drop("malformed")
                    log.debug("MAVLink message %s not understood", msg, exc_info=True)

    def _drop(self, why: str) -> None:
        d = self.telemetry.dropped
        d[why] = d.get(why, 0) + 1

    def _accept(self, msg) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self._drop("bad_data")
            return
        src, comp = msg.get_srcSystem(), msg.get_srcComponent()
        if self.system_id is None and kind == "HEARTBEAT" and _is_vehicle(msg):
            self.system_id, self.component_id = src, comp  # the first vehicle heard
        if src != self.system_id:
            self._drop("before_heartbeat" if self.system_id is None else "other_system")
            return
        if kind == "COMMAND_ACK":
            if msg.target_system in (0, self._source[0]):
                with self._cond:
                    self._acks[msg.command] = msg.result
                    self._cond.notify_all()
            return
        if comp != self.component_id:
            self._drop("other_component")
            return
        with self._cond:
            self._update(kind, msg)
            self._cond.notify_all()

    def _update(self, kind: str, msg) -> None:
        t = self.telemetry
        if kind == "HEARTBEAT":
            if _is_vehicle(msg):
                t.heartbeat_at = time.monotonic()
                t.autopilot, t.base_mode, t.custom_mode = msg.autopilot, msg.base_mode, msg.custom_mode
                t.system_status = msg.system_status
        elif kind == "LOCAL_POSITION_NED":
            values = (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz)
            if not self._fresh(msg.time_boot_ms) or not all(map(math.isfinite, values)):
                self._drop("stale_or_bad_position")
                return
            t.local, t.local_ms = values, msg.time_boot_ms
        elif kind == "ATTITUDE" and math.isfinite(msg.yaw):
            t.yaw = msg.yaw
        elif kind == "SYS_STATUS":
            t.voltage = msg.voltage_battery / 1000 if msg.voltage_battery != 0xFFFF else None
            t.battery = msg.battery_remaining / 100 if 0 <= msg.battery_remaining <= 100 else None
        elif kind == "GPS_RAW_INT":
            t.gps_fix = msg.fix_type
        elif kind == "EXTENDED_SYS_STATE":
            t.landed_state = msg.landed_state
        elif kind == "STATUSTEXT":
            text = msg.text if isinstance(msg.text, str) else msg.text.decode(errors="replace")
            t.texts.append((time.monotonic(), msg.severity, text.split("\x00")[0][:50]))

    def _fresh(self, ms: int) -> bool:
        """Newer than the position kept; a clock that went back is believed (a reboot) only
        once a second message moves forward from it."""
        t = self.telemetry
        if ms >= t.local_ms:
            self._reboot_ms = None
            return True
        if t.local_ms - ms > REBOOT_JUMP_MS and self._reboot_ms is not None \
                and 0 < ms - self._reboot_ms < 2000:
            self._reboot_ms = None
            return True
        self._reboot_ms = ms if t.local_ms - ms > REBOOT_JUMP_MS else self._reboot_ms
        return False

    def wait(self, predicate, timeout_s: float) -> bool:
        with self._cond:
            return self._cond.wait_for(predicate, timeout_s)

    def recent_text(self, since: float, max_severity: int = mav.MAV_SEVERITY_WARNING) -> str:
        with self._cond:
            texts = [x for at, sev, x in self.telemetry.texts if at >= since and sev <= max_severity]
        return texts[-1] if texts else ""

    # --- sending -------------------------------------------------------------------------------
    def _send_loop(self) -> None:
        next_hb = 0.0
        while not self._closed.wait(SETPOINT_PERIOD_S):
            try:
                now = time.monotonic()
                if now >= next_hb:
                    next_hb = now + 1.0
                    with self._send_lock:
                        self._conn.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID,
                                                      0, 0, mav.MAV_STATE_ACTIVE)
                if self._setpoint is not None and self.system_id is not None:
                    self._send_setpoint(*self._setpoint)
            except Exception as exc:  # a link that is down now may come back (autoreconnect)
                log.debug("MAVLink send: %s", exc)

    def set_setpoint(self, ned: tuple[float, float, float] | None) -> None:
        """Stream this LOCAL_NED position target at 10 Hz (None: stop streaming)."""
        self._setpoint = ned
        if ned is not None:
            self._send_setpoint(*ned)

    def _send_setpoint(self, n: float, e: float, d: float) -> None:
        with self._send_lock:
            self._conn.mav.set_position_target_local_ned_send(
                0, self.system_id, self.component_id, mav.MAV_FRAME_LOCAL_NED, POSITION_MASK,
                n, e, d, 0, 0, 0, 0, 0, 0, 0, 0)

    def command(self, command: int, *params: float) -> int | None:
        """COMMAND_LONG, resent up to `ack_retries` times; the COMMAND_ACK's result, or None."""
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        for attempt in range(self._retries + 1):
            with self._cond:
                self._acks.pop(command, None)
            with self._send_lock:
                self._conn.mav.command_long_send(self.system_id, self.component_id, command,
                                                 attempt, *p)
            with self._cond:
                if self._cond.wait_for(lambda: command in self._acks, self._ack_timeout):
                    result = self._acks[command]
                    if result != mav.MAV_RESULT_IN_PROGRESS:
                        return result
                    self._cond.wait_for(lambda: self._acks.get(command) !=
                                        mav.MAV_RESULT_IN_PROGRESS, 30.0)
                    return self._acks.get(command)
        return None

    def send_raw(self, data: bytes) -> None:
        """Bytes as they are (tests of the vehicle side use it)."""
        with self._send_lock:
            self._conn.write(data)


def _is_vehicle(msg) -> bool:
    return msg.type not in (mav.MAV_TYPE_GCS, mav.MAV_TYPE_ONBOARD_CONTROLLER) and \
        msg.autopilot != mav.MAV_AUTOPILOT_INVALID
