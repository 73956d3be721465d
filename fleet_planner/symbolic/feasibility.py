"""Is the mission practical with the robots alive now? If not, which impractical signal, and why.

Decision rules, checked in this order (the first that applies wins; each reason names the object,
robot or skill):

1. LoO: the mission names an object that is not in the environment (grounding found no object
   for a phrase, or a structured goal names an absent object).
2. LoA: no robot is alive at all.
3. LoS: an object skill the mission needs (wipe, unlock, polish...) is advertised by no robot
   alive. The skill exists as a concept; no robot has it.
4. For each placement goal, a relaxed reachability test: an object is somewhere (resting at a
   position, held by a manipulator, or riding on a carrier); a manipulator takes it where it
   reaches (a stationary arm: every position of its workspace; a mobile manipulator: anywhere);
   it puts it down where it reaches or onto a carrier that can stand there; a carrier goes
   anywhere (strict mode: ground kinds only on ws_ground). Robots are reusable, so objects are
   independent and the test is exact for this world model, up to the planner's restrictions
   (carriers never load themselves; see compile.py).
   - unreachable even ignoring weights -> LoA (a needed kind of robot is missing: nothing can lift
     it there, or nothing can carry it between workspaces) -- unless giving robots the base skills
     their kind implies (an arm that lacks `place`, a drone that lacks `moveto`) would make it
     reachable: then LoS, since the robot exists but lacks the skill;
   - reachable ignoring weights but not with them -> LoL (heavier than the workload of every robot
     that could do the lifting or carrying).
5. For each skill goal: some robot with the skill must reach the object where the goal needs it
   (where it stands for a gating skill; at its destination when `at_goal`; otherwise anywhere the
   object can be brought). Unreachable ignoring weights -> LoA, only with weights -> LoL.

Why this split: in MultiPlan+ LoA marks the absence of a kind of agent (no drone to fly the item
over, no arm at the shelf), LoS a robot that is there but cannot perform an action (nobody can
`wipe`), LoL an object heavier than the capable robots' limits, LoO an object that is not there.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from protocol.actions import LOA, LOL, LOO, LOS
from protocol.site import GROUND_KINDS, GROUND_WORKSPACE, RobotKind

from ..world import RobotInfo, WorldState
from .goals import GoalSet, PlaceGoal, SkillGoal, place_holds

Node = tuple[str, str]  # ("rest", position) | ("held", robot) | ("on", carrier)

_KIND_SKILLS = {
    RobotKind.ARM: ("pick", "place"),
    RobotKind.CARWITHARM: ("moveto", "pick", "place"),
    RobotKind.DRONE: ("moveto",), RobotKind.DOG: ("moveto",), RobotKind.CAR: ("moveto",),
    RobotKind.FORKLIFT: ("moveto",), RobotKind.HUMAN: ("moveto", "pick", "place"),
}


@dataclass(frozen=True, slots=True)
class Feasibility:
    signal: str | None  # None: practical
    reason: str = ""
    object: str | None = None

    @property
    def ok(self) -> bool:
        return self.signal is None


PRACTICAL = Feasibility(None)


@dataclass(frozen=True, slots=True)
class _Caps:
    """What the relaxed test needs to know about one robot."""

    name: str
    workload: int
    manipulator: bool
    carrier: bool
    reach: frozenset[str]  # where it can pick, place or apply a skill
    stands: frozenset[str]  # where it can be (carriers: where it can take an object)
    skills: frozenset[str]


def _allowed(state: WorldState, robot: RobotInfo) -> frozenset[str]:
    if state.strict and robot.kind in GROUND_KINDS:
        return frozenset(p for p in state.positions() if state.workspace_of(p) == GROUND_WORKSPACE)
    return frozenset(state.positions())


def _caps(state: WorldState, robot: RobotInfo, extra: tuple[str, ...] = ()) -> _Caps:
    skills = frozenset(robot.skills) | frozenset(extra)
    mobile = "moveto" in skills
    if mobile:
        reach = _allowed(state, robot)
    else:
        ws = state.workspace_of(robot.position)
        reach = frozenset(p for p in state.positions() if state.workspace_of(p) == ws)
    manip = "pick" in skills and "place" in skills
    return _Caps(robot.name, robot.workload, manip, mobile and "pick" not in skills,
                 reach, reach if mobile else frozenset({robot.position}), skills)


def fleet_caps(state: WorldState, *, kind_skills: bool = False) -> list[_Caps]:
    return [_caps(state, r, _KIND_SKILLS.get(r.kind, ()) if kind_skills else ())
            for r in state.robots.values()]


def _start(state: WorldState, obj: str) -> Node:
    info = state.objects[obj]
    if info.held_by:
        return ("held", info.held_by)
    if info.on and info.on in state.robots:
        return ("on", info.on)
    return ("rest", info.position or "")


def _edges(node: Node, caps: list[_Caps], weight: int | None,
           by_name: dict[str, _Caps] | None = None) -> list[tuple[Node, str]]:
    """Successor nodes, each with the robot doing the lifting or carrying (`by_name`: caps by
    robot name, built once per search by the caller: a fleet may have a thousand robots)."""
    by_name = by_name if by_name is not None else {c.name: c for c in caps}
    kind, where = node

    def fits(c: _Caps) -> bool:
        return weight is None or weight <= c.workload

    out: list[tuple[Node, str]] = []
    if kind in ("rest", "on"):
        spots = {where} if kind == "rest" else by_name[where].stands if where in by_name else set()
        out += [(("held", c.name), c.name) for c in caps
                if c.manipulator and fits(c) and c.reach & spots]
    elif where in by_name:
        holder = by_name[where]
        out += [(("rest", p), holder.name) for p in holder.reach]
        out += [(("on", c.name), c.name) for c in caps
                if c.carrier and c.name != holder.name and fits(c) and c.stands & holder.reach]
    return out


def reachable(state: WorldState, obj: str, caps: list[_Caps], weight: int | None) -> set[Node]:
    start = _start(state, obj)
    seen = {start}
    queue = deque([start])
    by_name = {c.name: c for c in caps}
    while queue:
        node = queue.popleft()
        for nxt, _ in _edges(node, caps, weight, by_name):
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return seen


def _at_targets(nodes: set[Node], targets: frozenset[str], caps: list[_Caps]) -> bool:
    stands = {c.name: c.stands for c in caps}
    return any((k == "rest" and w in targets) or (k == "on" and stands.get(w, frozenset()) & targets)
               for k, w in nodes)


def _helpers(state: WorldState, obj: str, caps: list[_Caps]) -> list[_Caps]:
    """The robots that take part in moving `obj` when weights are ignored."""
    names: set[str] = set()
    for node in reachable(state, obj, caps, None):
        names |= {robot for _, robot in _edges(node, caps, None)}
    return [c for c in caps if c.name in names]


def _place_verdict(state: WorldState, goal: PlaceGoal) -> Feasibility:
    caps = fleet_caps(state)
    obj = goal.object
    if _at_targets(reachable(state, obj, caps, None), goal.targets, caps):
        weight = state.objects[obj].weight
        if _at_targets(reachable(state, obj, caps, weight), goal.targets, caps):
            return PRACTICAL
        return Feasibility(LOL, _too_heavy(state, obj, _helpers(state, obj, caps)), obj)
    implied = fleet_caps(state, kind_skills=True)
    if _at_targets(reachable(state, obj, implied, None), goal.targets, implied):
        return Feasibility(LOS, _lacks_base_skill(state, caps, implied), obj)
    return Feasibility(LOA, _no_agent(state, goal, caps), obj)


def too_heavy_to_move(state: WorldState, obj: str) -> bool:
    """Some robot could move `obj` off where it is if weights were ignored, none with them: every
    placement of it is LoL, wherever the task meant it to go."""
    caps = fleet_caps(state)
    start = {_start(state, obj)}
    return bool(reachable(state, obj, caps, None) - start) and not (
        reachable(state, obj, caps, state.objects[obj].weight) - start)


def _too_heavy(state: WorldState, obj: str, helpers: list[_Caps]) -> str:
    weight = state.objects[obj].weight
    light = sorted((c for c in helpers if c.workload < weight), key=lambda c: -c.workload)
    names = ", ".join(f"{c.name} {c.workload} g" for c in light) or "none"
    return f"{obj} weighs {weight} g, more than the robots that could move it can take ({names})"


def _lacks_base_skill(state: WorldState, caps: list[_Caps], implied: list[_Caps]) -> str:
    gaps = []
    for have, could in zip(caps, implied, strict=True):
        missing = sorted(could.skills - have.skills)
        if missing:
            gaps.append(f"{have.name} ({state.robots[have.name].kind.value}) lacks "
                        f"{', '.join(missing)}")
    return "; ".join(gaps)


def _no_agent(state: WorldState, goal: PlaceGoal, caps: list[_Caps]) -> str:
    obj = goal.object
    kind, where = _start(state, obj)
    if kind == "rest" and not _edges(("rest", where), caps, None):
        return (f"no robot can pick up {obj} at {where} ({state.workspace_of(where)}): no arm "
                f"stands on {state.workspace_of(where)} and no mobile manipulator is alive")
    names = ", ".join(state.robots) or "none"
    return (f"nothing can bring {obj} from {state.workspace_of(state.where(obj))} to {goal.label}: "
            f"no carrier or mobile manipulator links them (robots alive: {names})")


def _skill_spots(state: WorldState, goals: GoalSet, goal: SkillGoal, nodes: set[Node]) -> set[Node]:
    """Where the object may be when the skill is applied."""
    if goal.object in goal.gates:
        return {_start(state, goal.object)}
    place = goals.place_of(goal.object)
    if goal.at_goal and place is not None:
        return {n for n in nodes if n[0] != "rest" or n[1] in place.targets}
    return nodes


def _skill_reached(goal: SkillGoal, spots: set[Node], caps: list[_Caps], targets) -> bool:
    by_name = {c.name: c for c in caps}
    for c in (c for c in caps if goal.skill in c.skills):
        for kind, where in spots:
            if kind == "held" and where == c.name:
                return True
            here = {where} if kind == "rest" else by_name[where].stands if where in by_name else set()
            if targets is not None and kind == "on":
                here = set(here) & targets
            if c.reach & here:
                return True
    return False


def _skill_verdict(state: WorldState, goals: GoalSet, goal: SkillGoal) -> Feasibility:
    caps = fleet_caps(state)
    place = goals.place_of(goal.object)
    targets = place.targets if goal.at_goal and place is not None else None
    for weight in (None, state.objects[goal.object].weight):
        nodes = reachable(state, goal.object, caps, weight)
        if not _skill_reached(goal, _skill_spots(state, goals, goal, nodes), caps, targets):
            owners = ", ".join(c.name for c in caps if goal.skill in c.skills)
            if weight is None:
                return Feasibility(LOA, f"{owners} can {goal.skill} but no robot can bring "
                                        f"{goal.object} within its reach", goal.object)
            return Feasibility(LOL, _too_heavy(state, goal.object, _helpers(state, goal.object, caps)),
                               goal.object)
    return PRACTICAL


def assess(state: WorldState, goals: GoalSet) -> Feasibility:
    """The first impractical signal that applies (see the module rules), or PRACTICAL."""
    if goals.missing:
        present = ", ".join(state.objects) or "none"
        return Feasibility(LOO, f"{', '.join(goals.missing)} is not in the environment "
                                f"(objects here: {present})", goals.missing[0])
    if not state.robots:
        return Feasibility(LOA, "no robot is alive")
    skills_alive = {s for r in state.robots.values() for s in r.skills}
    for action in goals.actions:
        if action not in skills_alive:
            return Feasibility(LOS, f"the task asks to {action} and no robot alive can "
                                    f"({', '.join(state.robots)})")
    for g in goals.skills:
        if g.skill not in skills_alive:
            return Feasibility(LOS, f"{g.object} needs the skill {g.skill!r} and no robot alive has "
                                    f"it ({', '.join(state.robots)})", g.object)
    for g in goals.places:
        if not place_holds(state, g) and not (verdict := _place_verdict(state, g)).ok:
            return verdict
    for g in goals.skills:
        if g.skill not in state.objects[g.object].done and not (
                verdict := _skill_verdict(state, goals, g)).ok:
            return verdict
    return PRACTICAL
