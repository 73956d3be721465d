"""Messages between a MuJoCo world process and the sim drivers (keys under NS/sim/...).

The world owns the physics of one site; each robot's driver runs its controllers on the
observation stream and answers every observation of a tick with a command for that tick
(lockstep), so a run with a seed is reproducible whatever the machine's speed.

Lockstep: a Command with `active=True` from a robot the world holds only activates it (its
controls are ignored): the world sends that tick's Observation and waits for the robot's Command
of the same tick before stepping, every tick, until a Command with `active=False` hands the robot
back to the world's hold (joints keep their targets, a base stops). A Command for another tick is
dropped. A controller silent for the world's timeout is put on hold.

Keys (built with `Keys.sim(...)`):
- `sim/clock`              publisher   SimClock
- `sim/spawn`              queryable   SpawnRequest -> SpawnReply (hot-adds a robot)
- `sim/layout`             queryable   LayoutQuery -> Layout
- `sim/probe`              queryable   ProbeRequest -> ProbeReply
- `sim/control`            queryable   SimControl -> Ack
- `sim/objects`            publisher   ObjectStates (also a queryable: the current states)
- `sim/robot/{name}/obs`   publisher   Observation
- `sim/robot/{name}/cmd`   subscriber  Command
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from .site import ObjectName, PositionName, RobotKind, RobotName, WireModel

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
Floats = Annotated[list[float], Field(max_length=64)]
Names = Annotated[list[ObjectName], Field(max_length=256)]


class SimClock(WireModel):
    t: float = Field(ge=0, description="simulated seconds since the world started")
    tick: int = Field(ge=0)
    rtf: float = Field(ge=0, description="simulated over wall seconds, over the last second")
    fast: bool = False  # stepping as fast as the controllers allow
    robots: list[RobotName] = Field(default_factory=list, max_length=256)


class SpawnRequest(WireModel):
    robot: RobotName
    kind: RobotKind
    workload: int = Field(ge=0, le=10_000_000, description="grams")
    position: PositionName


class ArmSpec(WireModel):
    """What an arm's controller must know: a robot description, as a URDF would give."""

    mount: Vec3  # shoulder-yaw axis foot: world frame (stationary) or base frame (on a base)
    mount_yaw: float = 0.0
    links: tuple[float, float, float, float]  # shoulder height, upper arm, forearm, wrist-to-tcp
    joint_lo: Floats
    joint_hi: Floats
    finger_open: float = Field(gt=0, description="largest opening of one finger, metres")
    grip_force: float = Field(ge=0, description="newtons per finger")
    torque: Floats  # actuator force limits of the arm joints


class LegSpec(WireModel):
    """A quadruped's legs (legged-robot convention: FL, FR, RL, RR; hip abduction, hip pitch,
    knee per leg), what its gait controller and a learned locomotion policy need."""

    joints: list[str] = Field(min_length=12, max_length=12)
    hips: list[Vec2] = Field(min_length=4, max_length=4)  # hip centres in the body frame
    abduct: float = Field(ge=0, description="hip-to-thigh lateral offset, metres")
    thigh: float = Field(gt=0)
    shin: float = Field(gt=0)
    stand: list[float] = Field(min_length=12, max_length=12)  # default joint angles
    stand_height: float = Field(gt=0, description="body centre above the ground standing")
    foot_radius: float = Field(gt=0)


class WheelSpec(WireModel):
    """Driven wheels: differential drive (two wheels, skid steering) on a free chassis."""

    joints: list[str] = Field(min_length=2, max_length=8)
    radius: float = Field(gt=0)
    track: float = Field(gt=0, description="distance between the left and right wheels")
    max_wheel_speed: float = Field(gt=0, description="rad/s")
    max_torque: float = Field(gt=0, description="N m per driven wheel")
    left: list[int] = Field(max_length=4)  # indices into joints
    right: list[int] = Field(max_length=4)


class BaseSpec(WireModel):
    drive: Literal["planar", "legs", "wheels"] = "planar"  # planar: joints pushed (the human)
    legs: LegSpec | None = None
    wheels: WheelSpec | None = None
    max_speed: float = Field(gt=0)
    max_yaw_rate: float = Field(gt=0)
    half_length: float = Field(gt=0)
    half_width: float = Field(gt=0)
    tray_z: float | None = None  # world height of the tray's top when unloaded
    tray_dx: float = 0.0  # tray centre ahead of the base centre
    tray_stroke: float = 0.0  # how far the tray sinks under a load its lift cannot hold


