"""One site's physics: the MuJoCo model and data, robots added while it runs (hot-add: the
spec is recompiled and the state carried over), commands applied, observations and object
states read out. No bus here (server.py puts it on zenoh).

After every control tick contacts.py works out who touches and holds what, and the measures
object skills are judged on (a tool's rubbing over an object, an object's twist in the grip, the
force pressed with); a spill's colour fades as it is wiped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from protocol.errors import FleetError
from protocol.sim import (
    Command,
    Layout,
    LayoutPosition,
    ObjectState,
    ObjectStates,
    Observation,
    ProbeReply,
    RobotDescription,
    SpawnRequest,
    stand_point,
)
from protocol.site import RobotKind, Site

from . import legged
from . import robots as R
from .contacts import ContactBook, Contacts, Measures
from .layout import build_layout
from .scene import CONTROL_DT, TIMESTEP, is_liquid, object_shape, scene_xml

SETTLE_S = 0.3
SERVE_RADIUS = 0.2  # a tray within this of a position's service point is 'at' the position
CLEARANCE = 0.75  # two ground robots' centres stay this far apart when they appear
ARM_REST = (0.0, 1.791, -1.59, -1.773, 0.0)  # tool 0.3 m out, 0.45 m up, pointing down
FINGERTIP_BELOW_TCP = 0.025
MIN_GRIP_OPENING = 0.006  # closed fingers touching something hold nothing between them
WIPED_RUB = 0.3  # metres of rubbing that clear a spill completely (its colour fades with it)


class WorldError(FleetError, ValueError):
    """A request the world cannot serve (an unknown position, a robot that cannot stand)."""


@dataclass(slots=True)
class RobotSim:
    desc: RobotDescription
    root: int = -1
    qadr: dict[str, int] = field(default_factory=dict)
    dadr: dict[str, int] = field(default_factory=dict)
    acts: list[int] = field(default_factory=list)
    tray_body: int = -1
    hand_body: int = -1
    tcp_site: int = -1
    reads: dict[str, tuple[list[int], list[int]]] = field(default_factory=dict)  # qpos, qvel

    @property
    def name(self) -> str:
        return self.desc.robot


class World:
    def __init__(self, site: Site, *, seed: int = 0, timestep: float = TIMESTEP,
                 control_dt: float = CONTROL_DT) -> None:
        self.site = site
        self.seed = seed
        self.layout: Layout = build_layout(site)
        self.spec = mujoco.MjSpec.from_string(scene_xml(site, self.layout, seed))
        self.spec.option.timestep = timestep
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.substeps = max(1, round(control_dt / timestep))
        self.control_dt = self.substeps * timestep
        self.tick = 0
        self.version = 0  # bumped on every recompile, so renderers know to rebuild
        self.robots: dict[str, RobotSim] = {}
        self.objects = [o.name for o in site.objects]
        self.measures = Measures()
        self.contacts = Contacts()
        self._liquids = [o for o in self.objects if is_liquid(o)]
        self._index()
        for _ in range(round(SETTLE_S / timestep)):
            mujoco.mj_step(self.model, self.data)
        self._read_contacts()

    @property
    def time(self) -> float:
        return float(self.data.time)

    # --- indices -------------------------------------------------------------------------------
    def _index(self) -> None:
        m = self.model
        self.obj_body = {o: m.body(o).id for o in self.objects}
        self.obj_qadr = {o: int(m.jnt_qposadr[m.body_jntadr[b]]) for o, b in self.obj_body.items()}
        self.obj_geom = {o: int(m.body_geomadr[b]) for o, b in self.obj_body.items()}
        # per-tick read-outs index numpy arrays once instead of looking names up per object
        self._obj_ids = np.array(list(self.obj_body.values()), dtype=np.int64)
        self._obj_sizes = [(s.half_height, s.half_width) for s in map(object_shape, self.obj_body)]
        bases = {n for n, r in self.robots.items() if r.desc.base is not None}
        self.book = ContactBook(m, set(self.robots), self.obj_body, bases)
        for r in self.robots.values():
            self._index_robot(r)

    def _index_robot(self, r: RobotSim) -> None:
        m, p = self.model, f"{r.name}/"
        r.root = m.body(p + "root").id
        r.qadr, r.dadr = {}, {}
        for j in range(m.njnt):
            jn = m.joint(j).name
            if jn.startswith(p):
                r.qadr[jn[len(p):]] = int(m.jnt_qposadr[j])
                r.dadr[jn[len(p):]] = int(m.jnt_dofadr[j])
        r.acts = [m.actuator(p + a).id for a in r.desc.actuators]
        r.tray_body = _find_body(m, p + "tray")
        r.hand_body = _find_body(m, p + "hand")
        r.tcp_site = m.site(p + "tcp").id if r.desc.arm is not None else -1
        r.reads = {group: ([r.qadr[j] for j in joints], [r.dadr[j] for j in joints])
                   for group, joints in _joint_groups(r.desc).items()}

    # --- robots --------------------------------------------------------------------------------
    def add_robot(self, req: SpawnRequest) -> RobotDescription:
        """Hot-add a robot; the rest of the world keeps its state. Idempotent per name."""
        if req.robot in self.robots:
            return self.robots[req.robot].desc
        pos = self.layout.position(req.position)
        if pos is None:
            raise WorldError(f"{req.robot}: position {req.position} is not on site "
                             f"{self.site.name}")
        built = self._build(req, pos)
        frame = self.spec.worldbody.add_frame()
        if built.description.kind is RobotKind.ARM:
            frame.pos = list(built.description.start)
            frame.quat = _yaw_quat(built.description.start_yaw)
        elif built.description.base is not None:
            frame.pos = [*built.description.start[:2], 0.0]
            if built.description.base.drive != "planar":  # a free body: the frame turns it
                frame.quat = _yaw_quat(built.description.start_yaw)
        child = mujoco.MjSpec.from_string(built.xml)
        frame.attach_body(child.body("root"), f"{req.robot}/", "")
        ctrl = self._save_ctrl()
        self.model, self.data = self.spec.recompile(self.model, self.data)
        sim = RobotSim(built.description)
        self.robots[req.robot] = sim
        self._index()
        if sim.desc.drone is not None:
            sim.desc = self._measured_drone(sim)
        self._restore_ctrl(ctrl)
        self._rest_pose(sim)
        self._load_tray(sim)
        mujoco.mj_forward(self.model, self.data)
        self._read_contacts()
        self._refade()
        self.version += 1
        return sim.desc

    def _build(self, req: SpawnRequest, pos: LayoutPosition) -> R.Built:
        dt = self.control_dt
        if req.kind is RobotKind.ARM:
            f = next((f for f in self.layout.furniture if f.workspace == pos.workspace), None)
            if f is None or f.mount is None:  # an arm on the floor stands on a pedestal
                return R.build_arm(req.robot, req.workload, (*pos.xyz[:2], 0.0), 0.0, 0.62, dt)
            k = sum(1 for r in self.robots.values()
                    if r.desc.kind is RobotKind.ARM and _near(r.desc.start, f.mount, f.size[0]))
            mount = (f.mount[0] + 0.6 * ((k + 1) // 2) * (-1) ** k, f.mount[1], f.mount[2])
            # joint 1's +-pi seam points along -x, away from the positions and the docks
            return R.build_arm(req.robot, req.workload, mount, 0.0, 0.0, dt)
        if req.kind is RobotKind.DRONE:
            x, y = self._free_spot(pos.xyz[:2], 0.45, airborne=True)
            return R.build_drone(req.robot, req.workload, (x, y, pos.xyz[2]), dt)
        build = legged.build_dog if req.kind is RobotKind.DOG else \
            lambda *a: R.build_base(a[0], req.kind, *a[1:])
        probe = build(req.robot, req.workload, (0.0, 0.0), 0.0, dt)
        x, y, yaw = stand_point(probe.description, pos)
        x, y = self._free_spot((x, y), CLEARANCE)
        return build(req.robot, req.workload, (x, y), yaw, dt)

    def _free_spot(self, xy: tuple[float, float], clearance: float, *, airborne: bool = False
                   ) -> tuple[float, float]:
        taken = [self.data.xpos[r.root][:2] for r in self.robots.values()
                 if r.desc.kind is not RobotKind.ARM and (airborne or r.desc.base is not None)]
        for k in range(40):
            a, rad = k * 2.4, clearance * math.sqrt(k) * 0.8
            cand = (xy[0] + rad * math.cos(a), xy[1] - abs(rad * math.sin(a)))
            if all(math.dist(cand, t) >= clearance for t in taken):
                return cand
        raise WorldError(f"no free spot near ({xy[0]:.2f}, {xy[1]:.2f}) for another robot")

    def _measured_drone(self, r: RobotSim) -> RobotDescription:
        """The description with the compiled body's true mass and body-frame inertia."""
        m = self.model
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.body_iquat[r.root])
        rot = rot.reshape(3, 3)
        tensor = rot @ np.diag(m.body_inertia[r.root]) @ rot.T
        drone = r.desc.drone.model_copy(update={
            "mass": float(m.body_subtreemass[r.root]),
            "inertia": tuple(float(v) for v in np.diag(tensor))})
        return r.desc.model_copy(update={"drone": drone})

    def _rest_pose(self, r: RobotSim) -> None:
        d = self.data
        if "byaw" in r.qadr:
            d.qpos[r.qadr["byaw"]] = r.desc.start_yaw
        legs = r.desc.base.legs if r.desc.base is not None else None
        if legs is not None:
            for j, v in zip(legs.joints, legs.stand, strict=True):
                d.qpos[r.qadr[j]] = v
            d.ctrl[r.acts[:12]] = legs.stand
        if r.desc.arm is not None:
            rest = [*ARM_REST, R.FINGER_OPEN, R.FINGER_OPEN]
            for j, v in zip(R.ARM_JOINTS, rest, strict=True):
                d.qpos[r.qadr[j]] = v
            arm_acts = r.acts[-len(R.ARM_JOINTS):]
            d.ctrl[arm_acts] = rest

    def _load_tray(self, r: RobotSim) -> None:
        """Objects resting where a carrier appears start on its tray (it was loaded there)."""
        if r.desc.drone is None and (r.desc.base is None or r.tray_body < 0):
            return
        mujoco.mj_forward(self.model, self.data)
        top, centre = self._tray_top(r)
        k = 0
        for o in self.objects:
            adr = self.obj_qadr[o]
            if math.dist(self.data.qpos[adr:adr + 2], centre) >= SERVE_RADIUS:
                continue
            dx = 0.06 * ((k + 1) // 2) * (-1) ** k
            half = object_shape(o).half_height
            # a hair into the tray, so the contact exists before the next step
            self.data.qpos[adr:adr + 3] = [centre[0] + dx, centre[1], top + half - 0.0003]
            dof = self.model.jnt_dofadr[self.model.body_jntadr[self.obj_body[o]]]
            self.data.qvel[dof:dof + 6] = 0.0
            k += 1

    def _tray_top(self, r: RobotSim) -> tuple[float, tuple[float, float]]:
        if r.desc.drone is not None:
            p = self.data.xpos[r.root]
            return float(p[2] + r.desc.drone.tray_z), (float(p[0]), float(p[1]))
        p = self.data.xpos[r.tray_body]
        return float(p[2]), (float(p[0]), float(p[1]))

    def _save_ctrl(self) -> dict[str, float]:
        m = self.model
        return {m.actuator(i).name: float(self.data.ctrl[i]) for i in range(m.nu)}

    def _restore_ctrl(self, saved: dict[str, float]) -> None:
        for name, v in saved.items():
            self.data.ctrl[self.model.actuator(name).id] = v

    # --- stepping ------------------------------------------------------------------------------
    def apply(self, cmd: Command) -> None:
        r = self.robots.get(cmd.robot)
        if r is None:
            raise WorldError(f"command for {cmd.robot}, which is not in this world")
        ctrl, names = self.data.ctrl, r.desc.actuators
        if cmd.arm is not None:
            if r.desc.arm is None or len(cmd.arm) != len(R.ARM_JOINTS):
                raise WorldError(f"{cmd.robot}: arm takes {len(R.ARM_JOINTS)} targets")
            ctrl[r.acts[names.index("j1"):][:len(R.ARM_JOINTS)]] = cmd.arm
        if cmd.wheels is not None:
            wheels = r.desc.base.wheels if r.desc.base is not None else None
            if wheels is None or len(cmd.wheels) != len(wheels.joints):
                raise WorldError(f"{cmd.robot}: wheels takes "
                                 f"{len(wheels.joints) if wheels else 0} speeds")
            top = wheels.max_wheel_speed
            ctrl[r.acts[:len(wheels.joints)]] = [max(-top, min(top, w)) for w in cmd.wheels]
        if cmd.legs is not None:
            if r.desc.base is None or r.desc.base.legs is None:
                raise WorldError(f"{cmd.robot} has no legs")
            ctrl[r.acts[:12]] = cmd.legs
        if cmd.base_vel is not None:
            if r.desc.base is None:
                raise WorldError(f"{cmd.robot} has no base to drive")
            if r.desc.base.drive != "planar":
                raise WorldError(f"{cmd.robot} moves on its {r.desc.base.drive}: command "
                                 f"those, not base_vel")
            vx, vy, wz = cmd.base_vel
            speed = math.hypot(vx, vy)
            cap = r.desc.base.max_speed / speed if speed > r.desc.base.max_speed else 1.0
            wz = max(-r.desc.base.max_yaw_rate, min(r.desc.base.max_yaw_rate, wz))
            ctrl[r.acts[:3]] = [vx * cap, vy * cap, wz]
        if cmd.tray is not None and "tray" in names:
            ctrl[r.acts[names.index("tray")]] = max(-R.TRAY_STROKE, min(0.0, cmd.tray))
        if cmd.rotors is not None:
            if r.desc.drone is None:
                raise WorldError(f"{cmd.robot} has no rotors")
            ctrl[r.acts[:4]] = cmd.rotors

    def hold(self, robot: str) -> None:
        """What a robot does without a controller: joints keep their targets, a base stops."""
        r = self.robots.get(robot)
        if r is None or r.desc.base is None:
            return
        if r.desc.base.legs is not None:  # it stands
            self.data.ctrl[r.acts[:12]] = r.desc.base.legs.stand
        elif r.desc.base.wheels is not None:
            self.data.ctrl[r.acts[:len(r.desc.base.wheels.joints)]] = 0.0
        elif r.desc.base.drive == "planar":
            self.data.ctrl[r.acts[:3]] = 0.0

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        self.tick += 1
        self._read_contacts()

    # --- contacts ------------------------------------------------------------------------------
    def _read_contacts(self) -> None:
        self.contacts = self.book.read(self.model, self.data, self._gripping)
        rubbed = self.measures.update(self.model, self.data, self.contacts, self.book,
                                      self.control_dt)
        if rubbed & set(self._liquids):
            self._refade()

    def _gripping(self, robot: str, obj: str) -> bool:
        """Between the fingers, not a spill the closed fingertips rest on: the fingers are apart
        and the object's centre is above the fingertips."""
        r = self.robots[robot]
        if "finger_l" not in r.qadr:
            return False
        q = self.data.qpos
        if q[r.qadr["finger_l"]] + q[r.qadr["finger_r"]] <= MIN_GRIP_OPENING:
            return False
        tcp = self.data.site_xpos[r.tcp_site]
        return bool(self.data.xpos[self.obj_body[obj]][2] > tcp[2] - FINGERTIP_BELOW_TCP)

    def _refade(self) -> None:
        for o in self._liquids:  # a spill fades as it is wiped
            self.model.geom_rgba[self.obj_geom[o], 3] = max(
                0.08, 1.0 - self.measures.rubbed.get(o, 0.0) / WIPED_RUB)

    # --- read-outs -----------------------------------------------------------------------------
    def observe(self, robot: str) -> Observation:
        r = self.robots[robot]
        d = self.data
        base = [*map(float, d.xpos[r.root]), *map(float, d.xquat[r.root])]
        obs = Observation(robot=robot, tick=self.tick, t=self.time, base=base,
                          base_vel=self._base_vel(r), effort=d.actuator_force[r.acts].tolist(),
                          objects=self._objects_vec())
        if "arm" in r.reads:
            qa, da = r.reads["arm"]
            obs.q, obs.qd = d.qpos[qa].tolist(), d.qvel[da].tolist()
        if "tray" in r.qadr:
            obs.tray = float(d.qpos[r.qadr["tray"]])
        if "legs" in r.reads:
            qa, da = r.reads["legs"]
            obs.legs_q, obs.legs_qd = d.qpos[qa].tolist(), d.qvel[da].tolist()
        if "wheels" in r.reads:
            obs.wheels_qd = d.qvel[r.reads["wheels"][1]].tolist()
        touching = self.contacts.touching.get(robot, {})
        obs.touching = {part: sorted(objs) for part, objs in touching.items() if objs}
        obs.bumped = sorted(self.contacts.bumps.get(robot, ()))
        pairs = self.measures.per_pair
        obs.contact = {o: [*pairs[(robot, o)], self.contacts.press.get((robot, o), 0.0)]
                       for (rb, o) in list(pairs) if rb == robot}
        for (rb, o), f in self.contacts.press.items():
            if rb == robot and o not in obs.contact:
                obs.contact[o] = [0.0, 0.0, f]
        return obs

    def _base_vel(self, r: RobotSim) -> list[float]:
        d = self.data
        if "free" in r.dadr:
            a = r.dadr["free"]
            return d.qvel[a:a + 6].tolist()
        if "bx" in r.dadr:
            return [float(d.qvel[r.dadr["bx"]]), float(d.qvel[r.dadr["by"]]), 0.0, 0.0, 0.0,
                    float(d.qvel[r.dadr["byaw"]])]
        return [0.0] * 6

    def _objects_vec(self) -> dict[str, list[float]]:
        """x, y, z, yaw, half height, half width of every object (one numpy pass)."""
        ids = self._obj_ids
        xyz = self.data.xpos[ids].tolist()
        w, x, y, z = self.data.xquat[ids].T
        yaws = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)).tolist()
        return {o: [*p, yaw, *size] for o, p, yaw, size in
                zip(self.obj_body, xyz, yaws, self._obj_sizes, strict=True)}

    def object_states(self) -> ObjectStates:
        d = self.data
        support = self.book.support(d)
        m = self.measures
        states = [ObjectState(name=o, xyz=tuple(map(float, d.xpos[b])),
                              quat=tuple(map(float, d.xquat[b])), support=support.get(o),
                              rub=m.rubbed.get(o, 0.0), twist=m.twisted.get(o, 0.0),
                              press=max((f for (_, ob), f in self.contacts.press.items()
                                         if ob == o), default=0.0))
                  for o, b in self.obj_body.items()]
        return ObjectStates(t=self.time, tick=self.tick, objects=states)

    def probe(self, position: str, ignore: str | None = None) -> ProbeReply:
        pos = self.layout.position(position)
        if pos is None:
            raise WorldError(f"position {position} is not on site {self.site.name}")
        for r in self.robots.values():
            if r.desc.drone is None and (r.desc.base is None or r.tray_body < 0):
                continue
            top, centre = self._tray_top(r)
            spots = [pos.xyz[:2]] if r.desc.drone is not None else [pos.approach, pos.xyz[:2]]
            if any(math.dist(centre, s) < SERVE_RADIUS for s in spots):
                return ProbeReply(position=position, xyz=(*centre, top), occupant=r.name,
                                  objects=self._objects_near(centre, top))
        x, y = pos.xyz[:2]
        z = self._surface_z(x, y, pos.xyz[2], ignore)
        return ProbeReply(position=position, xyz=(x, y, z), objects=self._objects_near((x, y), z))

    def _surface_z(self, x: float, y: float, default: float, ignore: str | None) -> float:
        """The top of whatever is there: scenery or objects (not robots, not `ignore`)."""
        groups = np.array([1, 0, 1, 0, 0, 0], dtype=np.uint8)
        gid = np.array([-1], dtype=np.int32)
        top = 3.0
        skip = self.obj_body.get(ignore, -1) if ignore else -1
        dist = mujoco.mj_ray(self.model, self.data, np.array([x, y, top]),
                             np.array([0.0, 0.0, -1.0]), groups, 1, skip, gid)
        return top - dist if dist >= 0 else default

    def _objects_near(self, xy: tuple[float, float], z: float) -> list[str]:
        d = self.data
        return [o for o, b in self.obj_body.items()
                if math.dist(d.xpos[b][:2], xy) < 0.1 and -0.05 < d.xpos[b][2] - z < 0.3]


def _joint_groups(desc: RobotDescription) -> dict[str, list[str]]:
    """The joints an observation reads, by group, in their published order."""
    groups = {}
    if desc.arm is not None:
        groups["arm"] = list(R.ARM_JOINTS)
    if desc.base is not None and desc.base.legs is not None:
        groups["legs"] = list(desc.base.legs.joints)
    if desc.base is not None and desc.base.wheels is not None:
        groups["wheels"] = list(desc.base.wheels.joints)
    return groups


def _find_body(m: mujoco.MjModel, name: str) -> int:
    try:
        return m.body(name).id
    except KeyError:
        return -1


def _near(a: tuple[float, ...], b: tuple[float, ...], tol: float) -> bool:
    return math.dist(a[:2], b[:2]) < tol


def _yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
