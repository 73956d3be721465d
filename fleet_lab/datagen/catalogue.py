"""The scenario catalogue (scenarios.yaml), checked when it is read."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from importlib import resources

import yaml

from protocol.errors import FleetError
from protocol.skills import BASE_SKILLS

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
# Weights of things a task acts on in place (stains, buttons, locks): they are never carried.
FIXED_WEIGHT = {"wipe": 0, "press": 0, "unlock": 20}
FIXED_DEFAULT_WEIGHT = 100


class CatalogueError(FleetError):
    """scenarios.yaml does not say what the generator needs."""


@dataclass(frozen=True, slots=True)
class Scenario:
    name: str
    family: str
    places: tuple[str, ...]
    objects: dict[str, int]  # movable things -> grams
    skills: dict[str, str]  # object skill -> its target (a movable object or a fixed thing)
    heavy: dict[str, int]

    def target_weight(self, skill: str) -> int:
        target = self.skills[skill]
        if target in self.objects:
            return self.objects[target]
        return FIXED_WEIGHT.get(skill, FIXED_DEFAULT_WEIGHT)

    def movable_skill(self, skill: str) -> bool:
        return self.skills[skill] in self.objects


def _names(values: object, what: str, scenario: str) -> tuple[str, ...]:
    if not isinstance(values, list) or not values:
        raise CatalogueError(f"{scenario}: {what} must be a non-empty list")
    for v in values:
        if not isinstance(v, str) or not _NAME.match(v):
            raise CatalogueError(f"{scenario}: {what} entry {v!r} is not a lower-case name")
    return tuple(values)


def _weights(values: object, what: str, scenario: str) -> dict[str, int]:
    if not isinstance(values, dict) or not values:
        raise CatalogueError(f"{scenario}: {what} must be a non-empty mapping of name: grams")
    for k, v in values.items():
        if not isinstance(k, str) or not _NAME.match(k) or not isinstance(v, int) or v < 0:
            raise CatalogueError(f"{scenario}: {what} entry {k!r}: {v!r} is not name: grams")
    return dict(values)


def _scenario(raw: object) -> Scenario:
    if not isinstance(raw, dict) or not isinstance(raw.get("name"), str):
        raise CatalogueError(f"a scenario must be a mapping with a name, got {raw!r:.60}")
    name = raw["name"]
    places = _names(raw.get("places"), "places", name)
    if len(places) < 3 or len(set(places)) != len(places):
        raise CatalogueError(f"{name}: needs at least three distinct places")
    objects = _weights(raw.get("objects"), "objects", name)
    skills = raw.get("skills") or {}
    if not isinstance(skills, dict) or any(
            not isinstance(s, str) or s in BASE_SKILLS or not _NAME.match(s)
            or not isinstance(t, str) or not _NAME.match(t) for s, t in skills.items()):
        raise CatalogueError(f"{name}: skills must map an object skill to a target name")
    heavy = _weights(raw.get("heavy"), "heavy", name)
    return Scenario(name, str(raw.get("family", "other")), places, objects, dict(skills), heavy)


@cache
def catalogue() -> tuple[Scenario, ...]:
    text = resources.files("fleet_lab.datagen").joinpath("scenarios.yaml").read_text(encoding="utf-8")
    scenarios = tuple(_scenario(raw) for raw in yaml.safe_load(text) or [])
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise CatalogueError("scenario names repeat in scenarios.yaml")
    return scenarios