class DroneSpec(WireModel):
    mass: float = Field(gt=0, description="kg, tray included")
    inertia: Vec3
    arm: float = Field(gt=0, description="rotor offset along x and y from the centre")
    yaw_coef: float = Field(gt=0, description="yaw torque per newton of thrust")
    max_thrust: float = Field(gt=0, description="newtons per rotor")
    tray_z: float = Field(description="tray top above the body origin")
    foot_z: float = Field(description="body origin above the ground when landed")


class RobotDescription(WireModel):
    robot: RobotName
    kind: RobotKind
    workload: int = Field(ge=0)
    start: Vec3
    start_yaw: float = 0.0
    actuators: list[str] = Field(default_factory=list, max_length=64)
    arm: ArmSpec | None = None
    base: BaseSpec | None = None
    drone: DroneSpec | None = None
    control_dt: float = Field(gt=0)


class LayoutPosition(WireModel):
    name: PositionName
    workspace: str
    xyz: Vec3  # the position's site: where an object placed there rests (its bottom)
    surface: Literal["floor", "top"]
    approach: Vec2  # where a ground robot's centre stands to serve this position
    facing: float = 0.0  # the yaw it faces there


class LayoutFurniture(WireModel):
    workspace: str
    kind: str
    center: Vec2
    size: Vec3  # full width (x), depth (y), height (z)
    mount: Vec3 | None = None  # where a stationary arm on this furniture stands


class Layout(WireModel):
    site: str
    positions: list[LayoutPosition] = Field(max_length=4096)
    furniture: list[LayoutFurniture] = Field(max_length=1024)
    aisle_y: float  # a clear lane in front of all furniture
    bounds: tuple[float, float, float, float]  # x_min, y_min, x_max, y_max

    def position(self, name: str) -> LayoutPosition | None:
        return next((p for p in self.positions if p.name == name), None)


class LayoutQuery(WireModel):
    pass


class SpawnReply(WireModel):
    description: RobotDescription
    layout: Layout
    first: Observation


class Observation(WireModel):
    """One robot's sensors at the start of a tick; answer it with the Command of that tick."""

    robot: RobotName
    tick: int = Field(ge=0)
    t: float = Field(ge=0)
    base: Floats  # x, y, z, qw, qx, qy, qz of the base (the mount, for a stationary arm)
    base_vel: Floats  # linear (world frame) then angular (body frame)
    q: Floats = Field(default_factory=list)  # arm joints then the two fingers
    qd: Floats = Field(default_factory=list)
    tray: float | None = None  # tray lift joint (0 = up; negative = sunk)
    effort: Floats = Field(default_factory=list)  # actuator forces, description.actuators order
    touching: dict[str, Names] = Field(default_factory=dict)  # finger_l/finger_r/tray/body
    objects: dict[ObjectName, Floats] = Field(default_factory=dict)  # x, y, z, yaw
    contact: dict[ObjectName, Floats] = Field(default_factory=dict)  # rub m, twist rad, press N
    bumped: list[str] = Field(default_factory=list, max_length=64)  # robots/furniture its base hit
    legs_q: Floats = Field(default_factory=list)  # a legged robot's twelve joints (LegSpec order)
    legs_qd: Floats = Field(default_factory=list)
    wheels_qd: Floats = Field(default_factory=list)  # wheel speeds, rad/s (WheelSpec order)


class Command(WireModel):
    robot: RobotName
    tick: int = Field(ge=0)
    active: bool = True  # False hands the robot back to the world's hold (lockstep ends)
    arm: Floats | None = None  # arm joint targets then the two finger targets
    base_vel: Floats | None = None  # vx, vy (world frame), yaw rate
    tray: float | None = None
    rotors: Floats | None = None  # thrust per rotor, newtons
    legs: Floats | None = None  # twelve leg joint targets, radians (LegSpec order)
    wheels: Floats | None = None  # wheel speed targets, rad/s (WheelSpec order)

    @model_validator(mode="after")
    def _sizes(self) -> Command:
        if self.base_vel is not None and len(self.base_vel) != 3:
            raise ValueError("base_vel takes 3 numbers: vx, vy, yaw rate")
        if self.legs is not None and len(self.legs) != 12:
            raise ValueError("legs takes 12 joint targets")
        if any(not math.isfinite(v) for v in [*(self.legs or ()), *(self.wheels or ())]):
            raise ValueError("legs and wheels take finite numbers")
        if self.rotors is not None and len(self.rotors) != 4:
            raise ValueError("rotors takes 4 thrusts")
        return self


