"""Robots by kind, authored here as MJCF: arm, mobile bases with a tray, car with an arm, drone.

Actuator limits come from the card's workload (`MARGIN` times what the workload needs), so a
load over the workload is really too heavy: an arm's grip slips or its joints saturate, a
carrier's tray lift sinks to its stop, a drone's rotors cannot climb. Each builder returns the
robot as a standalone MJCF (root body `root`, attached into the world with the prefix
`{robot}/`) and the description its driver needs.

Collision bits: 1 static scenery, 2 objects, 4 arm links (touch objects only), 8 bases and
drones (touch scenery, objects and each other).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from protocol.sim import ArmSpec, BaseSpec, DroneSpec, RobotDescription, WheelSpec
from protocol.site import RobotKind

G = 9.81
MARGIN = 1.5
FRICTION = 1.0
ARM_LINKS = (0.12, 0.42, 0.40, 0.16)  # shoulder height, upper arm, forearm, wrist-to-tcp
FINGER_OPEN = 0.045
ARM_JOINTS = ("j1", "j2", "j3", "j4", "j5", "finger_l", "finger_r")
ARM_LO = (-math.pi, -1.9, -2.8, -3.3, -math.pi)
ARM_HI = (math.pi, 1.9, 0.3, 1.6, math.pi)
ROTORS = ("rotor0", "rotor1", "rotor2", "rotor3")

ARM_COLLIDE = 'contype="4" conaffinity="2" group="1"'
BODY_COLLIDE = 'contype="8" conaffinity="11" group="1"'
NO_COLLIDE = 'contype="0" conaffinity="0" group="1"'
# Finger pads: stiff contacts (their parameters win the pair) so a held object does not creep
# along the pads under sustained sideways load, as soft default contacts let it.
PAD = 'solref="0.008 1" solimp="0.95 0.99 0.001" priority="1"'


@dataclass(frozen=True, slots=True)
class BaseShape:
    """A mobile base: chassis box half-sizes and centre height, tray top and offset."""

    half: tuple[float, float, float]
    z: float
    tray_top: float | None
    tray_dx: float
    max_speed: float
    rgba: str


BASES: dict[RobotKind, BaseShape] = {
    RobotKind.DOG: BaseShape((0.30, 0.14, 0.07), 0.40, 0.50, 0.0, 0.8, "0.95 0.75 0.2 1"),
    RobotKind.CAR: BaseShape((0.30, 0.20, 0.09), 0.18, 0.32, 0.0, 1.0, "0.2 0.5 0.9 1"),
    RobotKind.HUMAN: BaseShape((0.14, 0.20, 0.45), 0.50, 0.95, 0.30, 0.8, "0.8 0.55 0.45 1"),
    RobotKind.FORKLIFT: BaseShape((0.35, 0.25, 0.20), 0.25, 0.30, 0.55, 0.7, "0.95 0.55 0.1 1"),
    RobotKind.OTHER: BaseShape((0.25, 0.20, 0.09), 0.18, 0.32, 0.0, 0.8, "0.6 0.6 0.6 1"),
    RobotKind.CARWITHARM: BaseShape((0.32, 0.22, 0.10), 0.20, None, 0.0, 0.8,
                                    "0.3 0.7 0.4 1"),
}
TRAY_HALF = (0.15, 0.12)
TRAY_STROKE = 0.04
ARM_ON_BASE = (0.12, 0.0)  # arm mount on a carwitharm, base frame (x, y)
ARM_COLUMN = 0.25  # the carwitharm's arm stands on a column this tall above the chassis


@dataclass(frozen=True, slots=True)
class Built:
    xml: str
    description: RobotDescription


def _limits(workload_g: int) -> tuple[list[float], float]:
    """Joint torque limits and grip force per finger sized for the workload."""
    w = workload_g / 1000.0 * G * MARGIN
    _, l1, l2, l3 = ARM_LINKS
    torque = [w * (l1 + l2) + 1.0, w * (l1 + l2) + 1.5, w * l2 + 0.8, w * 0.08 + 0.4, 0.8]
    grip = max(0.5, w / (2 * FRICTION))
    return torque, grip


def arm_xml(workload_g: int, *, z0: float = 0.0) -> tuple[str, str, ArmSpec]:
    """The arm's kinematic chain (a body tree) and its actuators, from its shoulder-yaw foot."""
    l0, l1, l2, l3 = ARM_LINKS
    torque, grip = _limits(workload_g)
    tip = l3 - 0.06
    body = f"""
<body name="arm_l1" pos="0 0 {z0 + l0}" gravcomp="1">
 <joint name="j1" axis="0 0 1" damping="2" armature="0.05" range="{ARM_LO[0]} {ARM_HI[0]}"/>
 <geom type="cylinder" size="0.055 0.05" mass="1" rgba="0.85 0.85 0.9 1" {ARM_COLLIDE}/>
 <body name="arm_l2" gravcomp="1">
  <joint name="j2" axis="0 -1 0" damping="2" armature="0.05" range="{ARM_LO[1]} {ARM_HI[1]}"/>
  <geom type="capsule" fromto="0 0 0 {l1} 0 0" size="0.035" mass="1" rgba="0.9 0.45 0.1 1"
        {ARM_COLLIDE}/>
  <body name="arm_l3" pos="{l1} 0 0" gravcomp="1">
   <joint name="j3" axis="0 -1 0" damping="1" armature="0.03" range="{ARM_LO[2]} {ARM_HI[2]}"/>
   <geom type="capsule" fromto="0 0 0 {l2} 0 0" size="0.03" mass="0.7" rgba="0.85 0.85 0.9 1"
         {ARM_COLLIDE}/>
   <body name="arm_l4" pos="{l2} 0 0" gravcomp="1">
    <joint name="j4" axis="0 -1 0" damping="0.5" armature="0.01" range="{ARM_LO[3]} {ARM_HI[3]}"/>
    <geom type="capsule" fromto="0 0 0 0.06 0 0" size="0.025" mass="0.3" rgba="0.9 0.45 0.1 1"
          {ARM_COLLIDE}/>
    <body name="hand" pos="0.06 0 0" gravcomp="1">
     <joint name="j5" axis="1 0 0" damping="0.2" armature="0.01" range="{ARM_LO[4]} {ARM_HI[4]}"/>
     <geom name="palm" type="box" size="0.02 0.058 0.02" mass="0.2" rgba="0.2 0.2 0.2 1"
           {ARM_COLLIDE}/>
     <site name="tcp" pos="{tip} 0 0" size="0.005"/>
     <body name="finger_l" pos="0.06 0 0" gravcomp="1">
      <joint name="finger_l" type="slide" axis="0 1 0" range="0 {FINGER_OPEN}" damping="5"/>
      <geom name="finger_l" type="box" pos="0.03 0.007 0" size="0.035 0.006 0.015" mass="0.05"
            rgba="0.15 0.15 0.15 1" friction="{FRICTION} 0.02 0.001" condim="4" {PAD}
            {ARM_COLLIDE}/>
     </body>
     <body name="finger_r" pos="0.06 0 0" gravcomp="1">
      <joint name="finger_r" type="slide" axis="0 -1 0" range="0 {FINGER_OPEN}" damping="5"/>
      <geom name="finger_r" type="box" pos="0.03 -0.007 0" size="0.035 0.006 0.015" mass="0.05"
            rgba="0.15 0.15 0.15 1" friction="{FRICTION} 0.02 0.001" condim="4" {PAD}
            {ARM_COLLIDE}/>
     </body>
    </body>
   </body>
  </body>
 </body>
</body>"""
    gains = (800, 1500, 1000, 300, 50)
    acts = "".join(
        f'<position name="{j}" joint="{j}" kp="{kp}" dampratio="1" '
        f'forcerange="{-t:.4f} {t:.4f}"/>\n'
        for j, kp, t in zip(ARM_JOINTS[:5], gains, torque, strict=True))
    # stiff enough that a closed grip on any graspable object is force-limited, not spring-limited
    finger_kp = max(300.0, grip / 0.008)
    acts += "".join(
        f'<position name="{f}" joint="{f}" kp="{finger_kp:.1f}" dampratio="1" '
        f'ctrlrange="0 {FINGER_OPEN}" forcerange="{-grip:.4f} {grip:.4f}"/>\n'
        for f in ARM_JOINTS[5:])
    spec = ArmSpec(mount=(0.0, 0.0, z0), links=ARM_LINKS, joint_lo=list(ARM_LO),
                   joint_hi=list(ARM_HI), finger_open=FINGER_OPEN, grip_force=grip, torque=torque)
    return body, acts, spec


