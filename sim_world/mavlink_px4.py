"""The simulated vehicle with PX4's face: `fleet sim --mavlink NAME=...,autopilot=px4`.

The same flight stack as mavlink_copter.py, with PX4's wire conventions and offboard rules, so
the mavlink driver's PX4 sequence flies against physics here (real PX4 is not emulated: its
parameters, its commander's checks and its failsafe tree are not):
- HEARTBEAT autopilot MAV_AUTOPILOT_PX4, custom_mode = main mode << 16 | sub mode << 24;
  MAV_CMD_DO_SET_MODE takes the main mode in param2 and the AUTO sub mode in param3;
- OFFBOARD (main 6) is refused unless SET_POSITION_TARGET_LOCAL_NED arrived in the last 0.5 s;
  armed in OFFBOARD on the ground, a setpoint above it takes off (PX4 needs no NAV_TAKEOFF);
- in OFFBOARD, setpoints silent for 1 s (COM_OF_LOSS_T): failsafe to AUTO.LAND;
- AUTO.LOITER (4/3) holds, AUTO.LAND (4/6) lands, AUTO.RTL (4/5) returns; POSCTL (3) is the
  ground mode it boots in.
"""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mav

from .mavlink_copter import BRAKE, GUIDED, LAND, LOITER, RTL, STABILIZE, Copter

# internal (ArduCopter) mode -> PX4 (main, sub); LOITER before BRAKE: AUTO.LOITER decodes to it
MAIN_SUB = {GUIDED: (6, 0), LOITER: (4, 3), BRAKE: (4, 3), LAND: (4, 6), RTL: (4, 5),
            STABILIZE: (3, 0)}
STREAM_S = 0.5
OFFBOARD_LOSS_S = 1.0


class PX4Copter(Copter):
    AUTOPILOT = mav.MAV_AUTOPILOT_PX4

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.setpoint_at: float | None = None

    def custom_mode(self) -> int:
        main, sub = MAIN_SUB.get(self.mode, (0, 0))
        return (main << 16) | (sub << 24)

    def decode_mode(self, param2: float, param3: float) -> int:
        main, sub = int(param2), int(param3) if int(param2) == 4 else 0
        return next((k for k, v in MAIN_SUB.items() if v == (main, sub)), -1)

    def decode_custom(self, custom_mode: int) -> int:
        return self.decode_mode((custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF)

    def _streaming(self, within_s: float) -> bool:
        return self.setpoint_at is not None and self.wall() - self.setpoint_at <= within_s

    def set_mode(self, mode: int, obs) -> bool:
        if mode == GUIDED and mode != self.mode and not self._streaming(STREAM_S):
            self.text(mav.MAV_SEVERITY_WARNING, "Switching to Offboard requires setpoints")
            return False
        return super().set_mode(mode, obs)

    def _position_target(self, msg, obs) -> None:
        self.setpoint_at = self.wall()
        above = msg.coordinate_frame == mav.MAV_FRAME_LOCAL_NED and -msg.z > obs.base[2] + 0.2
        if self.mode == GUIDED and self.armed and not self.flying and above \
                and not msg.type_mask & 0b111:
            self.flying = True  # an offboard take-off: the setpoint lifts it
            self.ctl = self.new_controller()
            self._hold_here(obs)
        super()._position_target(msg, obs)

    def control(self, obs) -> list[float]:
        if self.mode == GUIDED and self.flying and not self._streaming(OFFBOARD_LOSS_S):
            self.failsafe = "offboard"
            self.text(mav.MAV_SEVERITY_CRITICAL, "Failsafe: offboard signal lost, landing")
            self.set_mode(LAND, obs)
        return super().control(obs)
