"""Drivers by name, each with a typed config (pydantic) registered under that name.

A robot file's `driver:` section is `{type: NAME, ...options}`; the options are validated by the
config class registered for NAME (unknown or bad options: a one-line error naming the field),
and `fleet agent --schema` prints the JSON schema of a robot file with every driver's options.
The driver's module is imported only when a robot uses it (heavy extras stay lazy); its config
lives in a light module (configs.py) so that the schema needs no extra.

Adding a driver is one class in configs.py (or any module imported there):

```python
@DriverConfig.register_subclass("mydriver", "robot_agent.drivers.mydriver:MyDriver")
class MyDriverConfig(DriverConfig):
    type: Literal["mydriver"] = "mydriver"
    port: str = Field(description="serial device")
    rate_hz: float = Field(default=50.0, gt=0, le=1000)
```
`MyDriver(**options)` is then called with the validated options (every field but `type`).
"""

from __future__ import annotations

import importlib
from typing import Any

from protocol.errors import FleetError

from ..driver import Driver
from . import configs  # noqa: F401 - registers the drivers' configs
from .base import DriverConfig, config_error


class DriverError(FleetError, ValueError):
    """A driver that is unknown, not installed, or given bad options."""


def driver_config(name: str, options: dict[str, Any] | None = None) -> DriverConfig:
    """The validated config of driver `name`; DriverError naming the bad field."""
    try:
        return DriverConfig.parse({**(options or {}), "type": name})
    except ValueError as exc:
        raise DriverError(str(exc)) from None


def build_driver(name: str | DriverConfig, options: dict[str, Any] | None = None) -> Driver:
    """A driver from a validated config, or from a name and raw options (validated here)."""
    config = name if isinstance(name, DriverConfig) else driver_config(name, options)
    module_name, cls_name = config.driver_class.split(":")
    try:
        cls = getattr(importlib.import_module(module_name), cls_name)
    except (ImportError, AttributeError) as exc:
        raise DriverError(f"driver {config.type!r} is not available here ({exc}); install the "
                          "extra it needs, e.g. pip install 'fleet-controller[sim]'") from None
    try:
        return cls(**config.options)
    except (TypeError, ValueError) as exc:
        raise DriverError(f"driver {config.type!r}: {config_error(exc)}") from None


__all__ = ["DriverConfig", "DriverError", "build_driver", "driver_config"]