# The fingers move as one (a parallel gripper): two force-limited fingers left independent
# would let a gripped object drift sideways with both at their limit, nothing centring it.
FINGER_COUPLING = '<equality><joint joint1="finger_l" joint2="finger_r"/></equality>'


def _wrap(bodies: str, actuators: str, extra: str = "") -> str:
    return (f'<mujoco><compiler angle="radian"/><worldbody>{bodies}</worldbody>'
            f"<actuator>{actuators}</actuator>{extra}</mujoco>")


def build_arm(robot: str, workload_g: int, mount: tuple[float, float, float], yaw: float,
              pedestal: float, control_dt: float) -> Built:
    """A stationary arm; `pedestal` lifts it when it stands on the floor."""
    body, acts, spec = arm_xml(workload_g, z0=pedestal)
    base = (f'<geom type="cylinder" size="0.07 {(pedestal + 0.06) / 2}" '
            f'pos="0 0 {(pedestal + 0.06) / 2}" rgba="0.3 0.3 0.35 1" {NO_COLLIDE}/>')
    xml = _wrap(f'<body name="root">{base}{body}</body>', acts, FINGER_COUPLING)
    spec = spec.model_copy(update={"mount": (mount[0], mount[1], mount[2] + pedestal),
                                   "mount_yaw": yaw})
    desc = RobotDescription(robot=robot, kind=RobotKind.ARM, workload=workload_g, start=mount,
                            start_yaw=yaw, actuators=list(ARM_JOINTS), arm=spec,
                            control_dt=control_dt)
    return Built(xml, desc)


