"""The symbolic backend in the planning loop: Fast Downward plans, served step by step, replanned
when the world differs from what the plan expected. Every test runs the real solver processes."""

import threading

import pytest

from fleet_planner.loop import InProcessExecutor, Mission, PlanningLoop, WorldBelief
from fleet_planner.symbolic.backend import SymbolicBackend
from fleet_planner.symbolic.embeddings import LexicalEmbedder
from fleet_planner.symbolic.solve import available
from fleet_planner.world import WorldState
from protocol import messages as M
from protocol.actions import parse_action
from protocol.results import SkillOutcome
from protocol.site import RobotCard, Site

pytestmark = pytest.mark.skipif(not available(), reason="up-fast-downward is not installed")

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2", "position#5"]},
                   {"name": "ws_table", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_cup", "position": "position#4", "weight": 50},
                {"name": "obj_lock", "position": "position#4", "weight": 10},
                {"name": "obj_sheet", "position": "position#3", "weight": 80}],
    "users": [{"name": "user#1", "position": "position#2"}],
})
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)", "unlock(name)",
                                                   "foldsheet(name)"],
                workload=100, position="position#4")
DRONE = RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"], workload=200,
                  position="position#1")
DOG = RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=500,
                position="position#5")
MM = RobotCard(name="ro_carwitharm", kind="carwitharm",
               skills=["moveto(name, position#x)", "pick(name)", "place(position#x)"], workload=300,
               position="position#1")


def run(goals=(), task="", fleet=(ARM, DRONE), executor=None, events=None, **kw):
    cards = list(fleet)
    backend = SymbolicBackend(embedder=LexicalEmbedder())
    loop = PlanningLoop(backend, executor or InProcessExecutor(), SITE, kw.pop("provider", lambda: cards),
                        on_event=events.append if events is not None else None)
    mission = Mission(task, goals=[M.GoalSpec.parse(g) for g in goals], **kw)
    return loop.run(mission), backend


def rejected(record):
    return [a for s in record.steps for a in s.attempts if a.code is not None]


def test_carrier_hand_off_in_multiplan_style():
    record, backend = run(["obj_cup@position#2"])
    assert record.state == M.MissionState.SUCCEEDED and not rejected(record)
    assert record.plan_text() == ["ro_drone.moveto(none, position#3)", "ro_arm.pick(obj_cup)",
                                  "ro_arm.place(position#3)", "ro_drone.moveto(obj_cup, position#2)",
                                  "endPlanning()"]
    assert record.final.where("obj_cup") == "position#2" and len(backend.stats) == 1


def test_fewest_robots_prefers_the_mobile_manipulator():
    record, _ = run(["obj_cup@user#1"], fleet=(ARM, DRONE, MM))
    assert record.state == M.MissionState.SUCCEEDED
    assert {a.robot for a in record.executed()} == {"ro_carwitharm"}
    assert [a.skill for a in record.executed()] == ["moveto", "pick", "moveto", "place"]


def test_unlock_before_pick_and_fold_at_the_destination():
    record, _ = run(["obj_cup@position#2", "unlock:obj_lock"])
    skills = [str(a) for a in record.executed()]
    assert skills.index("ro_arm.unlock(obj_lock)") < skills.index("ro_arm.pick(obj_cup)")
    record, backend = run(task="Put the sheet on position 4 and fold it there.")
    assert backend.goals.describe() == ["obj_sheet@position#4",
                                        "foldsheet:obj_sheet (at its destination)"]
    assert [str(a) for a in record.executed()] == ["ro_arm.pick(obj_sheet)", "ro_arm.place(position#4)",
                                                   "ro_arm.foldsheet(obj_sheet)"]


class FailOnce:
    def __init__(self):
        self.failed = False

    def execute(self, call, cancel):
        if not self.failed and call.skill == "pick":
            self.failed = True
            return SkillOutcome.failure(M.SkillErrorCode.GRASP_FAILED, "slipped")
        return SkillOutcome.success()


def test_a_failed_step_is_retried_without_replanning():
    record, backend = run(["obj_cup@position#2"], executor=FailOnce())
    assert record.state == M.MissionState.SUCCEEDED
    assert [s.result.ok for s in record.steps if s.result][:3] == [True, False, True]
    assert len(backend.stats) == 1


