"""The names a planner may use at one step: the robots alive now, the site's objects and positions.

Tool schemas and decoding grammars are both built from a `LiveNames`, rebuilt at every proposal
because the fleet changes between steps.
"""

from __future__ import annotations

from dataclasses import dataclass

from protocol import names as N
from protocol.site import RobotCard, SkillSchema
from protocol.skills import arg_specs

from ..loop import Environment

TEXT_PATTERN = "^[A-Za-z0-9_#.-]{1,32}$"  # what a free-text argument may hold (protocol.actions._ARG)


@dataclass(frozen=True, slots=True)
class LiveNames:
    robots: tuple[RobotCard, ...]
    objects: tuple[str, ...]
    positions: tuple[str, ...]

    @classmethod
    def from_env(cls, env: Environment) -> LiveNames:
        return cls(tuple(env.robots), tuple(env.state.objects), tuple(env.state.positions()))

    def values(self, kind: str) -> tuple[str, ...] | None:
        """The names an argument of this kind may take; None for free text."""
        if kind == "position":
            return self.positions
        if kind == "object":
            return self.objects
        if kind == "object_or_none":
            return (*self.objects, N.NONE)
        return None

    def params(self, skill: SkillSchema) -> list[tuple[str, str]] | None:
        """(argument name, kind) in call order; None when some argument has nothing to name
        (an object skill where no object exists), so the skill cannot be called validly."""
        out = []
        for name, prop in arg_specs(skill.model_dump()):
            kind = prop.get("x-arg", "text")
            values = self.values(kind)
            if values is not None and not values:
                return None
            out.append((name, kind))
        return out