def _chassis(kind: RobotKind, shape: BaseShape) -> str:
    hx, hy, hz = shape.half
    out = (f'<geom name="body" type="box" size="{hx} {hy} {hz}" pos="0 0 {shape.z}" '
           f'rgba="{shape.rgba}" mass="{CHASSIS_KG.get(kind, 20.0)}" {BODY_COLLIDE}/>')
    dark = 'rgba="0.15 0.15 0.15 1"'
    if kind is RobotKind.DOG:
        for sx in (-1, 1):
            for sy in (-1, 1):
                out += (f'<geom type="capsule" fromto="{sx * 0.22} {sy * 0.1} {shape.z} '
                        f'{sx * 0.24} {sy * 0.1} 0.03" size="0.025" {dark} {NO_COLLIDE}/>')
        out += f'<geom type="box" size="0.07 0.08 0.06" pos="0.36 0 {shape.z + 0.05}" {dark} ' \
               f'{NO_COLLIDE}/>'
    elif kind is RobotKind.HUMAN:
        out += (f'<geom type="sphere" size="0.11" pos="0 0 {shape.z + hz + 0.16}" '
                f'rgba="{shape.rgba}" {NO_COLLIDE}/>')
        out += (f'<geom type="capsule" fromto="0.05 0.18 {shape.z + 0.3} 0.3 0.12 '
                f'{shape.tray_top - 0.03}" size="0.03" rgba="{shape.rgba}" {NO_COLLIDE}/>')
    else:  # wheels: real ones (wheels_xml), and two passive casters, frictionless
        for sx in (-1, 1):
            out += (f'<geom type="sphere" size="{CASTER_R}" pos="{sx * (hx - 0.06)} 0 {CASTER_R}" '
                    f'friction="0 0 0" condim="1" priority="2" mass="0.2" {dark} {BODY_COLLIDE}/>')
    if kind is RobotKind.FORKLIFT:
        out += (f'<geom type="box" size="0.03 0.2 0.6" pos="{hx} 0 {0.6}" {dark} '
                f'{NO_COLLIDE}/>')
    return out


def _tray(shape: BaseShape, workload_g: int) -> tuple[str, str]:
    lift = workload_g / 1000.0 * G * MARGIN + 0.5
    kp = max(200.0, workload_g / 1000.0 * G / 0.005)
    tx, ty = TRAY_HALF
    top = shape.tray_top
    walls = "".join(
        f'<geom type="box" size="{sx} {sy} 0.02" pos="{px} {py} 0.02" rgba="0.3 0.3 0.3 1" '
        f'mass="0.05" {BODY_COLLIDE}/>'
        for sx, sy, px, py in ((tx, 0.006, 0, ty), (tx, 0.006, 0, -ty), (0.006, ty, tx, 0),
                               (0.006, ty, -tx, 0)))
    body = (f'<body name="tray" pos="{shape.tray_dx} 0 {top}" gravcomp="1">'
            f'<joint name="tray" type="slide" axis="0 0 1" range="{-TRAY_STROKE} 0" '
            f'damping="20"/>'
            f'<geom name="tray" type="box" size="{tx} {ty} 0.006" pos="0 0 -0.006" '
            f'rgba="0.25 0.25 0.25 1" mass="0.3" friction="{FRICTION} 0.01 0.001" '
            f'{BODY_COLLIDE}/>{walls}</body>')
    act = (f'<position name="tray" joint="tray" kp="{kp:.1f}" dampratio="1" '
           f'forcerange="{-lift:.3f} {lift:.3f}"/>')
    return body, act