def test_replans_when_the_carrier_leaves():
    cards = [ARM, DRONE, DOG]

    def provider():
        if len([c for c in cards if c.name == "ro_drone"]) and _steps_done[0] >= 1:
            cards.remove(DRONE)
        return list(cards)

    _steps_done = [0]
    events = []

    def count(event):
        events.append(event)
        if event.type == "result":
            _steps_done[0] += 1

    backend = SymbolicBackend(embedder=LexicalEmbedder())
    loop = PlanningLoop(backend, InProcessExecutor(), SITE, provider, on_event=count)
    record = loop.run(Mission("", goals=[M.GoalSpec.parse("obj_cup@position#2")]))
    assert record.state == M.MissionState.SUCCEEDED and not rejected(record)
    assert len(backend.stats) == 2  # planned with the drone (closer), then again with the dog
    assert record.executed()[-1].robot == "ro_dog" and record.final.where("obj_cup") == "position#2"


def test_impractical_signals_carry_their_reason():
    events = []
    record, _ = run(["obj_vase@position#2"], events=events)
    assert record.state == M.MissionState.IMPRACTICAL and record.signal == "LoOError"
    signal = next(e for e in events if e.type == "signal")
    assert "obj_vase" in signal.reason
    record, _ = run(["obj_cup@position#2"], fleet=(ARM,))
    assert record.signal == "LoAError" and record.plan_text() == ["LoAError()"]
    record, _ = run(task="bring me the vase")
    assert record.signal == "LoOError"


def test_nothing_to_do_ends_at_once():
    record, backend = run(["obj_cup@ws_table"])
    assert record.plan_text() == ["endPlanning()"] and not backend.stats


def test_crowded_start_and_two_objects_to_one_user():
    drone2 = RobotCard(name="ro_drone2", kind="drone", skills=["moveto(name, position#x)"], workload=200,
                       position="position#1")
    record, _ = run(["obj_cup@user#1", "obj_sheet@user#1"], fleet=(ARM, DRONE, drone2, DOG))
    assert record.state == M.MissionState.SUCCEEDED and not rejected(record)
    assert record.final.where("obj_cup") == record.final.where("obj_sheet") == "position#2"


def test_missions_in_parallel_threads_do_not_share_solver_files():
    results = []

    def one(goal):
        results.append(run([goal])[0].state)

    threads = [threading.Thread(target=one, args=(g,)) for g in
               ("obj_cup@position#2", "obj_sheet@position#5", "obj_cup@position#1")]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert results == [M.MissionState.SUCCEEDED] * 3


class OtherMission:
    """Executes, and meanwhile another mission sharing the belief moves things this plan does
    not use."""

    def __init__(self, belief):
        self.belief = belief
        self.done = False

    def execute(self, call, cancel):
        if not self.done:
            self.done = True
            self.belief.record(parse_action("ro_dog.moveto(none, position#1)"))
        return SkillOutcome.success()


def test_changes_by_another_mission_to_other_things_need_no_replanning():
    cards = [ARM, DRONE, DOG]
    belief = WorldBelief(WorldState.build(SITE, cards))
    backend = SymbolicBackend(embedder=LexicalEmbedder())
    loop = PlanningLoop(backend, OtherMission(belief), SITE, lambda: cards, belief=belief)
    record = loop.run(Mission("", goals=[M.GoalSpec.parse("obj_cup@position#2")]))
    assert record.state == M.MissionState.SUCCEEDED and len(backend.stats) == 1
    assert record.final.robots["ro_dog"].position == "position#1"


def test_strict_world_keeps_ground_robots_on_the_ground():
    cards = [ARM, DOG]
    strict = PlanningLoop(SymbolicBackend(embedder=LexicalEmbedder()), InProcessExecutor(), SITE,
                          lambda: cards, strict=True)
    goal = [M.GoalSpec.parse("obj_cup@position#2")]
    assert strict.run(Mission("", goals=goal)).signal == "LoAError"  # the dog may not reach the table
    cards.append(DRONE)
    record = strict.run(Mission("", goals=goal))
    assert record.state == M.MissionState.SUCCEEDED and not rejected(record)
    assert {a.robot for a in record.executed()} == {"ro_arm", "ro_drone"}
