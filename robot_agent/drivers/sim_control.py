"""Controllers of the sim driver, pure math on observations: arm inverse kinematics and
trajectories, a holonomic base's velocity law and route, a quadrotor's position controller.

They know a robot only by its description (protocol.sim.RobotDescription), as a real driver
knows its robot by its URDF; nothing here touches the bus or the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from protocol.sim import ArmSpec, DroneSpec, LayoutFurniture

Vec = tuple[float, float, float]


def smooth(s: float) -> float:
    """Smoothstep on [0, 1]: zero velocity at both ends."""
    s = min(1.0, max(0.0, s))
    return s * s * (3 - 2 * s)


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def yaw_of(quat: Sequence[float]) -> float:
    w, x, y, z = quat[:4]
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def lerp(a: Sequence[float], b: Sequence[float], s: float) -> list[float]:
    return [x + (y - x) * s for x, y in zip(a, b, strict=True)]


# --- arm ------------------------------------------------------------------------------------
class Unreachable(Exception):
    """An arm target outside the workspace; the message says how far and why."""


@dataclass(frozen=True, slots=True)
class ArmFrame:
    origin: Vec  # the shoulder-yaw axis foot, world frame
    yaw: float


class ArmModel:
    """A yaw-pitch-pitch-pitch-roll arm holding its gripper vertical (pointing down)."""

    def __init__(self, spec: ArmSpec, on_base: bool) -> None:
        self.spec = spec
        self.on_base = on_base
        self.l0, self.l1, self.l2, self.l3 = spec.links

    @property
    def reach(self) -> float:
        return self.l1 + self.l2

    def frame(self, base: Sequence[float]) -> ArmFrame:
        """The arm's frame in the world given the observed base pose (x y z qw qx qy qz)."""
        if not self.on_base:
            return ArmFrame(self.spec.mount, self.spec.mount_yaw)
        yaw = yaw_of(base[3:7])
        mx, my, mz = self.spec.mount
        c, s = math.cos(yaw), math.sin(yaw)
        return ArmFrame((base[0] + c * mx - s * my, base[1] + s * mx + c * my, base[2] + mz),
                        yaw + self.spec.mount_yaw)

    def azimuth(self, target: Vec, frame: ArmFrame) -> float:
        """The shoulder-yaw angle (joint 1) facing a point."""
        dx, dy = target[0] - frame.origin[0], target[1] - frame.origin[1]
        return wrap(math.atan2(dy, dx) - frame.yaw)

    def ik(self, target: Vec, grasp_yaw: float, frame: ArmFrame,
           q1: float | None = None) -> list[float]:
        """Joint angles putting the tool centre at `target` with the fingers closing across
        `grasp_yaw + pi/2` (an object's short side); raises Unreachable. `q1` forces the
        shoulder yaw (a sweep keeps it continuous instead of jumping at +-pi)."""
        dx, dy, dz = (target[i] - frame.origin[i] for i in range(3))
        c, s = math.cos(-frame.yaw), math.sin(-frame.yaw)
        wx, wy, wz = c * dx - s * dy, s * dx + c * dy, dz + self.l3
        r, z = math.hypot(wx, wy), wz - self.l0
        if q1 is None:
            q1 = math.atan2(wy, wx)
        dist = math.hypot(r, z)
        cos_elbow = (r * r + z * z - self.l1 ** 2 - self.l2 ** 2) / (2 * self.l1 * self.l2)
        if cos_elbow > 1.0:
            raise Unreachable(f"{dist:.2f} m from the shoulder; the arm reaches {self.reach:.2f} m")
        if cos_elbow < -1.0:
            raise Unreachable(f"{dist:.2f} m from the shoulder: too close to the arm's base")
        q3 = -math.acos(cos_elbow)
        q2 = math.atan2(z, r) - math.atan2(self.l2 * math.sin(q3), self.l1 + self.l2 * math.cos(q3))
        q4 = -math.pi / 2 - q2 - q3
        q5 = _half_turn(frame.yaw + q1 - grasp_yaw)
        q = [q1, q2, q3, q4, q5]
        for i, (v, lo, hi) in enumerate(zip(q, self.spec.joint_lo, self.spec.joint_hi,
                                            strict=True)):
            if not lo - 1e-6 <= v <= hi + 1e-6:
                raise Unreachable(f"joint {i + 1} would need {v:.2f} rad, outside its range "
                                  f"[{lo:.2f}, {hi:.2f}]")
        return q

    def top_at(self, radius: float, frame: ArmFrame, slack: float = 0.97) -> float:
        """The highest tool-centre height (world z) the arm reaches pointing down at a radius."""
        span = (slack * self.reach) ** 2 - radius ** 2
        return frame.origin[2] + self.l0 - self.l3 + math.sqrt(max(0.0, span))

    def fk(self, q: Sequence[float], frame: ArmFrame) -> Vec:
        """Tool centre in the world for joint angles q (first five)."""
        q1, q2, q3, q4 = q[:4]
        a2, a3, a4 = q2, q2 + q3, q2 + q3 + q4
        r = self.l1 * math.cos(a2) + self.l2 * math.cos(a3) + self.l3 * math.cos(a4)
        z = self.l0 + self.l1 * math.sin(a2) + self.l2 * math.sin(a3) + self.l3 * math.sin(a4)
        yaw = frame.yaw + q1
        return (frame.origin[0] + r * math.cos(yaw), frame.origin[1] + r * math.sin(yaw),
                frame.origin[2] + z)


