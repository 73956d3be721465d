"""MRED diagnosis: run a predicted plan through the world model and classify what went wrong.

- The plan runs from the record's initial state; each step is checked with `WorldState.step`
  and a rejected step changes nothing (as a failed step in the real world). A step that does not
  parse is an SE of subtype `SE_parse`.
- UE (subtypes UE_robot, UE_skill, UE_obj, UE_pos), PoE, PlE and SE come from the world model's
  verdicts on the steps up to the first signal.
- The goal is what the reference achieves: run the reference the same way and keep its final
  object placements and the object skills it applied (an impractical reference's goal is its
  signal). A state reaches the goal when every object is where the reference left it, placed
  (or still held, if the reference ends holding it), and has at least the object skills the
  reference applied to it.
- EE (ending error) is one of: stopped before the goal; went on after the goal (an action after
  the first step at which the goal held); went on after a signal; impractical signal on a
  feasible task; wrong impractical signal; missing impractical signal.
- Goal-condition success: a feasible task whose final state reaches the goal with no impractical
  signal given, or an impractical task answered with the reference's signal.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from fleet_planner.world import WorldState

from .metrics import MRED_TYPES, parsed

PARSE = "SE_parse"

STOPPED_EARLY = "stopped before the goal"
WENT_ON = "went on after the goal"
AFTER_SIGNAL = "went on after a signal"
SIGNAL_ON_FEASIBLE = "impractical signal on a feasible task"
WRONG_SIGNAL = "wrong impractical signal"
MISSING_SIGNAL = "missing impractical signal"


@dataclass(frozen=True, slots=True)
class Goal:
    signal: str | None  # the impractical signal of an impractical reference
    placements: dict[str, str | None]
    held: frozenset[str]  # objects still in a robot's hand at the end (not placed)
    done: dict[str, frozenset[str]]  # object -> skills the reference applied (only non-empty)
    changed: tuple[str, ...]  # objects whose placement or skills the reference changes
    steps: int  # reference action steps (signals excluded)
    violations: int  # reference steps the world model rejects (a broken reference)


@dataclass(frozen=True, slots=True)
class StepVerdict:
    text: str
    code: str | None  # None: accepted; an MRED code, SE_parse, or EE for a step after a signal
    message: str = ""


@dataclass(frozen=True, slots=True)
class Diagnosis:
    steps: tuple[StepVerdict, ...]
    types: tuple[str, ...]
    subtypes: tuple[str, ...]
    ending: str  # "" when the ending is right
    goal_reached: bool  # goal-condition success
    goal_fraction: float  # share of the reference's changed objects in their goal state
    issued: int  # action steps before the first signal
    accepted: int
    signal: str | None  # the first signal given, if any
    final: WorldState | None = None  # the state the plan leaves (annotated-goal checks)


def _type_of(code: str) -> str:
    return "UE" if code.startswith("UE") else "SE" if code == PARSE else code


def at_goal(state: WorldState, goal: Goal) -> bool:
    objects, held = state.objects, goal.held
    for name, where in goal.placements.items():
        if state.where(name) != where or (objects[name].held_by is not None) != (name in held):
            return False
    return all(skills <= objects[name].done for name, skills in goal.done.items())


def _object_ok(state: WorldState, goal: Goal, name: str) -> bool:
    obj = state.objects[name]
    return (state.where(name) == goal.placements[name]
            and (obj.held_by is not None) == (name in goal.held)
            and goal.done.get(name, frozenset()) <= obj.done)


def reference_goal(state: WorldState, plan: Sequence[str]) -> Goal:
    """The goal the reference plan reaches from `state` (see the module docstring)."""
    signal = None
    steps = violations = 0
    final = state
    for text in plan:
        action = parsed(text)
        if action is None:
            violations += 1
            continue
        if action.is_signal:
            signal = None if action.is_end else action.skill
            break
        steps += 1
        verdict, final = final.step(action)
        violations += not verdict
    placements = final.placements()
    held = frozenset(n for n, o in final.objects.items() if o.held_by is not None)
    done = {n: o.done for n, o in final.objects.items() if o.done}
    before = state.placements()
    changed = tuple(n for n in placements if placements[n] != before[n] or n in held
                    or final.objects[n].done != state.objects[n].done)
    return Goal(signal, placements, held, done, changed, steps, violations)


def diagnose(state: WorldState, plan: Sequence[str], goal: Goal) -> Diagnosis:
    """MRED verdicts of a predicted plan run from `state` against the reference `goal`."""
    verdicts: list[StepVerdict] = []
    codes: list[str] = []
    signal: str | None = None
    after_signal = False
    reached_at = 0 if at_goal(state, goal) else -1
    went_on = False
    issued = accepted = 0
    for text in plan:
        if signal is not None:
            after_signal = True
            verdicts.append(StepVerdict(str(text), "EE", f"after {signal}()"))
            continue
        action = parsed(text)
        if action is None:
            codes.append(PARSE)
            verdicts.append(StepVerdict(str(text), PARSE, "not an action"))
            continue
        if action.is_signal:
            signal = action.skill
            verdicts.append(StepVerdict(str(text), None))
            continue
        issued += 1
        if reached_at >= 0:
            went_on = True
        verdict, state = state.step(action)
        if not verdict:
            codes.append(str(verdict.code))
            verdicts.append(StepVerdict(str(text), str(verdict.code), verdict.message))
            continue
        accepted += 1
        verdicts.append(StepVerdict(str(text), None))
        if reached_at < 0 and at_goal(state, goal):
            reached_at = issued
    ending, success = _ending(state, goal, signal, after_signal, went_on, reached_at >= 0)
    fraction = _fraction(state, goal, signal, success)
    types = {_type_of(c) for c in codes} | ({"EE"} if ending else set())
    return Diagnosis(tuple(verdicts), tuple(t for t in MRED_TYPES if t in types),
                     tuple(sorted({c for c in codes if c.startswith("UE") or c == PARSE})),
                     ending, success, fraction, issued, accepted, signal, state)


def _ending(state: WorldState, goal: Goal, signal: str | None, after_signal: bool, went_on: bool,
            reached: bool) -> tuple[str, bool]:
    impractical = signal is not None and signal != "endPlanning"
    if goal.signal is not None:
        if signal == goal.signal:
            return (AFTER_SIGNAL if after_signal else ""), True
        return (WRONG_SIGNAL if impractical else MISSING_SIGNAL), False
    if impractical:
        return SIGNAL_ON_FEASIBLE, False
    success = at_goal(state, goal)
    if not reached:
        return STOPPED_EARLY, False
    if went_on:
        return WENT_ON, success
    return (AFTER_SIGNAL if after_signal else ""), success


def _fraction(state: WorldState, goal: Goal, signal: str | None, success: bool) -> float:
    if goal.signal is not None or not goal.changed:
        return 1.0 if success else 0.0
    if signal is not None and signal != "endPlanning":
        return 0.0
    return sum(_object_ok(state, goal, n) for n in goal.changed) / len(goal.changed)
