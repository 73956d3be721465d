"""The feature layout of manipulation policies: what a recorded frame holds and what a policy
is fed at run time, one definition for both (lerobot feature names, float32 vectors).

- `observation.state`: the arm's five joint angles and two finger openings (7).
- `observation.environment_state`: the skill's target in the arm's own frame (rotated by the
  mount's yaw, relative to the shoulder foot): the object's centre (3), cos and sin of twice its
  yaw (a two-finger grasp is symmetric under a half turn), its half height and half width, then
  where it goes (3): the object's own spot for pick and wipe, the probed spot for place; then
  the same two points relative to the tool centre (3 + 3, arm frame) and cos and sin of twice
  the yaw between the gripper's closing direction and the object (18). The relative terms are
  servo errors that a policy reads almost linearly (zero when the hand is on the object and
  aligned with it): the grasp is precise without the network learning the forward kinematics.
  Last the same errors in joint space: the arm's own inverse kinematics to above the object
  (5, the roll across its yaw) and above the goal (joints 1-4), minus the joints now; zeros
  where the point is out of reach (27). The policy still learns when to go where, at what
  height, when to close and lift: the phases of the skill.
- `action`: the seven joint targets the arm is commanded at the control rate (recorded so). A
  policy may learn them in another frame (`actions` in its fleet_policy.json, `chunk_actions`):
  `delta`, each arm joint's target minus its angle in the same frame (the servo error, a few
  hundredths of a radian); `relative`, each target of a predicted chunk minus the joints observed
  when it was predicted (the motion from here, as UMI/pi0 do); `object` / `goal`, each target of
  a chunk minus the IK solution above the object / the goal at prediction time (q plus the
  joint errors above; q where out of reach): near the object the residual is small whatever the
  object's azimuth, where absolute joint-1 targets spread over radians and blur the grasp by
  centimetres. The fingers stay absolute.

No torch here: the sim driver imports this without the [policy] extra.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from protocol.sim import ArmSpec, Observation

from ..drivers.sim_control import ArmModel, Unreachable

STATE = "observation.state"
ENV = "observation.environment_state"
ACTION = "action"
IMAGE_PREFIX = "observation.images."
STATE_NAMES = ("j1", "j2", "j3", "j4", "j5", "finger_l", "finger_r")
ENV_NAMES = ("obj_x", "obj_y", "obj_z", "obj_cos2yaw", "obj_sin2yaw", "obj_half_height",
             "obj_half_width", "goal_x", "goal_y", "goal_z", "obj_dx", "obj_dy", "obj_dz",
             "goal_dx", "goal_dy", "goal_dz", "grip_cos2yaw", "grip_sin2yaw",
             *(f"obj_dq{i}" for i in range(1, 6)), *(f"goal_dq{i}" for i in range(1, 5)))
APPROACH = 0.1  # the joint errors aim the tool centre this far above the object's top
ACTION_NAMES = tuple(f"{j}.target" for j in STATE_NAMES)
MANIPULATION_SKILLS = ("pick", "place", "wipe")
# what a policy's actions are (see above)
ABSOLUTE, DELTA, RELATIVE, OBJECT, GOAL = "absolute", "delta", "relative", "object", "goal"
ACTION_FRAMES = (ABSOLUTE, DELTA, RELATIVE, OBJECT, GOAL)
RELATIVE_JOINTS = 5  # the arm joints made relative; the finger targets stay absolute


@dataclass(frozen=True, slots=True)
class Target:
    """What a manipulation skill acts on: an object and where it goes (world frame)."""

    obj: str
    goal: tuple[float, float, float]


def features(cameras: Sequence[str] = (), height: int = 0, width: int = 0) -> dict:
    """The LeRobotDataset feature specification of a recording."""
    out = {
        STATE: {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": list(STATE_NAMES)},
        ENV: {"dtype": "float32", "shape": (len(ENV_NAMES),), "names": list(ENV_NAMES)},
        ACTION: {"dtype": "float32", "shape": (len(ACTION_NAMES),), "names": list(ACTION_NAMES)},
    }
    for cam in cameras:
        out[IMAGE_PREFIX + cam] = {"dtype": "image", "shape": (height, width, 3),
                                   "names": ["height", "width", "channels"]}
    return out


_OBJ_DQ = ENV_NAMES.index("obj_dq1")
_GOAL_DQ = ENV_NAMES.index("goal_dq1")


def reference(state, env, frame: str):
    """The five joint angles an action frame's arm targets are relative to, per row (numpy
    arrays of STATE_NAMES and ENV_NAMES rows; zeros for absolute actions)."""
    import numpy as np

    q = np.array(state[..., :RELATIVE_JOINTS], dtype=np.float64)
    if frame == ABSOLUTE:
        return np.zeros_like(q)
    if frame == OBJECT:
        q += env[..., _OBJ_DQ:_OBJ_DQ + RELATIVE_JOINTS]
    elif frame == GOAL:
        q[..., :4] += env[..., _GOAL_DQ:_GOAL_DQ + 4]
    return q


def chunk_actions(action, state, env, idx, frame: str):
    """Training chunks in a policy's action frame: `action`, `state` and `env` are a
    recording's rows (numpy), `idx` the (frames, chunk) rows of each frame's chunk. A delta
    action is relative to its own row, the others to the chunk's first row."""
    out = action[idx]
    ref = reference(state, env, frame)
    out[..., :RELATIVE_JOINTS] -= ref[idx] if frame == DELTA else ref[:, None]
    return out


