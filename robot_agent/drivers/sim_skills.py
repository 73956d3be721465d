"""The physical skills of the sim driver, run as controllers on the observation stream.

Every skill reads what it needs from observations (object poses, contacts, joint angles),
commands the robot tick by tick, and judges its own success from what the physics did: an
object really rose with the gripper, really rests where it was put, the tool really slid over
the spill. Failures carry the reason and the measurement behind it.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from protocol import names as N
from protocol.messages import SkillErrorCode as E
from protocol.sim import Layout, LayoutPosition, Observation, RobotDescription, stand_point

from ..driver import SkillOutcome
from .sim_control import (
    ArmModel,
    BaseLaw,
    DroneController,
    Unreachable,
    inside,
    joint_time,
    lerp,
    line_time,
    route,
    smooth,
    yaw_of,
)
from .sim_link import Lockstep, SkillAbort

OPEN, CLOSED = 1.0, 0.0
LIFT = 0.15
ABOVE = 0.12
SAFE_ABOVE_MOUNT = 0.25  # transit height over the arm's own mount
RUB_NEEDED = 0.2  # metres of tool sliding over the object
TWIST_NEEDED = 1.0  # radians the object turns in the grip
PRESS_NEEDED = 4.0  # newtons
RUB_SKILLS = ("wipe", "polish", "foldsheet", "unwrap")
TWIST_SKILLS = ("unlock", "unscrew", "open")
PRESS_SKILLS = ("press",)
OBJECT_SKILLS = RUB_SKILLS + TWIST_SKILLS + PRESS_SKILLS


def fail(code: E, message: str) -> SkillAbort:
    return SkillAbort(code, message)


class SimSkills:
    """Skill routines for one robot; `session()` opens the lockstep around each."""

    def __init__(self, desc: RobotDescription, layout: Layout,
                 session: Callable[[], Lockstep], position: str) -> None:
        self.desc = desc
        self.layout = layout
        self.session = session
        self.position = position
        self.holding: str | None = None
        self.arm = ArmModel(desc.arm, on_base=desc.base is not None) if desc.arm else None
        self.arm_cmd: list[float] | None = None
        self.grasp_dz = 0.0
        self.probe = None  # set by the driver: position, ignore -> ProbeReply

    # --- arm motion primitives -----------------------------------------------------------------
    def _fingers(self, grip: float) -> list[float]:
        return [self.desc.arm.finger_open * grip] * 2

    def _send_arm(self, ls: Lockstep, q5: list[float], grip: float) -> Observation:
        self.arm_cmd = [*q5, *self._fingers(grip)]
        return ls.step(arm=self.arm_cmd)

    def _joint_move(self, ls: Lockstep, target: list[float], grip: float) -> None:
        start = list(self.arm_cmd[:5]) if self.arm_cmd else list(ls.obs.q[:5])
        n = max(1, round(joint_time(start, target) / self.desc.control_dt))
        for k in range(1, n + 1):
            self._send_arm(ls, lerp(start, target, smooth(k / n)), grip)

    def _line(self, ls: Lockstep, p0, p1, grasp_yaw: float, grip: float,
              q5: float | None = None, speed: float = 0.18) -> None:
        n = max(1, round(line_time(p0, p1, speed) / self.desc.control_dt))
        for k in range(1, n + 1):
            q = self._ik(lerp(p0, p1, smooth(k / n)), grasp_yaw, ls.obs)
            if q5 is not None:
                q[4] = q5
            self._send_arm(ls, q, grip)

    def _arm_transit(self, ls: Lockstep, target, grasp_yaw: float, grip: float,
                 keep_roll: bool = False) -> None:
        """Up to a safe height, around the shoulder at that height, down onto `target`: the
        hand and what it holds stay clear of what lies on the furniture and the trays."""
        frame = self.arm.frame(ls.obs.base)
        here = self._tcp(ls.obs)
        o = frame.origin
        ceiling = min(self.arm.top_at(math.hypot(p[0] - o[0], p[1] - o[1]), frame)
                      for p in (here, target))
        safe = max(target[2], min(o[2] + SAFE_ABOVE_MOUNT, ceiling))
        q_now = list(self.arm_cmd[:5]) if self.arm_cmd else list(ls.obs.q[:5])
        goal_roll = q_now[4] if keep_roll else self._ik(target, grasp_yaw, ls.obs)[4]
        start_roll = q_now[4]
        up = (here[0], here[1], safe)
        if abs(sum(q_now[1:4]) + math.pi / 2) > 0.05:  # not pointing down yet: unfold first
            self._joint_move(ls, [*self._ik(up, 0.0, ls.obs)[:4], start_roll], grip)
        else:
            self._line(ls, here, up, 0.0, grip, q5=start_roll)
        # sweep joint 1 from where it is to where the target needs it, never across +-pi
        b0, b1 = self.arm.azimuth(up, frame), self.arm.azimuth(target, frame)
        if abs(b0 - q_now[0]) > math.pi:  # the measured joint sits across the seam
            b0 = q_now[0]
        r0, r1 = (math.hypot(p[0] - o[0], p[1] - o[1]) for p in (up, target))
        n = max(1, round(max(abs(b1 - b0) / 1.0, abs(r1 - r0) / 0.25, 0.4) / self.desc.control_dt))
        for k in range(1, n + 1):
            s = smooth(k / n)
            b, r = b0 + (b1 - b0) * s, r0 + (r1 - r0) * s
            a = b + frame.yaw
            p = (o[0] + r * math.cos(a), o[1] + r * math.sin(a), safe)
            q = self._ik(p, 0.0, ls.obs, q1=b)
            q[4] = start_roll + (goal_roll - start_roll) * s
            self._send_arm(ls, q, grip)
        self._line(ls, (target[0], target[1], safe), target, 0.0, grip, q5=goal_roll)

    def _hold(self, ls: Lockstep, seconds: float, grip: float | None = None) -> None:
        if grip is not None and self.arm_cmd is not None:
            self.arm_cmd = [*self.arm_cmd[:5], *self._fingers(grip)]
        for _ in range(max(1, round(seconds / self.desc.control_dt))):
            ls.step(arm=self.arm_cmd) if self.arm_cmd is not None else ls.step()

    def _ik(self, p, grasp_yaw: float, obs: Observation, q1: float | None = None) -> list[float]:
        try:
            return self.arm.ik(tuple(p), grasp_yaw, self.arm.frame(obs.base), q1)
        except Unreachable as exc:
            raise fail(E.UNREACHABLE, f"({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) is {exc}") from None

    def _tcp(self, obs: Observation):
        return self.arm.fk(obs.q, self.arm.frame(obs.base))

    def _retreat(self, ls: Lockstep, grip: float) -> None:
        here = self._tcp(ls.obs)
        up = (here[0], here[1], here[2] + ABOVE)
        try:
            self._line(ls, here, up, 0.0, grip, q5=self.arm_cmd[4])
        except SkillAbort:
            self._hold(ls, 0.3, grip)

    def _need_arm(self, skill: str) -> None:
        if self.arm is None:
            raise fail(E.UNKNOWN_SKILL, f"{self.desc.robot} has no arm to {skill} with")

    def _object(self, obs: Observation, name: str) -> list[float]:
        o = obs.objects.get(name)
        if o is None:
            raise fail(E.BAD_ARGS, f"there is no object {name} in this world")
        return o

    # --- pick and place ------------------------------------------------------------------------
    def pick(self, obj: str) -> SkillOutcome:
        self._need_arm("pick")
        if self.holding:
            raise fail(E.PRECONDITION, f"{self.desc.robot} already holds {self.holding}")
        with self.session() as ls:
            x, y, z, yaw, hh, hw = self._object(ls.obs, obj)
            if hw * 2 > 2 * self.desc.arm.finger_open - 0.01:
                raise fail(E.GRASP_FAILED, f"{obj} is {hw * 200:.0f} cm wide; the gripper "
                                           f"opens {self.desc.arm.finger_open * 200:.0f} cm")
            gz = _grasp_z(z, hh)
            above, at, lift = (x, y, gz + ABOVE), (x, y, gz), (x, y, gz + LIFT)
            for p in (above, at, lift):
                self._reach(p, yaw, ls.obs, obj)
            self._arm_transit(ls, above, yaw, OPEN)
            x, y, z, yaw = ls.obs.objects[obj][:4]  # it may have moved meanwhile: look again
            gz = _grasp_z(z, hh)
            at, lift = (x, y, gz), (x, y, gz + LIFT)
            self._line(ls, self._tcp(ls.obs), (x, y, gz + ABOVE), yaw, OPEN)
            self._line(ls, (x, y, gz + ABOVE), at, yaw, OPEN)
            self._hold(ls, 0.6, CLOSED)
            if not self._gripped(ls.obs, obj):
                self._release(ls)
                raise fail(E.GRASP_FAILED, f"the fingers closed without {obj} between them "
                                           f"(it is at {_xyz(ls.obs.objects[obj])})")
            z0 = ls.obs.objects[obj][2]
            self._line(ls, at, lift, yaw, CLOSED, q5=self.arm_cmd[4])
            self._hold(ls, 0.3)
            rise = ls.obs.objects[obj][2] - z0
            if rise < 0.6 * LIFT:
                saturated = self._saturated(ls.obs)
                self._release(ls)
                why = "its joints saturated" if saturated else "it slipped from the grip"
                raise fail(E.TOO_HEAVY, f"{obj} rose {rise * 100:.1f} of {LIFT * 100:.0f} cm: "
                                        f"too heavy for {self.desc.robot} ({why})")
            self.holding = obj
            self.grasp_dz = self._tcp(ls.obs)[2] - ls.obs.objects[obj][2]
            return SkillOutcome.success(f"picked {obj}: lifted {rise * 100:.1f} cm",
                                        lift_m=rise, sim_s=ls.elapsed)

    def _reach(self, p, yaw: float, obs: Observation, what: str) -> None:
        try:
            self._ik(p, yaw, obs)
        except SkillAbort as exc:
            raise fail(E.UNREACHABLE, f"{self.desc.robot} cannot reach {what}: {exc}") from None

    def _gripped(self, obs: Observation, obj: str) -> bool:
        t = obs.touching
        return obj in t.get("finger_l", []) and obj in t.get("finger_r", [])

    def _saturated(self, obs: Observation) -> bool:
        torque = self.desc.arm.torque
        start = self.desc.actuators.index("j1")
        return any(abs(f) > 0.97 * lim for f, lim in zip(obs.effort[start:start + 5], torque,
                                                        strict=False))

    def _release(self, ls: Lockstep) -> None:
        self._hold(ls, 0.4, OPEN)
        self._retreat(ls, OPEN)

    def place(self, position: str) -> SkillOutcome:
        self._need_arm("place")
        if not self.holding:
            raise fail(E.PRECONDITION, f"{self.desc.robot} holds nothing to place")
        obj = self.holding
        spot = self.probe(position, obj)
        with self.session() as ls:
            if not self._gripped(ls.obs, obj):
                self.holding = None
                raise fail(E.GRASP_FAILED, f"{obj} is no longer in the gripper")
            hh = ls.obs.objects[obj][4]
            x, y, z = spot.xyz
            tz = z + hh + 0.006 + self.grasp_dz
            above, at = (x, y, tz + ABOVE), (x, y, tz)
            q5 = self.arm_cmd[4]
            for p in (above, at):
                self._reach(p, 0.0, ls.obs, position)
            self._arm_transit(ls, above, 0.0, CLOSED, keep_roll=True)
            self._line(ls, above, at, 0.0, CLOSED, q5=q5, speed=0.12)
            self._hold(ls, 0.5, OPEN)
            self.holding = None
            self._retreat(ls, OPEN)
            self._hold(ls, 0.3)
            ox, oy, oz = ls.obs.objects[obj][:3]
            err = math.hypot(ox - x, oy - y)
            drop = z - (oz - hh)  # how far below the probed surface its bottom came to rest
            give = 0.07 if spot.occupant else 0.03  # a carrier's tray may sink under a load
            if err > 0.06 or not -0.03 < drop < give:
                raise fail(E.GRASP_FAILED, f"{obj} did not come to rest at {position}: it is at "
                                           f"{_xyz(ls.obs.objects[obj])}, {err * 100:.0f} cm off")
            on = f" on {spot.occupant}'s tray" if spot.occupant else ""
            if spot.occupant and drop > 0.015:
                on += f", which sank {drop * 100:.0f} cm under it"
            return SkillOutcome.success(f"placed {obj} at {position}{on}", error_m=err,
                                        sim_s=ls.elapsed)

    # --- locomotion ----------------------------------------------------------------------------
    def moveto(self, cargo: str, position: str) -> SkillOutcome:
        pos = self.layout.position(position)
        if pos is None:
            raise fail(E.BAD_ARGS, f"{position} is not a position of site {self.layout.site}")
        if self.desc.drone is not None:
            return self._fly(cargo, pos)
        if self.desc.base is None:
            raise fail(E.UNKNOWN_SKILL, f"{self.desc.robot} is stationary")
        gx, gy, gyaw = stand_point(self.desc, pos)
        margin = self.desc.base.half_width + 0.05
        for f in self.layout.furniture:
            if inside((gx, gy), f, margin):
                raise fail(E.UNREACHABLE, f"{position} needs {self.desc.robot} to stand "
                                          f"inside {f.workspace}'s {f.kind}")
        with self.session() as ls:
            self._check_cargo(ls.obs, cargo)
            start = ls.obs.base[:2]
            path = route(start, (gx, gy), self.layout.furniture, self.layout.aisle_y,
                         self.desc.base.half_length + 0.1)
            law = BaseLaw(self.desc.base.max_speed * 0.8)
            for i, wp in enumerate(path):
                self._drive(ls, law, wp, gyaw, final=i == len(path) - 1, position=position)
            err = math.hypot(ls.obs.base[0] - gx, ls.obs.base[1] - gy)
            self._check_cargo(ls.obs, cargo, arrived=True)
            self.position = position
            return SkillOutcome.success(f"at {position}", error_m=err, sim_s=ls.elapsed)

    def _drive(self, ls: Lockstep, law: BaseLaw, goal, yaw: float, *, final: bool,
               position: str) -> None:
        dt = self.desc.control_dt
        best, since = math.inf, ls.obs.t
        tol = 0.03 if final else 0.12
        while True:
            pos, heading = ls.obs.base[:2], yaw_of(ls.obs.base[3:7])
            dist = math.hypot(goal[0] - pos[0], goal[1] - pos[1])
            speed = math.hypot(*ls.obs.base_vel[:2])
            if dist < tol and (not final or (speed < 0.03 and abs(_wrap(yaw - heading)) < 0.05)):
                break
            if ls.obs.bumped:
                law.vx = law.vy = 0.0
                ls.step(base_vel=[0.0, 0.0, 0.0])
                raise fail(E.UNREACHABLE, f"{self.desc.robot} is blocked by "
                                          f"{', '.join(ls.obs.bumped)} at ({pos[0]:.2f}, "
                                          f"{pos[1]:.2f}), {dist:.2f} m short of {position}")
            if dist < best - 0.02:
                best, since = dist, ls.obs.t
            elif ls.obs.t - since > 3.0:
                law.vx = law.vy = 0.0
                ls.step(base_vel=[0.0, 0.0, 0.0])
                raise fail(E.UNREACHABLE, f"{self.desc.robot} is blocked at "
                                          f"({pos[0]:.2f}, {pos[1]:.2f}), {dist:.2f} m short of "
                                          f"{position}")
            ls.step(base_vel=law.command(pos, heading, goal, yaw, dt, final=final))
        if final:
            ls.step(base_vel=[0.0, 0.0, 0.0])

    def _check_cargo(self, obs: Observation, cargo: str, arrived: bool = False) -> None:
        if cargo == N.NONE:
            return
        o = self._object(obs, cargo)
        aboard = cargo in obs.touching.get("tray", []) or self._gripped(obs, cargo)
        if not aboard:
            dist = math.dist(o[:2], obs.base[:2])
            what = "fell off during the move" if arrived else "is not aboard"
            code = E.GRASP_FAILED if arrived else E.PRECONDITION
            raise fail(code, f"{cargo} {what} {self.desc.robot}: it is at {_xyz(o)}, "
                             f"{dist:.2f} m from its centre")
        base = self.desc.base
        if base is not None and obs.tray is not None and obs.tray < -0.6 * base.tray_stroke:
            raise fail(E.TOO_HEAVY, f"{self.desc.robot}'s tray sank {-obs.tray * 100:.1f} cm "
                                    f"under {cargo}: too heavy for its lift")

    # --- flight --------------------------------------------------------------------------------
    def _fly(self, cargo: str, pos: LayoutPosition) -> SkillOutcome:
        spec = self.desc.drone
        land_z = pos.xyz[2] + spec.foot_z
        with self.session() as ls:
            self._check_cargo(ls.obs, cargo)
            ctl = DroneController(spec)
            x0, y0, z0 = ls.obs.base[:3]
            cruise = max(1.2, land_z + 0.7, z0 + 0.5)
            self._climb(ls, ctl, (x0, y0, cruise), z0)
            self._transit(ls, ctl, (x0, y0), pos.xyz[:2], cruise)
            self._descend(ls, ctl, pos.xyz[:2], cruise, land_z)
            err = math.hypot(ls.obs.base[0] - pos.xyz[0], ls.obs.base[1] - pos.xyz[1])
            self._check_cargo(ls.obs, cargo, arrived=True)
            if err > 0.12:
                raise fail(E.UNREACHABLE, f"landed {err:.2f} m from {pos.name}")
            self.position = pos.name
            return SkillOutcome.success(f"landed at {pos.name}", error_m=err, sim_s=ls.elapsed)

    def _fly_to(self, ls: Lockstep, ctl: DroneController, goal, vel=(0.0, 0.0, 0.0)) -> None:
        ls.step(rotors=ctl.command(ls.obs.base, ls.obs.base_vel, goal, self.desc.control_dt, vel))

    def _climb(self, ls: Lockstep, ctl: DroneController, goal, z0: float) -> None:
        t0 = ls.obs.t
        while abs(ls.obs.base[2] - goal[2]) > 0.08:
            if ls.obs.t - t0 > 3.0 and ls.obs.base[2] - z0 < 0.15:
                self._motors_off(ls)
                raise fail(E.TOO_HEAVY, f"{self.desc.robot} rose {100 * (ls.obs.base[2] - z0):.0f}"
                                        f" cm in 3 s at full thrust: too heavy to fly")
            if ls.obs.t - t0 > 12.0:
                raise fail(E.TIMEOUT, "the climb did not settle")
            self._fly_to(ls, ctl, goal)

    def _transit(self, ls: Lockstep, ctl: DroneController, a, b, z: float) -> None:
        dist = math.dist(a, b)
        n = max(1, round(dist / 0.8 / self.desc.control_dt))
        v = ((b[0] - a[0]) / (n * self.desc.control_dt), (b[1] - a[1]) / (n * self.desc.control_dt))
        for k in range(1, n + 1):
            self._fly_to(ls, ctl, (*lerp(a, b, k / n), z), (v[0], v[1], 0.0))
        t0 = ls.obs.t
        while math.dist(ls.obs.base[:2], b) > 0.05 or math.hypot(*ls.obs.base_vel[:3]) > 0.1:
            if ls.obs.t - t0 > 8.0:
                raise fail(E.TIMEOUT, f"could not settle over the target "
                                      f"({math.dist(ls.obs.base[:2], b):.2f} m off)")
            self._fly_to(ls, ctl, (*b, z))

    def _descend(self, ls: Lockstep, ctl: DroneController, xy, z_from: float, z_to: float) -> None:
        n = max(1, round((z_from - z_to) / 0.4 / self.desc.control_dt))
        for k in range(1, n + 1):
            self._fly_to(ls, ctl, (*xy, z_from + (z_to - z_from) * k / n), (0.0, 0.0, -0.4))
        t0 = ls.obs.t
        while ls.obs.t - t0 < 4.0:
            if ls.obs.base[2] < z_to + 0.02 and abs(ls.obs.base_vel[2]) < 0.05:
                break
            self._fly_to(ls, ctl, (*xy, z_to - 0.03))
        self._motors_off(ls, ctl)

    def _motors_off(self, ls: Lockstep, ctl: DroneController | None = None) -> None:
        last = list(ls.obs.effort[:4])
        n = round(0.4 / self.desc.control_dt)
        for k in range(n):
            ls.step(rotors=[f * (1 - (k + 1) / n) for f in last])
        for _ in range(round(0.3 / self.desc.control_dt)):
            ls.step(rotors=[0.0] * 4)

    # --- object skills -------------------------------------------------------------------------
    def object_skill(self, skill: str, obj: str) -> SkillOutcome:
        self._need_arm(skill)
        with self.session() as ls:
            o = self._object(ls.obs, obj)
            before = list(ls.obs.contact.get(obj, [0.0, 0.0, 0.0]))
            if skill in RUB_SKILLS:
                return self._rub(ls, skill, obj, o, before)
            if skill in TWIST_SKILLS:
                return self._twist(ls, skill, obj, o, before)
            return self._press(ls, obj, o)

    def _tool_offset(self, ls: Lockstep) -> float:
        """How far below the tool centre the wiping surface is (a held object or fingertips)."""
        if self.holding and self._gripped(ls.obs, self.holding):
            held = ls.obs.objects[self.holding]
            return self.grasp_dz + held[4]
        return 0.025

    def _rub(self, ls: Lockstep, skill: str, obj: str, o: list[float], before) -> SkillOutcome:
        x, y, z, yaw, hh, hw = o
        grip = CLOSED
        q5 = None
        tz = z + hh + self._tool_offset(ls) - 0.004  # press lightly into it
        amp = max(0.03, min(0.08, hw * 0.8 if hw > 0.03 else 0.05))
        above = (x, y, tz + ABOVE)
        self._reach(above, 0.0, ls.obs, obj)
        self._reach((x, y, tz), 0.0, ls.obs, obj)
        self._arm_transit(ls, above, 0.0, grip, keep_roll=True)
        q5 = self.arm_cmd[4]
        self._line(ls, above, (x, y, tz), 0.0, CLOSED, q5=q5, speed=0.12)
        here = (x, y, tz)
        for _k in range(3):  # three strokes across it and back
            for sx, sy in ((amp, 0.0), (-amp, 0.0), (0.0, amp), (0.0, -amp)):
                nxt = (x + sx, y + sy, tz)
                self._line(ls, here, nxt, 0.0, CLOSED, q5=q5, speed=0.25)
                here = nxt
        self._line(ls, here, (x, y, tz), 0.0, CLOSED, q5=q5, speed=0.25)
        self._retreat(ls, CLOSED)
        rub = ls.obs.contact.get(obj, [0.0, 0.0, 0.0])[0] - before[0]
        if rub < RUB_NEEDED:
            raise fail(E.PRECONDITION, f"the tool slid only {rub:.2f} m over {obj} (needs "
                                       f"{RUB_NEEDED:.2f} m): it could not touch it properly")
        with_what = f" with {self.holding}" if self.holding else ""
        return SkillOutcome.success(f"{skill}: rubbed {obj}{with_what} over {rub:.2f} m",
                                    rub_m=rub, sim_s=ls.elapsed)

    def _twist(self, ls: Lockstep, skill: str, obj: str, o: list[float], before) -> SkillOutcome:
        if self.holding and self.holding != obj:
            raise fail(E.PRECONDITION, f"{self.desc.robot} holds {self.holding}; it needs a "
                                       f"free gripper to {skill} {obj}")
        x, y, z, yaw, hh, hw = o
        gz = _grasp_z(z, hh)
        above, at = (x, y, gz + ABOVE), (x, y, gz)
        for p in (above, at):
            self._reach(p, yaw, ls.obs, obj)
        self._arm_transit(ls, above, yaw, OPEN)
        self._line(ls, above, at, yaw, OPEN)
        self._hold(ls, 0.5, CLOSED)
        q = list(self.arm_cmd[:5])
        turn = 1.5 if q[4] < 0 else -1.5
        n = round(1.2 / self.desc.control_dt)
        for k in range(1, n + 1):
            self._send_arm(ls, [*q[:4], q[4] + turn * smooth(k / n)], CLOSED)
        self._release(ls)
        twist = ls.obs.contact.get(obj, [0.0, 0.0, 0.0])[1] - before[1]
        moved = math.dist(ls.obs.objects[obj][:2], (x, y))
        if twist < TWIST_NEEDED:
            raise fail(E.GRASP_FAILED, f"{obj} turned {math.degrees(twist):.0f} degrees in the "
                                       f"grip (needs {math.degrees(TWIST_NEEDED):.0f})")
        return SkillOutcome.success(f"{skill}: turned {obj} {math.degrees(twist):.0f} degrees",
                                    twist_rad=twist, moved_m=moved, sim_s=ls.elapsed)

    def _press(self, ls: Lockstep, obj: str, o: list[float]) -> SkillOutcome:
        x, y, z, yaw, hh, hw = o
        top = z + hh + 0.025
        above = (x, y, top + ABOVE)
        self._reach(above, 0.0, ls.obs, obj)
        self._reach((x, y, top - 0.02), 0.0, ls.obs, obj)
        self._arm_transit(ls, above, 0.0, CLOSED)
        self._line(ls, above, (x, y, top), 0.0, CLOSED, speed=0.12)
        peak = 0.0
        n = round(0.8 / self.desc.control_dt)
        for k in range(1, n + 1):
            self._send_arm(ls, self._ik((x, y, top - 0.02 * k / n), 0.0, ls.obs), CLOSED)
            peak = max(peak, ls.obs.contact.get(obj, [0.0, 0.0, 0.0])[2])
        self._retreat(ls, CLOSED)
        if peak < PRESS_NEEDED:
            raise fail(E.PRECONDITION, f"pressed {obj} with {peak:.1f} N (needs "
                                       f"{PRESS_NEEDED:.0f} N)")
        return SkillOutcome.success(f"pressed {obj} with {peak:.1f} N", press_n=peak,
                                    sim_s=ls.elapsed)


def _grasp_z(z: float, hh: float) -> float:
    """Tool-centre height for a grasp: the fingertips (2.5 cm below it) 1 cm above the object's
    bottom, so a held object juts out below them (it can wipe); never into the surface."""
    return z - hh + max(0.028, min(0.035, hh + 0.0175))


def _xyz(o) -> str:
    return f"({o[0]:.2f}, {o[1]:.2f}, {o[2]:.2f})"


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi
