"""Flight modes of the autopilots the mavlink driver flies, and which message set each uses.

No pymavlink here (robot files are checked without it). ArduCopter reports its mode as the
HEARTBEAT's custom_mode number; PX4 packs a main mode in bits 16-23 and a sub mode in 24-31.
Both take MAV_CMD_DO_SET_MODE with param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED (1): ArduCopter
reads the mode number from param2, PX4 the main mode from param2 and the sub mode from param3.

- ArduCopter (GUIDED): DO_SET_MODE GUIDED, COMPONENT_ARM_DISARM, NAV_TAKEOFF (altitude above
  home), SET_POSITION_TARGET_LOCAL_NED (MAV_FRAME_LOCAL_NED), NAV_LAND; hold: BRAKE or LOITER.
- PX4 (offboard): SET_POSITION_TARGET_LOCAL_NED streamed at 10 Hz from before the switch,
  DO_SET_MODE OFFBOARD, COMPONENT_ARM_DISARM, the climb and the transit by setpoint, NAV_LAND
  (PX4 goes to AUTO.LAND); hold: AUTO.LOITER.
"""

from __future__ import annotations

from dataclasses import dataclass

ARDUCOPTER_MODES = {0: "STABILIZE", 1: "ACRO", 2: "ALT_HOLD", 3: "AUTO", 4: "GUIDED",
                    5: "LOITER", 6: "RTL", 7: "CIRCLE", 9: "LAND", 11: "DRIFT", 13: "SPORT",
                    15: "AUTOTUNE", 16: "POSHOLD", 17: "BRAKE", 18: "THROW", 20: "GUIDED_NOGPS",
                    21: "SMART_RTL"}
PX4_MAIN = {1: "MANUAL", 2: "ALTCTL", 3: "POSCTL", 4: "AUTO", 5: "ACRO", 6: "OFFBOARD",
            7: "STABILIZED", 8: "RATTITUDE"}
PX4_AUTO = {1: "READY", 2: "TAKEOFF", 3: "LOITER", 4: "MISSION", 5: "RTL", 6: "LAND",
            8: "FOLLOW_TARGET", 9: "PRECLAND"}


@dataclass(frozen=True, slots=True)
class Autopilot:
    name: str
    fly_mode: str  # the mode the driver flies in
    land_mode: str  # the mode NAV_LAND puts the vehicle in
    hold_modes: dict[str, str]  # hold_mode option -> mode
    failsafe_modes: frozenset[str]
    offboard: bool  # PX4: setpoints streamed before and during OFFBOARD, no NAV_TAKEOFF

    def mode_name(self, telemetry) -> str:
        custom = telemetry.custom_mode
        if self.name == "ardupilot":
            return ARDUCOPTER_MODES.get(custom, f"MODE{custom}")
        main, sub = (custom >> 16) & 0xFF, (custom >> 24) & 0xFF
        name = PX4_MAIN.get(main, f"MAIN{main}")
        return f"AUTO.{PX4_AUTO.get(sub, sub)}" if main == 4 else name

    def mode_params(self, mode: str) -> tuple[float, float, float]:
        """param1..3 of MAV_CMD_DO_SET_MODE for a mode name."""
        if self.name == "ardupilot":
            number = next(k for k, v in ARDUCOPTER_MODES.items() if v == mode)
            return 1.0, float(number), 0.0
        if mode.startswith("AUTO."):
            sub = next(k for k, v in PX4_AUTO.items() if v == mode[5:])
            return 1.0, 4.0, float(sub)
        return 1.0, float(next(k for k, v in PX4_MAIN.items() if v == mode)), 0.0


AUTOPILOTS = {
    "ardupilot": Autopilot("ardupilot", "GUIDED", "LAND", {"brake": "BRAKE", "loiter": "LOITER"},
                           frozenset({"RTL", "LAND", "SMART_RTL"}), offboard=False),
    "px4": Autopilot("px4", "OFFBOARD", "AUTO.LAND", {"brake": "AUTO.LOITER",
                                                      "loiter": "AUTO.LOITER"},
                     frozenset({"AUTO.RTL", "AUTO.LAND"}), offboard=True),
}
