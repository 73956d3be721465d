"""Goals of a mission: where objects must end, and which object skills must have been applied.

A goal set is what grounding produces from a task text, or what an operator gives directly as
`GoalSpec`s (`obj_cup@position#3`, `obj_cup@ws_table`, `obj_cup@user#1`, `wipe:obj_spill`). It is
satisfied on a WorldState when every placement goal holds (the object rests at one of its target
positions, or rides on a carrier standing there; an object still held does not count) and every
skill goal's skill has been applied to its object.

Skill goals may be ordered against moves (`gates`): an unlock-like skill on `obj_lock` gates the
objects it frees (they are picked only after it), and a skill named after the placement in the
task (`put the sheet on the bed and fold it`) is done at the destination (`at_goal`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from protocol import names as N
from protocol.errors import FleetError
from protocol.messages import GoalSpec

from ..world import WorldState

# Skills that must come before the objects they guard are moved (a lock, a lid, a wrapping).
GATING_SKILLS = frozenset({"unlock", "unscrew", "unwrap", "open"})
# the reading "what the phrase names is not here" among a grounding's choices of goal sets
MISSING = "missing: "


class GoalError(FleetError):
    """A structured goal that names a place this site does not have, or is malformed."""


@dataclass(frozen=True, slots=True)
class PlaceGoal:
    object: str
    targets: frozenset[str]  # positions; any one of them will do
    label: str  # what was asked for: a position, a workspace or a user

    def __str__(self) -> str:
        return f"{self.object}@{self.label}"


@dataclass(frozen=True, slots=True)
class SkillGoal:
    object: str
    skill: str
    gates: tuple[str, ...] = ()  # objects that may be picked only after this skill
    at_goal: bool = False  # apply it where the object's placement goal puts it

    def __str__(self) -> str:
        return f"{self.skill}:{self.object}"


@dataclass(frozen=True, slots=True)
class GoalSet:
    places: tuple[PlaceGoal, ...] = ()
    skills: tuple[SkillGoal, ...] = ()
    missing: tuple[str, ...] = ()  # objects the mission names that are not present
    actions: tuple[str, ...] = ()  # actions asked for on nothing here ("vacuum under the bed")

    def __bool__(self) -> bool:
        return bool(self.places or self.skills)

    @property
    def objects(self) -> list[str]:
        seen: dict[str, None] = {}
        for g in (*self.places, *self.skills):
            seen.setdefault(g.object, None)
        return list(seen)

    def place_of(self, obj: str) -> PlaceGoal | None:
        return next((g for g in self.places if g.object == obj), None)

    def gates_of(self, obj: str) -> list[SkillGoal]:
        """The skill goals that must be done before `obj` may be picked."""
        return [g for g in self.skills if obj in g.gates]

    def unmet(self, state: WorldState) -> list[str]:
        """Goals not holding in `state`, as text; empty when the mission is done."""
        out = [str(g) for g in self.places if not place_holds(state, g)]
        out += [str(g) for g in self.skills
                if g.object not in state.objects or g.skill not in state.objects[g.object].done]
        return out

    def satisfied(self, state: WorldState) -> bool:
        return not self.unmet(state)

    def describe(self) -> list[str]:
        lines = [str(g) for g in self.places]
        for g in self.skills:
            extra = f" (before moving {', '.join(g.gates)})" if g.gates else ""
            extra += " (at its destination)" if g.at_goal else ""
            lines.append(f"{g}{extra}")
        return lines


def place_holds(state: WorldState, goal: PlaceGoal) -> bool:
    info = state.objects.get(goal.object)
    return info is not None and info.held_by is None and state.where(goal.object) in goal.targets


def resolve_place(state: WorldState, place: str, requester: str | None = None) -> frozenset[str]:
    """A position, workspace, user (or `me`) -> the positions that satisfy it."""
    place = place.strip().lower()
    if place in ("me", "requester"):
        if requester is None:
            raise GoalError("'me' needs a requester (a user#k)")
        place = requester
    if N.is_position(place):
        if state.workspace_of(place) is None:
            raise GoalError(f"{place} is not a position of this site")
        return frozenset({place})
    if N.is_user(place):
        pos = state.user_position(place)
        if pos is None:
            raise GoalError(f"there is no {place} on this site")
        return frozenset({pos})
    if N.is_workspace(place):
        ws = next((w for w in state.site.workspaces if w.name == place), None)
        if ws is None:
            raise GoalError(f"there is no workspace {place} on this site")
        return frozenset(ws.position_names)
    raise GoalError(f"{place!r} is not a position, workspace or user")


def from_specs(specs: Sequence[GoalSpec], state: WorldState,
               requester: str | None = None) -> GoalSet:
    """Structured goals -> a GoalSet; absent objects go to `missing` (the planner answers LoO).

    Gating skills (unlock...) gate the placement-goal objects standing where their object is."""
    missing = [s.object for s in specs if s.object not in state.objects]
    places = [PlaceGoal(s.object, resolve_place(state, s.at, requester), s.at)
              for s in specs if s.at is not None and s.object in state.objects]
    skills = [SkillGoal(s.object, s.skill) for s in specs
              if s.skill is not None and s.object in state.objects]
    return build(places, skills, state, missing)


def build(places: Iterable[PlaceGoal], skills: Iterable[SkillGoal], state: WorldState,
          missing: Iterable[str] = ()) -> GoalSet:
    """Assemble a goal set: one placement per object (the last said wins: "retrieve the tablet
    and bring it to the desk"), gates filled in."""
    by_obj: dict[str, PlaceGoal] = {}
    for g in places:
        by_obj.pop(g.object, None)
        by_obj[g.object] = g
    moved = list(by_obj)
    out_skills: dict[tuple[str, str], SkillGoal] = {}
    for g in skills:
        if g.skill in GATING_SKILLS and not g.gates and not g.at_goal:
            g = SkillGoal(g.object, g.skill, default_gates(state, g.object, moved, g.skill),
                          g.at_goal)
        out_skills.setdefault((g.skill, g.object), g)
    return GoalSet(tuple(by_obj.values()), tuple(out_skills.values()),
                   tuple(dict.fromkeys(missing)))


def default_gates(state: WorldState, obj: str, moved: Iterable[str], skill: str) -> tuple[str, ...]:
    """A lock guards itself and what stands with it: the objects to move at its position. It
    guards itself only where the skill can be done as it stands: "unwrap the bandage and hand
    it over", with the only unwrapping arm in the operating room, carries it there first."""
    here = state.where(obj)
    in_place = any(skill in r.skills and ("moveto" in r.skills or state.reaches(r, here))
                   for r in state.robots.values())
    return tuple(o for o in moved if (o == obj and in_place) or
                 (o != obj and here is not None and state.where(o) == here))
