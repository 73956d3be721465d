"""Every driver's options, typed (the robot file's `driver:` section); light: no driver imported.

The sim driver has no bus settings of its own: it speaks on its agent's session (the robot
file's `zenoh:` section, TLS included), in the agent's namespace.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from protocol.messages import SkillErrorCode
from protocol.site import RobotKind, SkillName

from .base import DriverConfig

Seconds = Annotated[float, Field(ge=0, le=3600)]


@DriverConfig.register_subclass("kinematic", "robot_agent.drivers.kinematic:KinematicDriver")
class KinematicConfig(DriverConfig):
    """No physics: a skill takes its duration, then the robot's state changes."""

    type: Literal["kinematic"] = "kinematic"
    durations: dict[SkillName, Seconds] = Field(default_factory=dict,
                                                description="seconds per skill")
    default_s: Seconds = Field(default=0.2, description="seconds of any other skill")
    fail: dict[SkillName, SkillErrorCode] = Field(
        default_factory=dict, description="skills that always fail with this code (rehearsals)")


@DriverConfig.register_subclass("sim", "robot_agent.drivers.sim:SimDriver")
class SimConfig(DriverConfig):
    """A robot in a MuJoCo world process (`fleet sim`) reached on the agent's own session."""

    type: Literal["sim"] = "sim"
    query_timeout_s: float = Field(default=10.0, ge=0.1, le=600)
    robot_kind: RobotKind | None = Field(default=None, description="body to spawn (default: "
                                         "the robot's kind)")
    policies: dict[SkillName, Annotated[str, Field(min_length=1)]] = Field(
        default_factory=dict, description="skill -> lerobot saved-policy folder ([policy] extra)")
    policy_device: str = "cpu"
    locomotion: str | None = Field(default=None, min_length=1, description="a learned legged "
                                   "policy (TorchScript .pt or ONNX) the dog walks with")


@DriverConfig.register_subclass("mavlink", "robot_agent.drivers.mavlink:MavlinkDriver")
class MavlinkOptions(DriverConfig):
    """A PX4 or ArduPilot vehicle over MAVLink; the driver checks positions, origin, modes."""

    type: Literal["mavlink"] = "mavlink"
    connection: str = Field(min_length=1, description="pymavlink connection string, e.g. "
                            "tcp:127.0.0.1:5760, udpin:0.0.0.0:14550 or /dev/ttyUSB0")
    positions: dict[str, Any] = Field(description="position#k -> [north, east, down] metres "
                                      "or {lat, lon, alt} (with origin)")
    baud: int = Field(default=57600, ge=1200, le=4_000_000)
    autopilot: Literal["ardupilot", "px4"] = "ardupilot"
    system_id: int | None = Field(default=None, ge=1, le=255)
    component_id: int = Field(default=1, ge=0, le=255)
    source_system: int = Field(default=255, ge=0, le=255)
    source_component: int = Field(default=191, ge=0, le=255)
    altitude_m: float = Field(default=1.5, ge=0.3, le=500)
    origin: dict[str, float] | None = None
    tolerance_m: float = Field(default=0.1, ge=0.05, le=50)
    land_tolerance_m: float = Field(default=0.25, ge=0.05, le=50)
    heartbeat_timeout_s: float = Field(default=3.0, ge=0.2, le=600)
    connect_timeout_s: float = Field(default=30.0, ge=0.2, le=600)
    ack_timeout_s: float = Field(default=3.0, ge=0.2, le=600)
    min_battery: float = Field(default=0.2, ge=0, le=1)
    hold_mode: str = "brake"
    payloads: dict[str, Annotated[int, Field(ge=0)]] = Field(default_factory=dict)
    site: str | None = None
