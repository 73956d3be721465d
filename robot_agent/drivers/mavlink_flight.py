"""One moveto flight of the mavlink driver: take off, fly, land, watched all the way.

Every wait polls the telemetry (mavlink_link.Telemetry) and checks, in this order: cancel (hold
position), the call's deadline (hold), the heartbeat's age (link lost), a disarm in flight, a
mode the driver did not ask for (a failsafe or the pilot), a low battery (return to launch).
"""

from __future__ import annotations

import math
import time

from protocol import names as N
from protocol.messages import SkillErrorCode as E

from ..driver import SkillOutcome
from .mavlink import POLL_S, FlightAbort
from .mavlink_link import mav, result_name

ON_GROUND = 1  # MAV_LANDED_STATE_ON_GROUND


class Flight:
    def __init__(self, driver, cancel, deadline: float) -> None:
        self.driver = driver
        self.link = driver.link
        self.cfg = driver.config
        self.ap = driver.autopilot
        self.cancel = cancel
        self.deadline = deadline
        self.t0 = time.monotonic()
        self.error_m: float | None = None

    def measured(self) -> dict[str, float]:
        out = {"flight_s": time.monotonic() - self.t0}
        if self.error_m is not None:
            out["error_m"] = self.error_m
        return out

    @property
    def t(self):
        return self.link.telemetry

    # --- the skill -----------------------------------------------------------------------------
    def moveto(self, cargo: str, position: str) -> SkillOutcome:
        target = self.cfg.ned.get(position)
        if target is None:
            raise FlightAbort(E.BAD_ARGS, f"{position} has no local NED coordinates in this "
                                          f"robot's driver.positions")
        self._payload(cargo)
        self._check(airborne=False)
        if not self.link.wait(lambda: self.t.local is not None, 3.0):
            raise FlightAbort(E.DRIVER_ERROR, "no LOCAL_POSITION_NED from the vehicle: no "
                                              "position estimate (EKF origin set?)")
        if self.t.armed and self.t.landed_state not in (None, ON_GROUND):
            self._set_mode(self.ap.fly_mode)
        else:
            self._takeoff()
        self._goto(target)
        self._land()
        n, e, _ = self.t.local[:3]
        self.error_m = math.hypot(n - target[0], e - target[1])
        if self.error_m > self.cfg.land_tolerance_m:
            raise FlightAbort(E.UNREACHABLE, f"landed {self.error_m:.2f} m from {position} "
                                             f"(tolerance {self.cfg.land_tolerance_m} m)")
        self.driver._position = position
        return SkillOutcome.success(f"landed at {position}", **self.measured())

    def _payload(self, cargo: str) -> None:
        if cargo == N.NONE:
            return
        card = self.driver._card
        weight = self.cfg.payloads.get(cargo)
        if weight is None:
            raise FlightAbort(E.PRECONDITION, f"the weight of {cargo} is unknown to {card.name}"
                                              " (give driver.payloads or driver.site): not "
                                              "taking off with an unknown load")
        if weight > card.workload:
            raise FlightAbort(E.TOO_HEAVY, f"{cargo} weighs {weight} g, more than {card.name}'s "
                                           f"workload of {card.workload} g: not taking off")

    # --- phases --------------------------------------------------------------------------------
    def _takeoff(self) -> None:
        t, cfg = self.t, self.cfg
        if t.battery is not None and t.battery < cfg.min_battery:
            raise FlightAbort(E.PRECONDITION, f"battery at {t.battery:.0%}, below the "
                                              f"{cfg.min_battery:.0%} needed to take off")
        n0, e0, d0 = t.local[:3]
        if self.ap.offboard:  # PX4 leaves OFFBOARD unless setpoints stream before and during
            self.link.set_setpoint((n0, e0, -cfg.altitude_m))
            self._sleep(1.0)
            self._set_mode(self.ap.fly_mode)
            self._arm()
        else:
            self._set_mode(self.ap.fly_mode)
            self._arm()
            climb = max(0.5, cfg.altitude_m + d0)  # NAV_TAKEOFF's altitude is above home
            self._command(mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, climb, what="take off")
        start = time.monotonic()
        while -self.t.local[2] < cfg.altitude_m - 0.2:
            self._check(airborne=True, mode=self.ap.fly_mode)
            if time.monotonic() - start > 6.0 and -self.t.local[2] + d0 < 0.15:
                self._command(mav.MAV_CMD_NAV_LAND, what="land after a failed take-off",
                              strict=False)
                raise FlightAbort(E.TOO_HEAVY, f"rose {100 * (-self.t.local[2] + d0):.0f} cm in "
                                               "6 s after take-off: too heavy or held down")
            self._sleep(POLL_S)

    def _goto(self, target) -> None:
        cfg = self.cfg
        goal = (target[0], target[1], -cfg.altitude_m)
        self.link.set_setpoint(goal)
        best, since = math.inf, time.monotonic()
        while True:
            self._check(airborne=True, mode=self.ap.fly_mode)
            n, e, d, vn, ve, vd = self.t.local
            dist = math.hypot(n - goal[0], e - goal[1])
            if dist < cfg.tolerance_m and abs(d - goal[2]) < 0.3 and \
                    math.sqrt(vn * vn + ve * ve + vd * vd) < 0.15:
                return
            if dist < best - 0.05:
                best, since = dist, time.monotonic()
            elif time.monotonic() - since > 15.0:
                self._hold()
                raise FlightAbort(E.UNREACHABLE, f"no progress for 15 s, {dist:.2f} m short: "
                                                 "holding position")
            self._sleep(POLL_S)

    def _land(self) -> None:
        if not self.ap.offboard:
            self.link.set_setpoint(None)
        self._command(mav.MAV_CMD_NAV_LAND, what="land")
        self.link.set_setpoint(None)
        self._wait_mode(self.ap.land_mode)
        since = None
        while self.t.armed:
            self._check(airborne=False, mode=self.ap.land_mode)
            if self.t.landed_state == ON_GROUND:
                since = since or time.monotonic()
                if time.monotonic() - since > 3.0:
                    break  # on the ground and not disarming on its own: good enough
            self._sleep(POLL_S)

    # --- commands ------------------------------------------------------------------------------
    def _command(self, command: int, *params: float, what: str, strict: bool = True) -> None:
        sent = time.monotonic()
        result = self.link.command(command, *params)
        if result == mav.MAV_RESULT_ACCEPTED or not strict:
            return
        why = self.link.recent_text(sent - 0.5)
        code = E.ROBOT_LOST if result is None else E.DRIVER_ERROR
        raise FlightAbort(code, f"{what} refused: COMMAND_ACK {result_name(result)}"
                                + (f" ({why})" if why else ""))

    def _arm(self) -> None:
        sent = time.monotonic()
        result = self.link.command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        if result != mav.MAV_RESULT_ACCEPTED:
            self.link.set_setpoint(None)
            why = self.link.wait(lambda: bool(self.link.recent_text(sent - 0.5)), 0.5) and \
                self.link.recent_text(sent - 0.5)
            raise FlightAbort(E.PRECONDITION if result is not None else E.ROBOT_LOST,
                              f"arm refused: COMMAND_ACK {result_name(result)}"
                              + (f" ({why})" if why else ""))
        if not self.link.wait(lambda: self.t.armed, 3.0):
            raise FlightAbort(E.DRIVER_ERROR, "arm accepted but the heartbeat never said armed")

    def _set_mode(self, mode: str) -> None:
        self._command(mav.MAV_CMD_DO_SET_MODE, *self.ap.mode_params(mode), what=f"mode {mode}")
        self._wait_mode(mode)

    def _wait_mode(self, mode: str) -> None:
        if not self.link.wait(lambda: self.ap.mode_name(self.t) == mode, 3.0):
            now = self.ap.mode_name(self.t)
            raise FlightAbort(E.DRIVER_ERROR, f"mode {mode} accepted but the vehicle stays in "
                                              f"{now}")

    def _hold(self) -> str:
        """Hold position where the vehicle is (cancel, timeout, no progress)."""
        self.link.set_setpoint(None)
        if not self.t.armed:  # armed: hold, whatever a late landed state says
            return "on the ground"
        mode = self.ap.hold_modes[self.cfg.hold_mode]
        result = self.link.command(mav.MAV_CMD_DO_SET_MODE, *self.ap.mode_params(mode))
        if result != mav.MAV_RESULT_ACCEPTED:
            return f"holding failed: {mode} got COMMAND_ACK {result_name(result)}"
        return f"holding position in {mode}"

    # --- the watch -----------------------------------------------------------------------------
    def _sleep(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self._check(airborne=False)
            self.cancel.wait(min(POLL_S, max(0.0, end - time.monotonic())))

    def _check(self, airborne: bool, mode: str | None = None) -> None:
        now, t, cfg = time.monotonic(), self.t, self.cfg
        if self.cancel.is_set():
            raise FlightAbort(E.CANCELLED, f"cancelled: {self._hold()}")
        if now > self.deadline:
            raise FlightAbort(E.TIMEOUT, f"the call's timeout passed: {self._hold()}")
        age = t.heartbeat_age(now)
        if age > cfg.heartbeat_timeout_s:
            self.link.set_setpoint(None)
            raise FlightAbort(E.ROBOT_LOST, f"no HEARTBEAT from system {self.link.system_id} for "
                                            f"{age:.1f} s: link lost (the autopilot's own "
                                            "failsafe decides what it does now)")
        if airborne and not t.armed:
            why = self.link.recent_text(self.t0)
            raise FlightAbort(E.DRIVER_ERROR, "the vehicle disarmed in flight"
                                              + (f" ({why})" if why else ""))
        current = self.ap.mode_name(t)
        if mode is not None and current != mode:
            self.link.set_setpoint(None)
            why = self.link.recent_text(self.t0)
            kind = "failsafe" if current in self.ap.failsafe_modes else "mode changed"
            raise FlightAbort(E.DRIVER_ERROR, f"{kind}: the vehicle switched to {current} while "
                                              f"flying in {mode}" + (f" ({why})" if why else ""))
        if airborne and t.battery is not None and t.battery < cfg.min_battery:
            self.link.set_setpoint(None)
            rtl = "RTL" if self.ap.name == "ardupilot" else "AUTO.RTL"
            self.link.command(mav.MAV_CMD_DO_SET_MODE, *self.ap.mode_params(rtl))
            raise FlightAbort(E.DRIVER_ERROR, f"battery at {t.battery:.0%}, below "
                                              f"{cfg.min_battery:.0%}: returning to launch")
