"""Parallel steps within one mission: a plan's independent steps go out at once.

`run_graph` takes the rest of a backend's plan (the step the loop just accepted first), turns it
into a dependency graph (schedule.py) and dispatches every step whose dependencies succeeded,
each checked against the world model with the live fleet and the robots' reports right before
it goes out (a step the world rejects waits for the running ones, then the backend replans). A
failed step stops new dispatches; the running ones finish, then the loop replans from the world
as it is. Steps are numbered in dispatch order, each with its own planned, dispatched and result
events, so the events and the Gantt chart show the overlap.

Threads: the mission's thread dispatches and waits; one worker per robot of the plan runs the
calls (PlanningLoop._execute, which is thread-safe: the belief is locked, events are appended).
"""

from __future__ import annotations

import threading
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from typing import TYPE_CHECKING

from protocol import messages as M
from protocol.actions import Action

from .schedule import Node, Schedule, dependency_graph
from .world import WorldState

if TYPE_CHECKING:
    from .loop import Mission, PlanningLoop, StepRecord


def run_graph(loop: PlanningLoop, mission: Mission, plan: list[Action], state: WorldState,
              first: StepRecord, memory: list[StepRecord],
              cancel: threading.Event) -> tuple[WorldState, bool]:
    """Run `plan` (plan[0] is `first`'s accepted action); (the world after, whether a step
    failed). An incomplete graph without a failure returns too: the loop replans."""
    sched = Schedule(dependency_graph(plan, state))
    robots = {a.robot for a in plan if a.robot}
    running: dict[Future, Node] = {}
    node_records: dict[int, StepRecord] = {}
    failures = 0  # steps that failed (a step dropped after a busy wait is no failure)
    with ThreadPoolExecutor(max_workers=max(1, len(robots)),
                            thread_name_prefix=f"steps-{mission.mission_id}") as pool:
        while True:
            if not (cancel.is_set() or sched.failed):
                for node in _ready(loop, sched, state, mission, memory, running):
                    record = first if node.index == 0 else _record(loop, memory, node.action)
                    node_records[node.index] = record
                    sched.start(node)
                    now = loop._current(state)
                    running[pool.submit(loop._execute, mission, now, record, node.action,
                                        cancel)] = node
            if not running:
                break
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                node = running.pop(future)
                _, failed = future.result()
                failures += failed
                sched.finish(node, node_records[node.index].executed_ok)
    return loop._current(state), failures > 0


def _ready(loop: PlanningLoop, sched: Schedule, state: WorldState, mission: Mission,
           memory: list[StepRecord], running: dict) -> list[Node]:
    """The ready steps the world accepts now (the others are held back until something ends)."""
    out = []
    budget = mission.max_steps - sum(s.executed_ok for s in memory) - len(running)
    for node in sched.ready():
        if len(out) >= budget:
            break
        if node.index == 0:  # the loop checked it a moment ago
            out.append(node)
            continue
        verdict = loop._current(state).check(node.action)
        if verdict:
            out.append(node)
        else:
            sched.held_back.add(node.index)
    return out


def _record(loop: PlanningLoop, memory: list[StepRecord], action: Action) -> StepRecord:
    """A plan step about to go out: remembered and announced like a proposed one."""
    from .loop import Attempt, StepRecord

    record = StepRecord(step=len(memory), action=action)
    record.attempts.append(Attempt(str(action), str(action), None, meta={"from_plan": True}))
    memory.append(record)
    loop._emit(M.Planned(step=record.step, action=str(action), raw=str(action),
                         backend=loop.backend.name))
    return record
