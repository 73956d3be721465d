"""The kinematic driver: state changes directly after a configurable duration.

For dry runs and scale tests: no physics, no world. It tracks only what a robot knows about
itself (where it is, what it holds) and refuses what it can tell is wrong (picking with a full
gripper, placing with an empty one); where objects are is the planner's world model's business.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping

from protocol.messages import SkillErrorCode
from protocol.site import RobotCard

from ..driver import Driver, DriverState, SkillOutcome
from .configs import KinematicConfig


class KinematicDriver(Driver):
    kind = "kinematic"

    def __init__(self, durations: Mapping[str, float] | None = None, default_s: float = 0.2,
                 fail: Mapping[str, str] | None = None) -> None:
        # one validation, the robot file's (pydantic ValidationError: a ValueError naming the field)
        config = KinematicConfig(durations=durations or {}, default_s=default_s, fail=fail or {})
        self._durations, self._default_s = config.durations, config.default_s
        self._fail: Mapping[str, SkillErrorCode] = config.fail  # to rehearse failures
        self._lock = threading.Lock()
        self._state = DriverState(position="position#0")

    def open(self, card: RobotCard) -> None:
        with self._lock:
            self._state = DriverState(position=card.position)

    def duration(self, skill: str) -> float:
        return self._durations.get(skill, self._default_s)

    def state(self) -> DriverState:
        with self._lock:
            s = self._state
            return DriverState(s.position, s.holding, s.pose, s.battery)

    def execute(self, skill: str, args: list[str], cancel: threading.Event,
                timeout_s: float) -> SkillOutcome:
        refusal = self._check(skill, args)
        if refusal is not None:
            return refusal
        duration = self.duration(skill)
        start = time.monotonic()
        if cancel.wait(min(duration, timeout_s)):
            return SkillOutcome.failure(SkillErrorCode.CANCELLED, f"{skill} cancelled",
                                        elapsed_s=time.monotonic() - start)
        if duration > timeout_s:
            return SkillOutcome.failure(SkillErrorCode.TIMEOUT,
                                        f"{skill} needs {duration:.2f} s, timeout {timeout_s} s")
        if skill in self._fail:
            return SkillOutcome.failure(self._fail[skill], f"{skill} failed (configured)")
        self._apply(skill, args)
        return SkillOutcome.success()

    def _check(self, skill: str, args: list[str]) -> SkillOutcome | None:
        holding = self.state().holding
        if skill == "pick" and holding is not None and args and args[0] != holding:
            return SkillOutcome.failure(SkillErrorCode.PRECONDITION,
                                        f"cannot pick {args[0]}: already holding {holding}")
        if skill == "place" and holding is None:
            return SkillOutcome.failure(SkillErrorCode.PRECONDITION, "nothing to place")
        return None

    def _apply(self, skill: str, args: list[str]) -> None:
        with self._lock:
            if skill == "moveto" and len(args) >= 2:
                self._state.position = args[1]  # what it carries rides along: nothing to track
            elif skill == "pick" and args:
                self._state.holding = args[0]
            elif skill == "place":
                self._state.holding = None
