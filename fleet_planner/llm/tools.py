"""OpenAI-style tool schemas from the live robot cards, the four impractical signals and endPlanning.

One tool per (robot, skill): `ro_arm__pick`. Each argument is a JSON-schema enum of the names
registered now (positions, objects, `none` for moveto's cargo), so a server that honours the
schema cannot produce an unregistered name; free-text arguments get a pattern instead. The
ToolSet keeps the map from tool name back to robot, skill and argument order for resolution.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from protocol.actions import END, IMPRACTICAL
from protocol.site import RobotCard, SkillSchema

from .live import TEXT_PATTERN, LiveNames

SEPARATOR = "__"
_TOOL_NAME = re.compile(r"^[A-Za-z0-9_-]{1,64}$")  # what OpenAI accepts as a function name

SIGNAL_DESCRIPTIONS = {
    END: "The mission is complete: stop planning.",
    "LoAError": "Impossible: a kind of robot the mission needs is missing from the team.",
    "LoSError": "Impossible: the robot exists but lacks a skill the mission needs.",
    "LoLError": "Impossible: an object is heavier than the workload of every robot able to move it.",
    "LoOError": "Impossible: an object the mission needs is not in the environment.",
}


@dataclass(frozen=True, slots=True)
class ToolEntry:
    robot: str | None  # None for a signal
    skill: str
    params: tuple[str, ...] = ()  # argument names in call order


@dataclass(slots=True)
class ToolSet:
    tools: list[dict[str, Any]] = field(default_factory=list)
    entries: dict[str, ToolEntry] = field(default_factory=dict)

    def add(self, name: str, entry: ToolEntry, function: dict[str, Any]) -> None:
        self.entries[name] = entry
        self.tools.append({"type": "function", "function": {"name": name, **function}})

    def name_of(self, robot: str | None, skill: str) -> str | None:
        return next((n for n, e in self.entries.items() if e.robot == robot and e.skill == skill), None)


def tool_name(robot: str, skill: str, index: int) -> str:
    name = f"{robot}{SEPARATOR}{skill}"
    return name if _TOOL_NAME.match(name) else f"robot{index}{SEPARATOR}{skill}"[:64]


def _param_schema(names: LiveNames, kind: str, base: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {"type": "string"}
    if base.get("description"):
        out["description"] = base["description"]
    values = names.values(kind)
    if values is None:
        out["pattern"] = TEXT_PATTERN
    else:
        out["enum"] = list(values)
    return out


def _parameters(props: dict[str, Any], order: list[str], strict: bool) -> dict[str, Any]:
    params: dict[str, Any] = {"type": "object", "properties": props, "required": order}
    if strict:
        params["additionalProperties"] = False
    return params


def _skill_function(card: RobotCard, skill: SkillSchema, params: list[tuple[str, str]],
                    names: LiveNames, strict: bool) -> dict[str, Any]:
    base = dict(skill.parameters.get("properties") or {})
    props = {p: _param_schema(names, kind, base.get(p) or {}) for p, kind in params}
    what = skill.description or f"The {skill.name} skill."
    function = {
        "description": f"{card.name} ({card.kind}, workload {card.workload} g): {what}",
        "parameters": _parameters(props, [p for p, _ in params], strict),
    }
    if strict:
        function["strict"] = True
    return function


def build_tools(names: LiveNames, *, strict: bool = True) -> ToolSet:
    """The tools of one step: every callable skill of every live robot, then the signals."""
    out = ToolSet()
    for index, card in enumerate(names.robots):
        for skill in card.skills:
            params = names.params(skill)
            if params is None:
                continue
            out.add(tool_name(card.name, skill.name, index),
                    ToolEntry(card.name, skill.name, tuple(p for p, _ in params)),
                    _skill_function(card, skill, params, names, strict))
    for sig in (END, *IMPRACTICAL):
        function: dict[str, Any] = {"description": SIGNAL_DESCRIPTIONS[sig],
                                    "parameters": _parameters({}, [], strict)}
        if strict:
            function["strict"] = True
        out.add(sig, ToolEntry(None, sig), function)
    return out
