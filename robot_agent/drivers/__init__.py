"""Drivers by name. Each is imported only when a robot file asks for it (heavy extras stay lazy).

A driver class is built as `cls(**options)` from the robot file's `driver:` section (every key
but `type`); its constructor validates the options and raises ValueError naming the bad one.
"""

from __future__ import annotations

import importlib
from typing import Any

from protocol.errors import FleetError

from ..driver import Driver

# name -> "module:Class"; the sim and MAVLink drivers register here when they land.
DRIVERS: dict[str, str] = {
    "kinematic": "robot_agent.drivers.kinematic:KinematicDriver",
    "sim": "robot_agent.drivers.sim:SimDriver",
    "mavlink": "robot_agent.drivers.mavlink:MavlinkDriver",
}


class DriverError(FleetError, ValueError):
    """A driver that is unknown, not installed, or given bad options."""


def build_driver(name: str, options: dict[str, Any] | None = None) -> Driver:
    target = DRIVERS.get(name)
    if target is None:
        raise DriverError(f"unknown driver {name!r}; known: {', '.join(sorted(DRIVERS))}")
    module_name, cls_name = target.split(":")
    try:
        cls = getattr(importlib.import_module(module_name), cls_name)
    except (ImportError, AttributeError) as exc:
        raise DriverError(f"driver {name!r} is not available here ({exc}); install the "
                          "extra it needs, e.g. pip install 'fleet-controller[sim]'") from None
    try:
        return cls(**(options or {}))
    except (TypeError, ValueError) as exc:
        raise DriverError(f"driver {name!r}: {exc}") from None
