"""What the simulated copter streams and sends on request (a mixin of mavlink_copter.Copter).

ENU world to MAVLink: north = y, east = x, down = -z; geodetic from the SIM_ORIGIN_* params
(flat earth); attitude from the body quaternion (FLU body to FRD); times since boot in wall
milliseconds, so they only grow.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pymavlink.dialects.v20 import ardupilotmega as mav

EARTH_R = 6378137.0
# streamed messages and their default periods in wall seconds
STREAMS: dict[str, float] = {
    "HEARTBEAT": 1.0, "SYS_STATUS": 1.0, "GPS_RAW_INT": 0.5, "EXTENDED_SYS_STATE": 0.25,
    "LOCAL_POSITION_NED": 0.1, "GLOBAL_POSITION_INT": 0.1, "ATTITUDE": 0.1, "VFR_HUD": 0.25,
}
SENSORS = (mav.MAV_SYS_STATUS_SENSOR_3D_GYRO | mav.MAV_SYS_STATUS_SENSOR_3D_ACCEL
           | mav.MAV_SYS_STATUS_SENSOR_GPS | mav.MAV_SYS_STATUS_SENSOR_BATTERY)


class TelemetryMixin:
    def telemetry(self, obs) -> None:
        now = self.wall()
        for name, due in self._due.items():
            if now >= due:
                self._due[name] = now + self.periods[name]
                self.send_message(getattr(mav, f"MAVLINK_MSG_ID_{name}"), obs)

    def send_message(self, msg_id: int, obs) -> bool:
        x, y, z = obs.base[:3]
        vx, vy, vz = obs.base_vel[:3]
        roll, pitch, yaw = _euler_ned(obs.base[3:7])
        lat, lon, alt = self._geodetic(obs.base[:3])
        rel = int((z - (self.home or [0, 0, 0])[2]) * 1000)
        o, ms = self.out, self._ms()
        if msg_id == mav.MAVLINK_MSG_ID_HEARTBEAT:
            base = self.base_mode()
            status = mav.MAV_STATE_CRITICAL if self.failsafe else (
                mav.MAV_STATE_ACTIVE if self.armed else mav.MAV_STATE_STANDBY)
            o.heartbeat_send(mav.MAV_TYPE_QUADROTOR, self.AUTOPILOT, base, self.custom_mode(),
                             status, 3)
        elif msg_id == mav.MAVLINK_MSG_ID_SYS_STATUS:
            # ArduPilot reports sensors it lacks (a geofence) as healthy: ground stations
            # read a missing health bit as a fault ("fence breach" in MAVProxy)
            health = (SENSORS | mav.MAV_SYS_STATUS_GEOFENCE) & ~(
                0 if self.gps_fix >= 3 else mav.MAV_SYS_STATUS_SENSOR_GPS)
            o.sys_status_send(SENSORS, SENSORS, health, 100, int(self.battery_v * 1000),
                              800 if self.flying else 50, self.battery_pct, 0, 0, 0, 0, 0, 0)
        elif msg_id == mav.MAVLINK_MSG_ID_GPS_RAW_INT:
            fix = self.gps_fix
            o.gps_raw_int_send(ms * 1000, fix, lat if fix else 0, lon if fix else 0, alt, 80, 120,
                               int(math.hypot(vx, vy) * 100), 0, 12 if fix >= 3 else 0)
        elif msg_id == mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
            state = mav.MAV_LANDED_STATE_ON_GROUND if not self.flying else (
                mav.MAV_LANDED_STATE_LANDING if self._landing() else mav.MAV_LANDED_STATE_IN_AIR)
            o.extended_sys_state_send(mav.MAV_VTOL_STATE_MC, state)
        elif msg_id == mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
            o.local_position_ned_send(ms, y, x, -z, vy, vx, -vz)
        elif msg_id == mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            hdg = int(math.degrees(yaw) % 360 * 100)
            o.global_position_int_send(ms, lat, lon, alt, rel, int(vy * 100), int(vx * 100),
                                       int(-vz * 100), hdg)
        elif msg_id == mav.MAVLINK_MSG_ID_ATTITUDE:
            w = obs.base_vel[3:6] if len(obs.base_vel) >= 6 else (0.0, 0.0, 0.0)
            o.attitude_send(ms, roll, pitch, yaw, w[0], -w[1], -w[2])
        elif msg_id == mav.MAVLINK_MSG_ID_VFR_HUD:
            throttle = int(100 * sum(self._last_rotors) / (4 * self.max_thrust)) \
                if self.flying else 0
            o.vfr_hud_send(math.hypot(vx, vy), math.hypot(vx, vy), int(math.degrees(yaw) % 360),
                           throttle, alt / 1000, vz)
        elif msg_id == mav.MAVLINK_MSG_ID_HOME_POSITION:
            h = self.home or list(obs.base[:3])
            hl = self._geodetic(h)
            o.home_position_send(*hl, h[1], h[0], -h[2], [1.0, 0.0, 0.0, 0.0], 0, 0, 0)
        elif msg_id == mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            caps = (mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                    | mav.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                    | mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT)
            o.autopilot_version_send(caps, (4 << 24) | (5 << 16) | (0 << 8) | 255, 0, 0, 0,
                                     [0] * 8, [0] * 8, [0] * 8, 0, 0, 0)
        else:
            return False
        return True

    def _geodetic(self, xyz: Sequence[float]) -> tuple[int, int, int]:
        """lat, lon in 1e-7 degrees and altitude AMSL in mm of a world point."""
        lat0, lon0 = self.params["SIM_ORIGIN_LAT"], self.params["SIM_ORIGIN_LON"]
        lat = lat0 + math.degrees(xyz[1] / EARTH_R)
        lon = lon0 + math.degrees(xyz[0] / (EARTH_R * math.cos(math.radians(lat0))))
        return int(lat * 1e7), int(lon * 1e7), int((self.params["SIM_ORIGIN_ALT"] + xyz[2]) * 1000)




def _euler_ned(q: Sequence[float]) -> tuple[float, float, float]:
    """Roll, pitch, yaw (NED, yaw from north) of a world-frame (ENU, FLU body) quaternion."""
    w, x, y, z = q[:4]
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, -pitch, (math.pi / 2 - yaw + math.pi) % (2 * math.pi) - math.pi
