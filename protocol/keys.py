"""Every key expression of the fleet, built in one place (DESIGN.md, 'Key expressions').

No other module formats a key string: build a `Keys` for the namespace and call its methods.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import FleetError

DEFAULT_NAMESPACE = "fleet/default"

# One chunk of a key: zenoh forbids '*', '$', '?', '#' and empty chunks; we stay narrower so a
# name is also a safe file name and SQL value.
_CHUNK = re.compile(r"^[A-Za-z0-9_\-.]+$")


class InvalidKeyName(FleetError, ValueError):
    """A robot name, skill, mission id or namespace that cannot be part of a key."""


def _chunk(value: str, what: str) -> str:
    if not isinstance(value, str) or not _CHUNK.match(value):
        raise InvalidKeyName(
            f"{what} {value!r} cannot be used in a key: use letters, digits, '_', '-' or '.'"
        )
    return value


def validate_namespace(namespace: str) -> str:
    parts = namespace.split("/") if isinstance(namespace, str) else [namespace]
    for part in parts:
        _chunk(part, "namespace chunk")
    return namespace


@dataclass(frozen=True, slots=True)
class Keys:
    """Key builders for one fleet namespace."""

    namespace: str = DEFAULT_NAMESPACE

    def __post_init__(self) -> None:
        validate_namespace(self.namespace)

    # robots
    def robot_alive(self, robot: str) -> str:
        return f"{self.namespace}/robot/{_chunk(robot, 'robot name')}/alive"

    def robot_card(self, robot: str) -> str:
        return f"{self.namespace}/robot/{_chunk(robot, 'robot name')}/card"

    def robot_state(self, robot: str) -> str:
        return f"{self.namespace}/robot/{_chunk(robot, 'robot name')}/state"

    def robot_skill(self, robot: str, skill: str) -> str:
        robot = _chunk(robot, "robot name")
        return f"{self.namespace}/robot/{robot}/skill/{_chunk(skill, 'skill name')}"

    def robot_cancel(self, robot: str) -> str:
        return f"{self.namespace}/robot/{_chunk(robot, 'robot name')}/cancel"

    def robot_result(self, robot: str, call_id: str) -> str:
        """The outcome of a recent call, asked for after a link loss (the agent keeps them)."""
        robot = _chunk(robot, "robot name")
        return f"{self.namespace}/robot/{robot}/result/{_chunk(call_id, 'call id')}"

    def any_robot_result(self, robot: str) -> str:
        return f"{self.namespace}/robot/{_chunk(robot, 'robot name')}/result/*"

    # readiness and the planner pair
    def ready(self, role: str, member: str) -> str:
        """Liveliness token of one ready member of a role (planner: able to plan)."""
        return f"{self.namespace}/{_chunk(role, 'role')}/ready/{_chunk(member, 'member id')}"

    def any_ready(self, role: str) -> str:
        return f"{self.namespace}/{_chunk(role, 'role')}/ready/*"

    def planner_leader(self, candidate: str) -> str:
        """A planner's candidacy token; the oldest live candidate is the active planner."""
        return f"{self.namespace}/planner/leader/{_chunk(candidate, 'planner id')}"

    def any_planner_leader(self) -> str:
        return f"{self.namespace}/planner/leader/*"

    def planner_info(self) -> str:
        return f"{self.namespace}/planner/info"

    def planner_belief(self) -> str:
        """The active planner's world belief: put on change, and a queryable for catch-up."""
        return f"{self.namespace}/planner/belief"

    # missions
    def mission_submit(self) -> str:
        return f"{self.namespace}/mission/submit"

    def mission_event(self, mission_id: str) -> str:
        return f"{self.namespace}/mission/{_chunk(mission_id, 'mission id')}/event"

    def mission_status(self, mission_id: str) -> str:
        return f"{self.namespace}/mission/{_chunk(mission_id, 'mission id')}/status"

    def mission_cancel(self, mission_id: str) -> str:
        return f"{self.namespace}/mission/{_chunk(mission_id, 'mission id')}/cancel"

    # site and simulation
    def site(self) -> str:
        return f"{self.namespace}/site"

    def sim(self, *chunks: str) -> str:
        if not chunks:
            raise InvalidKeyName("a sim key needs at least one chunk after 'sim'")
        return "/".join([self.namespace, "sim", *(_chunk(c, "sim key chunk") for c in chunks)])

    # wildcards used by subscribers and queriers
    def any_robot_alive(self) -> str:
        return f"{self.namespace}/robot/*/alive"

    def any_robot_card(self) -> str:
        return f"{self.namespace}/robot/*/card"

    def any_robot_state(self) -> str:
        return f"{self.namespace}/robot/*/state"

    def any_robot_skill(self, robot: str = "*") -> str:
        robot = robot if robot == "*" else _chunk(robot, "robot name")
        return f"{self.namespace}/robot/{robot}/skill/*"

    def any_mission_event(self) -> str:
        return f"{self.namespace}/mission/*/event"

    def any_mission_status(self) -> str:
        return f"{self.namespace}/mission/*/status"

    def any_mission_cancel(self) -> str:
        return f"{self.namespace}/mission/*/cancel"

    def mission_answer(self, mission_id: str) -> str:
        return f"{self.namespace}/mission/{_chunk(mission_id, 'mission id')}/answer"

    def any_mission_answer(self) -> str:
        return f"{self.namespace}/mission/*/answer"

    def any_sim(self) -> str:
        return f"{self.namespace}/sim/**"

    # parsing keys received on wildcards
    def parse_robot_key(self, key: str) -> tuple[str, str] | None:
        """`NS/robot/{name}/{leaf...}` -> (name, leaf), or None for a key outside that space."""
        rest = self._strip(key, "robot")
        if rest is None or "/" not in rest:
            return None
        name, leaf = rest.split("/", 1)
        return (name, leaf) if _CHUNK.match(name) else None

    def parse_mission_key(self, key: str) -> tuple[str, str] | None:
        """`NS/mission/{id}/{leaf}` -> (id, leaf); None for submit or foreign keys."""
        rest = self._strip(key, "mission")
        if rest is None or "/" not in rest:
            return None
        mission_id, leaf = rest.split("/", 1)
        return (mission_id, leaf) if _CHUNK.match(mission_id) else None

    def _strip(self, key: str, space: str) -> str | None:
        prefix = f"{self.namespace}/{space}/"
        return key[len(prefix):] if isinstance(key, str) and key.startswith(prefix) else None
