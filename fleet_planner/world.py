"""The world model: a state built from a Site and robot cards; check and apply actions.

Semantics are those of DESIGN.md ('World semantics'). `check` answers OK or a violation with its
MRED code and a sentence a person understands; `apply` returns the next state (a failed step
changes nothing, as in the real world). States are immutable: planners branch on them freely.

Robot roles come from skills, not names: a robot with `moveto` is mobile; one with `pick` and
`place` manipulates; a manipulator without `moveto` is a stationary arm reaching every position of
its workspace; a mobile robot without `pick` is a carrier.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from enum import StrEnum

from protocol import names as N
from protocol.actions import Action
from protocol.errors import FleetError
from protocol.site import GROUND_KINDS, GROUND_WORKSPACE, RobotCard, RobotKind, Site


class Code(StrEnum):
    """MRED error codes a single step can show (EE is about whole plans: see evaluation)."""

    UE_ROBOT = "UE_robot"
    UE_SKILL = "UE_skill"
    UE_OBJ = "UE_obj"
    UE_POS = "UE_pos"
    POE = "PoE"
    PLE = "PlE"
    SE = "SE"


@dataclass(frozen=True, slots=True)
class Verdict:
    ok: bool
    code: Code | None = None
    message: str = ""

    def __bool__(self) -> bool:
        return self.ok


OK = Verdict(True)


def _bad(code: Code, message: str) -> Verdict:
    return Verdict(False, code, message)


def _workload(robot: RobotInfo, name: str, weight: int) -> Verdict:
    if weight > robot.workload:
        return _bad(Code.PLE, f"{name} weighs {weight} g, over {robot.name}'s workload of "
                              f"{robot.workload} g")
    return OK


class InvalidAction(FleetError):
    """apply() was asked to perform an action that check() rejects."""

    def __init__(self, verdict: Verdict) -> None:
        self.verdict = verdict
        super().__init__(f"{verdict.code}: {verdict.message}")


@dataclass(frozen=True, slots=True)
class RobotInfo:
    name: str
    kind: RobotKind
    workload: int
    skills: dict[str, tuple[str, ...]]  # skill -> argument kinds, in call order
    position: str
    holding: str | None = None

    @property
    def mobile(self) -> bool:
        return "moveto" in self.skills

    @property
    def manipulator(self) -> bool:
        return "pick" in self.skills and "place" in self.skills

    @property
    def stationary(self) -> bool:
        return not self.mobile

    @property
    def carrier(self) -> bool:
        return self.mobile and "pick" not in self.skills

    @classmethod
    def from_card(cls, card: RobotCard) -> RobotInfo:
        skills = {s.name: s.arg_kinds for s in card.skills}
        return cls(card.name, card.kind, card.workload, skills, card.position)


@dataclass(frozen=True, slots=True)
class ObjectInfo:
    name: str
    weight: int
    position: str | None  # None while held
    held_by: str | None = None
    on: str | None = None  # the carrier it was placed onto, if any
    done: frozenset[str] = frozenset()  # object skills applied to it (wipe, unlock, ...)


@dataclass(frozen=True)
class WorldState:
    site: Site
    robots: dict[str, RobotInfo]
    objects: dict[str, ObjectInfo]
    strict: bool = False
    _ws_of: dict[str, str] = field(default_factory=dict, repr=False, compare=False)
    _users: dict[str, str] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def build(cls, site: Site, cards: Iterable[RobotCard], *, strict: bool = False) -> WorldState:
        robots = {c.name: RobotInfo.from_card(c) for c in cards}
        objects = {o.name: ObjectInfo(o.name, o.weight, o.position) for o in site.objects}
        ws_of = {p: ws.name for ws in site.workspaces for p in ws.position_names}
        users = {u.name: u.position for u in site.users}
        return cls(site, robots, objects, strict, ws_of, users)

    def with_fleet(self, cards: Iterable[RobotCard]) -> WorldState:
        """The same world with the robots alive now: known robots keep their tracked position
        and load (their cards may have changed), new ones join where their card says, and what
        a robot that left was holding stays where it last was."""
        cards = list(cards)
        if [c.name for c in cards] == list(self.robots) and all(
                _same_card(self.robots[c.name], c) for c in cards):
            return self
        robots = {}
        for card in cards:
            fresh = RobotInfo.from_card(card)
            old = self.robots.get(card.name)
            robots[card.name] = replace(fresh, position=old.position, holding=old.holding) if old else fresh
        objects = dict(self.objects)
        for name, robot in self.robots.items():
            if name not in robots and robot.holding in objects:
                objects[robot.holding] = replace(objects[robot.holding], held_by=None,
                                                 position=robot.position)
        for obj_name, obj in objects.items():
            if obj.on is not None and obj.on not in robots:
                objects[obj_name] = replace(obj, on=None)
        return self._with(robots, objects)

    # --- queries -----------------------------------------------------------------------------
    def workspace_of(self, position: str | None) -> str | None:
        return self._ws_of.get(position) if position else None

    def positions(self) -> list[str]:
        return list(self._ws_of)

    def user_position(self, user: str) -> str | None:
        return self._users.get(user)

    def where(self, obj: str) -> str | None:
        """The position of an object, following the robot that holds it."""
        info = self.objects[obj]
        if info.held_by:
            return self.robots[info.held_by].position
        return info.position

    def placements(self) -> dict[str, str | None]:
        return {name: self.where(name) for name in self.objects}

    def reaches(self, robot: RobotInfo, position: str | None) -> bool:
        """Can this manipulator act at that position from where it stands?"""
        if position is None:
            return False
        if robot.stationary:
            ws = self.workspace_of(robot.position)
            return ws is not None and self.workspace_of(position) == ws
        return position == robot.position

    def carries(self, robot: RobotInfo, obj: ObjectInfo) -> bool:
        if obj.held_by == robot.name or obj.on == robot.name:
            return True
        # Lenient: an object resting at a carrier's position rides on it (MultiPlan+ hand-off).
        return not self.strict and obj.held_by is None and obj.position == robot.position

    # --- check -------------------------------------------------------------------------------
    def check(self, action: Action) -> Verdict:
        if action.is_signal:
            return OK
        robot = self.robots.get(action.robot or "")
        if robot is None:
            return _bad(Code.UE_ROBOT, f"no robot named {action.robot} is in the fleet")
        kinds = robot.skills.get(action.skill)
        if kinds is None:
            return _bad(Code.UE_SKILL, f"{robot.name} has no skill {action.skill!r} "
                                      f"(it has {', '.join(robot.skills)})")
        if (verdict := self._check_args(robot, action, kinds)) is not None:
            return verdict
        handler = _CHECKS.get(action.skill, WorldState._check_object_skill)
        return handler(self, robot, action)

    def _check_args(self, robot: RobotInfo, action: Action, kinds: tuple[str, ...]) -> Verdict | None:
        if len(action.args) != len(kinds):
            return _bad(Code.SE, f"{robot.name}.{action.skill} takes {len(kinds)} argument(s) "
                                 f"({', '.join(kinds) or 'none'}), got {len(action.args)}")
        for i, (arg, kind) in enumerate(zip(action.args, kinds, strict=True), 1):
            if (verdict := self._check_arg(action.skill, i, arg, kind)) is not None:
                return verdict
        return None

    def _check_arg(self, skill: str, i: int, arg: str, kind: str) -> Verdict | None:
        if kind == "position":
            if not N.is_position(arg):
                return _bad(Code.SE, f"argument {i} of {skill} must be a position, got {arg!r}")
            if arg not in self._ws_of:
                return _bad(Code.UE_POS, f"{arg} is not a position of this site")
        elif kind in ("object", "object_or_none"):
            if arg == N.NONE and kind == "object_or_none":
                return None
            if not N.is_object(arg):
                return _bad(Code.SE, f"argument {i} of {skill} must be an object"
                                     f"{' or none' if kind == 'object_or_none' else ''}, got {arg!r}")
            if arg not in self.objects:
                return _bad(Code.UE_OBJ, f"there is no object {arg} here")
        return None

    def _check_moveto(self, robot: RobotInfo, action: Action) -> Verdict:
        cargo, dest = action.args
        if self.strict and robot.kind in GROUND_KINDS and self.workspace_of(dest) != GROUND_WORKSPACE:
            return _bad(Code.POE, f"{robot.name} is a ground robot and {dest} is on "
                                  f"{self.workspace_of(dest)}, not {GROUND_WORKSPACE}")
        if cargo == N.NONE:
            if self.strict and robot.holding:
                return _bad(Code.PLE, f"{robot.name} holds {robot.holding}: say so instead of none")
            return OK
        obj = self.objects[cargo]
        if not self.carries(robot, obj):
            return _bad(Code.PLE, f"{robot.name} does not carry {cargo}: it is at "
                                  f"{self.where(cargo)}, {robot.name} at {robot.position}")
        return _workload(robot, cargo, obj.weight)

    def _check_pick(self, robot: RobotInfo, action: Action) -> Verdict:
        (name,) = action.args
        obj = self.objects[name]
        if robot.holding:
            return _bad(Code.PLE, f"{robot.name} already holds {robot.holding}")
        if obj.held_by:
            return _bad(Code.PLE, f"{name} is held by {obj.held_by}")
        if not self.reaches(robot, obj.position):
            return _bad(Code.POE, self._reach_message(robot, name, obj.position))
        return _workload(robot, name, obj.weight)

    def _check_place(self, robot: RobotInfo, action: Action) -> Verdict:
        (dest,) = action.args
        if not robot.holding:
            return _bad(Code.PLE, f"{robot.name} holds nothing to place")
        if not self.reaches(robot, dest):
            return _bad(Code.POE, self._reach_message(robot, dest, dest))
        return OK

    def _check_object_skill(self, robot: RobotInfo, action: Action) -> Verdict:
        for arg, kind in zip(action.args, robot.skills[action.skill], strict=True):
            if kind not in ("object", "object_or_none") or arg == N.NONE:
                continue
            obj = self.objects[arg]
            if obj.held_by and obj.held_by != robot.name:
                return _bad(Code.PLE, f"{arg} is held by {obj.held_by}")
            if obj.held_by != robot.name and not self.reaches(robot, obj.position):
                return _bad(Code.POE, self._reach_message(robot, arg, obj.position))
        return OK

    def _reach_message(self, robot: RobotInfo, target: str, position: str | None) -> str:
        what = target if target == position else f"{target} at {position}"
        if robot.stationary:
            return (f"{robot.name} stands on {self.workspace_of(robot.position)} and cannot "
                    f"reach {what} on {self.workspace_of(position)}")
        return f"{robot.name} is at {robot.position}, not at {what}"

    # --- apply -------------------------------------------------------------------------------
    def apply(self, action: Action) -> WorldState:
        """The state after `action`; raises InvalidAction if check() rejects it."""
        verdict = self.check(action)
        if not verdict:
            raise InvalidAction(verdict)
        if action.is_signal:
            return self
        robot = self.robots[action.robot]  # type: ignore[index]
        effect = _EFFECTS.get(action.skill, WorldState._apply_object_skill)
        return effect(self, robot, action)

    def step(self, action: Action) -> tuple[Verdict, WorldState]:
        """check + apply; a rejected action leaves the state as it was."""
        verdict = self.check(action)
        return verdict, (self.apply(action) if verdict and not action.is_signal else self)

    def _with(self, robots: dict[str, RobotInfo] | None = None,
              objects: dict[str, ObjectInfo] | None = None) -> WorldState:
        return replace(self, robots=self.robots if robots is None else robots,
                       objects=self.objects if objects is None else objects)

    def _apply_moveto(self, robot: RobotInfo, action: Action) -> WorldState:
        cargo, dest = action.args
        robots = {**self.robots, robot.name: replace(robot, position=dest)}
        objects = dict(self.objects)
        moved = {cargo} if cargo != N.NONE else set()
        moved |= {o.name for o in objects.values() if o.on == robot.name}
        for name in moved:
            obj = objects[name]
            if obj.held_by is None:
                objects[name] = replace(obj, position=dest, on=robot.name)
        return self._with(robots, objects)

    def _apply_pick(self, robot: RobotInfo, action: Action) -> WorldState:
        (name,) = action.args
        robots = {**self.robots, robot.name: replace(robot, holding=name)}
        objects = {**self.objects, name: replace(self.objects[name], position=None,
                                                  held_by=robot.name, on=None)}
        return self._with(robots, objects)

    def _apply_place(self, robot: RobotInfo, action: Action) -> WorldState:
        (dest,) = action.args
        name = robot.holding
        assert name is not None
        carriers = [r.name for r in self.robots.values()
                    if r.carrier and r.position == dest and r.name != robot.name]
        robots = {**self.robots, robot.name: replace(robot, holding=None)}
        on = carriers[0] if len(carriers) == 1 else None
        objects = {**self.objects, name: replace(self.objects[name], position=dest,
                                                  held_by=None, on=on)}
        return self._with(robots, objects)

    def _apply_object_skill(self, robot: RobotInfo, action: Action) -> WorldState:
        objects = dict(self.objects)
        for arg in action.args:
            if arg in objects:
                obj = objects[arg]
                objects[arg] = replace(obj, done=obj.done | {action.skill})
        return self._with(objects=objects)


_CHECKS = {
    "moveto": WorldState._check_moveto,
    "pick": WorldState._check_pick,
    "place": WorldState._check_place,
}
_EFFECTS = {
    "moveto": WorldState._apply_moveto,
    "pick": WorldState._apply_pick,
    "place": WorldState._apply_place,
}


def run_plan(state: WorldState, actions: Iterable[Action]) -> tuple[list[Verdict], WorldState]:
    """Check and apply each action in turn (rejected ones change nothing)."""
    verdicts = []
    for a in actions:
        verdict, state = state.step(a)
        verdicts.append(verdict)
    return verdicts, state


def _same_card(info: RobotInfo, card: RobotCard) -> bool:
    return (info.workload == card.workload and info.kind == card.kind
            and info.skills == {s.name: s.arg_kinds for s in card.skills})
