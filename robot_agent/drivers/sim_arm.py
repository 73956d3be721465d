"""Arm skills of the sim driver: pick, place and the object skills, on inverse kinematics.

A mixin of SimSkills (sim_skills.py): it uses the robot description, the lockstep session and
the held-object state kept there. Every motion is a Cartesian path through the analytic IK of
sim_control.ArmModel, sent joint targets tick by tick; success is judged on what the physics
reports (the object rose, came to rest, was rubbed, turned, pressed).
"""

from __future__ import annotations

import math

from protocol.messages import SkillErrorCode as E
from protocol.sim import Observation

from ..driver import SkillOutcome
from .sim_control import Unreachable, joint_time, lerp, line_time, smooth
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
CLOTH_SKILLS = ("wipe", "polish")  # an empty hand takes a cloth within reach for these
CLOTH_WORDS = ("tissue", "napkin", "towel", "cloth", "rag", "sponge", "wipe")


def fail(code: E, message: str) -> SkillAbort:
    return SkillAbort(code, message)


def grasp_z(z: float, hh: float) -> float:
    """Tool-centre height for a grasp: the fingertips (2.5 cm below it) 1 cm above the object's
    bottom, so a held object juts out below them (it can wipe); never into the surface."""
    return z - hh + max(0.028, min(0.035, hh + 0.0175))


