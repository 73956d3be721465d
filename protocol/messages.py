"""Messages on the runtime keys (DESIGN.md, 'Key expressions'): pydantic at the wire only."""

from __future__ import annotations

import time
from enum import StrEnum
from typing import Annotated, Literal

from pydantic import Field, model_validator

from .site import ObjectName, PositionName, RobotName, SkillName, WireModel

Text = Annotated[str, Field(max_length=4096)]
Id = Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-.]{1,64}$")]


def now() -> float:
    return time.time()


class SkillErrorCode(StrEnum):
    """Why a skill call failed: a fixed list, so planners can react to each."""

    BUSY = "busy"
    UNKNOWN_SKILL = "unknown_skill"
    BAD_ARGS = "bad_args"
    PRECONDITION = "precondition"
    UNREACHABLE = "unreachable"
    TOO_HEAVY = "too_heavy"
    GRASP_FAILED = "grasp_failed"
    FELL = "fell"  # a legged robot went down, or a load fell off on the way
    SLIPPED = "slipped"  # wheels or feet lost traction: the base did not follow its drive
    STALLED = "stalled"  # the drive saturated without the base moving (too heavy, stuck)
    TIMEOUT = "timeout"
    CANCELLED = "cancelled"
    DRIVER_ERROR = "driver_error"
    ROBOT_LOST = "robot_lost"
    INTERNAL = "internal"


class ErrorCode(StrEnum):
    """Codes of an ErrorReply, the answer to a query that could not be served."""

    DECODE_ERROR = "decode_error"
    BAD_REQUEST = "bad_request"
    NOT_FOUND = "not_found"
    BUSY = "busy"
    OVERLOADED = "overloaded"
    UNAVAILABLE = "unavailable"
    INTERNAL = "internal"


class ErrorReply(WireModel):
    code: ErrorCode
    message: Text
    field: str | None = None


class Health(StrEnum):
    OK = "ok"
    DEGRADED = "degraded"
    FAULT = "fault"


class RobotState(WireModel):
    name: RobotName
    position: PositionName
    holding: ObjectName | None = None
    busy: bool = False
    call_id: Id | None = None
    pose: list[float] | None = Field(default=None, max_length=16)  # x, y, z[, yaw...]
    health: Health = Health.OK
    battery: float | None = Field(default=None, ge=0.0, le=1.0)
    # the autopilot's view, for a robot flown through one (mavlink driver); None elsewhere
    armed: bool | None = None
    mode: Annotated[str, Field(max_length=32)] | None = None  # e.g. GUIDED, LAND, AUTO.LOITER
    gps_fix: int | None = Field(default=None, ge=0, le=8)  # MAVLink GPS_FIX_TYPE (3: 3D fix)
    up_since: float | None = None  # when the agent joined (its token's declaration)
    seq: int = Field(default=0, ge=0)
    stamp: float = Field(default_factory=now)


class ToolCall(WireModel):
    """One action sent to the robot that must execute it; args in the skill's parameter order."""

    call_id: Id
    mission_id: Id | None = None
    robot: RobotName
    skill: SkillName
    args: list[Annotated[str, Field(max_length=128)]] = Field(default_factory=list, max_length=16)
    timeout_s: float = Field(default=60.0, gt=0, le=3600)


class SkillResult(WireModel):
    call_id: Id
    ok: bool
    code: SkillErrorCode | None = None
    message: Text = ""
    duration_s: float = Field(default=0.0, ge=0)
    end_state: RobotState | None = None
    measured: dict[str, float] = Field(default_factory=dict)  # e.g. final error in metres

    @model_validator(mode="after")
    def _code_iff_failed(self) -> SkillResult:
        if self.ok and self.code is not None:
            raise ValueError("a successful result carries no error code")
        if not self.ok and self.code is None:
            raise ValueError("a failed result needs an error code")
        return self


class Cancel(WireModel):
    call_id: Id | None = None  # None: whatever is running
    reason: Text = "cancelled by operator"


class Ack(WireModel):
    ok: bool
    message: Text = ""


class GoalSpec(WireModel):
    """A structured goal, for operators who skip grounding: `obj_cup@position#3`, `wipe:obj_x`."""

    object: ObjectName
    at: str | None = None  # a position, workspace or user name
    skill: SkillName | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> GoalSpec:
        if (self.at is None) == (self.skill is None):
            raise ValueError("a goal is either OBJECT@PLACE or SKILL:OBJECT")
        return self

    @classmethod
    def parse(cls, text: str) -> GoalSpec:
        text = text.strip()
        if "@" in text:
            obj, at = text.split("@", 1)
            return cls(object=obj, at=at.strip().lower())
        if ":" in text:
            skill, obj = text.split(":", 1)
            return cls(object=obj, skill=skill)
        raise ValueError(f"goal {text!r}: write OBJECT@PLACE or SKILL:OBJECT")

    def __str__(self) -> str:
        return f"{self.object}@{self.at}" if self.at else f"{self.skill}:{self.object}"


class MissionRequest(WireModel):
    task: Annotated[str, Field(max_length=4096)] = ""
    goals: list[GoalSpec] = Field(default_factory=list, max_length=64)
    # A name from the planner's allowed list (never a spec or an import path: see backends.py).
    backend: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.+-]{1,64}$")] | None = None
    max_steps: int = Field(default=40, ge=1, le=1000)
    reference_plan: list[Annotated[str, Field(max_length=512)]] | None = None
    requester: str | None = None  # user#k: where "me" is

    @model_validator(mode="after")
    def _something_to_do(self) -> MissionRequest:
        if not self.task.strip() and not self.goals:
            raise ValueError("a mission needs a task text or at least one goal")
        return self


class MissionAccepted(WireModel):
    mission_id: Id
    queued_at: float = Field(default_factory=now)


