"""The physical skills of the sim driver, run as controllers on the observation stream.

Every skill reads what it needs from observations (object poses, contacts, joint angles),
commands the robot tick by tick, and judges its own success from what the physics did: an
object really rose with the gripper, really rests where it was put, the tool really slid over
the spill. Failures carry the reason and the measurement behind it. Arm skills live in
sim_arm.py, locomotion and flight in sim_mobile.py, learned policies in sim_policy.py; this
class holds what they share.
"""

from __future__ import annotations

from collections.abc import Callable

from protocol.messages import SkillErrorCode as E
from protocol.sim import Layout, Observation, RobotDescription

from .sim_arm import OBJECT_SKILLS, ArmSkills, fail
from .sim_control import ArmModel
from .sim_drive import Drive
from .sim_link import Lockstep
from .sim_mobile import MobileSkills
from .sim_policy import PolicySkills

__all__ = ["OBJECT_SKILLS", "SimSkills"]


class SimSkills(ArmSkills, MobileSkills, PolicySkills):
    """Skill routines for one robot; `session()` opens the lockstep around each."""

    def __init__(self, desc: RobotDescription, layout: Layout,
                 session: Callable[[], Lockstep], position: str,
                 locomotion: str | None = None) -> None:
        self.desc = desc
        self.layout = layout
        self.session = session
        self.position = position
        self.holding: str | None = None
        self.arm = ArmModel(desc.arm, on_base=desc.base is not None) if desc.arm else None
        self.arm_cmd: list[float] | None = None
        self.grasp_dz = 0.0
        self.probe = None  # set by the driver: (position, ignore) -> ProbeReply
        self.policies = {}  # skill -> a loaded learned policy that runs it instead
        self.drive = Drive(desc, locomotion) if desc.base is not None else None

    def _object(self, obs: Observation, name: str) -> list[float]:
        o = obs.objects.get(name)
        if o is None:
            raise fail(E.BAD_ARGS, f"there is no object {name} in this world")
        return o