def xyz_text(o) -> str:
    return f"({o[0]:.2f}, {o[1]:.2f}, {o[2]:.2f})"


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class ArmSkills:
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
        down = abs(sum(q_now[1:4]) + math.pi / 2) <= 0.05
        # not pointing down yet, or no way straight up from here: unfold by a joint move
        if not (down and all(self._reachable(lerp(here, up, k / 10), ls.obs)
                             for k in range(11))):
            up = self._unfold_point(up, target, ls.obs)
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

    def _unfold_point(self, up, target, obs: Observation):
        """The point above the hand to unfold to; when a folded start puts the hand where
        pointing down is out of joint range, the first reachable point on the way to above
        the target (the rest of the transit starts from there)."""
        for k in range(9):
            s = k / 8
            p = (up[0] + (target[0] - up[0]) * s, up[1] + (target[1] - up[1]) * s, up[2])
            if self._reachable(p, obs):
                return p
        return up  # nothing on the way: _ik below says why

    def _reachable(self, p, obs: Observation) -> bool:
        try:
            self.arm.ik(tuple(p), 0.0, self.arm.frame(obs.base))
            return True
        except Unreachable:
            return False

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


    # --- pick and place ------------------------------------------------------------------------
    def pick(self, obj: str) -> SkillOutcome:
        self._need_arm("pick")
        if self.holding:
            raise fail(E.PRECONDITION, f"{self.desc.robot} already holds {self.holding}")
        with self.session() as ls:
            rise = self._grasp(ls, obj)
            return SkillOutcome.success(f"picked {obj}: lifted {rise * 100:.1f} cm",
                                        lift_m=rise, sim_s=ls.elapsed)

    def _grasp(self, ls: Lockstep, obj: str) -> float:
        """Grasp and lift `obj`, checking that it really rose; returns how far it rose."""
        x, y, z, yaw, hh, hw = self._object(ls.obs, obj)
        if hw * 2 > 2 * self.desc.arm.finger_open - 0.01:
            raise fail(E.GRASP_FAILED, f"{obj} is {hw * 200:.0f} cm wide; the gripper "
                                       f"opens {self.desc.arm.finger_open * 200:.0f} cm")
        gz = grasp_z(z, hh)
        above, at, lift = (x, y, gz + ABOVE), (x, y, gz), (x, y, gz + LIFT)
        for p in (above, at, lift):
            self._reach(p, yaw, ls.obs, obj)
        self._arm_transit(ls, above, yaw, OPEN)
        x, y, z, yaw = ls.obs.objects[obj][:4]  # it may have moved meanwhile: look again
        gz = grasp_z(z, hh)
        at, lift = (x, y, gz), (x, y, gz + LIFT)
        self._line(ls, self._tcp(ls.obs), (x, y, gz + ABOVE), yaw, OPEN)
        self._line(ls, (x, y, gz + ABOVE), at, yaw, OPEN)
        self._hold(ls, 0.6, CLOSED)
        if not self._gripped(ls.obs, obj):
            self._release(ls)
            raise fail(E.GRASP_FAILED, f"the fingers closed without {obj} between them "
                                       f"(it is at {xyz_text(ls.obs.objects[obj])})")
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
        return rise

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
            err, drop = self._put(ls, obj, spot.xyz, position, give=0.07 if spot.occupant else 0.03)
            on = f" on {spot.occupant}'s tray" if spot.occupant else ""
            if spot.occupant and drop > 0.015:
                on += f", which sank {drop * 100:.0f} cm under it"
            return SkillOutcome.success(f"placed {obj} at {position}{on}", error_m=err,
                                        sim_s=ls.elapsed)

    def _put(self, ls: Lockstep, obj: str, spot, where: str, give: float) -> tuple[float, float]:
        """Set the held object down with its bottom at `spot`; check it rests there. `give`:
        how far the support may sink under it (a carrier's tray). Returns (error, sink)."""
        if not self._gripped(ls.obs, obj):
            self.holding = None
            raise fail(E.GRASP_FAILED, f"{obj} is no longer in the gripper")
        hh = ls.obs.objects[obj][4]
        x, y, z = spot
        tz = z + hh + 0.006 + self.grasp_dz
        above, at = (x, y, tz + ABOVE), (x, y, tz)
        q5 = self.arm_cmd[4]
        for p in (above, at):
            self._reach(p, 0.0, ls.obs, where)
        self._arm_transit(ls, above, 0.0, CLOSED, keep_roll=True)
        self._line(ls, above, at, 0.0, CLOSED, q5=q5, speed=0.12)
        self._hold(ls, 0.5, OPEN)
        self.holding = None
        self._retreat(ls, OPEN)
        self._hold(ls, 0.3)
        ox, oy, oz = ls.obs.objects[obj][:3]
        err = math.hypot(ox - x, oy - y)
        drop = z - (oz - hh)  # how far below the probed surface its bottom came to rest
        if err > 0.06 or not -0.03 < drop < give:
            raise fail(E.GRASP_FAILED, f"{obj} did not come to rest at {where}: it is at "
                                       f"{xyz_text(ls.obs.objects[obj])}, {err * 100:.0f} cm off")
        return err, drop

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

    def _cloth(self, obs: Observation, target: str) -> str | None:
        """A cloth-like object within reach (tissue, towel...), nearest to the target."""
        tx, ty = obs.objects[target][:2]
        found = []
        for name, (x, y, z, yaw, hh, _hw) in obs.objects.items():
            if name == target or not any(w in name for w in CLOTH_WORDS):
                continue
            try:
                self._ik((x, y, grasp_z(z, hh) + ABOVE), yaw, obs)
            except SkillAbort:
                continue
            found.append((math.hypot(x - tx, y - ty), name))
        return min(found)[1] if found else None

    def _rub(self, ls: Lockstep, skill: str, obj: str, o: list[float], before) -> SkillOutcome:
        cloth = self._cloth(ls.obs, obj) if not self.holding and skill in CLOTH_SKILLS else None
        if cloth is None:
            return self._rub_with(ls, skill, obj, before)
        home = ls.obs.objects[cloth]
        home_bottom = (home[0], home[1], home[2] - home[4])
        self._grasp(ls, cloth)  # wipe with the tissue, then put it back where it was
        result = self._rub_with(ls, skill, obj, before)
        self._put(ls, cloth, home_bottom, f"where {cloth} was", give=0.07)
        return result

    def _rub_with(self, ls: Lockstep, skill: str, obj: str, before) -> SkillOutcome:
        x, y, z, yaw, hh, hw = self._object(ls.obs, obj)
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
        gz = grasp_z(z, hh)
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
