"""Arm skills run by a learned policy (a lerobot saved-policy folder), closed loop.

A mixin of SimSkills. Each control tick the observation is turned into the policy's features
(robot_agent.policies.features, the layout the demonstrations were recorded in), the policy's
`select_action` gives the seven joint targets, and the lockstep sends them; the skill's own
success checks watch the physics (the object really rose in the grip; it rests at the goal;
the spill was rubbed), so a policy succeeds or fails on the same terms as the scripted
controller, with the same timeout, cancel and workload limits (actuator limits come from the
workload; an object too heavy slips or saturates the joints whoever commands them).
"""

from __future__ import annotations

import math

from protocol.messages import SkillErrorCode as E
from protocol.sim import Observation

from ..driver import SkillOutcome
from ..policies.features import Target, env_vector, state_vector
from .sim_arm import LIFT, RUB_NEEDED, fail, xyz_text
from .sim_link import Lockstep

SETTLED_S = 0.3  # the success condition must hold this long
DEFAULT_MAX_S = 40.0  # a policy folder without a step budget runs at most this long
PLACED_CLEARANCE = 0.06  # the hand this far above the placed object: it let go and retreated


class PolicySkills:
    policies: dict  # skill -> a loaded policy (LerobotPolicy or anything with reset/act)
    camera = None  # an optional callback giving this tick's images (in-process worlds)

    def run_policy(self, skill: str, arg: str) -> SkillOutcome:
        self._need_arm(skill)
        runner = self.policies[skill]
        if skill == "pick" and self.holding:
            raise fail(E.PRECONDITION, f"{self.desc.robot} already holds {self.holding}")
        if skill == "place" and not self.holding:
            raise fail(E.PRECONDITION, f"{self.desc.robot} holds nothing to place")
        with self.session() as ls:
            target = self._policy_target(ls.obs, skill, arg)
            check = {"pick": self._pick_done, "place": self._place_done,
                     "wipe": self._wipe_done}[skill](ls.obs, target)
            runner.reset()
            steps = runner.max_steps or round(DEFAULT_MAX_S / self.desc.control_dt)
            held_since = None
            for _ in range(steps):
                images = self.camera() if runner.cameras and self.camera else None
                action = runner.act(state_vector(ls.obs), env_vector(
                    ls.obs, self.desc.arm, target, self.desc.base is not None), images)
                self.arm_cmd = list(action[:7])
                ls.step(arm=self.arm_cmd)
                if check(ls.obs):
                    held_since = ls.obs.t if held_since is None else held_since
                    if ls.obs.t - held_since >= SETTLED_S:
                        return self._policy_success(ls, skill, target, runner)
                else:
                    held_since = None
            raise self._policy_failure(ls, skill, target, steps)

    def _policy_target(self, obs: Observation, skill: str, arg: str) -> Target:
        if skill == "place":
            obj = self.holding
            if obj not in obs.objects:
                raise fail(E.BAD_ARGS, f"there is no object {obj} in this world")
            return Target(obj, tuple(self.probe(arg, obj).xyz))
        o = self._object(obs, arg)
        return Target(arg, (o[0], o[1], o[2] - o[4]))

    # --- success conditions, one per skill ------------------------------------------------------
    def _pick_done(self, obs0: Observation, target: Target):
        z0 = obs0.objects[target.obj][2]
        return lambda obs: (self._gripped(obs, target.obj)
                            and obs.objects[target.obj][2] - z0 > 0.9 * LIFT)

    def _place_done(self, obs0: Observation, target: Target):
        def done(obs: Observation) -> bool:
            x, y, z, _, hh = obs.objects[target.obj][:5]
            near = math.hypot(x - target.goal[0], y - target.goal[1]) < 0.06
            resting = -0.03 < target.goal[2] - (z - hh) < 0.07
            free = not any(target.obj in obs.touching.get(f, []) for f in ("finger_l", "finger_r"))
            clear = self._tcp(obs)[2] - (z + hh) > PLACED_CLEARANCE
            return near and resting and free and clear
        return done

    def _wipe_done(self, obs0: Observation, target: Target):
        rub0 = obs0.contact.get(target.obj, [0.0])[0]
        return lambda obs: (obs.contact.get(target.obj, [0.0])[0] - rub0 >= RUB_NEEDED
                            and self._tcp(obs)[2] - obs.objects[target.obj][2] > 0.08)

    # --- outcomes ------------------------------------------------------------------------------
    def _policy_success(self, ls: Lockstep, skill: str, target: Target, runner) -> SkillOutcome:
        obs = ls.obs
        how = f"by the {runner.type} policy"
        if skill == "pick":
            self.holding = target.obj
            self.grasp_dz = self._tcp(obs)[2] - obs.objects[target.obj][2]
            return SkillOutcome.success(f"picked {target.obj} {how}", sim_s=ls.elapsed,
                                        policy_ms=runner.last_latency_s * 1000)
        if skill == "place":
            self.holding = None
            x, y = obs.objects[target.obj][:2]
            err = math.hypot(x - target.goal[0], y - target.goal[1])
            return SkillOutcome.success(f"placed {target.obj} {how}", error_m=err,
                                        sim_s=ls.elapsed)
        return SkillOutcome.success(f"wiped {target.obj} {how}", sim_s=ls.elapsed)

    def _policy_failure(self, ls: Lockstep, skill: str, target: Target, steps: int):
        obs = ls.obs
        o = obs.objects[target.obj]
        where = f"{target.obj} is at {xyz_text(o)}"
        spent = f"after {steps * self.desc.control_dt:.1f} s of the policy"
        if skill == "pick":
            if self._gripped(obs, target.obj):
                why = "its joints saturated" if self._saturated(obs) else "it slipped"
                return fail(E.TOO_HEAVY, f"{target.obj} did not rise {LIFT * 100:.0f} cm in "
                                         f"the grip {spent} ({why}): too heavy, or the policy "
                                         f"let it sag; {where}")
            return fail(E.GRASP_FAILED, f"the policy did not grasp {target.obj} {spent}; {where}")
        if skill == "place":
            if not self._gripped(obs, target.obj):
                self.holding = None
            return fail(E.GRASP_FAILED, f"{target.obj} did not come to rest at the goal "
                                        f"{xyz_text(target.goal)} {spent}; {where}")
        return fail(E.PRECONDITION, f"the policy did not rub {target.obj} enough {spent}")
