"""Skill schemas: OpenAI-style function definitions, and the MultiPlan+ signature strings.

A skill's parameters are a JSON-schema object whose properties carry `x-arg`, the kind of name
an argument takes ('object', 'position', 'object_or_none', 'text'), so the world model and the
constrained decoders know what may fill each slot.
"""

from __future__ import annotations

import re
from typing import Any

from .errors import FleetError

ARG_KINDS = ("object", "position", "object_or_none", "text")

BASE_SKILLS = ("moveto", "pick", "place")
OBJECT_SKILLS = ("polish", "unlock", "unscrew", "unwrap", "foldsheet", "wipe", "open", "press")

_DESCRIPTIONS = {
    "moveto": "Move to a position, carrying the named object or 'none'.",
    "pick": "Pick up an object within reach.",
    "place": "Place the held object at a position within reach.",
    "polish": "Polish an object within reach.",
    "unlock": "Unlock an object (a lock, a drawer, a door) within reach.",
    "unscrew": "Unscrew an object (a lid, a bolt) within reach.",
    "unwrap": "Unwrap an object within reach.",
    "foldsheet": "Fold a sheet or cloth within reach.",
    "wipe": "Wipe an object or a spill within reach.",
    "open": "Open an object within reach.",
    "press": "Press a button or switch within reach.",
}

_SIGNATURE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*\((.*)\)\s*$")


class SkillSignatureError(FleetError, ValueError):
    """A skill signature string or schema that cannot be understood."""


def _param(token: str, skill: str) -> tuple[str, dict[str, Any]]:
    token = token.strip().strip("'\"").lower()
    if token.startswith("position"):
        return "position", {"type": "string", "x-arg": "position",
                            "description": "a position, position#k"}
    if token in ("name", "object", "obj", "target", "item"):
        kind = "object_or_none" if skill == "moveto" else "object"
        desc = "the object carried, or none" if kind == "object_or_none" else "an object, obj_*"
        return "name", {"type": "string", "x-arg": kind, "description": desc}
    if re.match(r"^[a-z_][a-z0-9_]*$", token):
        return token, {"type": "string", "x-arg": "text", "description": token}
    raise SkillSignatureError(f"cannot read parameter {token!r} of skill {skill!r}")


def schema_from_signature(signature: str) -> dict[str, Any]:
    """`'moveto(name, position#x)'` -> an OpenAI-style function schema."""
    m = _SIGNATURE.match(signature) if isinstance(signature, str) else None
    if not m:
        raise SkillSignatureError(f"{signature!r} is not a skill signature like pick(name)")
    skill = m.group(1).lower()
    props: dict[str, Any] = {}
    order: list[str] = []
    body = m.group(2).strip()
    for token in body.split(",") if body else []:
        name, prop = _param(token, skill)
        if name in props:  # two positions, say: number them
            name = f"{name}{len([k for k in order if k.startswith(name)]) + 1}"
        props[name] = prop
        order.append(name)
    return {
        "name": skill,
        "description": _DESCRIPTIONS.get(skill, f"The {skill} skill."),
        "parameters": {"type": "object", "properties": props, "required": order},
    }


def signature_from_schema(schema: dict[str, Any]) -> str:
    """Inverse of schema_from_signature, in MultiPlan+ spelling."""
    tokens = []
    for name, prop in arg_specs(schema):
        kind = prop.get("x-arg", "text")
        tokens.append("position#x" if kind == "position" else
                      "name" if kind in ("object", "object_or_none") else name)
    return f"{schema['name']}({', '.join(tokens)})"


def arg_specs(schema: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """Parameters in call order (the `required` order, then any others)."""
    params = schema.get("parameters") or {}
    props = params.get("properties") or {}
    order = list(params.get("required") or [])
    order += [k for k in props if k not in order]
    return [(k, props[k]) for k in order if k in props]


def arg_kinds(schema: dict[str, Any]) -> tuple[str, ...]:
    return tuple(prop.get("x-arg", "text") for _, prop in arg_specs(schema))


def base_schema(skill: str) -> dict[str, Any]:
    """Schema of a well-known skill by name."""
    if skill == "moveto":
        return schema_from_signature("moveto(name, position#x)")
    if skill == "place":
        return schema_from_signature("place(position#x)")
    return schema_from_signature(f"{skill}(name)")
