"""The one interface every driver implements: kinematic, sim (MuJoCo world process), MAVLink.

The agent runtime owns the wire; a driver only turns one skill call into motion and reports what
happened. Drivers are plain objects; one that talks on the bus itself (the sim driver, to its
world) is handed the agent's session and keys by `attach` before `open`: one session per robot,
from the one config path (fleet_bus.zenoh_config), TLS included.
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass

import zenoh

from protocol.keys import Keys
from protocol.results import SkillOutcome
from protocol.site import RobotCard

__all__ = ["Driver", "DriverState", "SkillOutcome"]  # SkillOutcome: drivers return it


@dataclass(slots=True)
class DriverState:
    position: str
    holding: str | None = None
    pose: list[float] | None = None
    battery: float | None = None
    armed: bool | None = None  # armed, mode, gps_fix: robots flown through an autopilot
    mode: str | None = None
    gps_fix: int | None = None


class Driver(ABC):
    """Runs skills for one robot. `execute` is called from one worker thread at a time."""

    kind: str = "abstract"

    def attach(self, session: zenoh.Session, keys: Keys) -> None:  # noqa: B027 - optional hook
        """The agent's session and keys, for a driver that speaks on the bus; before open."""

    def open(self, card: RobotCard) -> None:  # noqa: B027 - optional hook
        """Connect to the hardware or simulator; called once before any skill."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the hardware or simulator; called once, also after errors."""

    @abstractmethod
    def execute(self, skill: str, args: list[str], cancel: threading.Event,
                timeout_s: float) -> SkillOutcome:
        """Run one skill to completion, failure, cancel (`cancel` set) or timeout."""

    @abstractmethod
    def state(self) -> DriverState:
        """The robot's current state, cheap to call (the agent publishes it periodically)."""

    def __enter__(self) -> Driver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
