"""The legged dog and the wheeled bases, authored here as MJCF (free bodies on the floor).

Dog: a trunk with four legs (FL, FR, RL, RR), each with hip abduction, hip pitch and knee
joints under position actuators (twelve in all), round feet with friction, and the tray on its
back. Joint torques are sized for the trunk plus `MARGIN` times the workload, so a load over the
workload makes the legs sag: the tray sinks and the dog may go down.

Wheeled bases (car, carwitharm, forklift): a free chassis on two driven wheels (velocity
actuators, torque sized for the mass it carries) and two passive casters; differential drive.
A slipping wheel spins faster than the chassis moves; a stalled one saturates its torque.
"""

from __future__ import annotations

from protocol.sim import BaseSpec, LegSpec, RobotDescription, sagittal_ik
from protocol.site import RobotKind

from . import robots as R

LEGS = ("FL", "FR", "RL", "RR")
LEG_JOINTS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("abduct", "hip", "knee"))
HIP_X, HIP_Y = 0.24, 0.10
ABDUCT = 0.06
THIGH = SHIN = 0.25
FOOT_R = 0.022
STAND_DEPTH = 0.36  # foot below the hip when standing
TRUNK_HALF = (0.30, 0.13, 0.06)
TRUNK_KG = 11.0
LEG_KG = (0.6, 0.9, 0.3)  # hip housing, thigh, shin
TRAY_POST = 0.05  # the tray rides this far above the trunk: room to sink under an overload


def _stand() -> list[float]:
    hip, knee = sagittal_ik(0.0, -STAND_DEPTH, THIGH, SHIN)
    return [0.0, hip, knee] * 4


def _leg(name: str, hx: float, hy: float, side: float, torque: list[float]) -> tuple[str, str]:
    dark = 'rgba="0.2 0.2 0.22 1"'
    hip_kg, thigh_kg, shin_kg = LEG_KG
    return f"""
<body name="{name}_hip" pos="{hx} {hy} 0">
 <joint name="{name}_abduct" axis="1 0 0" range="-0.8 0.8" damping="1" armature="0.01"/>
 <geom type="cylinder" size="0.04 0.03" euler="1.5708 0 0" mass="{hip_kg}" {dark}
       {R.NO_COLLIDE}/>
 <body name="{name}_thigh" pos="0 {side * ABDUCT} 0">
  <joint name="{name}_hip" axis="0 1 0" range="-1.6 2.6" damping="1" armature="0.01"/>
  <geom type="capsule" fromto="0 0 0 0 0 {-THIGH}" size="0.025" mass="{thigh_kg}"
        rgba="0.95 0.75 0.2 1" {R.NO_COLLIDE}/>
  <body name="{name}_shin" pos="0 0 {-THIGH}">
   <joint name="{name}_knee" axis="0 1 0" range="-2.7 -0.3" damping="0.8" armature="0.01"/>
   <geom type="capsule" fromto="0 0 0 0 0 {-SHIN}" size="0.018" mass="{shin_kg}" {dark}
         {R.NO_COLLIDE}/>
   <geom name="{name}_foot" type="sphere" size="{FOOT_R}" pos="0 0 {-SHIN}" mass="0.05"
         friction="1.2 0.02 0.001" condim="3" {dark} {R.BODY_COLLIDE}/>
  </body>
 </body>
</body>""", "".join(
        f'<position name="{name}_{j}" joint="{name}_{j}" kp="{kp}" dampratio="1" '
        f'forcerange="{-t:.2f} {t:.2f}"/>' for j, kp, t in zip(
            ("abduct", "hip", "knee"), (400, 700, 700), torque, strict=True))


def _leg_torques(workload_g: int) -> list[float]:
    """Per-joint limits: two stance legs carry the trunk and MARGIN times the workload at
    the knee's lever (the thigh's horizontal reach when crouched), plus what it takes to move."""
    carried = (TRUNK_KG + 4 * sum(LEG_KG) + R.MARGIN * workload_g / 1000.0) * R.G
    knee = carried / 2 * THIGH * 0.75 + 4.0
    return [0.5 * knee + 4.0, knee, knee]


def build_dog(robot: str, workload_g: int, start: tuple[float, float], yaw: float,
              control_dt: float) -> R.Built:
    hx, hy, hz = TRUNK_HALF
    z0 = STAND_DEPTH + FOOT_R
    torque = _leg_torques(workload_g)
    legs, acts = "", ""
    for name, (sx, sy) in zip(LEGS, ((1, 1), (1, -1), (-1, 1), (-1, -1)), strict=True):
        body, act = _leg(name, sx * HIP_X, sy * HIP_Y, sy, torque)
        legs += body
        acts += act
    shape = R.BASES[RobotKind.DOG]
    top = z0 + hz
    # the tray rides on the trunk: its top given from the trunk's centre
    on_back = R.BaseShape(shape.half, shape.z, hz + TRAY_POST, 0.0, shape.max_speed, shape.rgba)
    tray, tray_act = R._tray(on_back, workload_g)
    head = (f'<geom type="box" size="0.07 0.07 0.05" pos="{hx + 0.05} 0 0.04" '
            f'rgba="0.15 0.15 0.15 1" mass="0.5" {R.NO_COLLIDE}/>')
    body = (f'<body name="root" pos="0 0 {z0}"><freejoint name="free"/>'
            f'<geom name="body" type="box" size="{hx} {hy} {hz}" rgba="{shape.rgba}" '
            f'mass="{TRUNK_KG}" {R.BODY_COLLIDE}/>{head}{tray}{legs}</body>')
    xml = R._wrap(body, acts + tray_act)
    legs_spec = LegSpec(joints=list(LEG_JOINTS), hips=[(HIP_X, HIP_Y), (HIP_X, -HIP_Y),
                                                      (-HIP_X, HIP_Y), (-HIP_X, -HIP_Y)],
                        abduct=ABDUCT, thigh=THIGH, shin=SHIN, stand=_stand(),
                        stand_height=z0, foot_radius=FOOT_R)
    base = BaseSpec(drive="legs", legs=legs_spec, max_speed=0.35, max_yaw_rate=0.6,
                    half_length=hx + 0.1, half_width=hy + ABDUCT + 0.05, tray_z=top + TRAY_POST,
                    tray_dx=0.0, tray_stroke=R.TRAY_STROKE)
    desc = RobotDescription(robot=robot, kind=RobotKind.DOG, workload=workload_g,
                            start=(start[0], start[1], 0.0), start_yaw=yaw,
                            actuators=[*LEG_JOINTS, "tray"], base=base, control_dt=control_dt)
    return R.Built(xml, desc)
