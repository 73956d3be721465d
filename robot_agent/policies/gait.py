"""Model-based locomotion for the legged dog: a trot with foot placement from body velocity.

`TrotGait.act(command, obs)` turns a velocity command (forward, lateral, yaw rate; body frame)
into the twelve joint targets of one control tick (50 Hz): diagonal leg pairs alternate, a
stance foot moves back under the body at the commanded velocity (yawing adds each hip's share),
a swing foot lifts and lands ahead by half a stride plus a Raibert correction for the velocity
error, and the stance legs lengthen or shorten against the trunk's roll and pitch. Feet are
placed by the leg inverse kinematics of protocol.sim (the robot known by its LegSpec). Nothing
is learned: it walks as built.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from protocol.sim import LegSpec, Observation, leg_ik

from .locomotion import CLOCK_PERIOD_S, body_frame

PERIOD_S = CLOCK_PERIOD_S  # one value: learned policies imitating this gait keep its clock
SWING_HEIGHT = 0.04
RAIBERT = 0.0  # s: swing target shift per m/s of velocity error
VEL_P, VEL_I, VEL_I_MAX = 0.0, 0.8, 0.6  # stance velocity correction (the trot's own drift)
ATTITUDE = 0.25  # m of leg length per radian of roll or pitch


class TrotGait:
    kind = "trot"

    def __init__(self, spec: LegSpec, dt: float) -> None:
        self.spec = spec
        self.dt = dt
        self.phase = 0.0
        self.depth = spec.stand_height - spec.foot_radius
        self.sides = [1.0 if y > 0 else -1.0 for _, y in spec.hips]
        self.offsets = (0.0, 0.5, 0.5, 0.0)  # FL+RR, then FR+RL
        self.integral = [0.0, 0.0]

    def reset(self) -> None:
        self.phase = 0.0
        self.integral = [0.0, 0.0]

    def act(self, command: Sequence[float], obs: Observation) -> list[float]:
        vel, _, roll, pitch = body_frame(obs)
        vx, vy, wz = self._corrected(command, vel)
        self.phase = (self.phase + self.dt / PERIOD_S) % 1.0
        stance_s = PERIOD_S / 2
        targets: list[float] = []
        for (hx, hy), side, off in zip(self.spec.hips, self.sides, self.offsets, strict=True):
            lvx, lvy = vx - wz * hy, vy + wz * hx
            step = (lvx * stance_s, lvy * stance_s)
            p = (self.phase + off) % 1.0
            # stance legs lean into the tilt (the sign and size that kept it up over seeds)
            level = ATTITUDE * (math.sin(roll) * hy - math.sin(pitch) * hx)
            if p < 0.5:
                s = p / 0.5
                x, y = (0.5 - s) * step[0], (0.5 - s) * step[1]
                z = -self.depth - level
            else:
                s = (p - 0.5) / 0.5
                blend = s * s * (3 - 2 * s)
                x = (-0.5 + blend) * step[0] + blend * RAIBERT * (vel[0] - vx)
                y = (-0.5 + blend) * step[1] + blend * RAIBERT * (vel[1] - vy)
                z = -self.depth + SWING_HEIGHT * math.sin(math.pi * s)
            targets += leg_ik((x, y + side * self.spec.abduct, z), side, self.spec)
        return targets

    def _corrected(self, command: Sequence[float], vel: Sequence[float]) -> list[float]:
        """The stance velocity that makes the trunk move at the command: the command plus
        proportional and integral terms on the measured velocity error."""
        out = list(command)
        for i in range(2):
            err = command[i] - vel[i]
            self.integral[i] = max(-VEL_I_MAX, min(VEL_I_MAX, self.integral[i]
                                                   + VEL_I * err * self.dt))
            out[i] = command[i] + VEL_P * err + self.integral[i]
        return out