def _half_turn(a: float) -> float:
    """A roll angle modulo pi (a two-finger grasp is symmetric), in [-pi/2, pi/2)."""
    return (a + math.pi / 2) % math.pi - math.pi / 2


def joint_time(q0: Sequence[float], q1: Sequence[float], speed: float = 1.2) -> float:
    return max(0.5, max(abs(b - a) for a, b in zip(q0, q1, strict=False)) / speed)


def line_time(p0: Sequence[float], p1: Sequence[float], speed: float = 0.18) -> float:
    return max(0.35, math.dist(p0, p1) / speed)


# --- base -----------------------------------------------------------------------------------
@dataclass(slots=True)
class BaseLaw:
    """Go-to-point velocity law with speed and acceleration limits (cargo rides on a tray)."""

    max_speed: float
    max_accel: float = 1.2
    gain: float = 1.8
    yaw_gain: float = 2.0
    max_yaw_rate: float = 1.2
    vx: float = 0.0
    vy: float = 0.0

    def command(self, pos: Sequence[float], yaw: float, goal: Sequence[float], goal_yaw: float,
                dt: float, *, final: bool) -> list[float]:
        ex, ey = goal[0] - pos[0], goal[1] - pos[1]
        dist = math.hypot(ex, ey)
        # arrive without overshoot: speed that can still brake in the distance left
        cap = min(self.max_speed, math.sqrt(2 * self.max_accel * dist) if final else self.max_speed)
        speed = min(cap, self.gain * dist) if final else cap
        tx, ty = (ex / dist * speed, ey / dist * speed) if dist > 1e-6 else (0.0, 0.0)
        step = self.max_accel * dt
        dvx, dvy = tx - self.vx, ty - self.vy
        dv = math.hypot(dvx, dvy)
        if dv > step:
            dvx, dvy = dvx * step / dv, dvy * step / dv
        self.vx, self.vy = self.vx + dvx, self.vy + dvy
        wz = max(-self.max_yaw_rate, min(self.max_yaw_rate, self.yaw_gain * wrap(goal_yaw - yaw)))
        return [self.vx, self.vy, wz]


def route(start: Sequence[float], goal: Sequence[float], furniture: Sequence[LayoutFurniture],
          aisle_y: float, margin: float) -> list[tuple[float, float]]:
    """Waypoints from start to goal: straight if that crosses no furniture, else via the aisle."""
    if not any(_crosses(start, goal, f, margin) for f in furniture):
        return [(goal[0], goal[1])]
    return [(start[0], aisle_y), (goal[0], aisle_y), (goal[0], goal[1])]


def around(path: list[tuple[float, float]], start: Sequence[float],
           obstacles: Sequence[tuple[float, float, float]], clearance: float
           ) -> list[tuple[float, float]]:
    """The path with waypoints beside each obstacle (x, y, radius) a leg passes too close to:
    `clearance` plus its radius out from it, on the side the leg already passes. Obstacles at
    the start or the goal are left alone (the robot is there, or is sent onto it)."""
    out, a = [], (start[0], start[1])
    for b in path:
        for ox, oy, r in sorted(obstacles, key=lambda o: math.dist(a, o[:2])):
            keep = clearance + r
            if min(math.dist(a, (ox, oy)), math.dist(b, (ox, oy))) < keep:
                continue
            px, py = _closest(a, b, (ox, oy))
            d = math.hypot(px - ox, py - oy)
            if d >= keep:
                continue
            if d < 1e-6:  # straight through its centre: pass on the left of the leg
                ux, uy = -(b[1] - a[1]), b[0] - a[0]
                d = math.hypot(ux, uy) or 1.0
                px, py = ox + ux / d * 1e-3, oy + uy / d * 1e-3
                d = 1e-3
            # two points, before and after it: the base passes it side on, parallel to the leg
            nx, ny = (px - ox) / d * keep, (py - oy) / d * keep
            length = math.dist(a, b) or 1.0
            tx, ty = (b[0] - a[0]) / length * keep, (b[1] - a[1]) / length * keep
            out += [(ox + nx - tx, oy + ny - ty), (ox + nx + tx, oy + ny + ty)]
            a = out[-1]
        out.append(b)
        a = b
    return out


