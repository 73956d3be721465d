"""The environment minus the robots (Site), and what a robot brings when it joins (RobotCard)."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from . import names as N
from .skills import SkillSignatureError, arg_kinds, schema_from_signature


def _normalise(value: Any) -> Any:
    return value.strip().lower() if isinstance(value, str) else value


def _matching(pattern, what: str):
    def check(value: str) -> str:
        if not pattern.match(value):
            raise ValueError(f"{value!r} is not a {what} name ({pattern.pattern})")
        return value

    return check


RobotName = Annotated[str, BeforeValidator(_normalise), AfterValidator(_matching(N.ROBOT_RE, "robot"))]
ObjectName = Annotated[str, BeforeValidator(_normalise), AfterValidator(_matching(N.OBJECT_RE, "object"))]
WorkspaceName = Annotated[
    str, BeforeValidator(_normalise), AfterValidator(_matching(N.WORKSPACE_RE, "workspace"))
]
PositionName = Annotated[
    str, BeforeValidator(_normalise), AfterValidator(_matching(N.POSITION_RE, "position"))
]
UserName = Annotated[str, BeforeValidator(_normalise), AfterValidator(_matching(N.USER_RE, "user"))]
SkillName = Annotated[str, BeforeValidator(_normalise), AfterValidator(_matching(N.SKILL_RE, "skill"))]


class WireModel(BaseModel):
    model_config = ConfigDict(extra="forbid", str_max_length=100_000)


class Position(WireModel):
    name: PositionName
    xyz: tuple[float, float, float] | None = None  # metres, world frame; the simulator fills it


def _position_from_str(value: Any) -> Any:
    return {"name": value} if isinstance(value, str) else value


class Workspace(WireModel):
    name: WorkspaceName
    positions: list[Annotated[Position, BeforeValidator(_position_from_str)]] = Field(min_length=1)
    furniture: str | None = None  # table, shelf, bin, cabinet...: the simulator's hint

    @property
    def position_names(self) -> list[str]:
        return [p.name for p in self.positions]


class ObjectSpec(WireModel):
    name: ObjectName
    position: PositionName
    weight: int = Field(ge=0, le=10_000_000, description="grams")


class UserSpec(WireModel):
    name: UserName
    position: PositionName


class Site(WireModel):
    name: str = "site"
    workspaces: list[Workspace] = Field(min_length=1)
    objects: list[ObjectSpec] = Field(default_factory=list)
    users: list[UserSpec] = Field(default_factory=list)

    @model_validator(mode="after")
    def _consistent(self) -> Site:
        seen: dict[str, str] = {}
        for ws in self.workspaces:
            for p in ws.position_names:
                if p in seen:
                    raise ValueError(f"{p} is on both {seen[p]} and {ws.name}")
                seen[p] = ws.name
        _unique([w.name for w in self.workspaces], "workspace")
        _unique([o.name for o in self.objects], "object")
        _unique([u.name for u in self.users], "user")
        for thing in [*self.objects, *self.users]:
            if thing.position not in seen:
                raise ValueError(f"{thing.name} stands on {thing.position}, which no workspace has")
        return self

    def workspace_of(self, position: str) -> str | None:
        for ws in self.workspaces:
            if position in ws.position_names:
                return ws.name
        return None

    def position_names(self) -> list[str]:
        return [p for ws in self.workspaces for p in ws.position_names]


def _unique(items: list[str], what: str) -> None:
    dup = {x for x in items if items.count(x) > 1}
    if dup:
        raise ValueError(f"{what} names repeat: {', '.join(sorted(dup))}")


class RobotKind(StrEnum):
    ARM = "arm"
    DRONE = "drone"
    DOG = "dog"
    CAR = "car"
    CARWITHARM = "carwitharm"
    HUMAN = "human"
    FORKLIFT = "forklift"
    OTHER = "other"


# DESIGN.md strict mode: these stay on ws_ground.
GROUND_KINDS = frozenset({RobotKind.DOG, RobotKind.CAR, RobotKind.HUMAN, RobotKind.FORKLIFT})
GROUND_WORKSPACE = "ws_ground"


def kind_from_name(robot: str) -> RobotKind:
    """MultiPlan+ names carry the kind: ro_drone, ro_arm2, ro_carwitharm."""
    stem = robot.removeprefix("ro_").rstrip("0123456789_")
    for kind in sorted(RobotKind, key=lambda k: -len(k.value)):
        if stem == kind.value or stem.startswith(kind.value):
            return kind
    return RobotKind.OTHER


class SkillSchema(WireModel):
    """An OpenAI-style function definition of one skill."""

    name: SkillName
    description: str = ""
    parameters: dict[str, Any] = Field(default_factory=lambda: {"type": "object", "properties": {}})

    @model_validator(mode="after")
    def _readable(self) -> SkillSchema:
        if self.parameters.get("type") != "object":
            raise ValueError(f"skill {self.name}: parameters must be a JSON-schema object")
        if not isinstance(self.parameters.get("properties", {}), dict):
            raise ValueError(f"skill {self.name}: parameters.properties must be a mapping")
        return self

    @classmethod
    def from_signature(cls, signature: str) -> SkillSchema:
        try:
            return cls.model_validate(schema_from_signature(signature))
        except SkillSignatureError as exc:
            raise ValueError(str(exc)) from exc

    @property
    def arg_kinds(self) -> tuple[str, ...]:
        return arg_kinds(self.model_dump())

    def to_openai_tool(self) -> dict[str, Any]:
        return {"type": "function", "function": self.model_dump()}


def _skill_from_any(value: Any) -> Any:
    if isinstance(value, str):
        try:
            return schema_from_signature(value)
        except SkillSignatureError as exc:
            raise ValueError(str(exc)) from exc
    if isinstance(value, dict) and value.get("type") == "function" and "function" in value:
        return value["function"]
    return value


class RobotCard(WireModel):
    """What a robot advertises: who it is, what it can do, how much it can lift or carry."""

    name: RobotName
    kind: RobotKind = RobotKind.OTHER
    skills: list[Annotated[SkillSchema, BeforeValidator(_skill_from_any)]] = Field(min_length=1)
    workload: int = Field(ge=0, le=10_000_000, description="grams it can lift or carry")
    position: PositionName
    software_version: str = "0.1.0"
    driver: str = "kinematic"

    @model_validator(mode="after")
    def _skills_unique(self) -> RobotCard:
        _unique([s.name for s in self.skills], f"{self.name}'s skill")
        return self

    def skill(self, name: str) -> SkillSchema | None:
        return next((s for s in self.skills if s.name == name), None)

    @property
    def skill_names(self) -> list[str]:
        return [s.name for s in self.skills]
