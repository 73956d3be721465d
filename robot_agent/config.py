"""The robot file (`robot.yaml`): who the robot is, what it can do, which driver runs it.

```yaml
name: ro_arm1
kind: arm                      # optional: guessed from the name
workload: 2000                 # grams
position: position#1           # where it starts
skills: ["moveto(name, position#x)", "pick(name)", "place(position#x)"]  # or schemas
driver: {type: kinematic, durations: {moveto: 0.5}, default_s: 0.2}
namespace: fleet/default
state_period_s: 1.0            # state published this often, and on every change
stop_grace_s: 2.0              # on SIGTERM a running skill gets this long, then is cancelled
on_disconnect: stop            # link to the router lost mid-skill: stop | finish
                               # (default: motion skills stop, other skills finish)
zenoh: {mode: client, connect: [tcp/127.0.0.1:7447]}   # read by the CLI, not here
```
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, field_validator
from pydantic_core import PydanticCustomError

from protocol.errors import FleetError
from protocol.keys import DEFAULT_NAMESPACE, validate_namespace
from protocol.site import PositionName, RobotCard, RobotKind, RobotName, kind_from_name

from .drivers import DriverConfig

MAX_CONFIG_BYTES = 1 << 20


class AgentConfigError(FleetError, ValueError):
    """A robot file that cannot be used; the message names the file and the field."""


class AgentConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: RobotName
    kind: RobotKind | None = None
    workload: int = Field(ge=0, le=10_000_000)
    position: PositionName
    skills: list[Any] = Field(min_length=1)
    driver: DriverConfig = Field(default_factory=lambda: DriverConfig.parse("kinematic"),
                                 description="the driver and its options (see the schema)")
    namespace: str = DEFAULT_NAMESPACE
    state_period_s: float = Field(default=1.0, gt=0.01, le=60)
    stop_grace_s: float = Field(default=2.0, ge=0, le=300)
    on_disconnect: Literal["stop", "finish"] | None = None
    zenoh: dict[str, Any] = Field(default_factory=dict)
    software_version: str = "0.1.0"

    @field_validator("driver", mode="before")
    @classmethod
    def _driver(cls, value: Any) -> DriverConfig:
        try:
            return DriverConfig.parse(value)  # the registered config of its type
        except ValueError as exc:
            raise PydanticCustomError("driver", str(exc).removeprefix("driver ")) from None

    @field_validator("namespace")
    @classmethod
    def _namespace(cls, value: str) -> str:
        try:
            return validate_namespace(value)
        except ValueError as exc:
            raise ValueError(str(exc)) from None

    def card(self) -> RobotCard:
        """The card this robot advertises when it joins (validated like a received one)."""
        return RobotCard(
            name=self.name, kind=self.kind or kind_from_name(self.name), skills=self.skills,
            workload=self.workload, position=self.position, driver=self.driver.type,
            software_version=self.software_version,
        )


def robot_file_schema() -> dict[str, Any]:
    """The JSON schema of a robot file, `driver:` as one of every registered driver's config."""
    drivers = tuple(DriverConfig.registry.values())
    union = TypeAdapter(Annotated[Union[drivers], Field(discriminator="type")])  # noqa: UP007
    schema = AgentConfig.model_json_schema()
    driver = union.json_schema(ref_template="#/$defs/{model}")
    schema.setdefault("$defs", {}).update(driver.pop("$defs", {}))
    schema["$defs"].pop("DriverConfig", None)  # the base: every driver's config replaces it
    schema["properties"]["driver"] = {**driver, "description": "the driver and its options; "
                                      "`type` picks the driver"}
    return schema


def parse_agent_config(data: Any, origin: str = "robot config") -> AgentConfig:
    """Validate a mapping (from YAML or code) into an AgentConfig, card included."""
    if not isinstance(data, dict):
        raise AgentConfigError(f"{origin}: expected a mapping of settings, got "
                               f"{type(data).__name__}")
    try:
        config = AgentConfig.model_validate(data)
        config.card()
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "file"
        raise AgentConfigError(f"{origin}: {where}: {err['msg']}") from None
    return config


def load_agent_config(path: str | Path) -> AgentConfig:
    path = Path(path)
    try:
        if path.stat().st_size > MAX_CONFIG_BYTES:
            raise AgentConfigError(f"{path}: larger than {MAX_CONFIG_BYTES} bytes")
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise AgentConfigError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise AgentConfigError(f"{path}: not valid YAML: {str(exc)[:200]}") from None
    return parse_agent_config(data, str(path))
