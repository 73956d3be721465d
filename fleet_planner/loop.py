"""The next-action planning loop (the paper's Algorithm 1), independent of transport.

Each step: the backend proposes ONE next action or a signal -> output resolution (parse) ->
validation against the world model and the robots alive now -> execution through an Executor ->
on success the world state and memory advance; on failure the failure is remembered and the
backend replans. A rejected proposal goes back to the backend with the reason, at most
`max_retries` times per step, and every proposal stays in the record.

The loop ends on endPlanning, an impractical signal, too many rejections or execution failures,
a cancel, or the step limit.
"""

from __future__ import annotations

import threading
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from protocol import messages as M
from protocol.actions import Action, ParseError, parse_action
from protocol.results import SkillOutcome, executed_plan
from protocol.site import RobotCard, Site

from .belief import WorldBelief as WorldBelief  # it lived here; callers import it from the loop
from .reservations import ReservationBook, ReservationTimeout, WaitInfo
from .schedule import dependency_graph, resources
from .world import WorldState

PARSE = "parse"
STALE = "stale"  # a rejection code: the world changed between planning and dispatch


@dataclass(slots=True)
class Mission:
    task: str
    goals: list[M.GoalSpec] = field(default_factory=list)
    mission_id: str = field(default_factory=lambda: uuid.uuid4().hex[:12])
    requester: str | None = None
    max_steps: int = 40
    reference_plan: list[str] | None = None
    first_step: int = 0  # a mission resumed after a restart numbers its steps on from there


@dataclass(slots=True)
class Environment:
    """What the planner sees at one step: the site, the robots alive now, the world state."""

    site: Site
    robots: list[RobotCard]
    state: WorldState


@dataclass(slots=True)
class Proposal:
    """A backend's answer: the raw text always; the action if the backend resolved it itself."""

    raw: str
    action: Action | None = None
    meta: dict[str, Any] = field(default_factory=dict)  # tokens, latency, confidence...


@dataclass(slots=True)
class Attempt:
    raw: str
    action: str | None  # display form when it parsed
    code: str | None  # None: accepted
    reason: str = ""
    propose_ms: float = 0.0
    meta: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class StepRecord:
    """Structured memory of one step: every proposal, the verdicts, what ran and how it went."""

    step: int
    attempts: list[Attempt] = field(default_factory=list)
    action: Action | None = None  # the accepted action or signal
    call_id: str | None = None
    result: SkillOutcome | None = None
    execute_ms: float = 0.0

    @property
    def executed_ok(self) -> bool:
        return self.result is not None and self.result.ok


@dataclass(slots=True)
class PlanningContext:
    mission: Mission
    env: Environment
    memory: list[StepRecord]
    rejected: list[Attempt]  # this step's rejected proposals, with reasons, oldest first

    def executed(self) -> list[Action]:
        """Actions that ran successfully so far, in order."""
        return executed_actions(self.memory)


def executed_actions(steps: Sequence[StepRecord]) -> list[Action]:
    return [s.action for s in steps if s.executed_ok and s.action is not None]


class Backend(Protocol):
    name: str

    def start(self, mission: Mission, env: Environment) -> None:
        """Called once before the first step (grounding, prompt set-up...)."""

    def propose(self, ctx: PlanningContext) -> Proposal:
        """ONE next action or signal."""


class Executor(Protocol):
    def execute(self, call: M.ToolCall, cancel: threading.Event) -> SkillOutcome:
        """Run one tool call; block until it finished, failed or was cancelled. The call was
        checked against the world model already: an executor does not check it again."""


class InProcessExecutor:
    """Every call succeeds at once (the loop applies it to the world model): dry runs,
    evaluation, tests of the loop."""

    def execute(self, call: M.ToolCall, cancel: threading.Event) -> SkillOutcome:
        if cancel.is_set():
            return SkillOutcome.failure(M.SkillErrorCode.CANCELLED, "cancelled")
        return SkillOutcome.success()