WHEEL_R = 0.07
CASTER_R = 0.035
CHASSIS_KG = {RobotKind.FORKLIFT: 60.0}  # a forklift's counterweight keeps a load from tipping it
WHEEL_ACCEL = 1.5  # m/s^2 the wheels' torque gives the chassis and MARGIN times its workload


def wheels_xml(shape: BaseShape, kind: RobotKind, workload_g: int
               ) -> tuple[str, str, WheelSpec]:
    """Two driven wheels (velocity servos, torque sized for the load) beside the chassis."""
    hx, hy, _ = shape.half
    mass = CHASSIS_KG.get(kind, 20.0) + MARGIN * workload_g / 1000.0
    torque = mass * WHEEL_ACCEL * WHEEL_R / 2 + 0.5
    ax = 0.0  # the axle under the centre: turning on the spot keeps the centre in place
    bodies, acts = "", ""
    for name, sy in (("wheel_l", 1), ("wheel_r", -1)):
        bodies += (f'<body name="{name}" pos="{ax} {sy * (hy + 0.035)} {WHEEL_R}">'
                   f'<joint name="{name}" axis="0 1 0" damping="0.05"/>'
                   f'<geom type="cylinder" size="{WHEEL_R} 0.03" euler="1.5708 0 0" mass="0.9" '
                   f'rgba="0.15 0.15 0.15 1" {NO_COLLIDE}/>'
                   # a sphere touches the floor (one clean rolling contact), the tyre shows
                   f'<geom type="sphere" size="{WHEEL_R}" mass="0.1" friction="1.1 0.02 0.001" '
                   f'rgba="0 0 0 0" {BODY_COLLIDE}/></body>')
        acts += (f'<velocity name="{name}" joint="{name}" kv="{torque * 4:.2f}" '
                 f'forcerange="{-torque:.3f} {torque:.3f}"/>')
    spec = WheelSpec(joints=["wheel_l", "wheel_r"], radius=WHEEL_R, track=2 * (hy + 0.035),
                     max_wheel_speed=shape.max_speed / WHEEL_R * 1.25, max_torque=torque,
                     left=[0], right=[1])
    return bodies, acts, spec


def build_base(robot: str, kind: RobotKind, workload_g: int, start: tuple[float, float],
               yaw: float, control_dt: float) -> Built:
    """A ground base, tray or arm on top: on two driven wheels (car, carwitharm, forklift...),
    or planar (x, y, yaw joints driven by velocity actuators: the human walker)."""
    shape = BASES.get(kind, BASES[RobotKind.OTHER])
    speed = shape.max_speed
    wheels = None
    if kind is RobotKind.HUMAN:
        joints = ('<joint name="bx" type="slide" axis="1 0 0" damping="5"/>'
                  '<joint name="by" type="slide" axis="0 1 0" damping="5"/>'
                  '<joint name="byaw" type="hinge" axis="0 0 1" damping="5"/>')
        acts = ('<velocity name="bx" joint="bx" kv="400" forcerange="-150 150"/>'
                '<velocity name="by" joint="by" kv="400" forcerange="-150 150"/>'
                '<velocity name="byaw" joint="byaw" kv="200" forcerange="-60 60"/>')
        names = ["bx", "by", "byaw"]
        inner = _chassis(kind, shape)
    else:
        wheel_bodies, acts, wheels = wheels_xml(shape, kind, workload_g)
        joints = '<freejoint name="free"/>'
        names = list(wheels.joints)
        inner = _chassis(kind, shape) + wheel_bodies
    arm = None
    if kind is RobotKind.CARWITHARM:
        top = shape.z + shape.half[2] + ARM_COLUMN
        body, arm_acts, arm = arm_xml(workload_g)
        inner += (f'<geom type="cylinder" size="0.05 {ARM_COLUMN / 2}" pos="{ARM_ON_BASE[0]} '
                  f'{ARM_ON_BASE[1]} {top - ARM_COLUMN / 2}" rgba="0.3 0.3 0.35 1" {NO_COLLIDE}/>'
                  f'<frame pos="{ARM_ON_BASE[0]} {ARM_ON_BASE[1]} {top}">{body}</frame>')
        arm = arm.model_copy(update={"mount": (ARM_ON_BASE[0], ARM_ON_BASE[1], top)})
        acts += arm_acts
        names += list(ARM_JOINTS)
    elif shape.tray_top is not None:
        tray, tray_act = _tray(shape, workload_g)
        inner += tray
        acts += tray_act
        names.append("tray")
    # The root stays world-aligned so the slides move along world x and y; the world sets the
    # yaw joint to `yaw` after adding the robot.
    xml = _wrap(f'<body name="root">{joints}{inner}</body>', acts,
                FINGER_COUPLING if arm is not None else "")
    base = BaseSpec(drive="wheels" if wheels else "planar", wheels=wheels, max_speed=speed,
                    max_yaw_rate=1.5, half_length=shape.half[0] + 0.05,
                    half_width=shape.half[1] + 0.05, tray_z=shape.tray_top,
                    tray_dx=shape.tray_dx,
                    tray_stroke=TRAY_STROKE if shape.tray_top is not None else 0.0)
    desc = RobotDescription(robot=robot, kind=kind, workload=workload_g,
                            start=(start[0], start[1], 0.0), start_yaw=yaw, actuators=names,
                            arm=arm, base=base, control_dt=control_dt)
    return Built(xml, desc)


