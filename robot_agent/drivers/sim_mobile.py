"""Locomotion skills of the sim driver: a ground base drives, a drone flies.

A mixin of SimSkills (sim_skills.py). A base goes to the stand point of the position
(protocol.sim.stand_point) along a route that crosses no furniture, with acceleration limits so
cargo stays on its tray; its bumpers stop it when it hits something. A drone climbs, flies over
at cruise height and lands with a position controller on four rotor thrusts; a load it cannot
lift keeps it on the ground.
"""

from __future__ import annotations

import math

from protocol import names as N
from protocol.messages import SkillErrorCode as E
from protocol.sim import LayoutPosition, Observation, stand_point

from ..driver import SkillOutcome
from .sim_arm import fail, xyz_text
from .sim_control import BaseLaw, DroneController, around, inside, lerp, route, yaw_of
from .sim_link import Lockstep

FLOOR_Z = 0.02  # an object whose bottom is this near the floor lies in a wheeled base's way


class MobileSkills:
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
            path = self.plan_route(ls.obs, (gx, gy), cargo)
            law = BaseLaw(self.desc.base.max_speed * 0.8)
            self.drive.reset()
            for i, wp in enumerate(path):
                self._drive(ls, law, wp, gyaw, final=i == len(path) - 1, position=position)
            err = math.hypot(ls.obs.base[0] - gx, ls.obs.base[1] - gy)
            self._check_cargo(ls.obs, cargo, arrived=True)
            self.position = position
            return SkillOutcome.success(f"at {position}", error_m=err, sim_s=ls.elapsed)

    def plan_route(self, obs: Observation, goal: tuple[float, float], cargo: str = N.NONE
                   ) -> list[tuple[float, float]]:
        """Waypoints to the goal: round the furniture (route), and for wheels, which cannot
        climb over anything, round the objects lying on the floor as well."""
        base = self.desc.base
        path = route(obs.base[:2], goal, self.layout.furniture, self.layout.aisle_y,
                     base.half_length + 0.1)
        if base.drive != "wheels":
            return path
        # an observation gives half width and height: its length taken as up to twice the width
        lying = [(v[0], v[1], 2 * v[5]) for name, v in obs.objects.items()
                 if name != cargo and v[2] - v[4] < FLOOR_Z]
        return around(path, obs.base[:2], lying, base.half_length + 0.1)

    def _drive(self, ls: Lockstep, law: BaseLaw, goal, yaw: float, *, final: bool,
               position: str) -> None:
        dt = self.desc.control_dt
        drive = self.drive
        best, since = math.inf, ls.obs.t
        while True:
            pos, heading = ls.obs.base[:2], yaw_of(ls.obs.base[3:7])
            dist = math.hypot(goal[0] - pos[0], goal[1] - pos[1])
            if drive.arrived(ls.obs, goal, yaw, final):
                break
            drive.watch(ls.obs)
            if ls.obs.bumped:
                hit = ", ".join(ls.obs.bumped)  # read before the stop step renews obs
                law.vx = law.vy = 0.0
                ls.step(**drive.stop())
                raise fail(E.UNREACHABLE, f"{self.desc.robot} is blocked by "
                                          f"{hit} at ({pos[0]:.2f}, "
                                          f"{pos[1]:.2f}), {dist:.2f} m short of {position}")
            if dist < best - 0.02:
                best, since = dist, ls.obs.t
            elif ls.obs.t - since > drive.tol.stuck_s:
                law.vx = law.vy = 0.0
                ls.step(**drive.stop())
                raise fail(E.STALLED, f"{self.desc.robot} makes no headway at "
                                          f"({pos[0]:.2f}, {pos[1]:.2f}), {dist:.2f} m short of "
                                          f"{position}")
            vel = law.command(pos, heading, goal, yaw, dt, final=final)
            ls.step(**drive.controls(ls.obs, vel, dist, final))
        if final:
            for _ in range(max(1, round(0.3 / dt))):  # come to rest (a dog sets its feet down)
                ls.step(**drive.stop())

    def _check_cargo(self, obs: Observation, cargo: str, arrived: bool = False) -> None:
        if cargo == N.NONE:
            return
        o = self._object(obs, cargo)
        aboard = cargo in obs.touching.get("tray", []) or self._gripped(obs, cargo)
        if not aboard:
            dist = math.dist(o[:2], obs.base[:2])
            what = "fell off during the move" if arrived else "is not aboard"
            code = E.GRASP_FAILED if arrived else E.PRECONDITION
            raise fail(code, f"{cargo} {what} {self.desc.robot}: it is at {xyz_text(o)}, "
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
