"""The base of every driver's config and the registry of drivers by name (see __init__.py)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, ValidationError


def config_error(exc: Exception) -> str:
    """One line naming the field: `durations.wipe: Input should be ...`."""
    if isinstance(exc, ValidationError):
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        return f"{where}: {err['msg']}" if where else err["msg"]
    return str(exc)


class DriverConfig(BaseModel):
    """Options of one driver: the `driver:` section of a robot file. Unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: str
    registry: ClassVar[dict[str, type[DriverConfig]]] = {}
    driver_class: ClassVar[str] = ""  # "module:Class", imported when a robot uses it

    @classmethod
    def register_subclass(cls, name: str, driver_class: str
                          ) -> Callable[[type[DriverConfig]], type[DriverConfig]]:
        def register(sub: type[DriverConfig]) -> type[DriverConfig]:
            if name in cls.registry:
                raise ValueError(f"driver {name!r} is registered twice")
            sub.driver_class = driver_class
            cls.registry[name] = sub
            return sub
        return register

    @classmethod
    def parse(cls, data: Any) -> DriverConfig:
        """A mapping (or a bare name) as the config of the driver its `type` names; ValueError
        with one line naming the field otherwise."""
        if isinstance(data, DriverConfig):
            return data
        if isinstance(data, str):
            data = {"type": data}
        if not isinstance(data, dict):
            raise ValueError(f"give a driver name or a mapping with a type, got "
                             f"{type(data).__name__}")
        name = data.get("type", "kinematic")
        sub = cls.registry.get(name) if isinstance(name, str) else None
        if sub is None:
            raise ValueError(f"unknown driver {name!r}; known: {', '.join(sorted(cls.registry))}")
        try:
            return sub.model_validate({**data, "type": name})
        except ValidationError as exc:
            raise ValueError(f"driver {name!r}: {config_error(exc)}") from None

    @property
    def options(self) -> dict[str, Any]:
        """The driver's keyword arguments: the options the file gave, validated (the driver's
        own defaults, which equal the config's, fill in the rest)."""
        return {k: getattr(self, k) for k in sorted(self.model_fields_set) if k != "type"}
