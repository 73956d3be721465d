"""The planner's shared belief of the world, corrected by what the robots report of themselves.

One WorldBelief per planner, shared by all its missions: a mission starts from (and, step by
step, sees) what earlier or concurrent missions did. Executed steps advance it (`record`); a
robot's own report (`RobotState` on `NS/robot/{name}/state`, read through the registry) wins
over it for that robot's position and what it holds: an object a robot reports holding is in its
gripper, one the belief had it hold but it does not report is where the robot is. A correction
changes the state the backends plan on, so a plan that no longer fits is replanned.

Which reports count: none while one of the planner's calls runs on that robot (`begin`/`end`),
none that say `busy`, and after a call only one from after that call's end -- the result's own
`end_state` when the executor passes it, else a report stamped after the call's agent-side start
(stamps are the robots' clocks: they must agree with the planner's to within half a skill's
duration). `confirmed` says whether each robot's latest report after its last call is in: a
mission ends succeeded only once its robots confirmed (the loop asks).

Thread-safe: mission threads call everything; `reports` is called under no lock of ours.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

from protocol.actions import Action
from protocol.messages import RobotState
from protocol.site import RobotCard

from .world import WorldState

log = logging.getLogger(__name__)

ReportProvider = Callable[[], Mapping[str, RobotState | None]]


@dataclass(slots=True)
class _Floor:
    """The oldest report of a robot that still tells something new."""

    seq: int | None = None
    stamp: float = 0.0
    confirmed: bool = True

    def admits(self, report: RobotState) -> bool:
        if self.seq is not None and report.seq >= self.seq:
            return True
        return report.stamp >= self.stamp  # also an agent restarted since (its seq reset)


class WorldBelief:
    def __init__(self, state: WorldState, reports: ReportProvider | None = None) -> None:
        self._state = state
        self._reports = reports
        self._lock = threading.Lock()
        self._running: dict[str, int] = {}  # robot -> calls in flight
        self._floors: dict[str, _Floor] = {}

    def snapshot(self, fleet: Sequence[RobotCard]) -> WorldState:
        """The belief with the robots alive now and their admissible reports applied."""
        reports = dict(self._reports()) if self._reports is not None else {}
        with self._lock:
            state = self._state.with_fleet(fleet)
            for name, report in reports.items():
                if report is not None and self._admits(name, report):
                    state = _corrected(state, report)
            self._state = state
            return state

    def record(self, action: Action) -> WorldState:
        """Apply an action that a robot executed; one another mission made impossible in the
        meantime leaves the belief as it is (the robot's next report settles it)."""
        with self._lock:
            _, self._state = self._state.step(action)
            return self._state

    def begin(self, robot: str) -> None:
        """A call to `robot` goes out: its reports are not the belief's business until it ends."""
        with self._lock:
            self._running[robot] = self._running.get(robot, 0) + 1

    def end(self, robot: str, duration_s: float, end_state: RobotState | None = None) -> None:
        """The call to `robot` came back (after `record`, if it succeeded)."""
        with self._lock:
            left = self._running.get(robot, 1) - 1
            self._running.pop(robot, None) if left <= 0 else self._running.update({robot: left})
            if end_state is not None and end_state.name == robot:
                self._state = _corrected(self._state, end_state)
                self._floors[robot] = _Floor(end_state.seq, end_state.stamp, True)
            else:
                self._floors[robot] = _Floor(None, time.time() - duration_s / 2, False)

    def busy_elsewhere(self, robot: str) -> bool:
        """The robot reports a call running that is none of this planner's (an operator's
        direct call, another planner's)."""
        report = dict(self._reports()).get(robot) if self._reports is not None else None
        with self._lock:
            return bool(report is not None and report.busy and not self._running.get(robot))

    def confirmed(self, robots: Iterable[str]) -> bool:
        """Each of these robots has reported since its last call (or never had one)."""
        with self._lock:
            return all(self._floors.get(r, _Floor()).confirmed for r in robots)

    def _admits(self, name: str, report: RobotState) -> bool:
        if report.busy or self._running.get(name):
            return False
        floor = self._floors.get(name)
        if floor is None:
            return True
        if not floor.admits(report):
            return False
        floor.confirmed = True
        return True


def _corrected(state: WorldState, report: RobotState) -> WorldState:
    """`state` with the robot where it says it is, holding what it says it holds."""
    robot = state.robots.get(report.name)
    if robot is None:
        return state
    position = report.position if state.workspace_of(report.position) else robot.position
    holding = report.holding if report.holding in state.objects else None
    if position == robot.position and holding == robot.holding:
        return state
    log.info("belief: %s reports %s holding %s (belief: %s holding %s)", robot.name, position,
             holding or "nothing", robot.position, robot.holding or "nothing")
    robots = dict(state.robots)
    objects = dict(state.objects)
    if robot.holding and robot.holding != holding and robot.holding in objects:
        objects[robot.holding] = replace(objects[robot.holding], held_by=None, on=None,
                                         position=position)
    if holding and holding != robot.holding:
        obj = objects[holding]
        if obj.held_by and obj.held_by in robots and obj.held_by != robot.name:
            robots[obj.held_by] = replace(robots[obj.held_by], holding=None)
        objects[holding] = replace(obj, held_by=robot.name, position=None, on=None)
    if position != robot.position:
        for name, obj in objects.items():
            if obj.on == robot.name and obj.held_by is None:
                objects[name] = replace(obj, position=position)
    robots[robot.name] = replace(robot, position=position, holding=holding)
    return replace(state, robots=robots, objects=objects)
