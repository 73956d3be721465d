"""The planning loop with a scripted backend: acceptance, rejection feedback, failures, fleet changes."""

import threading
from dataclasses import dataclass, field

from small_world import ARM, DOG, PLAN, SITE

from fleet_planner.loop import (
    InProcessExecutor,
    Mission,
    PlanningContext,
    PlanningLoop,
    Proposal,
)
from protocol import messages as M
from protocol.results import SkillOutcome


@dataclass
class Scripted:
    """Answers from a script; records what the loop fed back to it."""

    script: list[str]
    name: str = "scripted"
    seen: list[PlanningContext] = field(default_factory=list)

    def start(self, mission, env):
        self.started = (mission, [c.name for c in env.robots])

    def propose(self, ctx):
        self.seen.append(ctx)
        return Proposal(self.script.pop(0))


def make(script, fleet=(DOG, ARM), executor=None, **kw):
    events = []
    backend = Scripted(list(script))
    fleet = list(fleet)
    loop = PlanningLoop(backend, executor or InProcessExecutor(), SITE, lambda: fleet,
                        on_event=events.append, **kw)
    return loop, backend, events, fleet


def test_a_plan_runs_to_the_end():
    loop, backend, events, _ = make(PLAN)
    record = loop.run(Mission("bring the cup to position 2"))
    assert record.state == M.MissionState.SUCCEEDED
    assert record.final.where("obj_cup") == "position#2"
    assert record.plan_text()[-1] == "endPlanning()" and len(record.executed()) == 4
    kinds = [e.type for e in events]
    assert kinds.count("dispatched") == 4 and kinds.count("result") == 4
    assert kinds[-2:] == ["signal", "ended"]
    assert [str(a) for a in backend.seen[-1].executed()] == PLAN[:4]


def test_rejections_are_fed_back_and_kept():
    loop, backend, events, _ = make(["ro_cat.pick(obj_cup)", "garbage", *PLAN])
    record = loop.run(Mission("x"))
    assert record.state == M.MissionState.SUCCEEDED
    first = record.steps[0]
    assert [a.code for a in first.attempts] == ["UE_robot", "parse", None]
    assert [a.code for a in backend.seen[2].rejected] == ["UE_robot", "parse"]
    assert [e.code for e in events if e.type == "rejected"] == ["UE_robot", "parse"]


def test_too_many_rejections_fail_the_mission():
    loop, *_ = make(["ro_cat.pick(obj_cup)"] * 3)
    record = loop.run(Mission("x"))
    assert record.state == M.MissionState.FAILED and "UE_robot" in record.reason
    assert len(record.steps[0].attempts) == 3


def test_impractical_signal_ends_the_mission():
    loop, *_ = make(["LoLError()"])
    record = loop.run(Mission("lift the piano"))
    assert record.state == M.MissionState.IMPRACTICAL and record.signal == "LoLError"


class FailingExecutor:
    def __init__(self, fail_first):
        self.fail_first = fail_first

    def execute(self, call, cancel):
        if self.fail_first:
            self.fail_first -= 1
            return SkillOutcome.failure(M.SkillErrorCode.UNREACHABLE, "path blocked")
        return SkillOutcome.success()


def test_execution_failure_is_remembered_and_replanned():
    loop, backend, _, _ = make([PLAN[0], *PLAN], executor=FailingExecutor(1))
    record = loop.run(Mission("x"))
    assert record.state == M.MissionState.SUCCEEDED
    assert record.steps[0].result.code == "unreachable"
    assert backend.seen[1].memory[0].result.message == "path blocked"


def test_repeated_execution_failures_end_it():
    loop, *_ = make([PLAN[0]] * 5, executor=FailingExecutor(5), max_failures=2)
    record = loop.run(Mission("x"))
    assert record.state == M.MissionState.FAILED and "unreachable" in record.reason


def test_step_limit_and_cancel():
    loop, *_ = make(PLAN)
    assert loop.run(Mission("x", max_steps=2)).state == M.MissionState.STEP_LIMIT
    cancel = threading.Event()
    cancel.set()
    loop, *_ = make(PLAN)
    assert loop.run(Mission("x"), cancel).state == M.MissionState.CANCELLED


def test_a_robot_that_leaves_is_gone_at_the_next_step():
    loop, backend, _, fleet = make([PLAN[0], "ro_arm.pick(obj_cup)", "LoAError()"])


    original = backend.propose

    def propose(ctx):
        if len(backend.seen) == 1:
            fleet.remove(ARM)  # the arm's token vanished after the first step
        return original(ctx)

    backend.propose = propose
    record = loop.run(Mission("x"))
    assert record.steps[1].attempts[0].code == "UE_robot"
    assert [c.name for c in backend.seen[-1].env.robots] == ["ro_dog"]
    # feasible with the arm: its loss is the reason, not an impractical task
    assert record.state == M.MissionState.ROBOT_LOST
    assert "lost ro_arm" in record.reason and "LoAError" in record.reason


def test_a_robot_back_within_the_rejoin_time_gets_the_step_planned_again():
    loop, backend, _, fleet = make([PLAN[0], "LoAError()", *PLAN[1:]], rejoin_s=10.0)
    original = backend.propose

    def propose(ctx):
        if len(backend.seen) == 1:
            fleet.remove(ARM)  # a router restart: the arm's token is gone for a while
            threading.Timer(0.3, fleet.append, [ARM]).start()
        return original(ctx)

    backend.propose = propose
    record = loop.run(Mission("x"))
    assert record.state == M.MissionState.SUCCEEDED, record.reason
    assert [c.name for c in backend.seen[2].env.robots] == ["ro_dog", "ro_arm"]


def test_missions_sharing_a_belief_see_each_others_effects():
    from fleet_planner.loop import WorldBelief
    from fleet_planner.world import WorldState

    belief = WorldBelief(WorldState.build(SITE, []))
    fleet = [DOG, ARM]
    first = PlanningLoop(Scripted(list(PLAN)), InProcessExecutor(), SITE, lambda: fleet,
                         belief=belief).run(Mission("cup to 2"))
    assert first.state == M.MissionState.SUCCEEDED
    # the second mission starts where the first left the cup and the dog, not from the site
    again = Scripted(["ro_arm.pick(obj_cup)", "ro_dog.moveto(obj_cup, position#1)", "endPlanning()"])
    second = PlanningLoop(again, InProcessExecutor(), SITE, lambda: fleet, belief=belief).run(
        Mission("cup back to 1"))
    assert again.seen[0].env.state.where("obj_cup") == "position#2"
    assert second.steps[0].attempts[0].code == "PoE"  # the arm no longer reaches the cup
    assert second.state == M.MissionState.SUCCEEDED
    assert belief.snapshot(fleet).where("obj_cup") == "position#1"
