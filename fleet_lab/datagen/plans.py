"""Reference plans for generated records, built in the MultiPlan+ style and checked step by
step with the world model.

Goals are ("at", object, position) or ("skill", skill, object). For each goal the candidates
are the MultiPlan+ patterns: an arm moving within its workspace; the hand-off (a carrier comes
into the arm's workspace, the arm places the object on it, the carrier takes it to the
destination); a mobile manipulator (move, pick, move, place); an object skill by a robot that
reaches the object. Carriers only carry what a manipulator put on them (the strict loading rule),
even though the lenient world model would let them take whatever rests at their position.
A depth-first search takes the shortest candidate first and keeps a candidate only if every step
is accepted and every earlier goal still holds.
"""

from __future__ import annotations

import random
from collections.abc import Sequence

from fleet_planner.world import RobotInfo, WorldState
from protocol import names as N
from protocol.actions import Action

Goal = tuple[str, str, str]
MAX_CANDIDATES = 12


def holds(state: WorldState, goal: Goal) -> bool:
    kind, a, b = goal
    if kind == "at":
        return a in state.objects and state.where(a) == b and state.objects[a].held_by is None
    return b in state.objects and a in state.objects[b].done


def simulate(state: WorldState, actions: Sequence[Action]) -> WorldState | None:
    for action in actions:
        verdict, state = state.step(action)
        if not verdict:
            return None
    return state


def _ws_positions(state: WorldState, position: str) -> list[str]:
    ws = state.workspace_of(position)
    return [p for p in state.positions() if state.workspace_of(p) == ws]


def _move(robot: RobotInfo, cargo: str, to: str) -> list[Action]:
    return [] if robot.position == to and cargo == N.NONE else [Action(robot.name, "moveto", (cargo, to))]


def _deliveries(state: WorldState, obj: str, dest: str, rng: random.Random) -> list[list[Action]]:
    src = state.where(obj)
    if src is None or src == dest:
        return [[]] if src == dest else []
    robots = list(state.robots.values())
    arms = [r for r in robots if r.stationary and r.manipulator and state.reaches(r, src)]
    # a carrier with something on it would take that along (moveto 'none' still moves its load):
    # legal in the world model, but not a reference anyone would write
    loaded = {o.on for o in state.objects.values() if o.on is not None}
    carriers = [r for r in robots if r.carrier and r.name not in loaded]
    out: list[list[Action]] = []
    for arm in arms:
        pick = Action(arm.name, "pick", (obj,))
        if state.reaches(arm, dest):
            out.append([pick, Action(arm.name, "place", (dest,))])
            continue
        spots = [p for p in _ws_positions(state, src) if p != src] or [src]
        for carrier in carriers:
            spot = carrier.position if carrier.position in spots else rng.choice(spots)
            out.append([*_move(carrier, N.NONE, spot), pick, Action(arm.name, "place", (spot,)),
                        Action(carrier.name, "moveto", (obj, dest))])
    for m in (r for r in robots if r.mobile and r.manipulator):
        out.append([*_move(m, N.NONE, src), Action(m.name, "pick", (obj,)),
                    Action(m.name, "moveto", (obj, dest)), Action(m.name, "place", (dest,))])
    return out


def _skill_uses(state: WorldState, skill: str, obj: str) -> list[list[Action]]:
    where = state.where(obj)
    out: list[list[Action]] = []
    for r in state.robots.values():
        if skill not in r.skills:
            continue
        act = Action(r.name, skill, (obj,))
        if state.objects[obj].held_by == r.name or (r.stationary and state.reaches(r, where)):
            out.append([act])
        elif r.mobile and where is not None:
            out.append([*_move(r, N.NONE, where), act])
    return out


def candidates(state: WorldState, goal: Goal, rng: random.Random) -> list[list[Action]]:
    kind, a, b = goal
    found = _deliveries(state, a, b, rng) if kind == "at" else _skill_uses(state, a, b)
    rng.shuffle(found)  # ties go to a random robot, not always the first listed
    found.sort(key=len)
    return found[:MAX_CANDIDATES]


def solve(state: WorldState, goals: Sequence[Goal], rng: random.Random) -> list[Action] | None:
    """A plan reaching every goal in order, or None."""
    if not goals:
        return []
    for option in candidates(state, goals[0], rng):
        after = simulate(state, option)
        if after is None or not holds(after, goals[0]):
            continue
        rest = solve(after, goals[1:], rng)
        if rest is None:
            continue
        final = simulate(after, rest)
        if final is not None and holds(final, goals[0]):
            return option + rest
    return None