def _closest(a: Sequence[float], b: Sequence[float], p: Sequence[float]) -> tuple[float, float]:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = dx * dx + dy * dy or 1e-9
    t = max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / n))
    return a[0] + t * dx, a[1] + t * dy


def _crosses(a: Sequence[float], b: Sequence[float], f: LayoutFurniture, margin: float) -> bool:
    x0, x1 = f.center[0] - f.size[0] / 2 - margin, f.center[0] + f.size[0] / 2 + margin
    y0, y1 = f.center[1] - f.size[1] / 2 - margin, f.center[1] + f.size[1] / 2 + margin
    for k in range(41):  # sampling is plenty at these sizes
        s = k / 40
        x, y = a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s
        if x0 < x < x1 and y0 < y < y1:
            return True
    return False


def inside(xy: Sequence[float], f: LayoutFurniture, margin: float = 0.0) -> bool:
    return (abs(xy[0] - f.center[0]) < f.size[0] / 2 + margin
            and abs(xy[1] - f.center[1]) < f.size[1] / 2 + margin)


# --- drone ----------------------------------------------------------------------------------
G = 9.81


def _quat_mat(q: Sequence[float]) -> list[list[float]]:
    w, x, y, z = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def _cross(a: Sequence[float], b: Sequence[float]) -> list[float]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _unit(v: Sequence[float]) -> list[float]:
    n = math.sqrt(sum(x * x for x in v)) or 1.0
    return [x / n for x in v]


class DroneController:
    """Cascaded position/attitude control to four rotor thrusts (yaw held at zero)."""

    KP = (2.2, 2.2, 4.0)
    KD = (2.4, 2.4, 3.2)
    KI = (0.3, 0.3, 1.5)
    ATT_P, ATT_D = 40.0, 10.0
    # Commanded acceleration bounds per axis. Upwards it may ask a lot: the controller does not
    # know its payload, so the position and integral terms must be free to call for the thrust
    # a load needs; the rotors' own limit is what says no to an overload.
    ACC_LO = (-3.0, -3.0, -4.0)
    ACC_HI = (3.0, 3.0, 10.0)
    I_MAX = (2.0, 2.0, 6.0)

    def __init__(self, spec: DroneSpec) -> None:
        self.spec = spec
        a, k = spec.arm, spec.yaw_coef
        # rotors at (+a,+a), (-a,+a), (-a,-a), (+a,-a); spins +,-,+,-
        # rows: thrust, roll torque (sum y f), pitch torque (-sum x f), yaw torque
        self._mix = [[0.25, 0.25 / a, -0.25 / a, 0.25 / k],
                     [0.25, 0.25 / a, 0.25 / a, -0.25 / k],
                     [0.25, -0.25 / a, 0.25 / a, 0.25 / k],
                     [0.25, -0.25 / a, -0.25 / a, -0.25 / k]]
        self.integral = [0.0, 0.0, 0.0]

    def command(self, base: Sequence[float], vel: Sequence[float], goal: Sequence[float],
                dt: float, goal_vel: Sequence[float] = (0.0, 0.0, 0.0)) -> list[float]:
        pos, quat = base[:3], base[3:7]
        lin, ang = vel[:3], vel[3:6]
        acc = []
        near = math.hypot(goal[0] - pos[0], goal[1] - pos[1]) < 0.3
        for i in range(3):
            e = goal[i] - pos[i]
            if i == 2 or near:  # no horizontal wind-up while it travels: it would overshoot
                self.integral[i] = max(-self.I_MAX[i], min(self.I_MAX[i],
                                                           self.integral[i] + e * dt))
            a = self.KP[i] * e + self.KD[i] * (goal_vel[i] - lin[i]) + self.KI[i] * self.integral[i]
            acc.append(max(self.ACC_LO[i], min(self.ACC_HI[i], a)))
        acc[2] += G
        rot = _quat_mat(quat)
        zb = _unit(acc)
        yb = _unit(_cross(zb, [1.0, 0.0, 0.0]))
        xb = _cross(yb, zb)
        rd = [[xb[i], yb[i], zb[i]] for i in range(3)]
        # e_R = 1/2 vee(Rd^T R - R^T Rd)
        m = [[sum(rd[k][i] * rot[k][j] - rot[k][i] * rd[k][j] for k in range(3))
              for j in range(3)] for i in range(3)]
        e_r = [0.5 * m[2][1], 0.5 * m[0][2], 0.5 * m[1][0]]
        thrust = self.spec.mass * sum(acc[i] * rot[i][2] for i in range(3))
        inertia = self.spec.inertia
        torque = [inertia[i] * (-self.ATT_P * e_r[i] - self.ATT_D * ang[i]) for i in range(3)]
        wrench = [thrust, *torque]
        top = self.spec.max_thrust
        return [max(0.0, min(top, sum(row[j] * wrench[j] for j in range(4))))
                for row in self._mix]