class ObjectState(WireModel):
    name: ObjectName
    xyz: Vec3
    quat: tuple[float, float, float, float]
    support: str | None = None  # what it rests on: a workspace, a robot, 'floor', or None
    rub: float = 0.0  # metres of tool sliding over it, all robots together
    twist: float = 0.0
    press: float = 0.0


class ObjectStates(WireModel):
    t: float = Field(ge=0)
    tick: int = Field(ge=0)
    objects: list[ObjectState] = Field(max_length=4096)


class ProbeRequest(WireModel):
    position: PositionName
    ignore: ObjectName | None = None  # the object the asker holds: not an obstacle there


class ProbeReply(WireModel):
    position: PositionName
    xyz: Vec3  # where to put an object's bottom: a carrier's tray top if one stands there
    occupant: RobotName | None = None
    objects: Names = Field(default_factory=list)  # objects resting within the position's reach


class SimControl(WireModel):
    action: Literal["stop", "frame", "pause", "resume"]
    path: str | None = Field(default=None, max_length=1024)  # where 'frame' writes its PNG


SpawnReply.model_rebuild()

CARWITHARM_REACH = 0.5  # a mobile manipulator stands this far short of a floor spot it serves


def stand_point(desc: RobotDescription, pos: LayoutPosition) -> tuple[float, float, float]:
    """Where a ground robot's centre stands (x, y, yaw) to serve a position.

    A carrier puts its tray centre on the spot (floor) or on the approach point (furniture);
    a mobile manipulator stands at the approach point, or short of a floor spot by its reach.
    Shared by the world (where a robot appears) and the sim driver (where it drives).
    """
    yaw = pos.facing
    cx, cy = pos.xyz[:2] if pos.surface == "floor" else pos.approach
    ahead = 0.0
    if desc.arm is not None:
        ahead = CARWITHARM_REACH if pos.surface == "floor" else 0.0
    elif desc.base is not None:
        ahead = desc.base.tray_dx
    return (cx - ahead * math.cos(yaw), cy - ahead * math.sin(yaw), yaw)

# Leg geometry, shared like stand_point: the world authors the dog's standing pose with it, the
# sim driver's gait controller places the feet with it.
def sagittal_ik(x: float, z: float, l1: float, l2: float) -> tuple[float, float]:
    """Hip pitch and knee angles putting the foot at (x, z) from the hip pitch axis (z < 0);
    the knee bends backwards (knee angle negative). Out of reach: the nearest reachable point."""
    u, w = -x, -z
    r = min(max(math.hypot(u, w), abs(l1 - l2) + 1e-3), l1 + l2 - 1e-4)
    a = math.atan2(u, w)
    cos_k = (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    knee = -math.acos(max(-1.0, min(1.0, cos_k)))
    hip = a - math.atan2(l2 * math.sin(knee), l1 + l2 * math.cos(knee))
    return hip, knee


def leg_ik(foot: tuple[float, float, float], side: float, spec: LegSpec) -> list[float]:
    """Joint angles (abduct, hip, knee) of one leg for a foot at `foot` from its hip centre
    (body frame); `side` is +1 for a left leg, -1 for a right one."""
    x, y, z = foot
    s = side * spec.abduct
    d = math.sqrt(max(1e-6, y * y + z * z - s * s))
    abduct = math.atan2(y, -z) - math.atan2(s, d)
    hip, knee = sagittal_ik(x, -d, spec.thigh, spec.shin)
    return [abduct, hip, knee]


MODELS = (SimClock, SpawnRequest, SpawnReply, LayoutQuery, Layout, Observation, Command,
          ObjectStates, ProbeRequest, ProbeReply, SimControl)


def _register() -> None:
    from .codec import register

    for cls in MODELS:
        register(cls)


_register()