class MissionState(StrEnum):
    QUEUED = "queued"
    RUNNING = "running"
    WAITING = "waiting"  # for a robot or object another mission holds, or a busy robot
    SUCCEEDED = "succeeded"
    IMPRACTICAL = "impractical"
    FAILED = "failed"
    CANCELLED = "cancelled"
    STEP_LIMIT = "step_limit"
    ROBOT_LOST = "robot_lost"  # robots it needed dropped out and did not come back in time

    @property
    def finished(self) -> bool:
        return self not in (MissionState.QUEUED, MissionState.RUNNING, MissionState.WAITING)


class Planned(WireModel):
    type: Literal["planned"] = "planned"
    step: int = Field(ge=0)
    action: Text
    raw: Text = ""
    backend: str = ""


class Dispatched(WireModel):
    type: Literal["dispatched"] = "dispatched"
    step: int = Field(ge=0)
    call: ToolCall


class Result(WireModel):
    type: Literal["result"] = "result"
    step: int = Field(ge=0)
    result: SkillResult


class Rejected(WireModel):
    type: Literal["rejected"] = "rejected"
    step: int = Field(ge=0)
    raw: Text
    code: str  # an MRED code: UE_robot, UE_skill, UE_obj, UE_pos, PoE, PlE, SE, or parse
    reason: Text
    attempt: int = Field(default=1, ge=1)


class Signalled(WireModel):
    type: Literal["signal"] = "signal"
    step: int = Field(ge=0)
    signal: Literal["endPlanning", "LoAError", "LoSError", "LoLError", "LoOError"]
    reason: Text = ""


class Waiting(WireModel):
    """The mission waits before `step`: for robots/objects another mission holds (`holder`), or
    for a robot that answered `busy` (holder None). `reason` reads "waiting for ro_arm1 (mission
    X)"; the next dispatched event ends the wait."""

    type: Literal["waiting"] = "waiting"
    step: int = Field(ge=0)
    resources: list[Annotated[str, Field(max_length=128)]] = Field(default_factory=list,
                                                                   max_length=64)
    holder: Id | None = None
    reason: Text = ""


class Question(WireModel):
    """The planner is unsure which goals the task means (low confidence or a near tie): the
    numbered choices, best first. The mission goes on with `chosen` until the operator answers
    with `fleet answer MISSION N` (an Answer on NS/mission/{id}/answer)."""

    type: Literal["question"] = "question"
    step: int = Field(ge=0)
    prompt: Text
    choices: list[Annotated[str, Field(max_length=4096)]] = Field(min_length=1, max_length=9)
    chosen: int = Field(default=1, ge=1, le=9)


class Answer(WireModel):
    """The operator's choice for a mission's question (1-based)."""

    choice: int = Field(ge=1, le=9)


class Accepted(WireModel):
    """A mission's first event: what was asked, so that whoever follows the events (a standby
    planner above all) can resume the mission even if the planner dies a moment later."""

    type: Literal["accepted"] = "accepted"
    request: MissionRequest
    submitted_by: Annotated[str, Field(max_length=64)] | None = None


class Ended(WireModel):
    type: Literal["ended"] = "ended"
    state: MissionState
    reason: Text = ""
    steps: int = Field(default=0, ge=0)


EventBody = Annotated[
    Accepted | Planned | Dispatched | Result | Rejected | Signalled | Waiting | Question | Ended,
    Field(discriminator="type")
]


class MissionEvent(WireModel):
    mission_id: Id
    seq: int = Field(ge=0)
    stamp: float = Field(default_factory=now)
    event: EventBody


class MissionStatus(WireModel):
    mission_id: Id
    task: Text = ""
    state: MissionState
    reason: Text = ""
    executed: list[Text] = Field(default_factory=list)  # actions that ran, display form
    created: float = Field(default_factory=now)
    updated: float = Field(default_factory=now)
    events: list[MissionEvent] = Field(default_factory=list)  # the full history, for catch-up
    reference_plan: list[Text] | None = None
    request: MissionRequest | None = None  # what was asked: a standby can resume from it
    planner: Annotated[str, Field(max_length=64)] | None = None  # the planner that answered
    # Who asked, as far as the transport tells: the session id the request was stamped with
    # (fleet_bus.provenance); the secure mode's ACL says which role it can have been.
    submitted_by: Annotated[str, Field(max_length=64)] | None = None
    cancelled_by: Annotated[str, Field(max_length=64)] | None = None


class PlannerInfo(WireModel):
    """The active planner's answer on `NS/planner/info`: who it is and what it knows."""

    planner: Annotated[str, Field(max_length=64)]
    ready: bool  # able to plan (the backend warmed up)
    missions: int = Field(ge=0)
    running: int = Field(ge=0)
    started: float
    restored: int = Field(default=0, ge=0)  # missions restored from its store at start


class PlacedObject(WireModel):
    name: ObjectName
    position: PositionName | None = None  # None while held
    held_by: RobotName | None = None
    on: RobotName | None = None
    done: list[SkillName] = Field(default_factory=list, max_length=64)


class PlacedRobot(WireModel):
    name: RobotName
    position: PositionName
    holding: ObjectName | None = None


class BeliefSnapshot(WireModel):
    """The planner's world belief (objects and robots as it believes them), for a standby and
    for the planner's own restart."""

    objects: list[PlacedObject] = Field(default_factory=list, max_length=4096)
    robots: list[PlacedRobot] = Field(default_factory=list, max_length=4096)
    version: int = Field(default=0, ge=0)
    stamp: float = Field(default_factory=now)


class StatusQuery(WireModel):
    with_events: bool = True


# Site and RobotCard live in site.py; they travel on NS/site and NS/robot/{name}/card.
