"""The one interface every driver implements: kinematic, sim (MuJoCo world process), MAVLink.

The agent runtime owns the wire; a driver only turns one skill call into motion and reports what
happened. Drivers are plain objects (no zenoh types cross this line except inside a driver that
needs its own session, like the sim driver).
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass

from protocol.results import SkillOutcome
from protocol.site import RobotCard

__all__ = ["Driver", "DriverState", "SkillOutcome"]  # SkillOutcome: drivers return it


@dataclass(slots=True)
class DriverState:
    position: str
    holding: str | None = None
    pose: list[float] | None = None
    battery: float | None = None


class Driver(ABC):
    """Runs skills for one robot. `execute` is called from one worker thread at a time."""

    kind: str = "abstract"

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
