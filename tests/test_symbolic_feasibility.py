"""Feasibility: which impractical signal, and a reason naming the object, robot or skill."""

from fleet_planner.symbolic.feasibility import assess
from fleet_planner.symbolic.goals import from_specs
from fleet_planner.world import WorldState
from protocol.messages import GoalSpec
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_shelf", "positions": ["position#3", "position#4"]},
                   {"name": "ws_table", "positions": ["position#5"]}],
    "objects": [{"name": "obj_book", "position": "position#3", "weight": 300},
                {"name": "obj_piano", "position": "position#3", "weight": 90000},
                {"name": "obj_spill", "position": "position#5", "weight": 0}],
})
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"], workload=1000,
                position="position#3")
DRONE = RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"], workload=500,
                  position="position#1")
WIPER = RobotCard(name="ro_carwitharm", kind="carwitharm",
                  skills=["moveto(name, position#x)", "pick(name)", "place(position#x)", "wipe(name)"],
                  workload=200, position="position#1")


def verdict(robots, *goals):
    state = WorldState.build(SITE, robots)
    return assess(state, from_specs([GoalSpec.parse(g) for g in goals], state))


def test_practical_hand_off():
    assert verdict([ARM, DRONE], "obj_book@ws_ground").ok
    assert verdict([ARM], "obj_book@position#4").ok  # the arm reaches its whole workspace


def test_loo_names_the_absent_object():
    v = verdict([ARM, DRONE], "obj_vase@ws_ground")
    assert v.signal == "LoOError" and "obj_vase" in v.reason


def test_loa_when_nothing_carries_between_workspaces():
    v = verdict([ARM], "obj_book@ws_ground")
    assert v.signal == "LoAError" and "obj_book" in v.reason and "ro_arm" in v.reason
    v = verdict([DRONE], "obj_book@ws_ground")
    assert v.signal == "LoAError" and "no robot can pick up obj_book" in v.reason
    assert verdict([], "obj_book@ws_ground").signal == "LoAError"


def test_los_for_a_skill_nobody_has_and_for_a_kind_missing_its_base_skill():
    v = verdict([ARM, DRONE], "wipe:obj_spill")
    assert v.signal == "LoSError" and "wipe" in v.reason
    handless = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)"], workload=1000,
                         position="position#3")
    v = verdict([handless, DRONE], "obj_book@ws_ground")
    assert v.signal == "LoSError" and "ro_arm" in v.reason and "place" in v.reason


def test_lol_names_weights():
    v = verdict([ARM, DRONE], "obj_piano@ws_ground")
    assert v.signal == "LoLError" and "90000 g" in v.reason and "ro_drone 500 g" in v.reason
    light = RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"], workload=100,
                      position="position#1")
    assert verdict([ARM, light], "obj_book@ws_ground").signal == "LoLError"


def test_skills_need_reach():
    assert verdict([WIPER], "wipe:obj_spill").ok  # it drives there
    fixed_wiper = RobotCard(name="ro_arm2", kind="arm", skills=["pick(name)", "place(position#x)",
                                                                 "wipe(name)"],
                            workload=100, position="position#3")
    v = verdict([fixed_wiper], "wipe:obj_spill")
    assert v.signal == "LoAError" and "ro_arm2 can wipe" in v.reason
    assert verdict([fixed_wiper, ARM, DRONE], "wipe:obj_book").ok
