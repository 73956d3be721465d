"""How a ground base turns the route law's velocity into actuator commands, by its drive, and
how it notices that the physics did not follow (a fall, a slip, a stall).

- planar (the human walker): the velocity itself (its joints are pushed).
- legs (the dog): a locomotion policy at the control rate, the trot gait controller or a learned
  policy (TorchScript/ONNX) named in the robot file; the command is turned to face the way it
  goes (a trot strafes poorly), so mostly forward speed and yaw rate.
- wheels (car, carwitharm, forklift): differential drive to wheel speeds; wheels cannot strafe.

`Drive.watch(obs)` raises the cause as a skill failure: FELL (the trunk tilted over or sank to
the floor), SLIPPED (the wheels turn much faster than the chassis moves), STALLED (the wheels at
their torque limit and the chassis still).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from protocol.messages import SkillErrorCode as E
from protocol.sim import Observation, RobotDescription

from ..policies.locomotion import DiffDrive, LearnedLegs, projected_gravity, world_to_body
from .sim_arm import fail, wrap
from .sim_control import yaw_of

TURN_GAIN = 1.5
FALL_TILT_COS = 0.6  # projected gravity's down component below this: tilted past ~53 degrees
SLIP_MPS = 0.25
STALL_S = 1.5
SLIP_S = 1.0
# a wheeled base backs out when its next point is behind and this near (leaving furniture: a
# turn on the spot would sweep its corners into it); a dog turns within its footprint
BACK_M = {"wheels": 0.8}


@dataclass(frozen=True, slots=True)
class Tolerance:
    final_m: float
    yaw: float
    speed: float
    stuck_s: float


TOLERANCES = {"planar": Tolerance(0.03, 0.05, 0.03, 3.0),
              "legs": Tolerance(0.08, 0.2, 0.2, 6.0),
              "wheels": Tolerance(0.05, 0.1, 0.05, 4.0)}


class Drive:
    def __init__(self, desc: RobotDescription, locomotion: str | None = None) -> None:
        self.desc = desc
        self.base = desc.base
        self.kind = self.base.drive
        self.tol = TOLERANCES[self.kind]
        self.policy = None
        if self.kind == "legs":
            if locomotion:
                self.policy = LearnedLegs(locomotion, self.base.legs, desc.control_dt)
            else:
                from ..policies.gait import TrotGait

                self.policy = TrotGait(self.base.legs, desc.control_dt)
        elif self.kind == "wheels":
            self.policy = DiffDrive(self.base.wheels)
        self._slip_since: float | None = None
        self._stall_since: float | None = None
        self.falls = 0

    def reset(self) -> None:
        if self.policy is not None:
            self.policy.reset()
        self._slip_since = self._stall_since = None

    def controls(self, obs: Observation, vel: list[float], dist: float, final: bool) -> dict:
        """Actuator commands for the route law's world-frame velocity (vx, vy, yaw rate)."""
        if self.kind == "planar":
            return {"base_vel": vel}
        fwd, lat = world_to_body(obs, vel[0], vel[1])
        top = self.base.max_yaw_rate
        wz = max(-top, min(top, vel[2]))
        speed = math.hypot(fwd, lat)
        if final and dist < 1.5 * self.tol.final_m:
            lat = 0.0  # there: turn to the goal's heading on the spot
        elif speed > 0.01:  # face the way it goes (backing up the last bit), slow while turning
            err = math.atan2(lat, fwd)
            back = dist < BACK_M.get(self.kind, 0.3) and abs(err) > math.pi / 2
            if back:
                err = wrap(err - math.pi)
            wz = max(-top, min(top, TURN_GAIN * err))
            fwd = speed * max(0.0, math.cos(err)) ** 4 * (-1.0 if back else 1.0)
            lat = 0.0
        if self.kind == "wheels":
            return {"wheels": self.policy.act([fwd, 0.0, wz], obs)}
        return {"legs": self.policy.act([fwd, lat, wz], obs)}

    def stop(self) -> dict:
        if self.kind == "planar":
            return {"base_vel": [0.0, 0.0, 0.0]}
        if self.kind == "wheels":
            return {"wheels": [0.0] * len(self.base.wheels.joints)}
        return {"legs": list(self.base.legs.stand)}

    def watch(self, obs: Observation) -> None:
        if self.kind == "legs":
            self._watch_fall(obs)
        elif self.kind == "wheels":
            self._watch_wheels(obs)

    def _watch_fall(self, obs: Observation) -> None:
        down = -projected_gravity(obs)[2]
        low = obs.base[2] < 0.55 * self.base.legs.stand_height
        if down < FALL_TILT_COS or low:
            self.falls += 1
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, down))))
            raise fail(E.FELL, f"{self.desc.robot} fell at ({obs.base[0]:.2f}, {obs.base[1]:.2f})"
                               f": its trunk tilted {tilt:.0f} degrees, {obs.base[2]:.2f} m above "
                               f"the floor")

    def _watch_wheels(self, obs: Observation) -> None:
        spec = self.base.wheels
        if not obs.wheels_qd:
            return
        surface = spec.radius * sum(abs(w) for w in obs.wheels_qd) / len(obs.wheels_qd)
        fwd, _ = world_to_body(obs, obs.base_vel[0], obs.base_vel[1])
        moving = math.hypot(fwd, spec.track / 2 * obs.base_vel[5])
        self._slip_since = _since(self._slip_since, obs.t, surface - moving > SLIP_MPS)
        if self._slip_since is not None and obs.t - self._slip_since > SLIP_S:
            raise fail(E.SLIPPED, f"{self.desc.robot}'s wheels slip: their rims run at "
                                  f"{surface:.2f} m/s, the chassis at {moving:.2f} m/s")
        n = len(spec.joints)
        saturated = any(abs(f) > 0.95 * spec.max_torque for f in obs.effort[:n])
        self._stall_since = _since(self._stall_since, obs.t, saturated and moving < 0.02)
        if self._stall_since is not None and obs.t - self._stall_since > STALL_S:
            against = obs.touching.get("body", [])  # an object on the floor in its way
            why = f"stuck against {', '.join(against)}" if against else "too heavy or stuck"
            raise fail(E.STALLED, f"{self.desc.robot}'s wheels are at their torque limit and it "
                                  f"does not move: {why}")

    def arrived(self, obs: Observation, goal, goal_yaw: float, final: bool) -> bool:
        dist = math.hypot(goal[0] - obs.base[0], goal[1] - obs.base[1])
        if not final:
            return dist < 0.2
        speed = math.hypot(*obs.base_vel[:2])
        return (dist < self.tol.final_m and speed < self.tol.speed
                and abs(wrap(goal_yaw - yaw_of(obs.base[3:7]))) < self.tol.yaw)


def _since(t0: float | None, now: float, condition: bool) -> float | None:
    if not condition:
        return None
    return now if t0 is None else t0
