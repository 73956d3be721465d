"""What a step did, one type from the driver to the store, and the plan a mission executed.

`SkillOutcome` is the plain in-process result: a driver returns it, the agent sends it as the
wire `SkillResult` (messages.py, pydantic: checked on arrival), the planner's executor turns the
reply back into it, the loop keeps it in its step records and the observer's store reads it back
from its rows. The wire model exists only at the two edges of the bus.

`executed_plan` is the one definition of "the plan a mission executed" (MultiPlan+ style: the
actions that ran successfully, in order, then the closing signal), computed from the mission's
events by the planner's loop and service, the observer's reports and the evaluation alike.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from . import messages as M


@dataclass(slots=True)
class SkillOutcome:
    ok: bool
    code: M.SkillErrorCode | None = None
    message: str = ""
    measured: dict[str, float] = field(default_factory=dict)
    duration_s: float = 0.0
    end_state: M.RobotState | None = None  # the robot's own report as the call ended (planner)

    @classmethod
    def success(cls, message: str = "", **measured: float) -> SkillOutcome:
        return cls(True, None, message, dict(measured))

    @classmethod
    def failure(cls, code: M.SkillErrorCode, message: str, **measured: float) -> SkillOutcome:
        return cls(False, code, message, dict(measured))

    def to_wire(self, call_id: str, end_state: M.RobotState | None = None) -> M.SkillResult:
        """The wire form; raises pydantic's ValidationError for an outcome that breaks its rules
        (a failure without a code, a negative duration, a message over the limit...)."""
        return M.SkillResult(call_id=call_id, ok=self.ok, code=self.code, message=self.message,
                             duration_s=self.duration_s, end_state=end_state,
                             measured=self.measured)

    @classmethod
    def from_wire(cls, result: M.SkillResult) -> SkillOutcome:
        return cls(result.ok, result.code, result.message, dict(result.measured),
                   result.duration_s, result.end_state)


def executed_plan(events: Iterable[M.EventBody], *, signal: bool = True) -> list[str]:
    """The actions whose step succeeded, in step order, then (with `signal`) the closing
    signal if there was one."""
    planned: dict[int, str] = {}
    done: dict[int, str] = {}
    closing = None
    for body in events:
        if isinstance(body, M.Planned):
            planned[body.step] = body.action
        elif isinstance(body, M.Result) and body.result.ok and body.step in planned:
            done[body.step] = planned[body.step]
        elif isinstance(body, M.Signalled):
            closing = body.signal
    plan = [done[step] for step in sorted(done)]
    return plan + [f"{closing}()"] if closing and signal else plan