DRONE_MASS = 1.2
DRONE_ARM = 0.17
DRONE_YAW = 0.02
DRONE_FOOT = 0.06


def build_drone(robot: str, workload_g: int, start: tuple[float, float, float],
                control_dt: float) -> Built:
    """A quadrotor: a free body, four thrusts along its z axis, a tray on top."""
    m, a = DRONE_MASS, DRONE_ARM
    thrust = MARGIN * (m + workload_g / 1000.0) * G / 4 * 1.1
    tx = 0.1
    rotors = "".join(
        f'<site name="{r}" pos="{sx * a} {sy * a} 0.01" size="0.01"/>'
        f'<geom type="cylinder" size="0.07 0.004" pos="{sx * a} {sy * a} 0.02" '
        f'rgba="0.6 0.6 0.65 0.5" mass="0.01" {NO_COLLIDE}/>'
        for r, (sx, sy) in zip(ROTORS, ((1, 1), (-1, 1), (-1, -1), (1, -1)), strict=True))
    walls = "".join(
        f'<geom type="box" size="{sx} {sy} 0.015" pos="{px} {py} 0.05" mass="0.01" '
        f'rgba="0.3 0.3 0.3 1" {BODY_COLLIDE}/>'
        for sx, sy, px, py in ((tx, 0.005, 0, tx), (tx, 0.005, 0, -tx), (0.005, tx, tx, 0),
                               (0.005, tx, -tx, 0)))
    body = f"""<body name="root" pos="{start[0]} {start[1]} {start[2] + DRONE_FOOT}">
 <joint name="free" type="free" damping="0.05"/>
 <geom name="body" type="box" size="0.08 0.08 0.03" mass="{m * 0.7}" rgba="0.2 0.2 0.25 1"
       {BODY_COLLIDE}/>
 <geom name="tray" type="box" size="{tx} {tx} 0.005" pos="0 0 0.035" mass="{m * 0.1}"
       rgba="0.35 0.35 0.35 1" friction="{FRICTION} 0.01 0.001" {BODY_COLLIDE}/>
 {walls}
 <geom type="capsule" fromto="{-a} {-a} 0 {a} {a} 0" size="0.01" mass="{m * 0.05}"
       rgba="0.2 0.2 0.25 1" {NO_COLLIDE}/>
 <geom type="capsule" fromto="{-a} {a} 0 {a} {-a} 0" size="0.01" mass="{m * 0.05}"
       rgba="0.2 0.2 0.25 1" {NO_COLLIDE}/>
 <geom name="foot" type="box" size="0.03 0.03 0.03" pos="0 0 -0.03" mass="{m * 0.05}"
       rgba="0.1 0.1 0.1 1" {BODY_COLLIDE}/>
 {rotors}
</body>"""
    signs = (1, -1, 1, -1)
    acts = "".join(f'<motor name="{r}" site="{r}" gear="0 0 1 0 0 {s * DRONE_YAW}" '
                   f'ctrlrange="0 {thrust:.4f}"/>' for r, s in zip(ROTORS, signs, strict=True))
    drone = DroneSpec(mass=m, inertia=(0.0074, 0.0043, 0.0043), arm=a, yaw_coef=DRONE_YAW,
                      max_thrust=thrust, tray_z=0.04, foot_z=DRONE_FOOT)
    desc = RobotDescription(robot=robot, kind=RobotKind.DRONE, workload=workload_g,
                            start=start, actuators=list(ROTORS), drone=drone,
                            control_dt=control_dt)
    return Built(_wrap(body, acts), desc)