@dataclass(slots=True)
class MissionRecord:
    mission: Mission
    steps: list[StepRecord]
    state: M.MissionState
    reason: str
    final: WorldState
    signal: str | None = None
    events: list[M.EventBody] = field(default_factory=list)  # what the loop emitted, in order

    def executed(self) -> list[Action]:
        return executed_actions(self.steps)

    def plan_text(self) -> list[str]:
        """The executed actions plus the closing signal, MultiPlan+ style."""
        return executed_plan(self.events)


EventSink = Callable[[M.EventBody], None]
FleetProvider = Callable[[], Sequence[RobotCard]]


@dataclass
class PlanningLoop:
    backend: Backend
    executor: Executor
    site: Site
    fleet: FleetProvider  # the robots alive now (the registry, or a fixed list)
    on_event: EventSink | None = None
    max_retries: int = 2
    max_failures: int = 2
    call_timeout_s: float = 60.0
    strict: bool = False
    belief: WorldBelief | None = None  # shared across missions; None: this run's own state
    # Sharing a fleet (DESIGN.md 'Execution'): robots and objects the plan needs are held in
    # `book`; with `parallel` (and a belief) a backend's whole plan runs along its dependency
    # graph; next-action backends (no plan_ahead) always run one step at a time.
    book: ReservationBook | None = None
    parallel: bool = False
    busy_retry_s: float = 0.2  # first pause before calling a busy robot again (doubles to 2 s)
    settle_s: float = 3.0  # at the end, how long the robots' own reports are awaited
    # A robot of this mission's fleet that is gone when a signal comes (a router restart, a
    # lost link) is awaited this long and the step planned again: its absence, not the task,
    # may be what made the task look impractical. The service passes its link-loss grace.
    rejoin_s: float = 0.0

    def run(self, mission: Mission, cancel: threading.Event | None = None,
            initial: WorldState | None = None) -> MissionRecord:
        cancel = cancel or threading.Event()
        self._events: list[M.EventBody] = []  # this run's; a loop runs one mission at a time
        state = initial or self._current(None)
        self.backend.start(mission, self._env(state))
        memory: list[StepRecord] = []
        failures = settles = stale = rejoins = 0
        seen = {c.name for c in self.fleet()}  # this mission's robots, to notice who went
        while True:
            if cancel.is_set():
                return self._end(mission, memory, state, M.MissionState.CANCELLED, "cancelled")
            if sum(s.executed_ok for s in memory) >= mission.max_steps:
                return self._end(mission, memory, state, M.MissionState.STEP_LIMIT,
                                 f"stopped after {mission.max_steps} steps")
            state = self._current(state)
            seen |= {c.name for c in self.fleet()}
            record = StepRecord(step=mission.first_step + len(memory))
            memory.append(record)
            action, state = self._accepted_proposal(mission, state, memory, record)
            if action is None:
                last = record.attempts[-1]
                return self._end(mission, memory, state, M.MissionState.FAILED,
                                 f"no valid proposal after {len(record.attempts)} tries; "
                                 f"last: {last.code}: {last.reason}")
            if action.is_end and settles < 3 and not self._settled(memory, state):
                memory.pop()  # the robots' reports changed the world: ask again
                settles += 1
                continue
            if action.is_signal and not action.is_end and rejoins < 3 and \
                    self._rejoined(seen, cancel):
                memory.pop()  # a robot that had gone is back: plan this step again
                rejoins += 1
                continue
            if action.is_signal:
                self._emit(M.Signalled(step=record.step, signal=action.skill,
                                       reason=record.attempts[-1].raw))
                outcome = (M.MissionState.SUCCEEDED if action.is_end
                           else M.MissionState.IMPRACTICAL)
                lost = [] if action.is_end else sorted(
                    set(self._lost_robots(memory)) | self._gone(seen))
                if lost:  # feasible with them: the loss is the reason, not "impractical"
                    return self._end(mission, memory, state, M.MissionState.ROBOT_LOST,
                                     f"lost {', '.join(lost)} (without them: {action.skill})")
                return self._end(mission, memory, state, outcome, action.skill, action.skill)
            plan = self._plan_ahead(action)
            try:
                held = self._reserve(mission, record.step, plan, state, cancel)
            except ReservationTimeout as exc:
                return self._end(mission, memory, state, M.MissionState.FAILED, str(exc))
            fresh = self._fresh(record, plan, state, strict=stale < 3) if held else None
            if fresh is None:
                memory.pop()  # cancelled, or others changed what the plan uses: replan
                stale += held
                continue
            state, stale = fresh, 0
            if len(plan) > 1 and self.parallel and self.belief is not None:
                from .parallel import run_graph

                state, failed = run_graph(self, mission, plan, state, record, memory, cancel)
            else:
                state, failed = self._execute(mission, state, record, action, cancel)
            failures = failures + 1 if failed else 0
            if failures > self.max_failures:
                ended = (M.MissionState.ROBOT_LOST if self._lost_robots(memory[-1:])
                         else M.MissionState.FAILED)
                return self._end(mission, memory, state, ended,
                                 f"{failures} execution failures in a row; last: "
                                 f"{record.result.code}: {record.result.message}")  # type: ignore[union-attr]

    def _lost_robots(self, steps: Sequence[StepRecord]) -> list[str]:
        """Robots whose call failed as lost (no word within the grace period) and that are
        still gone."""
        here = {c.name for c in self.fleet()}
        return sorted({s.action.robot for s in steps if s.action is not None and s.result
                       and str(s.result.code) == M.SkillErrorCode.ROBOT_LOST.value
                       and s.action.robot not in here})

    def _gone(self, seen: set[str]) -> set[str]:
        return seen - {c.name for c in self.fleet()}

    def _rejoined(self, seen: set[str], cancel: threading.Event) -> bool:
        """Wait up to `rejoin_s` for this mission's robots that are gone; True if any came
        back (the step is then planned again)."""
        gone = self._gone(seen)
        deadline = time.monotonic() + self.rejoin_s
        while gone and not cancel.is_set() and time.monotonic() < deadline:
            time.sleep(0.1)
            if self._gone(seen) < gone:
                return True
        return False

    def _plan_ahead(self, action: Action) -> list[Action]:
        """The backend's plan from this action on, if it has one; else just the action."""
        ahead = getattr(self.backend, "plan_ahead", None)
        plan = list(ahead()) if callable(ahead) else []
        return plan if plan and plan[0] == action else [action]

    def _reserve(self, mission: Mission, step: int, plan: list[Action], state: WorldState,
                 cancel: threading.Event) -> bool:
        """Hold the robots and objects of `plan` (waiting for other missions', with `waiting`
        events); a robot of this mission that holds an object stays held with it. False when
        it had to wait: what the others did meanwhile makes the plan stale (or cancelled)."""
        if self.book is None:
            return True
        mine = self.book.held_by(mission.mission_id)
        keep = {r for r in mine if (info := state.robots.get(r)) and info.holding}
        keep |= {state.robots[r].holding for r in keep}  # type: ignore[misc]

        waited: list[WaitInfo] = []

        def waiting(info: WaitInfo) -> None:
            waited.append(info)
            self._emit(M.Waiting(step=step, resources=info.resources[:64], holder=info.holder,
                                 reason=info.describe()[:4096]))

        needed = resources(dependency_graph(plan, state))
        held = self.book.hold(mission.mission_id, needed, keep=keep, cancel=cancel,
                              on_wait=waiting)
        return held and not waited

    def _fresh(self, record: StepRecord, plan: list[Action], planned_on: WorldState, *,
               strict: bool = True) -> WorldState | None:
        """The world now, if what the plan uses is as it was planned on (other missions moved
        on while it was planned or waited; not `strict`: if its first step is still valid);
        None (with a `rejected` event) otherwise."""
        now = self._current(planned_on)
        used = resources(dependency_graph(plan, planned_on))
        same = all(now.robots.get(n) == planned_on.robots.get(n) and
                   now.objects.get(n) == planned_on.objects.get(n) for n in used)
        if same or (not strict and now.check(plan[0])):
            return now
        self._emit(M.Rejected(step=record.step, raw=str(plan[0]), code=STALE,
                              reason="the robots or objects it uses changed while it was "
                                     "planned: replanning", attempt=len(record.attempts)))
        return None

    def _settled(self, memory: list[StepRecord], proposed_on: WorldState) -> bool:
        """Before a mission ends succeeded: its robots' own reports are in and agree with the
        world the backend judged the goals on (for its robots and the objects they handled)."""
        if self.belief is None:
            return True
        done = [s.action for s in memory if s.executed_ok and s.action is not None]
        robots = {a.robot for a in done if a.robot}
        objects = {arg for a in done for arg in a.args if arg in proposed_on.objects}
        deadline = time.monotonic() + self.settle_s
        while not self.belief.confirmed(robots) and time.monotonic() < deadline:
            time.sleep(0.02)  # reports come on change, within milliseconds of a call's end
        now = self._current(proposed_on)
        return all(now.robots.get(r) == proposed_on.robots.get(r) for r in robots) and all(
            now.objects.get(o) == proposed_on.objects.get(o) for o in objects)

    def _current(self, state: WorldState | None) -> WorldState:
        if self.belief is not None:
            return self.belief.snapshot(self.fleet())
        if state is None:
            return WorldState.build(self.site, self.fleet(), strict=self.strict)
        return state.with_fleet(self.fleet())

    def _env(self, state: WorldState) -> Environment:
        cards = [c for c in self.fleet() if c.name in state.robots]
        return Environment(self.site, cards, state)

    def _accepted_proposal(self, mission: Mission, state: WorldState, memory: list[StepRecord],
                           record: StepRecord) -> tuple[Action | None, WorldState]:
        rejected: list[Attempt] = []
        for attempt_no in range(1, self.max_retries + 2):
            ctx = PlanningContext(mission, self._env(state), memory[:-1], list(rejected))
            t0 = time.perf_counter()
            proposal = self.backend.propose(ctx)
            propose_ms = (time.perf_counter() - t0) * 1e3
            state = state.with_fleet(self.fleet())  # robots may have come or gone meanwhile
            attempt = self._judge(proposal, state, propose_ms)
            record.attempts.append(attempt)
            if attempt.code is None:
                action = proposal.action or parse_action(proposal.raw)
                if not action.is_signal:
                    self._emit(M.Planned(step=record.step, action=str(action),
                                         raw=proposal.raw[:4096], backend=self.backend.name))
                record.action = action
                if isinstance(proposal.meta.get("question"), dict):
                    self._ask(record.step, proposal.meta["question"])
                return action, state
            rejected.append(attempt)
            self._emit(M.Rejected(step=record.step, raw=proposal.raw[:4096] or "(empty)",
                                  code=attempt.code, reason=attempt.reason[:4096],
                                  attempt=attempt_no))
        return None, state

    @staticmethod
    def _judge(proposal: Proposal, state: WorldState, propose_ms: float) -> Attempt:
        try:
            action = proposal.action or parse_action(proposal.raw)
        except ParseError as exc:
            return Attempt(proposal.raw, None, PARSE, str(exc), propose_ms, proposal.meta)
        verdict = state.check(action)
        code = None if verdict else str(verdict.code)
        return Attempt(proposal.raw, str(action), code, verdict.message, propose_ms, proposal.meta)

    def _execute(self, mission: Mission, state: WorldState, record: StepRecord, action: Action,
                 cancel: threading.Event) -> tuple[WorldState, bool]:
        if not self._idle(action, record.step, cancel):
            return state, False  # the world changed while the robot was busy: replan
        call = M.ToolCall(call_id=f"{mission.mission_id}-{record.step}", mission_id=mission.mission_id,
                          robot=action.robot, skill=action.skill, args=list(action.args),
                          timeout_s=self.call_timeout_s)
        record.call_id = call.call_id
        self._emit(M.Dispatched(step=record.step, call=call))
        t0 = time.perf_counter()
        if self.belief is not None:
            self.belief.begin(call.robot)  # its reports wait until the call is back
        result: SkillOutcome | None = None
        try:
            result = self._call(call, record.step, cancel)
            record.execute_ms = (time.perf_counter() - t0) * 1e3
            if not result.ok and result.code is None:
                result.code = M.SkillErrorCode.INTERNAL
            result.message, result.duration_s = result.message[:4096], max(result.duration_s, 0.0)
            record.result = result
            self._emit(M.Result(step=record.step,
                                result=result.to_wire(call.call_id, result.end_state)))
            if not result.ok:
                return state, True  # a failed step never counts as done
            if self.belief is not None:
                return self.belief.record(action), False
            return state.apply(action), False
        finally:
            if self.belief is not None:
                self.belief.end(call.robot, result.duration_s if result else 0.0,
                                result.end_state if result else None)

    def _idle(self, action: Action, step: int, cancel: threading.Event) -> bool:
        """Wait while the robot reports a call that is not ours (a `waiting` event says so),
        then check the step again against what it reports now; False: the step is dropped."""
        if self.belief is None or not self.belief.busy_elsewhere(action.robot or ""):
            return True
        self._emit(M.Waiting(step=step, resources=[action.robot or ""],
                             reason=f"waiting for {action.robot} (busy with another call)"))
        deadline = time.monotonic() + (self.book.timeout_s if self.book is not None else 300.0)
        while self.belief.busy_elsewhere(action.robot or "") and not cancel.is_set():
            if time.monotonic() > deadline:
                break  # the call below meets the same `busy` and reports it as a timeout
            cancel.wait(0.05)
        verdict = self._current(None).check(action)
        if not verdict:
            self._emit(M.Rejected(step=step, raw=str(action), code=str(verdict.code),
                                  reason=f"after {action.robot} was busy: {verdict.message}"))
        return bool(verdict)

    def _call(self, call: M.ToolCall, step: int, cancel: threading.Event) -> SkillOutcome:
        """One call; a robot that answers `busy` (a call from outside this planner) is waited
        for and called again: a reason to wait, never a failure of the step."""
        pause, waited, told = self.busy_retry_s, 0.0, False
        limit = self.book.timeout_s if self.book is not None else 300.0
        while True:
            result = self.executor.execute(call, cancel)
            if result.code != M.SkillErrorCode.BUSY or cancel.is_set():
                return result
            if waited >= limit:
                return SkillOutcome.failure(M.SkillErrorCode.TIMEOUT, f"{call.robot} stayed "
                                            f"busy for {waited:.0f} s: {result.message}")
            if not told:
                self._emit(M.Waiting(step=step, resources=[call.robot], reason=(
                    f"waiting for {call.robot} (busy: {result.message})")[:4096]))
                told = True
            cancel.wait(pause)
            waited, pause = waited + pause, min(pause * 2, 2.0)

    def _end(self, mission: Mission, memory: list[StepRecord], state: WorldState,
             outcome: M.MissionState, reason: str, signal: str | None = None) -> MissionRecord:
        executed = sum(s.executed_ok for s in memory)
        if self.book is not None:
            self.book.release(mission.mission_id)
        self._emit(M.Ended(state=outcome, reason=reason[:4096], steps=executed))
        return MissionRecord(mission, memory, outcome, reason, state, signal, self._events)

    def _ask(self, step: int, question: dict) -> None:
        """The backend is unsure of the goals: a question event with its numbered choices."""
        choices = [str(c)[:4096] for c in question.get("choices", [])][:9]
        if choices:
            self._emit(M.Question(step=step, prompt=str(question.get("prompt", ""))[:4096],
                                  choices=choices))

    def _emit(self, event: M.EventBody) -> None:
        self._events.append(event)
        if self.on_event is not None:
            self.on_event(event)
