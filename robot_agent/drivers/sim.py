"""The sim driver: a robot in a MuJoCo world process (`fleet sim`), driven over NS/sim/... keys.

On open it asks the world to add the robot (hot-add: the world keeps running), then each skill
runs as a controller on the robot's observation stream, in lockstep with the physics (see
sim_world/server.py). The agent code above this driver is the code that drives a real robot.

Robot file:

```yaml
driver: {type: sim,
         policies: {pick: policies/act_pick}, policy_device: cpu, locomotion: dog.pt}
```
It speaks on its agent's session (`attach`: the robot file's `zenoh:` section, TLS included),
in the agent's namespace; options are typed in configs.py (SimConfig).
`policies` names the skills a learned policy runs (a lerobot saved-policy folder each, loaded
when the robot opens; needs the [policy] extra); the other skills stay scripted. `locomotion` is
a learned legged policy (TorchScript `.pt` or ONNX) the dog walks with instead of its trot gait.
"""

from __future__ import annotations

import logging
import threading
import time

import zenoh

from protocol.keys import Keys
from protocol.messages import SkillErrorCode
from protocol.sim import SpawnRequest
from protocol.site import RobotCard, RobotKind

from ..driver import Driver, DriverState, SkillOutcome
from .sim_control import yaw_of
from .sim_link import Lockstep, SimLink, SkillAbort
from .sim_skills import OBJECT_SKILLS, SimSkills

log = logging.getLogger(__name__)


class SimDriver(Driver):
    kind = "sim"

    def __init__(self, query_timeout_s: float = 10.0,
                 robot_kind: str | None = None, policies: dict[str, str] | None = None,
                 policy_device: str = "cpu", locomotion: str | None = None) -> None:
        self._bus: zenoh.Session | None = None  # the agent's session and keys (attach)
        self._keys: Keys | None = None
        self._query_timeout = float(query_timeout_s)
        self._kind_override = RobotKind(robot_kind) if robot_kind else None
        self._link: SimLink | None = None
        self._skills: SimSkills | None = None
        self._lock = threading.Lock()
        self._cancel = threading.Event()
        self._deadline = 0.0
        self._card: RobotCard | None = None
        self._policy_dirs = _policy_dirs(policies)
        self._policy_device = policy_device
        if locomotion is not None and (not isinstance(locomotion, str) or not locomotion):
            raise ValueError("locomotion: give the path of a TorchScript or ONNX policy file")
        self._locomotion = locomotion

    # --- lifecycle -----------------------------------------------------------------------------
    def attach(self, session: zenoh.Session, keys: Keys) -> None:
        self._bus, self._keys = session, keys

    def open(self, card: RobotCard) -> None:
        if self._bus is None or self._keys is None:
            raise RuntimeError(f"{card.name}: the sim driver speaks on its agent's session; "
                               "attach(session, keys) it before open")
        kind = self._kind_override or card.kind
        if kind is RobotKind.OTHER:
            kind = RobotKind.CAR if "moveto" in card.skill_names else RobotKind.ARM
        self._card = card
        link = SimLink(self._keys, self._bus, self._query_timeout)
        try:
            reply = link.open(SpawnRequest(robot=card.name, kind=kind, workload=card.workload,
                                           position=card.position))
        except SkillAbort as exc:
            link.close()
            raise RuntimeError(f"{card.name}: cannot join the simulated world: {exc}") from None
        except Exception:
            link.close()
            raise
        self._link = link
        self._skills = SimSkills(reply.description, reply.layout, self._session, card.position,
                                 self._locomotion)
        self._skills.probe = link.probe
        self._skills.holding = _held(reply.first, card.name)
        self._skills.policies = self._load_policies()
        log.info("%s joined world %s as a %s", card.name, reply.layout.site, kind)

    def _load_policies(self) -> dict:
        if not self._policy_dirs:
            return {}
        from ..policies.lerobot_runner import LerobotPolicy

        loaded = {}
        for skill, path in self._policy_dirs.items():
            loaded[skill] = LerobotPolicy(path, self._policy_device)
            log.info("%s: %s runs the %s policy of %s", self._card.name, skill,
                     loaded[skill].type, path)
        return loaded

    def close(self) -> None:
        if self._link is not None:
            self._link.close()
            self._link = None

    def _session(self) -> Lockstep:
        return Lockstep(self._link, self._cancel, self._deadline, self._skills.desc)

    # --- the Driver interface ------------------------------------------------------------------
    def execute(self, skill: str, args: list[str], cancel: threading.Event,
                timeout_s: float) -> SkillOutcome:
        if self._skills is None:
            return SkillOutcome.failure(SkillErrorCode.DRIVER_ERROR, "the sim driver is not open")
        with self._lock:
            self._cancel = cancel
            self._deadline = time.monotonic() + timeout_s
            try:
                return self._dispatch(skill, args)
            except SkillAbort as exc:
                return SkillOutcome.failure(exc.code, str(exc))

    def _dispatch(self, skill: str, args: list[str]) -> SkillOutcome:
        # the agent checked the arguments against the card (Agent.check_call): not again here
        s = self._skills
        if skill == "moveto":
            return s.moveto(args[0], args[1])
        if skill in s.policies:
            return s.run_policy(skill, args[0])
        if skill == "pick":
            return s.pick(args[0])
        if skill == "place":
            return s.place(args[0])
        if skill in OBJECT_SKILLS:
            return s.object_skill(skill, args[0])
        return SkillOutcome.failure(SkillErrorCode.UNKNOWN_SKILL,
                                    f"the sim driver has no controller for {skill!r}")

    def state(self) -> DriverState:
        s = self._skills
        if s is None or self._link is None:
            return DriverState(position=self._card.position if self._card else "position#0")
        obs = self._link.latest()
        pose = None
        if obs is not None and len(obs.base) >= 7:
            pose = [*obs.base[:3], yaw_of(obs.base[3:7])]
        return DriverState(position=s.position, holding=s.holding, pose=pose)


def _held(obs, robot: str) -> str | None:
    both = set(obs.touching.get("finger_l", [])) & set(obs.touching.get("finger_r", []))
    return sorted(both)[0] if both else None


def _policy_dirs(value) -> dict[str, str]:
    from ..policies.features import MANIPULATION_SKILLS

    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError("policies: give a mapping of skill to policy folder")
    out = {}
    for skill, path in value.items():
        if skill not in MANIPULATION_SKILLS:
            raise ValueError(f"policies: {skill!r} cannot run a learned policy here; "
                             f"give one of {', '.join(MANIPULATION_SKILLS)}")
        if not isinstance(path, str) or not path:
            raise ValueError(f"policies: {skill}: give the policy folder as a path")
        out[skill] = path
    return out
