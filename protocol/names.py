"""Name conventions of the MultiPlan+ world, shared by models, parser and world model."""

from __future__ import annotations

import re

NONE = "none"  # the 'carry nothing' argument of moveto

ROBOT_RE = re.compile(r"^ro_[a-z0-9_\-]+$")
OBJECT_RE = re.compile(r"^obj_[a-z0-9_\-.]+$")
WORKSPACE_RE = re.compile(r"^ws_[a-z0-9_\-.]+$")
POSITION_RE = re.compile(r"^position#[0-9]+$")
USER_RE = re.compile(r"^user#[0-9]+$")
SKILL_RE = re.compile(r"^[a-z][a-z0-9_]*$")


def is_robot(name: str) -> bool:
    return bool(ROBOT_RE.match(name))


def is_object(name: str) -> bool:
    return bool(OBJECT_RE.match(name))


def is_position(name: str) -> bool:
    return bool(POSITION_RE.match(name))


def is_workspace(name: str) -> bool:
    return bool(WORKSPACE_RE.match(name))


def is_user(name: str) -> bool:
    return bool(USER_RE.match(name))


def position_index(name: str) -> int:
    return int(name.split("#", 1)[1])