def state_vector(obs: Observation) -> list[float]:
    if len(obs.q) < len(STATE_NAMES):
        raise ValueError(f"{obs.robot}: the observation has no arm joints")
    return [float(v) for v in obs.q[:len(STATE_NAMES)]]


def arm_frame(spec: ArmSpec, base: Sequence[float], on_base: bool
              ) -> tuple[tuple[float, float, float], float]:
    """Origin and yaw of the arm's frame in the world (the shoulder-yaw foot)."""
    if not on_base:
        return spec.mount, spec.mount_yaw
    w, x, y, z = base[3:7]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    mx, my, mz = spec.mount
    c, s = math.cos(yaw), math.sin(yaw)
    return (base[0] + c * mx - s * my, base[1] + s * mx + c * my, base[2] + mz), \
        yaw + spec.mount_yaw


def env_vector(obs: Observation, spec: ArmSpec, target: Target, on_base: bool = False
               ) -> list[float]:
    o = obs.objects.get(target.obj)
    if o is None:
        raise ValueError(f"there is no object {target.obj} in this world")
    origin, yaw = arm_frame(spec, obs.base, on_base)
    c, s = math.cos(-yaw), math.sin(-yaw)

    def local(p: Sequence[float]) -> list[float]:
        dx, dy, dz = (p[i] - origin[i] for i in range(3))
        return [c * dx - s * dy, s * dx + c * dy, dz]

    x, y, z, oyaw, hh, hw = o[:6]
    rel = 2 * (oyaw - yaw)
    obj, goal = local((x, y, z)), local(target.goal)
    arm = ArmModel(spec, on_base)
    tcp = local(arm.fk(obs.q, arm.frame(obs.base)))
    # the gripper closes across yaw + q1 - q5 (sim_control.ArmModel.ik's roll)
    grip = 2 * (oyaw - (yaw + obs.q[0] - obs.q[4]))
    frame = arm.frame(obs.base)
    q_obj = _joint_error(arm, frame, obs.q, (x, y, z + hh + APPROACH), oyaw)
    q_goal = _joint_error(arm, frame, obs.q, (target.goal[0], target.goal[1],
                                              target.goal[2] + 2 * hh + APPROACH), 0.0)[:4]
    return [*obj, math.cos(rel), math.sin(rel), hh, hw, *goal,
            *(a - b for a, b in zip(obj, tcp, strict=True)),
            *(a - b for a, b in zip(goal, tcp, strict=True)), math.cos(grip), math.sin(grip),
            *q_obj, *q_goal]


def _joint_error(arm: ArmModel, frame, q: Sequence[float], p, grasp_yaw: float
                 ) -> list[float]:
    """IK(p) - q for the five arm joints (joint 1 wrapped to +-pi, the roll to +-pi/2)."""
    try:
        goal = arm.ik(tuple(p), grasp_yaw, frame)
    except Unreachable:
        return [0.0] * 5
    d = [g - v for g, v in zip(goal, q[:5], strict=True)]
    d[0] = (d[0] + math.pi) % (2 * math.pi) - math.pi
    d[4] = (d[4] + math.pi / 2) % math.pi - math.pi / 2
    return d
